/* fuzz_udp.c - the UDP transport's datagram decoder (hal/can_udp.c) on any bytes.
 *
 * A datagram comes from anyone on the multicast group. Whatever it holds, the
 * decoder must return (no crash, no allocation beyond the datagram's own size,
 * which ASan's allocator would report), and a frame it accepts must survive
 * its own encoder: encode(decode(d)) decodes to the same frame. */
#include <msgpack.h>     /* msgpack_zone */
#include <stdint.h>      /* uint8_t */
#include <stdlib.h>      /* abort */
#include <string.h>      /* memcmp */
#include "hal/can_udp.h" /* can_udp_decode, can_udp_encode */

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static msgpack_zone zone;
    static int ready;
    if (!ready) {
        msgpack_zone_init(&zone, MSGPACK_ZONE_CHUNK_SIZE);
        ready = 1;
    }
    struct can_frame f, g;
    double ts, ts2;
    if (can_udp_decode(&zone, data, size, &f, &ts) != CAN_UDP_OK)
        return 0;
    uint8_t buf[CAN_UDP_MAX_DATAGRAM];
    const size_t n = can_udp_encode(&f, ts, buf, sizeof buf);
    if (n == 0 || can_udp_decode(&zone, buf, n, &g, &ts2) != CAN_UDP_OK)
        abort(); /* a frame the decoder took, its own encoder refuses */
    if (g.can_id != f.can_id || g.can_dlc != f.can_dlc || memcmp(g.data, f.data, f.can_dlc) != 0 ||
        memcmp(&ts, &ts2, sizeof ts) != 0)
        abort();
    return 0;
}
