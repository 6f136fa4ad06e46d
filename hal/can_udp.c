/* can_udp.c - a CAN port on UDP multicast, python-can udp_multicast compatible (see can_udp.h). */
#define _GNU_SOURCE /* ppoll (can_fd_wait.h): a wait with microsecond resolution */
#include "can_udp.h"
#include "can_fd_wait.h" /* can_fd_wait */
#include <arpa/inet.h>   /* inet_pton */
#include <errno.h>       /* errno, E* */
#include <math.h>        /* isfinite */
#include <msgpack.h>     /* msgpack_packer, msgpack_unpack, msgpack_zone */
#include <net/if.h>      /* if_nametoindex */
#include <stdio.h>       /* snprintf */
#include <string.h>      /* memcmp, memcpy, memset, strlen */
#include <sys/socket.h>  /* socket, bind, connect, recvmsg, send, SO_RXQ_OVFL */
#include <time.h>        /* clock_gettime */
#include <unistd.h>      /* close */

/* The keys, in python-can's order (pack_message's dict): the encoder writes
 * them so, and the decoder marks each one off as it is seen. */
enum {
    K_TIMESTAMP, K_ARBITRATION_ID, K_IS_EXTENDED_ID, K_IS_REMOTE_FRAME, K_IS_ERROR_FRAME,
    K_CHANNEL, K_DLC, K_DATA, K_IS_FD, K_BITRATE_SWITCH, K_ERROR_STATE_INDICATOR, K_COUNT
};
static const char *const key_names[K_COUNT] = {
    "timestamp", "arbitration_id", "is_extended_id", "is_remote_frame", "is_error_frame",
    "channel", "dlc", "data", "is_fd", "bitrate_switch", "error_state_indicator",
};

/* ---- encoder --------------------------------------------------------------- */
/* The packer writes into a caller's fixed buffer: no allocation per frame. */
typedef struct {
    uint8_t *buf;
    size_t cap, len;
} fixed_buf_t;

static int fixed_write(void *data, const char *bytes, size_t n)
{
    fixed_buf_t *fb = data;
    if (n > fb->cap - fb->len)
        return -1;
    memcpy(fb->buf + fb->len, bytes, n);
    fb->len += n;
    return 0;
}

static int pack_key(msgpack_packer *pk, int key)
{
    size_t n = strlen(key_names[key]);
    return msgpack_pack_str(pk, n) || msgpack_pack_str_body(pk, key_names[key], n);
}

size_t can_udp_encode(const struct can_frame *frame, double timestamp_s, uint8_t *buf, size_t cap)
{
    if (!can_frame_valid(frame))
        return 0;
    bool ext = (frame->can_id & CAN_EFF_FLAG) != 0;
    bool rtr = (frame->can_id & CAN_RTR_FLAG) != 0;
    bool err = (frame->can_id & CAN_ERR_FLAG) != 0;
    if (rtr && err)
        return 0; /* python-can refuses a frame that is both */
    /* python-can's arbitration_id carries no flags; an error frame's id is
     * its error class bits (as python-can's socketcan interface does). */
    uint32_t id = frame->can_id & (err ? CAN_ERR_MASK : ext ? CAN_EFF_MASK : CAN_SFF_MASK);
    uint8_t data_len = rtr ? 0 : frame->can_dlc; /* a remote frame has a dlc, no data */

    fixed_buf_t fb = { .buf = buf, .cap = cap, .len = 0 };
    msgpack_packer pk;
    msgpack_packer_init(&pk, &fb, fixed_write);
    /* msgpack-c picks the shortest encoding of each integer, as Python's
     * msgpack does, so the bytes equal pack_message()'s for the same frame. */
    int bad = msgpack_pack_map(&pk, K_COUNT);
    bad |= pack_key(&pk, K_TIMESTAMP) || msgpack_pack_double(&pk, timestamp_s);
    bad |= pack_key(&pk, K_ARBITRATION_ID) || msgpack_pack_uint32(&pk, id);
    bad |= pack_key(&pk, K_IS_EXTENDED_ID) || (ext ? msgpack_pack_true(&pk) : msgpack_pack_false(&pk));
    bad |= pack_key(&pk, K_IS_REMOTE_FRAME) || (rtr ? msgpack_pack_true(&pk) : msgpack_pack_false(&pk));
    bad |= pack_key(&pk, K_IS_ERROR_FRAME) || (err ? msgpack_pack_true(&pk) : msgpack_pack_false(&pk));
    bad |= pack_key(&pk, K_CHANNEL) || msgpack_pack_nil(&pk);
    bad |= pack_key(&pk, K_DLC) || msgpack_pack_uint8(&pk, frame->can_dlc);
    bad |= pack_key(&pk, K_DATA) || msgpack_pack_bin_with_body(&pk, frame->data, data_len);
    bad |= pack_key(&pk, K_IS_FD) || msgpack_pack_false(&pk);
    bad |= pack_key(&pk, K_BITRATE_SWITCH) || msgpack_pack_false(&pk);
    bad |= pack_key(&pk, K_ERROR_STATE_INDICATOR) || msgpack_pack_false(&pk);
    return bad ? 0 : fb.len;
}

/* ---- decoder --------------------------------------------------------------- */
static int key_index(const msgpack_object *key)
{
    if (key->type != MSGPACK_OBJECT_STR)
        return -1;
    for (int k = 0; k < K_COUNT; k++)
        if (key->via.str.size == strlen(key_names[k])
            && memcmp(key->via.str.ptr, key_names[k], key->via.str.size) == 0)
            return k;
    return -1;
}

/* The decoded values, before the frame checks. */
typedef struct {
    double timestamp;
    uint64_t id;
    bool ext, rtr, err, fd, brs, esi;
    uint64_t dlc;
    const uint8_t *data;
    uint32_t data_len;
} fields_t;

static bool take_bool(const msgpack_object *v, bool *out)
{
    if (v->type != MSGPACK_OBJECT_BOOLEAN)
        return false;
    *out = v->via.boolean;
    return true;
}

/* One value into fields_t; false when its type is not what python-can sends
 * (or what Message() would accept in its place, for the timestamp). */
static bool take_value(int key, const msgpack_object *v, fields_t *f)
{
    switch (key) {
    case K_TIMESTAMP:
        if (v->type == MSGPACK_OBJECT_FLOAT64 || v->type == MSGPACK_OBJECT_FLOAT32)
            f->timestamp = v->via.f64;
        else if (v->type == MSGPACK_OBJECT_POSITIVE_INTEGER)
            f->timestamp = (double)v->via.u64;
        else
            return false;
        return true;
    case K_ARBITRATION_ID:
        if (v->type != MSGPACK_OBJECT_POSITIVE_INTEGER)
            return false; /* a negative id is refused as a type: no such frame */
        f->id = v->via.u64;
        return true;
    case K_IS_EXTENDED_ID: return take_bool(v, &f->ext);
    case K_IS_REMOTE_FRAME: return take_bool(v, &f->rtr);
    case K_IS_ERROR_FRAME: return take_bool(v, &f->err);
    case K_IS_FD: return take_bool(v, &f->fd);
    case K_BITRATE_SWITCH: return take_bool(v, &f->brs);
    case K_ERROR_STATE_INDICATOR: return take_bool(v, &f->esi);
    case K_CHANNEL: /* whatever the sender calls its channel: not used here */
        return v->type == MSGPACK_OBJECT_NIL || v->type == MSGPACK_OBJECT_STR
               || v->type == MSGPACK_OBJECT_POSITIVE_INTEGER || v->type == MSGPACK_OBJECT_NEGATIVE_INTEGER;
    case K_DLC:
        if (v->type != MSGPACK_OBJECT_POSITIVE_INTEGER)
            return false;
        f->dlc = v->via.u64;
        return true;
    case K_DATA:
        if (v->type != MSGPACK_OBJECT_BIN)
            return false;
        f->data = (const uint8_t *)v->via.bin.ptr;
        f->data_len = v->via.bin.size;
        return true;
    default:
        return false;
    }
}

/* python-can's Message._check, for classical frames. */
static can_udp_err_t check_fields(const fields_t *f)
{
    if (!isfinite(f->timestamp) || f->timestamp < 0.0)
        return CAN_UDP_E_FRAME;
    if (f->rtr && (f->err || f->fd))
        return CAN_UDP_E_FRAME;
    if (f->ext ? f->id >= 0x20000000U : f->id >= 0x800U)
        return CAN_UDP_E_FRAME;
    if (f->dlc > (f->fd ? 64U : 8U))
        return CAN_UDP_E_FRAME;
    if (f->rtr ? f->data_len != 0 : f->dlc != f->data_len)
        return CAN_UDP_E_FRAME;
    if (!f->fd && (f->brs || f->esi))
        return CAN_UDP_E_FRAME;
    if (f->fd)
        return CAN_UDP_E_FD;
    return CAN_UDP_OK;
}

static can_udp_err_t decode_object(const msgpack_object *obj, struct can_frame *frame, double *timestamp_s)
{
    if (obj->type != MSGPACK_OBJECT_MAP)
        return CAN_UDP_E_NOT_MAP;
    if (obj->via.map.size != K_COUNT)
        return CAN_UDP_E_KEY;
    /* Keys first, values after: the answer for a datagram does not depend on
     * the order of its keys. 11 distinct known keys = exactly python-can's. */
    int keys[K_COUNT];
    uint32_t seen = 0;
    for (uint32_t i = 0; i < K_COUNT; i++) {
        keys[i] = key_index(&obj->via.map.ptr[i].key);
        if (keys[i] < 0 || (seen & (1U << keys[i])))
            return CAN_UDP_E_KEY;
        seen |= 1U << keys[i];
    }
    fields_t f;
    memset(&f, 0, sizeof f);
    for (uint32_t i = 0; i < K_COUNT; i++)
        if (!take_value(keys[i], &obj->via.map.ptr[i].val, &f))
            return CAN_UDP_E_TYPE;
    can_udp_err_t err = check_fields(&f);
    if (err != CAN_UDP_OK)
        return err;
    memset(frame, 0, sizeof *frame);
    frame->can_id = (uint32_t)f.id | (f.ext ? CAN_EFF_FLAG : 0U) | (f.rtr ? CAN_RTR_FLAG : 0U)
                    | (f.err ? CAN_ERR_FLAG : 0U);
    frame->can_dlc = (uint8_t)f.dlc;
    if (f.data_len > 0)
        memcpy(frame->data, f.data, f.data_len);
    *timestamp_s = f.timestamp;
    return CAN_UDP_OK;
}

/* Big-endian unsigned of n bytes at p. */
static uint32_t be(const uint8_t *p, unsigned n)
{
    uint32_t v = 0;
    for (unsigned i = 0; i < n; i++)
        v = (v << 8) | p[i];
    return v;
}

/* Does every header in buf[0, len) claim no more than the bytes left? msgpack-c
 * trusts a map's or an array's count and allocates its elements before it
 * reads one, so that five bytes (dd ff ff ff ff, an array of 2^32 - 1) ask
 * for 128 GiB. Walked first, a datagram's allocation is bounded by its own
 * length: each element takes a byte at least, and so each claimed one must. */
static bool msgpack_sizes_fit(const uint8_t *buf, size_t len)
{
    size_t pos = 0, pending = 1; /* objects still to read */
    while (pending > 0) {
        if (pos >= len || pending > len - pos)
            return false;
        const uint8_t b = buf[pos++];
        pending--;
        size_t skip = 0, count = 0;
        unsigned n = 0; /* bytes of a length or count field */
        if (b <= 0x7f || b >= 0xe0 || b == 0xc0 || b == 0xc2 || b == 0xc3) {
            /* fixint, nil, bool: the byte itself */
        } else if (b <= 0x8f) {
            count = 2u * (b & 0x0fu);
        } else if (b <= 0x9f) {
            count = b & 0x0fu;
        } else if (b <= 0xbf) {
            skip = b & 0x1fu;
        } else {
            switch (b) {
            case 0xc4: case 0xd9: n = 1; break;              /* bin8, str8 */
            case 0xc5: case 0xda: n = 2; break;              /* bin16, str16 */
            case 0xc6: case 0xdb: n = 4; break;              /* bin32, str32 */
            case 0xc7: n = 1; skip = 1; break;               /* ext8: length, type */
            case 0xc8: n = 2; skip = 1; break;
            case 0xc9: n = 4; skip = 1; break;
            case 0xca: skip = 4; break;                      /* float32 */
            case 0xcb: skip = 8; break;                      /* float64 */
            case 0xcc: case 0xd0: skip = 1; break;           /* (u)int8 */
            case 0xcd: case 0xd1: skip = 2; break;
            case 0xce: case 0xd2: skip = 4; break;
            case 0xcf: case 0xd3: skip = 8; break;
            case 0xd4: skip = 2; break;                      /* fixext 1..16: type and data */
            case 0xd5: skip = 3; break;
            case 0xd6: skip = 5; break;
            case 0xd7: skip = 9; break;
            case 0xd8: skip = 17; break;
            case 0xdc: case 0xde: n = 2; break;              /* array16, map16 */
            case 0xdd: case 0xdf: n = 4; break;              /* array32, map32 */
            default: return false;                            /* 0xc1: never used */
            }
            if (n > 0) {
                if (n > len - pos)
                    return false;
                const size_t v = be(buf + pos, n), left = len - pos - n;
                pos += n;
                /* compared before scaling, so that nothing wraps on a 32-bit size_t */
                if (b == 0xdc || b == 0xdd) {
                    if (v > left)
                        return false;
                    count = v;
                } else if (b == 0xde || b == 0xdf) {
                    if (v > left / 2)
                        return false;
                    count = 2 * v;
                } else {
                    if (v > left || skip > left - v)
                        return false;
                    skip += v;
                }
            }
        }
        if (skip > len - pos || count > len - pos)
            return false;
        pos += skip;
        pending += count;
    }
    return true;
}

can_udp_err_t can_udp_decode(struct msgpack_zone *zone, const uint8_t *buf, size_t len,
                             struct can_frame *frame, double *timestamp_s)
{
    if (len == 0 || len > CAN_UDP_MAX_DATAGRAM || !msgpack_sizes_fit(buf, len))
        return CAN_UDP_E_MSGPACK;
    size_t off = 0;
    msgpack_object obj;
    /* One whole object, nothing after it (EXTRA_BYTES), nothing missing
     * (CONTINUE). The zone keeps its first chunk across clears, so steady
     * state allocates nothing. */
    msgpack_unpack_return r = msgpack_unpack((const char *)buf, len, &off, zone, &obj);
    can_udp_err_t err = (r == MSGPACK_UNPACK_SUCCESS) ? decode_object(&obj, frame, timestamp_s)
                                                      : CAN_UDP_E_MSGPACK;
    msgpack_zone_clear(zone);
    return err;
}

const char *can_udp_err_name(can_udp_err_t err)
{
    switch (err) {
    case CAN_UDP_OK: return "ok";
    case CAN_UDP_E_MSGPACK: return "not one msgpack object";
    case CAN_UDP_E_NOT_MAP: return "not a msgpack map";
    case CAN_UDP_E_KEY: return "missing, unknown or repeated key";
    case CAN_UDP_E_TYPE: return "value of the wrong type";
    case CAN_UDP_E_FRAME: return "frame refused (dlc, id or flags)";
    case CAN_UDP_E_FD: return "CAN FD frame";
    default: return "unknown";
    }
}

/* ---- the port -------------------------------------------------------------- */
static can_udp_t *udp_of(can_port_t *port)
{
    return (can_udp_t *)port->backend;
}

static double realtime_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static can_status_t udp_send(can_port_t *port, const struct can_frame *frame)
{
    can_udp_t *udp = udp_of(port);
    uint8_t buf[256]; /* one classical frame packs to under 200 bytes */
    size_t n = can_udp_encode(frame, realtime_s(), buf, sizeof buf);
    if (n == 0) {
        port->stats.tx_rejected++;
        return CAN_EINVAL;
    }
    /* The socket is connected to the group: send() goes there. */
    ssize_t sent = send(udp->tx_fd, buf, n, MSG_DONTWAIT);
    if (sent == (ssize_t)n) {
        port->stats.tx_frames++;
        return CAN_OK;
    }
    udp->stats.send_errors++;
    return (sent < 0 && (errno == EAGAIN || errno == ENOBUFS)) ? CAN_FULL : CAN_EIO;
}

static bool is_own(const can_udp_t *udp, const struct sockaddr_storage *from)
{
    if (udp->family == AF_INET) {
        const struct sockaddr_in *a = (const struct sockaddr_in *)from;
        const struct sockaddr_in *self = (const struct sockaddr_in *)&udp->self;
        return a->sin_family == AF_INET && a->sin_port == self->sin_port
               && a->sin_addr.s_addr == self->sin_addr.s_addr;
    }
    const struct sockaddr_in6 *a = (const struct sockaddr_in6 *)from;
    return a->sin6_family == AF_INET6 && a->sin6_port == udp->self.sin6_port
           && memcmp(&a->sin6_addr, &udp->self.sin6_addr, sizeof a->sin6_addr) == 0;
}

/* SO_RXQ_OVFL: the socket's count of datagrams dropped for a full receive
 * buffer comes with each datagram; what it grew by since is lost frames. */
static void take_drop_counter(can_udp_t *udp, struct msghdr *msg)
{
    for (struct cmsghdr *c = CMSG_FIRSTHDR(msg); c != NULL; c = CMSG_NXTHDR(msg, c)) {
        if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL
            && c->cmsg_len >= CMSG_LEN(sizeof(uint32_t))) {
            uint32_t drops;
            memcpy(&drops, CMSG_DATA(c), sizeof drops);
            udp->port.stats.rx_overruns += drops - udp->kernel_drops;
            udp->kernel_drops = drops;
        }
    }
}

static void count_drop(can_udp_t *udp, can_udp_err_t err)
{
    switch (err) {
    case CAN_UDP_E_FD: udp->stats.fd_ignored++; return;
    case CAN_UDP_E_KEY: udp->stats.bad_key++; break;
    case CAN_UDP_E_TYPE: udp->stats.bad_type++; break;
    case CAN_UDP_E_FRAME: udp->stats.bad_frame++; break;
    default: udp->stats.not_msgpack++; break;
    }
    udp->port.stats.rx_malformed++;
}

/* splitmix64: small and good enough for a loss model (hal/ has no lib/). */
static uint64_t loss_draw(can_udp_t *udp)
{
    uint64_t z = (udp->loss_state += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

void can_udp_set_rx_loss(can_udp_t *udp, double fraction, uint64_t seed)
{
    udp->loss_state = seed;
    udp->loss_below = !(fraction > 0.0) ? 0
                      : fraction >= 1.0 ? UINT64_MAX
                                        : (uint64_t)(fraction * 18446744073709551616.0);
}

static can_status_t udp_recv(can_port_t *port, struct can_frame *frame)
{
    can_udp_t *udp = udp_of(port);
    for (;;) {
        uint8_t buf[CAN_UDP_MAX_DATAGRAM + 1]; /* one byte more: a longer datagram shows */
        struct sockaddr_storage from;
        struct iovec iov = { .iov_base = buf, .iov_len = sizeof buf };
        union { /* aligned room for the SO_RXQ_OVFL counter */
            char bytes[CMSG_SPACE(sizeof(uint32_t))];
            struct cmsghdr align;
        } control;
        struct msghdr msg = {
            .msg_name = &from, .msg_namelen = sizeof from, .msg_iov = &iov, .msg_iovlen = 1,
            .msg_control = control.bytes, .msg_controllen = sizeof control.bytes,
        };
        ssize_t n = recvmsg(udp->rx_fd, &msg, MSG_DONTWAIT | MSG_TRUNC);
        if (n < 0)
            return (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) ? CAN_EMPTY : CAN_EIO;
        take_drop_counter(udp, &msg);
        if (is_own(udp, &from)) {
            udp->stats.own++;
            continue;
        }
        /* With MSG_TRUNC, n is the datagram's real length. */
        struct timespec t0, t1;
        clock_gettime(CLOCK_MONOTONIC, &t0);
        can_udp_err_t err = (size_t)n > CAN_UDP_MAX_DATAGRAM
            ? CAN_UDP_E_MSGPACK
            : can_udp_decode(udp->zone, buf, (size_t)n, frame, &udp->last_timestamp);
        if (err != CAN_UDP_OK) {
            /* What a stranger's datagram costs the node: the proof that none
             * can take a tick from it (docs/transports.md). */
            clock_gettime(CLOCK_MONOTONIC, &t1);
            int64_t ns = (int64_t)(t1.tv_sec - t0.tv_sec) * 1000000000 + (t1.tv_nsec - t0.tv_nsec);
            if (ns > (int64_t)udp->stats.refused_max_ns)
                udp->stats.refused_max_ns = ns > UINT32_MAX ? UINT32_MAX : (uint32_t)ns;
            count_drop(udp, err);
            continue;
        }
        if (udp->loss_below != 0 && loss_draw(udp) < udp->loss_below) {
            udp->stats.rx_lost_by_plan++;
            continue;
        }
        port->stats.rx_frames++;
        return CAN_OK;
    }
}

static can_status_t udp_wait(can_port_t *port, uint32_t timeout_us)
{
    return can_fd_wait(udp_of(port)->rx_fd, timeout_us);
}

static const can_port_ops_t udp_ops = { .send = udp_send, .recv = udp_recv, .wait = udp_wait };

void can_udp_cfg_default(can_udp_cfg_t *cfg)
{
    cfg->group = CAN_UDP_GROUP_V4;
    cfg->port = CAN_UDP_PORT;
    cfg->hop_limit = 1;
    cfg->ifname = NULL;
}

/* Make both sockets, join, connect; on failure return -errno (fds closed by
 * the caller). */
static int setup_v4(can_udp_t *udp, const struct in_addr *group, const can_udp_cfg_t *cfg)
{
    const char *ifname = cfg->ifname ? cfg->ifname : "lo";
    unsigned int ifindex = if_nametoindex(ifname);
    if (ifindex == 0)
        return -ENODEV;
    int on = 1, off = 0, ttl = cfg->hop_limit;
    struct sockaddr_in addr = { .sin_family = AF_INET, .sin_port = htons(cfg->port), .sin_addr = *group };
    struct ip_mreqn mreq = { .imr_multiaddr = *group, .imr_ifindex = (int)ifindex };
    if (setsockopt(udp->rx_fd, SOL_SOCKET, SO_REUSEADDR, &on, sizeof on) < 0
        || setsockopt(udp->rx_fd, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on) < 0
        || setsockopt(udp->rx_fd, IPPROTO_IP, IP_MULTICAST_ALL, &off, sizeof off) < 0
        || bind(udp->rx_fd, (struct sockaddr *)&addr, sizeof addr) < 0
        || setsockopt(udp->rx_fd, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mreq, sizeof mreq) < 0)
        return -errno;
    struct ip_mreqn out = { .imr_ifindex = (int)ifindex };
    if (setsockopt(udp->tx_fd, IPPROTO_IP, IP_MULTICAST_IF, &out, sizeof out) < 0
        || setsockopt(udp->tx_fd, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof ttl) < 0
        || setsockopt(udp->tx_fd, IPPROTO_IP, IP_MULTICAST_LOOP, &on, sizeof on) < 0
        || connect(udp->tx_fd, (struct sockaddr *)&addr, sizeof addr) < 0)
        return -errno;
    return 0;
}

static int setup_v6(can_udp_t *udp, const struct in6_addr *group, const can_udp_cfg_t *cfg)
{
    unsigned int ifindex = 0; /* the routing table's choice */
    if (cfg->ifname != NULL && (ifindex = if_nametoindex(cfg->ifname)) == 0)
        return -ENODEV;
    int on = 1, hops = cfg->hop_limit;
    struct sockaddr_in6 addr = { .sin6_family = AF_INET6, .sin6_port = htons(cfg->port),
                                 .sin6_addr = *group, .sin6_scope_id = ifindex };
    struct ipv6_mreq mreq = { .ipv6mr_multiaddr = *group, .ipv6mr_interface = ifindex };
    if (setsockopt(udp->rx_fd, SOL_SOCKET, SO_REUSEADDR, &on, sizeof on) < 0
        || setsockopt(udp->rx_fd, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on) < 0
        || setsockopt(udp->rx_fd, IPPROTO_IPV6, IPV6_V6ONLY, &on, sizeof on) < 0
        || bind(udp->rx_fd, (struct sockaddr *)&addr, sizeof addr) < 0
        || setsockopt(udp->rx_fd, IPPROTO_IPV6, IPV6_JOIN_GROUP, &mreq, sizeof mreq) < 0)
        return -errno;
    int all_off = 0; /* Linux >= 4.20; where it is missing, the bind to the group still filters */
    (void)setsockopt(udp->rx_fd, IPPROTO_IPV6, IPV6_MULTICAST_ALL, &all_off, sizeof all_off);
    if ((ifindex != 0
         && setsockopt(udp->tx_fd, IPPROTO_IPV6, IPV6_MULTICAST_IF, &ifindex, sizeof ifindex) < 0)
        || setsockopt(udp->tx_fd, IPPROTO_IPV6, IPV6_MULTICAST_HOPS, &hops, sizeof hops) < 0
        || setsockopt(udp->tx_fd, IPPROTO_IPV6, IPV6_MULTICAST_LOOP, &on, sizeof on) < 0
        || connect(udp->tx_fd, (struct sockaddr *)&addr, sizeof addr) < 0)
        return -errno;
    return 0;
}

int can_udp_open(can_udp_t *udp, const can_udp_cfg_t *cfg)
{
    memset(udp, 0, sizeof *udp);
    udp->rx_fd = udp->tx_fd = -1;
    if (cfg->group == NULL || cfg->hop_limit == 0)
        return -EINVAL;
    union {
        struct in_addr v4;
        struct in6_addr v6;
    } group;
    if (inet_pton(AF_INET, cfg->group, &group.v4) == 1) {
        if (!IN_MULTICAST(ntohl(group.v4.s_addr)))
            return -EINVAL;
        udp->family = AF_INET;
    } else if (inet_pton(AF_INET6, cfg->group, &group.v6) == 1) {
        if (!IN6_IS_ADDR_MULTICAST(&group.v6))
            return -EINVAL;
        udp->family = AF_INET6;
    } else {
        return -EINVAL;
    }
    udp->zone = msgpack_zone_new(MSGPACK_ZONE_CHUNK_SIZE);
    if (udp->zone == NULL)
        return -ENOMEM;
    udp->rx_fd = socket(udp->family, SOCK_DGRAM | SOCK_CLOEXEC, IPPROTO_UDP);
    udp->tx_fd = socket(udp->family, SOCK_DGRAM | SOCK_CLOEXEC, IPPROTO_UDP);
    int rc = (udp->rx_fd < 0 || udp->tx_fd < 0) ? -errno
             : udp->family == AF_INET ? setup_v4(udp, &group.v4, cfg)
                                      : setup_v6(udp, &group.v6, cfg);
    /* The connected send socket's own address: what our datagrams come from. */
    socklen_t self_len = sizeof udp->self;
    if (rc == 0 && getsockname(udp->tx_fd, (struct sockaddr *)&udp->self, &self_len) < 0)
        rc = -errno;
    if (rc != 0) {
        can_udp_close(udp);
        return rc;
    }
    if (udp->family == AF_INET)
        snprintf(udp->name, sizeof udp->name, "udp:%s:%u", cfg->group, (unsigned)cfg->port);
    else
        snprintf(udp->name, sizeof udp->name, "udp:[%s]:%u", cfg->group, (unsigned)cfg->port);
    udp->port.ops = &udp_ops;
    udp->port.backend = udp;
    udp->port.name = udp->name;
    return 0;
}

void can_udp_close(can_udp_t *udp)
{
    if (udp->rx_fd >= 0)
        close(udp->rx_fd);
    if (udp->tx_fd >= 0)
        close(udp->tx_fd);
    udp->rx_fd = udp->tx_fd = -1;
    if (udp->zone != NULL)
        msgpack_zone_free(udp->zone);
    udp->zone = NULL;
}
