/* can_frame.h - the one CAN frame type of the project: SocketCAN's struct can_frame.
 *
 * On Linux this is <linux/can.h> itself, so a frame read from a raw socket is the
 * frame the firmware handles. Elsewhere (a Cortex-M build) the same layout is
 * declared here, so firmware/ never depends on a hosted system. */
#ifndef CAN_FRAME_H
#define CAN_FRAME_H

#include <stdint.h> /* uint8_t, uint32_t */

#if defined(__linux__) && !defined(CAN_FRAME_FREESTANDING)
#include <linux/can.h> /* struct can_frame, CAN_*_FLAG, CAN_SFF_MASK */
#else
typedef uint32_t canid_t;
#define CAN_EFF_FLAG 0x80000000U /* extended frame format (29-bit id) */
#define CAN_RTR_FLAG 0x40000000U /* remote transmission request */
#define CAN_ERR_FLAG 0x20000000U /* error message frame */
#define CAN_SFF_MASK 0x000007FFU
#define CAN_EFF_MASK 0x1FFFFFFFU
#define CAN_MAX_DLEN 8
struct can_frame {
    canid_t can_id; /* 32-bit id + EFF/RTR/ERR flags */
    uint8_t can_dlc; /* payload length, 0..8 */
    uint8_t __pad;
    uint8_t __res0;
    uint8_t len8_dlc;
    uint8_t data[CAN_MAX_DLEN] __attribute__((aligned(8)));
};
#endif

#endif /* CAN_FRAME_H */
