#!/usr/bin/python3
"""board_pycan.py - python-can talks to the emulated board directly.

  board_pycan.py PTY

PTY is the board's serial line (qemu -serial pty). The script knows nothing
of the project's code: it is python-can 4.x (Debian's python3-can) with its
`slcan` interface, pyserial, and the CAN ids and layouts of docs/tensile.dbc.
  1. corrupted SLCAN lines (bad hex, a wrong length, dlc 9, an id above 29
     bits, a line cut in half, an overlong line) written raw: the board must
     count each one and keep ticking (its "#s" figures, docs/mcu.md);
  2. at 100 ticks a second ("#r100"), a python-can slcan bus reads the board's heartbeat (0x701), STATUS
     (0x181), telemetry (0x281, 0x381) and SYNC (0x080);
  3. commands: an SDO download and upload of speed_mm_per_min (0x2001,
     um/min), answered on 0x581; NMT stop and start, seen in the heartbeat.
Exit 0 when all holds, 1 with the reason otherwise.
"""
import struct
import sys
import time

import can
import serial

BAD_LINES = [b"t18G8000000000000000", b"t1823AABB", b"t182900000000000000000",
             b"T200000000", b"t1828000", b"7" * 100]


def figures(port: serial.Serial) -> dict:
    """The board's '#v NAME VALUE' lines, after '#s', up to '#z'."""
    port.reset_input_buffer()
    port.write(b"#s\r")
    out, buf, end = {}, b"", time.time() + 3
    while time.time() < end:
        buf += port.read(4096)
        while b"\r" in buf:
            line, buf = buf.split(b"\r", 1)
            if line.startswith(b"#v "):
                name, value = line[3:].split()
                out[name.decode()] = int(value)
            elif line == b"#z":
                return out
    raise RuntimeError("no '#z' from the board")


def expect(cond: bool, what: str) -> None:
    if not cond:
        print("FAIL:", what)
        sys.exit(1)
    print("ok:", what)


def main() -> int:
    pty = sys.argv[1]
    # 1. corrupted lines, raw
    with serial.serial_for_url(pty, baudrate=115200, timeout=0.05) as port:
        before = figures(port)
        port.write(b"".join(line + b"\r" for line in BAD_LINES))
        time.sleep(0.2)
        after = figures(port)
        # 100 ticks a second: the board's frames (some 1 300 a second at 1 kHz)
        # would outrun python-can's one-message-a-call reader on a loaded
        # machine, and its answers would wait behind them.
        port.write(b"#r100\r")
    rejected = after["slcan_rejected"] - before["slcan_rejected"]
    expect(rejected == len(BAD_LINES), f"the board rejected and counted all {len(BAD_LINES)} corrupted lines "
           f"(hex {after['slcan_bad_hex']}, length {after['slcan_bad_length']}, dlc {after['slcan_bad_dlc']}, "
           f"id {after['slcan_bad_id']}, overlong {after['slcan_overlong']})")
    expect(after["ticks"] > before["ticks"], f"and kept ticking ({before['ticks']} -> {after['ticks']} ticks)")

    # 2. python-can's slcan bus on the same line
    bus = can.Bus(interface="slcan", channel=pty, ttyBaudrate=115200, sleep_after_open=0)
    try:
        seen, heartbeat = {}, None
        end = time.time() + 2
        while time.time() < end:
            msg = bus.recv(0.1)
            if msg is None:
                continue
            seen[msg.arbitration_id] = seen.get(msg.arbitration_id, 0) + 1
            if msg.arbitration_id == 0x701:
                heartbeat = msg.data[0]
        for ident, name in ((0x701, "heartbeat"), (0x181, "STATUS"), (0x281, "TELEM_FORCE"),
                            (0x381, "TELEM_MOTION"), (0x080, "SYNC")):
            expect(seen.get(ident, 0) > 0, f"{name} 0x{ident:03X} from the board ({seen.get(ident, 0)} in 2 s)")
        expect(heartbeat in (5, 127), f"heartbeat NMT state {heartbeat} (operational or pre-operational)")

        def sdo(data: bytes) -> bytes:
            bus.send(can.Message(arbitration_id=0x601, data=data, is_extended_id=False))
            end = time.time() + 5
            while time.time() < end:
                msg = bus.recv(0.1)
                if msg is not None and msg.arbitration_id == 0x581:
                    return bytes(msg.data)
            raise RuntimeError("no SDO answer on 0x581")

        # 3. commands: SDO download 7000 um/min to 0x2001, upload it back
        answer = sdo(bytes([0x23, 0x01, 0x20, 0x00]) + struct.pack("<i", 7000))
        expect(answer[:4] == bytes([0x60, 0x01, 0x20, 0x00]), f"SDO download of 0x2001 acknowledged ({answer.hex()})")
        answer = sdo(bytes([0x40, 0x01, 0x20, 0x00, 0, 0, 0, 0]))
        value = struct.unpack("<i", answer[4:8])[0]
        expect(answer[0] == 0x43 and value == 7000, f"SDO upload of 0x2001 gives {value} um/min ({answer.hex()})")

        def heartbeat_after(command: int, want: int) -> list:
            """The heartbeat states seen until one says want (2 s at most)."""
            bus.send(can.Message(arbitration_id=0x000, data=[command, 0x01], is_extended_id=False))
            states, end = [], time.time() + 5
            while time.time() < end and (not states or states[-1] != want):
                msg = bus.recv(0.1)
                if msg is not None and msg.arbitration_id == 0x701:
                    states.append(msg.data[0])
            return states

        states = heartbeat_after(0x02, 4)
        expect(states[-1:] == [4], f"NMT stop: the board's heartbeat says stopped (4; seen {states})")
        states = heartbeat_after(0x01, 5)
        expect(states[-1:] == [5], f"NMT start: the board's heartbeat says operational (5; seen {states})")
    finally:
        bus.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
