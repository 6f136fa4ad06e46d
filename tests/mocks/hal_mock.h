/* hal_mock.h - the HAL (hal.h) for the firmware's unit tests: CMocka mocks and a recorder.
 *
 * Inputs come from CMocka's queues:
 *   hal_sample_read()        *sample = *mock_ptr_type(const hal_sample_t *):
 *                            will_return_always(hal_sample_read, &feed) and
 *                            change `feed` between ticks (set feed.fresh too);
 *   hal_peer_silence_ticks() mock_type(uint32_t): will_return / _count / _always.
 * hal_ticks() returns hal_mock.ticks (the test's clock); received frames come
 * from hal_mock_rx_push(). Outputs are recorded: every hal_drive_write() (and,
 * when hal_mock.check_drive is set, its arguments are check_expected()), every
 * hal_can_send() frame in hal_mock.tx. */
#ifndef HAL_MOCK_H
#define HAL_MOCK_H

#include <stdbool.h>            /* bool */
#include <stdint.h>             /* uint32_t */
#include "hal/hal.h"            /* hal_sample_t, struct can_frame */

#define HAL_MOCK_TX_LEN 8192 /* frames recorded; more are counted in tx_lost */
#define HAL_MOCK_RX_LEN 256

typedef struct {
    uint32_t ticks;            /* what hal_ticks() returns */
    uint32_t init_calls;
    /* drive */
    uint32_t drive_writes;
    int32_t drive_velocity_nm_per_s; /* the last write */
    bool drive_enable;
    bool check_drive;          /* check_expected(velocity_nm_per_s), check_expected(enable) */
    /* bus out */
    struct can_frame tx[HAL_MOCK_TX_LEN];
    uint32_t tx_count;
    uint32_t tx_lost;
    bool tx_fail;              /* hal_can_send() returns false (frames still recorded) */
    bool bus_off;              /* what hal_can_bus_off() returns */
    /* bus in */
    struct can_frame rx[HAL_MOCK_RX_LEN];
    uint32_t rx_head, rx_tail;
} hal_mock_t;

extern hal_mock_t hal_mock;

void hal_mock_reset(void);
/* Queue a frame for hal_can_receive(); false when the queue is full. */
bool hal_mock_rx_push(const struct can_frame *f);
/* Forget the recorded frames. */
void hal_mock_tx_clear(void);
/* How many recorded frames have this can_id; *first (if not NULL) = the index
 * of the first one, or -1. */
uint32_t hal_mock_tx_count(uint32_t can_id, int32_t *first);
/* The n-th (0-based) recorded frame with this can_id, or NULL. */
const struct can_frame *hal_mock_tx_nth(uint32_t can_id, uint32_t n);

#endif /* HAL_MOCK_H */
