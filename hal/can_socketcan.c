/* can_socketcan.c - a CAN port on a Linux CAN_RAW socket (see can_socketcan.h). */
#define _GNU_SOURCE /* ppoll (can_fd_wait.h): a wait with microsecond resolution */
#include "can_socketcan.h"
#include "can_fd_wait.h"     /* can_fd_wait */
#include <errno.h>           /* errno, E* */
#include <linux/can/error.h> /* CAN_ERR_* */
#include <linux/can/raw.h>   /* SOL_CAN_RAW, CAN_RAW_* */
#include <net/if.h>          /* if_nametoindex */
#include <string.h>          /* memset, memcpy, strlen */
#include <sys/socket.h>      /* socket, setsockopt, recvmsg, SO_RXQ_OVFL */
#include <unistd.h>          /* write, close */

static can_socketcan_t *sc_of(can_port_t *port)
{
    return (can_socketcan_t *)port->backend;
}

void can_socketcan_cfg_default(can_socketcan_cfg_t *cfg)
{
    memset(cfg, 0, sizeof *cfg);
}

const char *can_bus_state_name(can_bus_state_t state)
{
    switch (state) {
    case CAN_BUS_ACTIVE: return "error-active";
    case CAN_BUS_WARNING: return "error-warning";
    case CAN_BUS_PASSIVE: return "error-passive";
    case CAN_BUS_OFF: return "bus-off";
    default: return "unknown";
    }
}

bool can_err_decode(const struct can_frame *frame, can_err_info_t *info)
{
    memset(info, 0, sizeof *info);
    if (!(frame->can_id & CAN_ERR_FLAG) || frame->can_dlc != CAN_ERR_DLC)
        return false;
    info->classes = frame->can_id & CAN_ERR_MASK;
    info->tx_errors = frame->data[6];
    info->rx_errors = frame->data[7];
    /* Bus-off outranks everything in the same frame; a restart means the
     * controller is error-active again; otherwise data[1] says which
     * threshold was crossed (passive before warning: the worse one counts). */
    if (info->classes & CAN_ERR_BUSOFF) {
        info->state_known = true;
        info->state = CAN_BUS_OFF;
    } else if (info->classes & CAN_ERR_RESTARTED) {
        info->state_known = true;
        info->state = CAN_BUS_ACTIVE;
    } else if (info->classes & CAN_ERR_CRTL) {
        uint8_t crtl = frame->data[1];
        info->state_known = true;
        if (crtl & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE))
            info->state = CAN_BUS_PASSIVE;
        else if (crtl & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING))
            info->state = CAN_BUS_WARNING;
        else if (crtl & CAN_ERR_CRTL_ACTIVE)
            info->state = CAN_BUS_ACTIVE;
        else
            info->state_known = false; /* only an overflow report */
    }
    return true;
}

static void take_error_frame(can_socketcan_t *sc, const struct can_frame *frame)
{
    can_err_info_t info;
    sc->stats.error_frames++;
    if (!can_err_decode(frame, &info)) {
        sc->port.stats.rx_malformed++;
        return;
    }
    sc->last_error = info;
    if (!info.state_known)
        return;
    if (info.state == CAN_BUS_OFF && sc->state != CAN_BUS_OFF)
        sc->stats.bus_off++;
    if (info.state == CAN_BUS_PASSIVE && sc->state != CAN_BUS_PASSIVE)
        sc->stats.passive++;
    if (info.state == CAN_BUS_ACTIVE && sc->state == CAN_BUS_OFF)
        sc->stats.restarted++;
    sc->state = info.state;
}

/* SO_RXQ_OVFL: the kernel hands the socket's drop counter (a free-running
 * uint32) with every frame; the difference since the last frame is what was
 * lost in between. */
static void take_drop_counter(can_socketcan_t *sc, struct msghdr *msg)
{
    for (struct cmsghdr *c = CMSG_FIRSTHDR(msg); c != NULL; c = CMSG_NXTHDR(msg, c)) {
        if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL
            && c->cmsg_len >= CMSG_LEN(sizeof(uint32_t))) {
            uint32_t drops;
            memcpy(&drops, CMSG_DATA(c), sizeof drops);
            sc->port.stats.rx_overruns += drops - sc->kernel_drops;
            sc->kernel_drops = drops;
        }
    }
}

static can_status_t sc_send(can_port_t *port, const struct can_frame *frame)
{
    can_socketcan_t *sc = sc_of(port);
    if (!can_frame_valid(frame)) {
        port->stats.tx_rejected++;
        return CAN_EINVAL;
    }
    struct can_frame copy = *frame;
    memset(copy.data + copy.can_dlc, 0, (size_t)(CAN_MAX_DLEN - copy.can_dlc));
    copy.__pad = copy.__res0 = copy.len8_dlc = 0;
    ssize_t n = write(sc->fd, &copy, sizeof copy);
    if (n == (ssize_t)sizeof copy) {
        port->stats.tx_frames++;
        return CAN_OK;
    }
    /* ENOBUFS/EAGAIN: the interface's transmit queue is full, the frame is
     * lost; anything else (ENETDOWN when bus-off or down) is a transport error. */
    if (n < 0 && (errno == ENOBUFS || errno == EAGAIN))
        return CAN_FULL;
    return CAN_EIO;
}

static can_status_t sc_recv(can_port_t *port, struct can_frame *frame)
{
    can_socketcan_t *sc = sc_of(port);
    for (;;) {
        struct can_frame f;
        struct iovec iov = { .iov_base = &f, .iov_len = sizeof f };
        union { /* aligned room for the SO_RXQ_OVFL counter */
            char buf[CMSG_SPACE(sizeof(uint32_t))];
            struct cmsghdr align;
        } control;
        struct msghdr msg = {
            .msg_iov = &iov, .msg_iovlen = 1,
            .msg_control = control.buf, .msg_controllen = sizeof control.buf,
        };
        ssize_t n = recvmsg(sc->fd, &msg, MSG_DONTWAIT);
        if (n < 0)
            return (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) ? CAN_EMPTY : CAN_EIO;
        take_drop_counter(sc, &msg);
        /* Only classical frames are asked for (no CAN_RAW_FD_FRAMES), so
         * anything but exactly one struct can_frame is not ours to trust. */
        if (n != (ssize_t)sizeof f || (msg.msg_flags & MSG_TRUNC) || f.can_dlc > CAN_MAX_DLEN) {
            port->stats.rx_malformed++;
            continue;
        }
        if (f.can_id & CAN_ERR_FLAG) {
            take_error_frame(sc, &f);
            if (!sc->deliver_error_frames)
                continue;
        } else if (!can_frame_valid(&f)) {
            port->stats.rx_malformed++;
            continue;
        }
        *frame = f;
        port->stats.rx_frames++;
        return CAN_OK;
    }
}

static can_status_t sc_wait(can_port_t *port, uint32_t timeout_us)
{
    return can_fd_wait(sc_of(port)->fd, timeout_us);
}

static const can_port_ops_t socketcan_ops = { .send = sc_send, .recv = sc_recv, .wait = sc_wait };

static int fail(int fd)
{
    int err = errno;
    close(fd);
    return -err;
}

int can_socketcan_open(can_socketcan_t *sc, const char *ifname, const can_socketcan_cfg_t *cfg)
{
    memset(sc, 0, sizeof *sc);
    sc->fd = -1;
    if (ifname == NULL || ifname[0] == '\0' || cfg->filter_count > CAN_SOCKETCAN_MAX_FILTERS)
        return -EINVAL;
    size_t len = strlen(ifname);
    if (len >= sizeof sc->ifname)
        return -ENAMETOOLONG;
    memcpy(sc->ifname, ifname, len + 1);

    int fd = socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
    if (fd < 0)
        return -errno;
    unsigned int ifindex = if_nametoindex(ifname);
    if (ifindex == 0) {
        close(fd);
        return -ENODEV;
    }
    if (cfg->filter_count > 0) {
        struct can_filter filters[CAN_SOCKETCAN_MAX_FILTERS];
        for (uint32_t i = 0; i < cfg->filter_count; i++) {
            filters[i].can_id = cfg->filters[i].id;
            filters[i].can_mask = cfg->filters[i].mask;
        }
        if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, filters,
                       (socklen_t)(cfg->filter_count * sizeof filters[0])) < 0)
            return fail(fd);
    }
    can_err_mask_t err_mask = cfg->err_mask ? cfg->err_mask : CAN_ERR_MASK;
    if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) < 0)
        return fail(fd);
    int on = 1;
    if (setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on) < 0)
        return fail(fd);
    struct sockaddr_can addr = { .can_family = AF_CAN, .can_ifindex = (int)ifindex };
    if (bind(fd, (struct sockaddr *)&addr, sizeof addr) < 0)
        return fail(fd);

    sc->fd = fd;
    sc->deliver_error_frames = cfg->deliver_error_frames;
    sc->state = CAN_BUS_ACTIVE;
    sc->port.ops = &socketcan_ops;
    sc->port.backend = sc;
    sc->port.name = sc->ifname;
    return 0;
}

void can_socketcan_close(can_socketcan_t *sc)
{
    if (sc->fd >= 0)
        close(sc->fd);
    sc->fd = -1;
}

can_bus_state_t can_socketcan_bus_state(const can_socketcan_t *sc)
{
    return sc->state;
}
