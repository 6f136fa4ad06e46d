/* can_udp.h - a CAN port on UDP multicast, wire-compatible with python-can's udp_multicast.
 *
 * For machines whose kernel has no CAN. Every frame is one UDP datagram to a
 * multicast group, holding one msgpack map with exactly python-can's 11 keys
 * (timestamp, arbitration_id, is_extended_id, is_remote_frame, is_error_frame,
 * channel, dlc, data, is_fd, bitrate_switch, error_state_indicator), packed as
 * python-can packs them (use_bin_type: keys are str, data is bin), so either
 * side reads the other's datagrams.
 *
 * Differences from python-can, each on purpose:
 *  - a port sends from its own socket and drops its own datagrams when the
 *    group loops them back (python-can receives its own), so that this port
 *    behaves like SocketCAN and the in-process bus;
 *  - IPv4 groups go through the loopback interface unless another one is
 *    named: nothing leaves the machine by default (python-can follows the
 *    routing table; inside a network namespace with 224.0.0.0/4 routed to lo
 *    the two agree). Linux's lo carries no IPv6 multicast, so IPv6 groups
 *    follow the routing table unless an interface is named;
 *  - the receiving socket is bound to the group, not to any address, and
 *    IP_MULTICAST_ALL is off: another group on the same port is not heard.
 * A datagram that python-can would refuse (not msgpack, a missing, unknown or
 * repeated key, a value of the wrong type, dlc != len(data), an 11-bit id of
 * 0x800 or more, ...) is counted and dropped. CAN FD frames do not fit a
 * struct can_frame: they are counted and ignored, as python-can does with fd=False.
 * Datagrams the kernel dropped for a full receive buffer (SO_RXQ_OVFL) are
 * added to the port's rx_overruns. */
#ifndef CAN_UDP_H
#define CAN_UDP_H

#include <netinet/in.h> /* struct sockaddr_in6, in_port_t */
#include <stdbool.h>    /* bool */
#include <stddef.h>     /* size_t */
#include <stdint.h>     /* uint8_t, uint16_t, uint32_t */
#include "can_port.h"   /* can_port_t, can_status_t */

#define CAN_UDP_GROUP_V4 "239.74.163.2"                          /* python-can's DEFAULT_GROUP_IPv4 */
#define CAN_UDP_GROUP_V6 "ff15:7079:7468:6f6e:6465:6d6f:6d63:6173" /* python-can's DEFAULT_GROUP_IPv6 */
#define CAN_UDP_PORT 43113U
#define CAN_UDP_MAX_DATAGRAM 4096U /* python-can's max_buffer */
#define CAN_UDP_IFNAMSIZ 16

typedef struct {
    const char *group; /* multicast address, IPv4 (224.0.0.0/4) or IPv6 (ff00::/8) */
    uint16_t port;
    uint8_t hop_limit; /* IPv4 TTL / IPv6 hop limit; python-can's default is 1 */
    /* Interface to send on and join the group at; NULL: "lo" for IPv4, the
     * routing table's choice for IPv6 (see above). */
    const char *ifname;
} can_udp_cfg_t;

/* Why a datagram was dropped (can_udp_decode's answer). */
typedef enum {
    CAN_UDP_OK = 0,
    CAN_UDP_E_MSGPACK = -1, /* not one whole msgpack object (truncated, trailing bytes, too long) */
    CAN_UDP_E_NOT_MAP = -2, /* msgpack, but not a map */
    CAN_UDP_E_KEY = -3,     /* a key missing, unknown, repeated, or not a string */
    CAN_UDP_E_TYPE = -4,    /* a value of the wrong msgpack type */
    CAN_UDP_E_FRAME = -5,   /* a frame python-can's Message(check=True) refuses */
    CAN_UDP_E_FD = -6,      /* a CAN FD frame: well-formed, but not carried here */
} can_udp_err_t;

typedef struct {
    uint32_t own;         /* our own datagrams, looped back by the group, dropped */
    uint32_t not_msgpack; /* CAN_UDP_E_MSGPACK and CAN_UDP_E_NOT_MAP */
    uint32_t bad_key;     /* CAN_UDP_E_KEY */
    uint32_t bad_type;    /* CAN_UDP_E_TYPE */
    uint32_t bad_frame;   /* CAN_UDP_E_FRAME */
    uint32_t fd_ignored;  /* CAN_UDP_E_FD */
    uint32_t send_errors; /* sendto failed (see errno at the time) */
    uint32_t refused_max_ns; /* the longest decode of a datagram that was refused */
    uint32_t rx_lost_by_plan; /* good frames dropped by the loss model (can_udp_set_rx_loss) */
} can_udp_stats_t;

typedef struct {
    can_port_t port;
    int rx_fd, tx_fd;
    int family; /* AF_INET or AF_INET6 */
    /* the send socket's own address: a datagram from it is our own */
    struct sockaddr_in6 self; /* or a struct sockaddr_in, by family */
    char name[64];            /* "udp:GROUP:PORT", the port's name */
    struct msgpack_zone *zone; /* the decoder's scratch memory, taken once at open */
    double last_timestamp;     /* of the last frame received, seconds */
    uint32_t kernel_drops;     /* the receive socket's SO_RXQ_OVFL count, last seen */
    uint64_t loss_below;       /* the loss model: a frame is lost when a draw is below this */
    uint64_t loss_state;       /* its generator (splitmix64) */
    can_udp_stats_t stats;
} can_udp_t;

/* The defaults: python-can's IPv4 group and port, hop limit 1, loopback. */
void can_udp_cfg_default(can_udp_cfg_t *cfg);

/* Open a port. Returns 0, or a negative errno: -EINVAL for a group that is
 * not a multicast address or a hop limit of 0, -ENODEV for no such interface,
 * -ENOMEM, or what socket(), bind() or the group join said. */
int can_udp_open(can_udp_t *udp, const can_udp_cfg_t *cfg);
void can_udp_close(can_udp_t *udp);

/* Fault injection (soaks, tests): from now on each good frame received is
 * lost with probability fraction (0..1), draws seeded by seed; counted in
 * stats.rx_lost_by_plan. A lossy network, on this receiver only, where the
 * kernel has no netem to do it. 0 turns it off. */
void can_udp_set_rx_loss(can_udp_t *udp, double fraction, uint64_t seed);

/* The codec alone (no socket; for tests and tools).
 * Encode one frame as python-can's pack_message() would: returns the length,
 * or 0 when the frame is malformed or cap too small. */
size_t can_udp_encode(const struct can_frame *frame, double timestamp_s, uint8_t *buf, size_t cap);
/* Decode one datagram. zone is scratch memory (msgpack_zone_init'ed); it is
 * cleared before returning. On CAN_UDP_OK *frame and *timestamp_s are set. */
can_udp_err_t can_udp_decode(struct msgpack_zone *zone, const uint8_t *buf, size_t len,
                             struct can_frame *frame, double *timestamp_s);
const char *can_udp_err_name(can_udp_err_t err);

#endif /* CAN_UDP_H */
