#!/usr/bin/python3
"""hostile_udp.py - a stranger on the multicast group: hostile datagrams at a rate.

  hostile_udp.py GROUP PORT RATE SECONDS [FILE]...

Sends RATE datagrams a second for SECONDS to GROUP:PORT, in turn: each FILE
(the fuzz corpus's allocation bombs and frames, as bytes), msgpack headers that
promise more than the datagram holds (array32 / map32 / str32 / bin32 with
counts up to 2^32 - 1), truncated and random bytes, a frame whose data is
longer than 8 bytes, and an oversized datagram. Prints how many it sent.
Standard library only; run it inside a private network namespace only
(tests/interop/netns.sh): it sends to a multicast group.
"""
import random
import socket
import struct
import sys
import time


def payloads(files):
    out = [open(f, "rb").read() for f in files]
    for count in (1 << 24, 0xFFFFFFFF):
        out.append(b"\xdd" + struct.pack(">I", count))          # array32
        out.append(b"\xdf" + struct.pack(">I", count))          # map32
        out.append(b"\xdb" + struct.pack(">I", count) + b"x")   # str32
        out.append(b"\xc6" + struct.pack(">I", count) + b"y")   # bin32
    out.append(b"\x85")                                          # fixmap of 5, nothing after
    # a python-can shaped map whose data is 64 bytes: no CAN frame has that
    out.append(b"\x83\xa2id\xcd\x01\x82\xa4data\xc4\x40" + bytes(64) + b"\xa3dlc\x40")
    out.append(bytes(65000))                                     # near the UDP limit
    return out


def main() -> int:
    group, port, rate, seconds = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
    fixed = payloads(sys.argv[5:])
    rng = random.Random(12345)
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, 1)
    s.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_LOOP, 1)
    sent, k = 0, 0
    start = time.monotonic()
    while time.monotonic() - start < seconds:
        if k % 3 == 2:
            data = bytes(rng.getrandbits(8) for _ in range(rng.randrange(1, 200)))
        else:
            data = fixed[k % len(fixed)]
        k += 1
        try:
            s.sendto(data, (group, port))
            sent += 1
        except OSError:
            pass
        next_at = start + k / rate
        pause = next_at - time.monotonic()
        if pause > 0:
            time.sleep(pause)
    print(f"hostile_udp: sent {sent} datagrams in {time.monotonic() - start:.1f} s", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
