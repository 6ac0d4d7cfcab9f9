"""ctest check of uvms-rt (issue 4): the case study for 2 s at 1 kHz in real time completes,
the controller's compute time stays under 5 % of the period at p99, and its log matches the
lockstep run (the in-process plant uses the nominal dt, so timing does not change the numbers).

    python3 tests/rt/check_uvms_rt.py PATH/TO/uvms-rt

Needs only NumPy (the log format is read here; see python/uvms/rt_log.py).
"""

from __future__ import annotations

import json
import struct
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np


def read_log(path: Path) -> dict[str, np.ndarray]:
    data = path.read_bytes()
    assert data[:8] == b"UVMSRTLG", "not a uvms-rt log"
    (hlen,) = struct.unpack_from("<I", data, 8)
    header = json.loads(data[12 : 12 + hlen])
    rows, off, cols = header["rows"], 12 + hlen, {}
    for c in header["columns"]:
        dt = np.dtype(c["dtype"])
        cols[c["name"]] = np.frombuffer(data, dt, rows * c["width"], off).reshape(rows, -1)
        off += rows * c["width"] * dt.itemsize
    return cols


def run(exe: str, *args: str) -> dict[str, object]:
    p = subprocess.run([exe, *args, "--json"], capture_output=True, text=True, check=False)
    if p.returncode != 0:
        sys.exit(f"uvms-rt {' '.join(args)}: exit {p.returncode}: {p.stderr}")
    return dict(json.loads(p.stdout))


def main() -> int:
    exe = sys.argv[1]
    with tempfile.TemporaryDirectory() as d:
        rt_log, ls_log = Path(d) / "rt.uvmslog", Path(d) / "ls.uvmslog"
        s = run(exe, "--duration", "2", "--rate-hz", "1000", "--log", str(rt_log))
        run(exe, "--duration", "2", "--rate-hz", "1000", "--mode", "lockstep", "--log", str(ls_log))
        assert s["cycles"] == 2000, s
        assert s["stopped"] == "completed", s
        p99 = s["controller_compute_ns"]["p99"]  # type: ignore[index]
        assert p99 < 0.05 * 1e6, f"controller p99 {p99} ns >= 5 % of the 1 ms period"
        a, b = read_log(rt_log), read_log(ls_log)
        for name in a:
            if name.endswith("_ns") or name == "flags":
                continue
            assert np.array_equal(a[name].view(np.uint64), b[name].view(np.uint64)), name
    print(
        f"uvms-rt 2 s at 1 kHz: ok (controller p99 {p99 / 1000:.1f} us, "
        f"{s['overruns']} overruns; log == lockstep)"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
