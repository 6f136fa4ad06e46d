#!/bin/sh
# test_dbc_canmatrix.sh - a second, outside reader of docs/tensile.dbc:
# canmatrix (python3-canmatrix) decodes the controller's SDO frames, built
# here byte by byte as CiA 301 lays them out, for every object of
# firmware/params.def at its default and both limits: the signal the DBC
# multiplexes for the object's index, signed, scaled into the key's unit
# (travel_min_mm's -20 mm default reads -20, not 4274967296). The table is
# read from params.def itself, not from the project's code.
# Skips (77) without python3-canmatrix.
set -u
cd "$(dirname "$0")/../.." || exit 1
PY=${TENSILE_PYTHON:-/usr/bin/python3}
"$PY" -c 'import canmatrix.formats' 2>/dev/null ||
    { echo "test_dbc_canmatrix: SKIP: python3-canmatrix not installed"; exit 77; }
"$PY" - docs/tensile.dbc firmware/params.def <<'PYEOF'
import re
import struct
import sys
import warnings

warnings.simplefilter("ignore")
import logging  # noqa: E402

logging.disable(logging.WARNING)  # its import lists the formats it lacks
import canmatrix.formats  # noqa: E402

dbc, params_def = sys.argv[1], sys.argv[2]
text = re.sub(r"/\*.*?\*/", "", open(params_def, encoding="utf-8").read(), flags=re.S)
params = []
for m in re.finditer(r'PARAM\(\s*(\w+),\s*(0x[0-9A-Fa-f]+),\s*"([^"]*)",\s*"([^"]*)",\s*(-?\d+),\s*"[^"]*",'
                     r'\s*(-?\d+),\s*(-?\d+),\s*(-?\d+),', text):
    params.append(dict(key=m.group(3), index=int(m.group(2), 16), unit=m.group(4), scale=int(m.group(5)),
                       values=[int(m.group(i)) for i in (8, 6, 7)]))  # default, min, max
assert len(params) > 30, f"params.def: {len(params)} parameters read"
db = canmatrix.formats.loadp_flat(dbc)
fail = 0
for cob_id, cs in ((0x581, 0x43), (0x601, 0x23)):
    frame = db.frame_by_id(canmatrix.ArbitrationId(cob_id))
    bad = fail
    for p in params:
        for raw in p["values"]:
            data = bytes([cs]) + struct.pack("<HB", p["index"], 0) + struct.pack("<i", raw)
            decoded = frame.decode(data)
            got = decoded.get(p["key"])
            want = raw / p["scale"]
            others = [n for n, v in decoded.items() if v.signal.multiplex not in (None, "Multiplexor")
                      and n != p["key"]]
            if got is None or abs(float(got.phys_value) - want) > 1e-9 * (1 + abs(want)) \
                    or got.signal.unit != p["unit"] or others:
                print(f"FAIL: {frame.name} 0x{p['index']:04X} raw {raw}: "
                      f"{p['key']} = {None if got is None else got.phys_value} (want {want} {p['unit']}), "
                      f"also decoded {others}")
                fail = 1
    if fail == bad:
        print(f"ok: canmatrix decodes {frame.name}: {len(params)} objects, signed and scaled")
neg = db.frame_by_id(canmatrix.ArbitrationId(0x581)).decode(
    bytes([0x43]) + struct.pack("<HB", 0x2030, 0) + struct.pack("<i", -20000000))
print(f"ok: travel_min_mm = {float(neg['travel_min_mm'].phys_value):g} mm")
sys.exit(fail)
PYEOF
