"""The fixed-rate executable uvms-rt: the JSON interface, lockstep logs equal to the Python run
bit for bit, real-time runs with overrun accounting (with and without the spin window and the
warm-up) whose logs equal the lockstep run's, the UDP plant path against `uvms plant-server`
(with injected loss and delay), the safe stop on a non-finite state, the watchdog, SIGINT after
the ready line, and argument and scenario errors naming key and value. With thrusters: the
lockstep log (the allocator's columns included) equals the Python run bit for bit, the UDP plant
applies the thrusts it is sent (its lockstep log equals the in-process one) and a plant for
another thruster count refuses the run with a message.

Timing: nothing here waits a fixed time for the executable; time budgets are generous and bound
medians or the 2000-cycle p99 (its 20th worst cycle), never a maximum."""

from __future__ import annotations

import json
import os
import selectors
import shutil
import subprocess
import sys
import sysconfig
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import uvms
from uvms.cli import main as uvms_main
from uvms.cycle_log import TIMING_COLUMNS

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "scenarios" / "paper.yaml"
THRUSTERS = ROOT / "scenarios" / "faults" / "thrusters.yaml"
THRUSTERS_SATURATED = ROOT / "scenarios" / "faults" / "thrusters_saturated.yaml"
ALLOCATOR_COLUMNS = (
    "thrust",
    "h0_achieved",
    "h0_unallocated",
    "thrusters_limited",
    "dofs_limited",
    "alloc_iterations",
    "alloc_converged",
    "allocation_ns",
)
KEYS = ("controller_compute_ns", "plant_compute_ns", "wakeup_latency_ns", "period_ns")


def _find_uvms_rt() -> str | None:
    """$UVMS_RT, the one installed beside this Python, PATH, then the build trees."""
    candidates = [
        os.environ.get("UVMS_RT"),
        str(Path(sysconfig.get_paths()["scripts"]) / "uvms-rt"),
        shutil.which("uvms-rt"),
        str(ROOT / "build" / "ctest" / "cpp" / "uvms-rt"),
    ]
    for c in candidates:
        if c and Path(c).is_file() and os.access(c, os.X_OK):
            return c
    return None


UVMS_RT = _find_uvms_rt()


def test_uvms_rt_is_installed_beside_the_interpreter() -> None:
    # `pip install .` puts the executable in this environment's scripts directory
    installed = Path(sysconfig.get_paths()["scripts"]) / "uvms-rt"
    assert installed.is_file(), f"{installed} missing: `pip install .` must install uvms-rt"
    assert os.access(installed, os.X_OK), f"{installed} is not executable"
    p = subprocess.run([str(installed), "--help"], capture_output=True, text=True, check=False)
    assert p.returncode == 0, p.stderr
    assert "--scenario" in p.stdout + p.stderr


def rt(*args: str, timeout: float = 60.0) -> subprocess.CompletedProcess[str]:
    assert UVMS_RT is not None, "uvms-rt is neither installed nor built (pip install .)"
    return subprocess.run(
        [UVMS_RT, *args], capture_output=True, text=True, timeout=timeout, check=False
    )


def rt_json(*args: str) -> dict[str, Any]:
    p = rt(*args, "--json")
    assert p.returncode == 0, p.stderr
    out: dict[str, Any] = json.loads(p.stdout)
    return out


class PlantServer:
    """`uvms plant-server --port 0` in a subprocess; .port is the port it announced."""

    def __init__(self, *extra: str, scenario: Path = PAPER) -> None:
        self.proc = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "uvms",
                "plant-server",
                "--port",
                "0",
                "--scenario",
                str(scenario),
                "--idle-timeout",
                "3",
                "--max-runs",
                "1",
                *extra,
            ],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        assert self.proc.stdout is not None
        line = self.proc.stdout.readline()
        assert "udp://127.0.0.1:" in line, line + self.proc.stderr.read()
        self.port = int(line.rsplit(":", 1)[1])
        self.url = f"udp://127.0.0.1:{self.port}"

    def wait(self) -> int:
        """Wait for the server to stop by itself; returns its exit status."""
        self.proc.communicate(timeout=10)  # also closes the pipes
        return self.proc.returncode

    def __enter__(self) -> PlantServer:
        return self

    def __exit__(self, *exc: object) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.communicate(timeout=10)


def test_default_is_the_case_study():
    a = rt_json("--duration", "0.2", "--mode", "lockstep")
    b = rt_json("--scenario", str(PAPER), "--duration", "0.2", "--mode", "lockstep")
    assert a["ee_position_error_final_m"] == b["ee_position_error_final_m"]
    assert a["scenario"] == b["scenario"] == "paper"


def assert_logs_bit_identical(a: Any, b: Any) -> None:
    """Every column but the measured timing ones, compared as IEEE-754 bit patterns."""
    assert a.rows == b.rows
    assert list(a.columns) == list(b.columns)
    for name in a.columns:
        if name in TIMING_COLUMNS:
            continue
        assert np.array_equal(a[name].view(np.uint64), b[name].view(np.uint64)), name


@pytest.fixture(scope="module")
def lockstep_2s(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, Any], Any]:
    """The case study for 2 s at 1 kHz in lockstep: its summary and its log."""
    log = tmp_path_factory.mktemp("lockstep") / "ls.npz"
    s = rt_json(
        "--scenario", str(PAPER), "--duration", "2", "--mode", "lockstep", "--log", str(log)
    )
    assert s["cycles"] == 2000
    return s, uvms.read_log(log)


@pytest.fixture(scope="module")
def realtime_2s(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, Any], Any]:
    """The same 2 s at 1 kHz in real time (the default options): its summary and its log."""
    log = tmp_path_factory.mktemp("realtime") / "rt.npz"
    s = rt_json("--scenario", str(PAPER), "--duration", "2", "--rate-hz", "1000", "--log", str(log))
    return s, uvms.read_log(log)


def test_json_interface_lockstep(lockstep_2s):
    s = lockstep_2s[0]
    assert s["cycles"] == s["cycles_planned"] == 2000
    assert s["overruns"] == 0
    assert s["mode"] == "lockstep"
    for k in KEYS:
        assert set(s[k]) >= {"p50", "p99", "p999", "max"}, k
    assert 0.0 <= s["ee_position_error_final_m"] < 0.1
    assert s["stopped"] == "completed"
    assert s["spin_us"] == 0
    assert s["warm"] is False


def test_the_log_is_an_npz_that_numpy_reads(tmp_path):
    log = tmp_path / "ls.npz"
    s = rt_json("--duration", "0.05", "--mode", "lockstep", "--log", str(log))
    schema = json.loads(uvms.cycle_log_schema(6))
    with np.load(log) as z:  # no pickle, no uvms code
        assert sorted(z.files) == sorted([c["name"] for c in schema] + ["meta"])
        for c in schema:
            assert z[c["name"]].dtype == np.dtype(c["dtype"]), c["name"]
            assert z[c["name"]].shape == (50, *c["shape"]), c["name"]
        meta = json.loads(str(z["meta"]))
        q = z["q"]
    assert meta["format"] == "uvms-cycle-log"
    assert meta["columns"] == schema
    assert meta["meta"]["summary"] == s  # the JSON summary, in the file
    assert meta["meta"]["uvms_version"] == uvms.__version__
    assert np.array_equal(uvms.read_log(log)["q"], q)
    # the Python writer writes the same format
    assert uvms_main(["run", str(PAPER), "--out", str(tmp_path / "py"), "--duration", "0.05"]) == 0
    with np.load(tmp_path / "py" / "log.npz") as z:
        assert sorted(z.files) == sorted([c["name"] for c in schema] + ["meta"])
        py = json.loads(str(z["meta"]))
        assert py["columns"] == schema
        assert np.array_equal(z["q"].view(np.uint64), q.view(np.uint64))


def test_lockstep_log_equals_python_run_bit_for_bit(tmp_path, lockstep_2s):
    s, a = lockstep_2s
    assert uvms_main(["run", str(PAPER), "--out", str(tmp_path / "py"), "--duration", "2"]) == 0
    b = uvms.read_log(tmp_path / "py" / "log.npz")
    assert a.rows == b.rows == 2000
    assert_logs_bit_identical(a, b)
    # the same final error (Eigen's norm vs NumPy's: last-bit differences only)
    assert s["ee_position_error_final_m"] == pytest.approx(
        b.meta["ee_position_error_final_m"], rel=1e-12
    )


def test_lockstep_with_faults_equals_python_run_bit_for_bit(tmp_path):
    # every fault that acts through ClosedLoop::control (sim/faults.hpp), early in a 1 s run
    cs = uvms.paper_case_study()
    f = uvms.FaultConfig()
    f.noise_p0_W = [0.02, 0.02, 0.02]
    f.noise_q = [1e-4] * 6
    f.delay_periods = 3
    f.h0_max = [3000.0] * 6
    f.lost_vehicle_direction = 1
    f.lost_vehicle_direction_time = 0.3
    f.lost_joint = 6
    f.lost_joint_time = 0.4
    f.payload_mass = 20.0
    f.payload_volume = 0.01
    f.payload_time = 0.5
    f.current_step_W = [0.3, 0.3, 0.0]
    f.current_step_time = 0.6
    f.buoyancy_error = 0.02
    f.buoyancy_error_time = 0.0
    cs.faults = f
    cs.duration = 1.0
    scenario = tmp_path / "faulted.yaml"
    uvms.dump_scenario(cs, str(scenario), "faulted", "lockstep")
    rt_log = tmp_path / "rt.npz"
    s = rt_json("--scenario", str(scenario), "--log", str(rt_log))
    assert s["cycles"] == 1000
    assert uvms_main(["run", str(scenario), "--out", str(tmp_path / "py")]) == 0
    a = uvms.read_log(rt_log)
    b = uvms.read_log(tmp_path / "py" / "log.npz")
    assert a.rows == b.rows == 1000
    assert_logs_bit_identical(a, b)
    assert np.all(a["tau"][400:, 5] == 0.0)
    assert np.all(a["h0"][300:, 1] == 0.0)


def check_realtime_accounting(s: dict[str, Any], cycles: int, period_ns: float) -> None:
    """The loop's own accounting of a real-time run that completed."""
    assert s["cycles"] == cycles
    assert s["stopped"] == "completed"
    assert isinstance(s["overruns"], int)
    assert s["overruns"] >= 0
    # every skipped grid point is an overrun: cycle k started at or after its deadline, and the
    # last one's is (cycles - 1 + overruns) periods after the start (the upper margin: the last
    # cycle's own wake-up and compute, generous for a loaded machine)
    grid_s = (cycles - 1 + s["overruns"]) * period_ns * 1e-9
    assert grid_s - 1e-6 <= s["wall_time_s"] <= grid_s + 0.5
    assert s["period_ns"]["p50"] == pytest.approx(period_ns, rel=0.05)
    assert s["wakeup_latency_ns"]["p50"] >= 0  # never before the deadline


def test_realtime_1khz_accounts_overruns(realtime_2s):
    s, t = realtime_2s
    check_realtime_accounting(s, 2000, 1e6)
    assert s["spin_us"] == 0
    assert s["warm"] is False
    assert s["sleep_latency_ns"]["p50"] >= 0  # spin 0: the wake-up latency itself
    # the controller's compute time stays well under the period: under 5 % of it at p50 (about
    # 0.5 % on the benchmark machine) and under half of it at the p99 of 2000 cycles. Budgets
    # only, and generous ones: on a shared 2-core VM with the other test worker busy, preemptions
    # have set the p99 at 51 µs (10 µs quiet); the benchmark measures the real figures.
    assert s["controller_compute_ns"]["p50"] < 0.05 * 1e6
    assert s["controller_compute_ns"]["p99"] < 0.5 * 1e6
    assert t.rows == 2000
    assert np.all(t["controller_ns"] > 0)
    # the JSON percentiles are those of the log's columns
    assert s["controller_compute_ns"]["max"] == t["controller_ns"].max()
    assert s["wakeup_latency_ns"]["max"] == t["wakeup_latency_ns"].max()


def test_realtime_log_equals_lockstep_bit_for_bit(realtime_2s, lockstep_2s):
    """In-process plant: wall-clock timing does not change the numbers (dt is nominal)."""
    assert_logs_bit_identical(realtime_2s[1], lockstep_2s[1])


def test_warm_with_thrusters_keeps_the_allocation_bit_for_bit(tmp_path):
    # the saturated thruster scenario: --warm also allocates the dry h0 on a scratch copy of the
    # allocator (its warm start copied, the live one untouched), so the thrust commands, the
    # allocator's report and every other column equal the lockstep run's bit for bit
    log = tmp_path / "warm.npz"
    args = ("--scenario", str(THRUSTERS_SATURATED), "--duration", "0.5")
    s = rt_json(*args, "--spin-us", "200", "--warm", "--log", str(log))
    assert s["warm"] is True
    ls = tmp_path / "ls.npz"
    rt_json(*args, "--mode", "lockstep", "--log", str(ls))
    a, b = uvms.read_log(log), uvms.read_log(ls)
    assert a.rows == b.rows > 0
    assert np.any(a["alloc_iterations"] > 0)  # saturated: the warm-up ran the active set
    assert_logs_bit_identical(a, b)


def test_spin_and_warm_keep_the_numbers_and_the_rate(tmp_path):
    # 0.5 s at 1 kHz, waking 200 µs early and warming the controller in the window: the same
    # log as the lockstep run (the warm-up runs on scratch copies), the loop's accounting holds,
    # the wake-up latency is what the kernel's exceeds the window by, and the options are in the
    # summary
    log = tmp_path / "spin.npz"
    s = rt_json("--duration", "0.5", "--spin-us", "200", "--warm", "--log", str(log))
    check_realtime_accounting(s, 500, 1e6)
    assert s["spin_us"] == 200
    assert s["warm"] is True
    assert set(s["sleep_latency_ns"]) >= {"p50", "p99", "p999", "max"}
    # the cycle starts by the spin, not by the kernel's wake-up: at the median, later by no
    # more than what the kernel's lateness exceeds the window by (plus a generous 50 µs)
    lat, sleep = s["wakeup_latency_ns"]["p50"], s["sleep_latency_ns"]["p50"]
    assert 0 <= lat <= max(0.0, sleep - 200e3) + 50e3
    ls = tmp_path / "ls.npz"
    rt_json("--duration", "0.5", "--mode", "lockstep", "--log", str(ls))
    a, b = uvms.read_log(log), uvms.read_log(ls)
    assert a.rows == 500
    assert_logs_bit_identical(a, b)


def test_udp_plant_server_1s():
    with PlantServer() as server:
        s = rt_json(
            "--scenario",
            str(PAPER),
            "--duration",
            "1",
            "--plant",
            server.url,
            "--plant-timeout-ms",
            "0.8",
        )
        assert server.wait() == 0  # bounded: stops by itself after the run
    assert s["cycles"] == 1000
    assert s["stopped"] == "completed"
    assert s["states_missing"] <= 50
    assert s["ee_position_error_final_m"] < 0.1


def test_udp_injected_loss_and_delay():
    with PlantServer("--drop", "0.03", "--delay-us", "1500", "--delay-prob", "0.02") as server:
        s = rt_json(
            "--scenario",
            str(PAPER),
            "--duration",
            "1",
            "--plant",
            server.url,
            "--plant-timeout-ms",
            "0.5",
        )
        assert server.wait() == 0
    assert s["cycles"] == 1000
    assert s["stopped"] == "completed"
    assert s["states_missing"] > 0  # reported
    # the safe command when it must (the final read after the loop may miss one more)
    assert abs(s["safe_commands"] - s["states_missing"]) <= 1
    assert s["states_late"] > 0
    # The loop keeps its rate: the median period is one period of 1 ms, not the plant's reply
    # time (a loop paced by the replies, not sleeping) and not two periods (one in two skipped,
    # waiting for late states). The budget is wide because a loaded machine wakes the loop late.
    assert 0.9e6 <= s["period_ns"]["p50"] <= 1.9e6


def test_watchdog_stops_when_the_plant_stops_answering():
    with PlantServer("--drop", "1") as server:
        p = rt("--duration", "2", "--plant", server.url, "--watchdog-ms", "50", "--json")
        server.proc.kill()
    assert p.returncode == 4, p.stderr
    assert "watchdog: no state from the plant for 50 cycles" in p.stderr
    assert json.loads(p.stdout)["stopped"] == "watchdog"


def test_non_finite_state_triggers_the_safe_stop(tmp_path):
    log = tmp_path / "f.npz"
    p = rt(
        "--mode",
        "lockstep",
        "--duration",
        "1",
        "--inject-fault",
        "nan-state@100",
        "--log",
        str(log),
        "--json",
    )
    assert p.returncode == 3
    assert "non-finite state (q[0] = nan) at cycle 100 (t = 0.1" in p.stderr
    assert "safe command sent, loop stopped" in p.stderr
    s = json.loads(p.stdout)
    assert s["stopped"] == "fault"
    assert s["cycles"] == 101
    t = uvms.read_log(log)
    assert t["flags"][-1] & 1  # the safe command
    assert np.all(t["h0"][-1] == 0.0)
    assert np.all(t["tau"][-1] == 0.0)


def test_non_finite_command_triggers_the_safe_stop():
    p = rt("--mode", "lockstep", "--duration", "1", "--inject-fault", "nan-command@7")
    assert p.returncode == 3
    assert "non-finite command at cycle 7" in p.stderr


def wait_for_line(proc: subprocess.Popen[str], text: str, timeout: float) -> list[str]:
    """Read proc's stderr line by line until a line contains `text` (fails after `timeout` s or
    when the process ends first); returns the lines read."""
    assert proc.stderr is not None
    lines: list[str] = []
    deadline = time.monotonic() + timeout
    with selectors.DefaultSelector() as sel:
        sel.register(proc.stderr, selectors.EVENT_READ)
        while not any(text in line for line in lines):
            left = deadline - time.monotonic()
            assert left > 0, f"no {text!r} on stderr within {timeout} s: {lines}"
            if sel.select(left):
                line = proc.stderr.readline()
                assert line, f"uvms-rt ended before {text!r}: {lines}"
                lines.append(line)
    return lines


def test_sigint_stops_cleanly(tmp_path, interrupt):
    assert UVMS_RT is not None
    log = tmp_path / "s.npz"

    def started(proc: subprocess.Popen[str]) -> None:
        # the handlers are installed when it says so, however long the set-up took
        wait_for_line(proc, "uvms-rt: ready", timeout=60)
        time.sleep(0.2)  # let a few cycles run (not needed for a clean stop)

    code, out, err = interrupt([UVMS_RT, "--duration", "60", "--log", str(log), "--json"], started)
    assert code == 0, err
    s = json.loads(out)
    assert s["stopped"] == "signal"
    assert 0 < s["cycles"] < 60000
    assert uvms.read_log(log).rows == s["cycles"]


def test_ready_line_once_before_the_summary():
    p = rt("--duration", "0.01", "--mode", "lockstep", "--json")
    assert p.returncode == 0, p.stderr
    assert p.stderr.splitlines().count("uvms-rt: ready") == 1
    json.loads(p.stdout)
    # nothing built, nothing ready: a bad argument exits before the line
    assert "uvms-rt: ready" not in rt("--rate-hz", "0").stderr.splitlines()


@pytest.mark.parametrize(
    ("old", "new", "fragment"),
    [
        ("mass: 80", "mass: -80", "plant.links[0].mass: must be > 0 (got -80)"),
        ("lambda_p0: 0.4", "lambda_p0: 0.4\n  gain: 3", "controller.gain: unknown key"),
        ("dt: 0.001", "dt: 1e-9", "run.dt: must be in"),
        ("Q0: [1, 0, 0, 0]", "Q0: [1, 1, 0, 0]", "initial.Q0: must be a unit quaternion"),
        ("Q0: [1, 0, 0, 0]", "Q0: [0, 0, 0, 0]", "initial.Q0: must be a unit quaternion"),
        ("q: [0, -0.5", "q: [.nan, -0.5", "initial.q[0]: must be finite (got .nan)"),
        ("mass: 80", "mass: .inf", "plant.links[0].mass: must be finite (got .inf)"),
    ],
)
def test_bad_scenario_errors_name_key_and_value(tmp_path, old, new, fragment):
    bad = tmp_path / "bad.yaml"
    bad.write_text(PAPER.read_text().replace(old, new, 1))
    p = rt("--scenario", str(bad), "--duration", "0.1", "--json")
    assert p.returncode == 2
    assert f"{bad}: {fragment}" in p.stderr
    assert p.stdout == ""  # nothing ran


def test_bad_arguments():
    assert rt("--rate-hz", "0").returncode == 2
    assert rt("--plant", "udp://10.0.0.1:5000").returncode == 2
    assert "--help" in rt("--help").stdout


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (("--spin-us", "-1"), "--spin-us: must be >= 0 (got -1)"),
        (("--spin-us", "nan"), "--spin-us: must be a finite number (got 'nan')"),
        (("--spin-us", "x"), "--spin-us: must be a finite number (got 'x')"),
        (
            ("--spin-us", "1000"),
            "--spin-us: must be less than the period (1000 us at 1000 Hz) (got 1000)",
        ),
        (
            ("--rate-hz", "10000", "--spin-us", "100"),
            "--spin-us: must be less than the period (100 us at 10000 Hz) (got 100)",
        ),
        (("--warm",), "--warm: needs --spin-us N > 0"),
        (("--warm", "--spin-us", "0"), "--warm: needs --spin-us N > 0"),
        (("--warm", "--spin-us", "1e-4"), "--warm: needs --spin-us N > 0"),  # rounds to 0 ns
    ],
)
def test_bad_spin_options_are_rejected_with_a_message(args, fragment):
    p = rt(*args, "--duration", "0.01", "--json")
    assert p.returncode == 2, p.stderr
    assert fragment in p.stderr
    assert p.stdout == ""  # nothing ran


# --- with thrusters ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def thruster_scenario(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The saturated thruster scenario for 1 s with two faults early: thruster 4 fails at 0.3 s
    (the allocator is told: reconfigured), thruster 1 fails at 0.6 s (not told: unknown)."""
    cs = uvms.load_scenario(str(THRUSTERS_SATURATED))
    told = uvms.ThrusterFault()
    told.thruster = 4
    told.time = 0.3
    unknown = uvms.ThrusterFault()
    unknown.thruster = 1
    unknown.time = 0.6
    unknown.allocator_informed = False
    cs.thrusters.faults = [told, unknown]
    cs.duration = 1.0
    path = tmp_path_factory.mktemp("thrusters") / "thrusters_1s.yaml"
    uvms.dump_scenario(cs, str(path), "thrusters_1s", "lockstep")
    return path


def test_lockstep_with_thrusters_equals_python_run_bit_for_bit(tmp_path, thruster_scenario):
    rt_log = tmp_path / "rt.npz"
    s = rt_json("--scenario", str(thruster_scenario), "--log", str(rt_log))
    assert s["cycles"] == 1000
    assert s["stopped"] == "completed"
    a_sum = s["allocation"]
    assert a_sum["thrusters"] == 8
    assert a_sum["limited_cycles"] > 0  # saturated
    assert a_sum["iterations"]["max"] >= 1  # the active set iterated
    assert a_sum["compute_ns"]["p50"] >= 0
    assert uvms_main(["run", str(thruster_scenario), "--out", str(tmp_path / "py")]) == 0
    a = uvms.read_log(rt_log)
    b = uvms.read_log(tmp_path / "py" / "log.npz")
    assert a.rows == b.rows == 1000
    assert a.n_thrusters == b.n_thrusters == 8
    assert_logs_bit_identical(a, b)  # the allocator's columns included
    for name in ALLOCATOR_COLUMNS:
        assert name in a, name
    assert a["thrust"].shape == (1000, 8)
    assert a["h0_achieved"].shape == a["h0_unallocated"].shape == (1000, 6)
    assert a["dofs_limited"].dtype == np.int64
    assert b["thrusters_limited"].dtype == np.int64  # the Python writer keeps the dtypes
    # the allocator's columns against their definitions (B from the layout, independently)
    cs = uvms.load_scenario(str(thruster_scenario))
    B = uvms.allocation_matrix(cs.thrusters.layout)
    u, t = a["thrust"], a["t"]
    np.testing.assert_allclose(a["h0_achieved"], u @ B.T, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(a["h0_unallocated"], a["h0"] - u @ B.T, rtol=1e-9, atol=1e-7)
    lo, hi = -0.8 * 410.0, 410.0
    assert np.all(u >= lo - 1e-9)
    assert np.all(u <= hi + 1e-9)
    assert np.all(u[t >= 0.3, 4] == 0.0)  # told: its bounds are [0, 0]
    assert np.any(u[t >= 0.6, 1] != 0.0)  # not told: the allocator still uses it
    at_bound = (np.abs(u - lo) < 1e-6) | (np.abs(u - hi) < 1e-6)
    bits = (a["thrusters_limited"][:, None] >> np.arange(8)) & 1
    ok = ~((t >= 0.3)[:, None] & (np.arange(8) == 4))  # a failed thruster: limited by health
    assert np.array_equal(bits.astype(bool)[ok], at_bound[ok])
    assert np.any(a["dofs_limited"] != 0)
    assert set(np.unique(a["alloc_converged"])) <= {0, 1}
    assert np.all(a["alloc_iterations"] >= 0)
    # the summary's figures are the log's
    assert a_sum["limited_cycles"] == int(np.count_nonzero(a["dofs_limited"]))
    assert a_sum["iterations"]["max"] == a["alloc_iterations"].max()
    assert a_sum["compute_ns"]["max"] == a["allocation_ns"].max()
    # the ideal actuator's log has none of the allocator's columns, nor the header key
    with np.load(tmp_path / "py" / "log.npz") as z:
        assert json.loads(str(z["meta"]))["n_thrusters"] == 8
    ideal = tmp_path / "ideal.npz"
    rt_json("--duration", "0.01", "--mode", "lockstep", "--log", str(ideal))
    with np.load(ideal) as z:
        assert not set(ALLOCATOR_COLUMNS) & set(z.files)
        assert "n_thrusters" not in json.loads(str(z["meta"]))
    assert uvms.read_log(ideal).n_thrusters == 0


def test_realtime_with_thrusters_equals_lockstep(tmp_path, thruster_scenario):
    """In-process plant, wall-clock timing: the same rows; the allocation is timed."""
    rt_log, ls_log = tmp_path / "rt.npz", tmp_path / "ls.npz"
    s = rt_json(
        "--scenario",
        str(thruster_scenario),
        "--mode",
        "realtime",
        "--duration",
        "0.3",
        "--log",
        str(rt_log),
    )
    rt_json("--scenario", str(thruster_scenario), "--duration", "0.3", "--log", str(ls_log))
    a, b = uvms.read_log(rt_log), uvms.read_log(ls_log)
    assert s["cycles"] == a.rows == 300
    assert_logs_bit_identical(a, b)
    assert np.all(a["allocation_ns"] > 0)
    assert np.all(a["allocation_ns"] <= a["controller_ns"])  # timed within the controller
    assert s["allocation"]["compute_ns"]["p99"] < 0.5e6  # a generous budget: half a period


def test_udp_plant_server_applies_the_thrusts(tmp_path):
    # lockstep over UDP with a generous timeout: every state arrives, and the server's plant
    # (the thruster model and the simulator through the bindings) gives the in-process rows
    udp_log, ls_log = tmp_path / "udp.npz", tmp_path / "ls.npz"
    with PlantServer(scenario=THRUSTERS) as server:
        s = rt_json(
            "--scenario",
            str(THRUSTERS),
            "--duration",
            "0.5",
            "--mode",
            "lockstep",
            "--plant",
            server.url,
            "--plant-timeout-ms",
            "2000",
            "--log",
            str(udp_log),
        )
        assert server.wait() == 0
    assert s["cycles"] == 500
    assert s["stopped"] == "completed"
    assert s["states_missing"] == 0
    assert s["allocation"]["thrusters"] == 8
    rt_json(
        "--scenario",
        str(THRUSTERS),
        "--duration",
        "0.5",
        "--mode",
        "lockstep",
        "--log",
        str(ls_log),
    )
    a, b = uvms.read_log(udp_log), uvms.read_log(ls_log)
    assert_logs_bit_identical(a, b)
    # the vehicle moved by the thrusts: with h0 applied instead it would not be these rows
    assert np.any(a["h0"] != a["h0_achieved"])


@pytest.mark.parametrize(
    ("server_scenario", "client_scenario", "fragment"),
    [
        (PAPER, THRUSTERS, "the client's run has thrusters 8, the server's scenario n_links 6, "),
        (THRUSTERS, PAPER, "thrusters 0, the server's scenario n_links 6, thrusters 8 (layout"),
    ],
)
def test_udp_plant_for_other_thrusters_refuses_the_run(server_scenario, client_scenario, fragment):
    with PlantServer(scenario=server_scenario) as server:
        p = rt("--scenario", str(client_scenario), "--duration", "0.1", "--plant", server.url)
    assert p.returncode == 6, p.stderr
    assert "refused the run: " in p.stderr, p.stderr
    assert fragment in p.stderr, p.stderr
