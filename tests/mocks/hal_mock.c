/* hal_mock.c - CMocka mocks of hal.h with a recorder (see hal_mock.h). */
#include "hal_mock.h"
#include <setjmp.h> /* jmp_buf, for cmocka.h */
#include <stdarg.h> /* va_list, for cmocka.h */
#include <stddef.h> /* size_t, NULL, for cmocka.h */
#include <cmocka.h> /* mock(), check_expected() */
#include <string.h> /* memset */

hal_mock_t hal_mock;

void hal_mock_reset(void)
{
    memset(&hal_mock, 0, sizeof hal_mock);
}

bool hal_mock_rx_push(const struct can_frame *f)
{
    if (hal_mock.rx_tail - hal_mock.rx_head >= HAL_MOCK_RX_LEN)
        return false;
    hal_mock.rx[hal_mock.rx_tail % HAL_MOCK_RX_LEN] = *f;
    hal_mock.rx_tail++;
    return true;
}

void hal_mock_tx_clear(void)
{
    hal_mock.tx_count = 0;
    hal_mock.tx_lost = 0;
}

uint32_t hal_mock_tx_count(uint32_t can_id, int32_t *first)
{
    uint32_t n = 0;
    if (first)
        *first = -1;
    for (uint32_t i = 0; i < hal_mock.tx_count; i++) {
        if (hal_mock.tx[i].can_id != can_id)
            continue;
        if (n == 0 && first)
            *first = (int32_t)i;
        n++;
    }
    return n;
}

const struct can_frame *hal_mock_tx_nth(uint32_t can_id, uint32_t n)
{
    for (uint32_t i = 0; i < hal_mock.tx_count; i++)
        if (hal_mock.tx[i].can_id == can_id && n-- == 0)
            return &hal_mock.tx[i];
    return NULL;
}

/* ---- hal.h ------------------------------------------------------------------ */
void hal_init(void)
{
    hal_mock.init_calls++;
}

uint32_t hal_ticks(void)
{
    return hal_mock.ticks;
}

void hal_sample_read(hal_sample_t *sample)
{
    const hal_sample_t *src = mock_ptr_type(const hal_sample_t *);
    *sample = *src;
}

void hal_drive_write(int32_t velocity_nm_per_s, bool enable)
{
    hal_mock.drive_writes++;
    hal_mock.drive_velocity_nm_per_s = velocity_nm_per_s;
    hal_mock.drive_enable = enable;
    if (hal_mock.check_drive) {
        check_expected(velocity_nm_per_s);
        check_expected(enable);
    }
}

uint32_t hal_peer_silence_ticks(void)
{
    return mock_type(uint32_t);
}

bool hal_can_send(const struct can_frame *frame)
{
    if (hal_mock.tx_count < HAL_MOCK_TX_LEN)
        hal_mock.tx[hal_mock.tx_count++] = *frame;
    else
        hal_mock.tx_lost++;
    return !hal_mock.tx_fail;
}

bool hal_can_bus_off(void)
{
    return hal_mock.bus_off;
}

bool hal_can_receive(struct can_frame *frame)
{
    if (hal_mock.rx_head == hal_mock.rx_tail)
        return false;
    *frame = hal_mock.rx[hal_mock.rx_head % HAL_MOCK_RX_LEN];
    hal_mock.rx_head++;
    return true;
}
