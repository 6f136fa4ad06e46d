#!/usr/bin/python3
"""dbc_console.py - an outside tool on the machine's bus: python-can plus the DBC, nothing else.

  dbc_console.py DBC GROUP [EXPECTED_PEAK_N]

Joins python-can's udp_multicast bus on GROUP, waits until the controller
reports its plant alive (STATUS), starts a test (HOST_CMD "start"), and
follows it to the end: TELEM_FORCE / TELEM_MOTION samples, their sequence
counter, the RESULT set. Every id, layout, scaling, value name and flag comes
from the DBC file; nothing from the project's code. Exit 0 when the test
completed with a full result set, no sample lost, and the peak force agrees
with the telemetry (and with EXPECTED_PEAK_N within 1 %, when given).
"""
import re
import sys
import time

import can


class Signal:
    def __init__(self, name, mux, start, length, signed, factor, offset, unit):
        self.name, self.mux, self.start, self.length = name, mux, start, length
        self.signed, self.factor, self.offset, self.unit = signed, factor, offset, unit

    def raw(self, payload: int) -> int:
        v = (payload >> self.start) & ((1 << self.length) - 1)
        if self.signed and v & (1 << (self.length - 1)):
            v -= 1 << self.length
        return v


class Message:
    def __init__(self, ident, name, dlc):
        self.id, self.name, self.dlc, self.signals = ident, name, dlc, []


def parse_dbc(path):
    """BO_, SG_ (Intel byte order only, as this DBC uses), VAL_ and CM_ SG_."""
    by_id, by_name, values = {}, {}, {}
    msg = None
    bo = re.compile(r"^BO_ (\d+) (\w+): (\d+) \w+")
    sg = re.compile(r"^ SG_ (\w+) (M|m\d+)? ?: (\d+)\|(\d+)@1([+-]) \(([^,]+),([^)]+)\) \[[^]]*\] \"([^\"]*)\"")
    val = re.compile(r"^VAL_ (\d+) (\w+) (.*);")
    for line in open(path, encoding="utf-8"):
        m = bo.match(line)
        if m:
            msg = Message(int(m.group(1)), m.group(2), int(m.group(3)))
            by_id[msg.id], by_name[msg.name] = msg, msg
            continue
        m = sg.match(line)
        if m and msg is not None:
            mux = m.group(2)
            mux = "M" if mux == "M" else (int(mux[1:]) if mux else None)
            msg.signals.append(Signal(m.group(1), mux, int(m.group(3)), int(m.group(4)), m.group(5) == "-",
                                      float(m.group(6)), float(m.group(7)), m.group(8)))
            continue
        m = val.match(line)
        if m:
            pairs = re.findall(r'(\d+) "([^"]*)"', m.group(3))
            values[(int(m.group(1)), m.group(2))] = {int(k): v for k, v in pairs}
    return by_id, by_name, values


def decode(msg: Message, data: bytes) -> dict:
    payload = int.from_bytes(data, "little")
    out = {}
    mux = None
    for s in msg.signals:
        if s.mux == "M":
            mux = s.raw(payload)
    for s in msg.signals:
        if isinstance(s.mux, int) and s.mux != mux:
            continue
        out[s.name] = s.raw(payload) * s.factor + s.offset
    return out


def encode(msg: Message, **physical) -> bytes:
    payload = 0
    mux = next((int(physical.get(s.name, 0)) for s in msg.signals if s.mux == "M"), None)
    for s in msg.signals:
        if isinstance(s.mux, int) and s.mux != mux:
            continue
        raw = round((physical.get(s.name, 0) - s.offset) / s.factor)
        payload |= (raw & ((1 << s.length) - 1)) << s.start
    return payload.to_bytes(msg.dlc, "little")


def value_of(values, msg: Message, signal: str, name: str) -> int:
    for k, v in values[(msg.id, signal)].items():
        if v == name:
            return k
    raise KeyError(name)


# HOST_CMD says who sends it (Source): the controller takes commands from its host only.
HOST_NODE = 3


def main() -> int:
    if len(sys.argv) not in (3, 4):
        print(__doc__, file=sys.stderr)
        return 2
    by_id, by_name, values = parse_dbc(sys.argv[1])
    expected_peak = float(sys.argv[3]) if len(sys.argv) == 4 else None
    status, cmd, emcy = by_name["STATUS"], by_name["HOST_CMD"], by_name["EMCY_Controller"]
    emcy_name = values[(emcy.id, "ErrorCode")]
    force_msg, motion_msg, result_msg = by_name["TELEM_FORCE"], by_name["TELEM_MOTION"], by_name["RESULT"]
    state_name = values[(status.id, "State")]
    start = value_of(values, cmd, "Command", "start")
    peer_alive = 1 << 7  # CM_ SG_ STATUS Flags: "bit7 plant alive"
    # Before START, one expedited SDO download of sensor_timeout_ms: 100 ms,
    # the value `tensile firmware` boots with already (the plant is a process
    # on a shared machine, not a drive on a real-time bus; see
    # docs/transports.md), written here as an operator would write any other
    # parameter. Its object index (SdoIndex's value table), its signal (the
    # one multiplexed for that index, in ms) and the command specifiers come
    # from the DBC. The answer must be the download reply.
    sdo_rx, sdo_tx = by_name["SDO_RX_Controller"], by_name["SDO_TX_Controller"]
    sdo_param, sdo_value, sdo_sent, sdo_done = "sensor_timeout_ms", 100, False, False
    sdo_index = value_of(values, sdo_rx, "SdoIndex", sdo_param)
    sdo_download = value_of(values, sdo_rx, "SdoCommand", "download")
    sdo_reply = value_of(values, sdo_tx, "SdoCommand", "download_reply")

    samples, lost, last_seq, peak_telemetry, last_extension = 0, 0, None, 0.0, 0.0
    results, total = {}, None
    left_idle, started_at, state = False, None, None
    with can.Bus(interface="udp_multicast", channel=sys.argv[2]) as bus:
        deadline = time.monotonic() + 90.0
        while time.monotonic() < deadline:
            m = bus.recv(timeout=0.5)
            if m is None or m.is_error_frame or m.arbitration_id not in by_id:
                continue
            msg = by_id[m.arbitration_id]
            if len(m.data) != msg.dlc:
                continue  # not as the DBC says: not ours to trust
            sig = decode(msg, bytes(m.data))
            if msg is sdo_tx and sdo_sent and not sdo_done and int(sig["SdoIndex"]) == sdo_index:
                if int(sig["SdoCommand"]) != sdo_reply:
                    print(f"dbc_console: SDO download refused: {sig}", file=sys.stderr)
                    break
                sdo_done = True
                print(f"dbc_console: {sdo_param} = {sdo_value} by SDO (object 0x{sdo_index:04X})", file=sys.stderr)
            if msg is status:
                state = state_name.get(int(sig["State"]), "?")
                if not sdo_sent and int(sig["Flags"]) & peer_alive and state == "idle":
                    bus.send(can.Message(arbitration_id=sdo_rx.id, is_extended_id=False,
                                         data=encode(sdo_rx, SdoCommand=sdo_download, SdoIndex=sdo_index,
                                                     SdoSubindex=0, **{sdo_param: sdo_value})))
                    sdo_sent = True
                if started_at is None and sdo_done and int(sig["Flags"]) & peer_alive and state == "idle":
                    bus.send(can.Message(arbitration_id=cmd.id, data=encode(cmd, Command=start, Source=HOST_NODE),
                                         is_extended_id=False))
                    started_at = time.monotonic()
                    print(f"dbc_console: plant alive, START sent (Command={start})", file=sys.stderr)
                if state != "idle" and started_at is not None:
                    left_idle = True
                if left_idle and state == "idle" and total is not None and len(results) >= total:
                    break
                if state == "fault":
                    print(f"dbc_console: controller in fault: {sig}", file=sys.stderr)
                    break
            elif msg is emcy and started_at is not None and not left_idle:
                # a refused command is an EMCY whose ErrorCode the DBC names refused_*
                name = emcy_name.get(int(sig["ErrorCode"]), "?")
                if name.startswith("refused_") and int(sig["FaultValue"]) == start:
                    print(f"dbc_console: START refused: {name}", file=sys.stderr)
                    break
            elif msg is force_msg and left_idle:
                seq = int(sig["TelemetrySeq"])
                if last_seq is not None:
                    lost += (seq - last_seq - 1) % 256
                last_seq = seq
                samples += 1
                peak_telemetry = max(peak_telemetry, sig["Force"])
            elif msg is motion_msg and left_idle:
                last_extension = sig["Extension"]
            elif msg is result_msg:
                index = int(sig["ResultIndex"])
                name = [s.name for s in result_msg.signals if s.mux == index][0]
                results[name] = sig[name]
                total = int(sig["ResultTotal"])
    print(f"dbc_console: final state {state}, {samples} samples, {lost} lost by TelemetrySeq, "
          f"peak telemetry {peak_telemetry:.3f} N, last extension {last_extension:.4f} mm", file=sys.stderr)
    for k, v in results.items():
        print(f"dbc_console: RESULT {k} = {v:g}", file=sys.stderr)
    ok = left_idle and state == "idle" and total is not None and len(results) >= total and samples > 1000
    ok = ok and lost == 0 and "PeakForce" in results
    ok = ok and abs(results["PeakForce"] - peak_telemetry) <= 0.01 * peak_telemetry
    if ok and expected_peak is not None:
        ok = abs(results["PeakForce"] - expected_peak) <= 0.01 * expected_peak
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
