"""The ``uvms`` command as users of command-line tools expect it: one version everywhere
(pyproject.toml, the package metadata, the compiled module, uvms-rt); progress on a long
``uvms run`` (silenced by --quiet) with results equal, bit for bit, to one unchunked run; Ctrl-C
ending ``uvms plant-server`` and ``uvms run`` with status 130 and no traceback; bad option values,
unwritable outputs and missing files reported in one line naming them; and every path argument
of the Python API taking an ``os.PathLike``."""

from __future__ import annotations

import importlib
import inspect
import io
import json
import os
import pkgutil
import re
import subprocess
import sys
import sysconfig
import tomllib
from collections.abc import Callable
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import uvms
import uvms.case_study
import uvms.cli
import uvms.cycle_log
import uvms.faults
import uvms.plant_server
import uvms.singularity
from uvms import _core
from uvms.cli import ProgressLine, main
from uvms.cycle_log import Progress, RunInterrupted, run_closed_loop

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "scenarios" / "paper.yaml"
SCRIPTS = Path(sysconfig.get_paths()["scripts"])
PROGRESS = re.compile(
    r"^uvms run: +(\d+)%  t = (\d+\.\d) / (\d+\.\d) s, \d+x real time, ETA \d+:\d\d$"
)


def uvms_cmd(argv: str, *extra: str) -> list[str]:
    """``python -m uvms`` with the words of argv, then extra (paths, which may hold spaces)."""
    return [sys.executable, "-m", "uvms", *argv.split(), *extra]


def run_cmd(argv: str, *extra: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        uvms_cmd(argv, *extra), capture_output=True, text=True, timeout=120, check=False
    )


def one_error_line(err: str) -> str:
    """The message of a one-line error (no traceback, nothing else on stderr)."""
    assert "Traceback" not in err, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    return lines[0]


# --- the version ---------------------------------------------------------------------------
def pyproject_version() -> str:
    with open(ROOT / "pyproject.toml", "rb") as f:
        version: str = tomllib.load(f)["project"]["version"]
    return version


def test_version_is_defined_once_and_agrees_everywhere() -> None:
    version = pyproject_version()
    assert metadata.version("uvms") == version  # the installed package is this tree's
    assert uvms.__version__ == version
    assert _core.__version__ == version  # CMake's project(VERSION), read from pyproject.toml
    p = run_cmd("--version")
    assert p.returncode == 0, p.stderr
    assert p.stdout == f"uvms {version}\n"
    entry = SCRIPTS / "uvms"
    assert entry.is_file(), f"{entry}: the `uvms` entry point is not installed"
    p = subprocess.run([str(entry), "--version"], capture_output=True, text=True, check=False)
    assert (p.returncode, p.stdout) == (0, f"uvms {version}\n")
    rt = SCRIPTS / "uvms-rt"
    assert rt.is_file(), f"{rt}: `pip install .` must install uvms-rt"
    p = subprocess.run([str(rt), "--version"], capture_output=True, text=True, check=False)
    assert (p.returncode, p.stdout) == (0, f"uvms-rt {version}\n")


def test_no_other_file_spells_the_version() -> None:
    version = pyproject_version()
    spelled = []
    for path in [ROOT / "CMakeLists.txt", *ROOT.glob("python/**/*"), *ROOT.glob("cpp/**/*")]:
        if path.is_file() and path.suffix in {".txt", ".py", ".pyi", ".cpp", ".hpp", ".cmake"}:
            text = path.read_text(encoding="utf-8")
            if f'"{version}"' in text or f"VERSION {version}" in text:
                spelled.append(str(path.relative_to(ROOT)))
    assert spelled == []


# --- progress and --quiet ------------------------------------------------------------------
def test_run_quiet_prints_nothing_on_stderr(tmp_path: Path) -> None:
    p = run_cmd("run paper --duration 2 --progress-every 0 --quiet --json --out", str(tmp_path))
    assert p.returncode == 0, p.stderr
    assert p.stderr == ""
    assert json.loads(p.stdout)["cycles"] == 2000


def test_run_shows_progress_on_stderr(tmp_path: Path) -> None:
    p = run_cmd("run paper --duration 3 --progress-every 0 --json --out", str(tmp_path))
    assert p.returncode == 0, p.stderr
    lines = p.stderr.splitlines()
    # off a terminal: one line per 1000 periods (1 s at 1 kHz), none at the end (the summary)
    assert [PROGRESS.match(line).groups() for line in lines] == [  # type: ignore[union-attr]
        ("33", "1.0", "3.0"),
        ("67", "2.0", "3.0"),
    ], p.stderr
    assert json.loads(p.stdout)["interrupted"] is False


def test_run_off_a_terminal_is_silent_by_default(tmp_path: Path) -> None:
    # the default interval off a terminal is 10 s of wall time: a short run prints no progress
    p = run_cmd("run paper --duration 0.5 --out", str(tmp_path))
    assert p.returncode == 0, p.stderr
    assert p.stderr == ""


class FakeTerminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def progress(done: int, wall: float, total: int = 4000) -> Progress:
    return Progress(done, total, done * 1e-3, total * 1e-3, wall)


def test_progress_line_on_a_terminal_is_rewritten_in_place() -> None:
    out = FakeTerminal()
    line = ProgressLine("uvms run", out, every=0.5)
    line(progress(1000, 0.1))  # before the interval: nothing
    line(progress(2000, 1.0))
    line(progress(3000, 1.2))  # 0.2 s later: nothing
    line(progress(4000, 2.0))  # the end: always
    line.close()
    assert out.getvalue() == (
        "\ruvms run:  50%  t = 2.0 / 4.0 s, 2x real time, ETA 0:01\x1b[K"
        "\ruvms run: 100%  t = 4.0 / 4.0 s, 2x real time, ETA 0:00\x1b[K\n"
    )


def test_progress_figures() -> None:
    p = Progress(done=250, total=1000, t=15.0, duration=60.0, wall_time_s=0.5)
    assert p.fraction == 0.25
    assert p.rate == 30.0  # 15 s simulated in 0.5 s
    assert p.eta_s == 1.5  # 45 s left at 30x
    assert uvms.cli._clock(3725.0) == "1:02:05"
    assert uvms.cli._clock(float("inf")) == "?"


def faulty_case(duration: float) -> Any:
    """The case study with sensor noise and a measurement delay: state that lives across the
    chunks (the noise generator, the delay line) is carried over."""
    cs = uvms.faults.fault_case("sensor_noise", duration)
    f = cs.faults
    f.delay_periods = 3
    cs.faults = f
    return cs


def test_chunked_run_equals_one_run_bit_for_bit() -> None:
    cs = faulty_case(0.25)
    n = round(cs.duration / cs.dt)
    whole = uvms.ClosedLoop(cs).run(n)
    seen: list[int] = []
    chunked, _ = run_closed_loop(cs, "x", chunk_steps=7, progress=lambda p: seen.append(p.done))
    one, _ = run_closed_loop(cs, "x", chunk_steps=10**9)
    assert seen == [*range(7, n, 7), n]
    assert chunked.rows == one.rows == n
    for name, a in one.columns.items():
        assert np.array_equal(chunked[name], a), name
    # and one ClosedLoop.run call has the same columns and rows (row 0: the initial state)
    assert whole.keys() == one.columns.keys()
    for name, a in whole.items():
        assert np.array_equal(chunked[name], a), name
    assert np.array_equal(chunked["q"][0], cs.initial.q)


def test_ctrl_c_in_a_run_keeps_the_periods_run() -> None:
    cs = uvms.paper_case_study()
    cs.duration = 1.0

    def stop_after_two_chunks(p: Progress) -> None:
        if p.done == 200:
            raise KeyboardInterrupt  # as the SIGINT handler would, between two chunks

    with pytest.raises(RunInterrupted) as stop:
        run_closed_loop(cs, "x", chunk_steps=100, progress=stop_after_two_chunks)
    assert isinstance(stop.value, KeyboardInterrupt)
    log = stop.value.log
    assert log.rows == 200
    cs.duration = 0.2
    full, _ = run_closed_loop(cs, "x")
    for name, a in full.columns.items():
        assert np.array_equal(log[name], a), name


def test_run_closed_loop_checks_its_arguments() -> None:
    cs = uvms.paper_case_study()
    for bad in (0, -1, 1.5, True, "10"):
        with pytest.raises(ValueError, match=r"chunk_steps: must be an integer >= 1"):
            run_closed_loop(cs, chunk_steps=bad)  # type: ignore[arg-type]
    cs.duration = 1e9  # 1e12 periods
    with pytest.raises(ValueError, match=r"duration: its log would need .* GB"):
        run_closed_loop(cs)


# --- Ctrl-C --------------------------------------------------------------------------------
def test_ctrl_c_ends_the_plant_server_cleanly(interrupt: Callable[..., Any]) -> None:
    def listening(proc: subprocess.Popen[str]) -> None:
        assert proc.stdout is not None
        ready = proc.stdout.readline()
        assert "listening on udp://127.0.0.1:" in ready, ready

    code, _, err = interrupt(uvms_cmd("plant-server --port 0 --idle-timeout 60"), listening, 30)
    assert code == 130, err
    assert one_error_line(err).startswith("uvms plant-server: interrupted: 0 commands")


def test_ctrl_c_ends_a_long_run_cleanly_and_writes_what_was_run(
    tmp_path: Path, interrupt: Callable[..., Any]
) -> None:
    def first_progress_line(proc: subprocess.Popen[str]) -> None:
        assert proc.stderr is not None
        first = proc.stderr.readline()
        assert PROGRESS.match(first.rstrip("\n")), first

    cmd = uvms_cmd("run paper --duration 100 --progress-every 0 --json --out", str(tmp_path))
    code, out, err = interrupt(cmd, first_progress_line)
    assert code == 130, err
    assert "Traceback" not in err
    summary = json.loads(out)
    assert summary["interrupted"] is True
    rows = summary["cycles"]
    assert 1000 <= rows < 100_000
    assert rows % 1000 == 0  # whole chunks
    t = summary["duration_s"]
    assert f"uvms run: interrupted at t = {t:.3f} s" in err.splitlines()[-1]
    log = uvms.read_log(tmp_path / "log.npz")
    assert log.rows == rows
    assert json.loads((tmp_path / "summary.json").read_text()) == summary
    cs = uvms.paper_case_study()
    cs.duration = 1.0
    head, _ = run_closed_loop(cs, "paper")
    for name, a in head.columns.items():
        assert np.array_equal(log[name][:1000], a), name


@pytest.mark.parametrize(
    ("argv", "target"),
    [
        ("paper --no-comparisons --no-figures --out {out}", "run_paper"),
        ("faults --only none --out {out}", "run_faults"),
    ],
)
def test_ctrl_c_elsewhere_is_status_130_without_traceback(
    argv: str,
    target: str,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    def interrupted(*_args: object, **_kw: object) -> None:
        raise KeyboardInterrupt

    module = uvms.case_study if target == "run_paper" else uvms.faults
    monkeypatch.setattr(module, target, interrupted)
    assert main(argv.format(out=tmp_path).split()) == 130
    assert one_error_line(capsys.readouterr().err) == "uvms: interrupted"


# --- bad option values ---------------------------------------------------------------------
@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        ("plant-server --port 0 --max-runs 0", "--max-runs: must be an integer >= 1 (got '0')"),
        ("plant-server --port 0 --max-runs -2", "--max-runs: must be an integer >= 1 (got '-2')"),
        ("plant-server --port 0 --max-runs x", "--max-runs: must be an integer (got 'x')"),
        (
            "plant-server --port 0 --delay-us -1",
            "--delay-us: must be a finite number > 0 (got '-1')",
        ),
        ("plant-server --port 0 --delay-us 0", "--delay-us: must be a finite number > 0 (got '0')"),
        ("plant-server --port 0 --idle-timeout 0", "--idle-timeout: must be a finite number > 0"),
        ("run paper --duration 0", "--duration: must be a finite number > 0 (got '0')"),
        ("run paper --duration -1", "--duration: must be a finite number > 0 (got '-1')"),
        ("run paper --duration nan", "--duration: must be a finite number > 0 (got 'nan')"),
        ("run paper --progress-every -1", "--progress-every: must be a finite number >= 0"),
        ("paper --duration 0", "--duration: must be a finite number > 0 (got '0')"),
        ("faults --duration -5", "--duration: must be a finite number > 0 (got '-5')"),
    ],
)
def test_bad_option_values_are_rejected_naming_them(
    argv: str, fragment: str, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as exc:
        main(argv.split())
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert f"error: argument {fragment}" in err.splitlines()[-1], err


@pytest.mark.parametrize(
    ("kw", "message"),
    [
        ({"max_runs": -1}, r"max_runs: must be an integer >= 0 \(got -1\)"),
        ({"max_runs": 1.5}, r"max_runs: must be an integer >= 0 \(got 1.5\)"),
        ({"delay_us": -1.0}, r"delay_us: must be a finite number >= 0 \[us\] \(got -1.0\)"),
        ({"delay_us": float("inf")}, r"delay_us: must be a finite number >= 0"),
        ({"idle_timeout": 0.0}, r"idle_timeout: must be a finite number > 0 \[s\] \(got 0.0\)"),
        ({"idle_timeout": "1"}, r"idle_timeout: must be a finite number > 0 \[s\] \(got '1'\)"),
        ({"drop": 1.5}, r"drop: must be in \[0, 1\] \(got 1.5\)"),
        ({"delay_prob": -0.1}, r"delay_prob: must be in \[0, 1\]"),
    ],
)
def test_serve_checks_its_arguments(kw: dict[str, Any], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        uvms.plant_server.serve(uvms.paper_case_study(), 0, **kw)
    with pytest.raises(ValueError, match=r"port: must be an integer in \[0, 65535\]"):
        uvms.plant_server.serve(uvms.paper_case_study(), 70000)


# --- files that cannot be read or written --------------------------------------------------
@pytest.fixture
def under_a_file(tmp_path: Path) -> Path:
    """A path whose parent is a regular file: no one, root included, can create it."""
    (tmp_path / "a_file").write_text("x")
    return tmp_path / "a_file" / "out"


@pytest.mark.parametrize(
    "argv",
    [
        "run paper --duration 0.01 --out {out}",
        "paper --duration 0.01 --no-comparisons --no-figures --out {out}",
        "faults --duration 0.01 --only none --out {out}",
        "faults --scenarios {out}",
    ],
)
def test_an_unwritable_out_is_one_line_naming_it(
    argv: str, under_a_file: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(argv.format(out=under_a_file).split()) == 1
    assert one_error_line(capsys.readouterr().err) == (
        f"uvms: error: cannot write {under_a_file}: Not a directory"
    )


def test_an_out_that_is_a_file_is_one_line_naming_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "a_file"
    out.write_text("x")
    assert main(["run", "paper", "--duration", "0.01", "--out", str(out)]) == 1
    assert one_error_line(capsys.readouterr().err) == (
        f"uvms: error: cannot write {out}: not a directory"
    )


def test_a_log_that_cannot_be_written_is_one_line_naming_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "log.npz").mkdir()  # the directory is writable, the file is not
    assert main(["run", "paper", "--duration", "0.01", "--out", str(tmp_path)]) == 1
    assert one_error_line(capsys.readouterr().err) == (
        f"uvms: error: {tmp_path / 'log.npz'}: Is a directory"
    )


def test_unwritable_out_in_a_process_has_no_traceback(under_a_file: Path) -> None:
    p = run_cmd("run paper --duration 0.01 --out", str(under_a_file))
    assert p.returncode == 1
    assert one_error_line(p.stderr) == f"uvms: error: cannot write {under_a_file}: Not a directory"


@pytest.mark.parametrize("command", ["run {path}", "plant-server --port 0 --scenario {path}"])
def test_a_missing_scenario_is_one_line_naming_it(command: str, tmp_path: Path) -> None:
    missing = tmp_path / "nope.yaml"
    p = run_cmd(command.format(path=missing) + " --rate-hz 1000")
    assert p.returncode == 1
    assert one_error_line(p.stderr) == (
        f"uvms: error: cannot read scenario {missing}: no such file, nor a scenario shipped "
        "with uvms"
    )


def test_a_scenario_that_is_a_directory_is_one_line_naming_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["run", str(tmp_path), "--out", str(tmp_path / "o")]) == 2
    line = one_error_line(capsys.readouterr().err)
    assert line.startswith(f"uvms: error: {tmp_path}: "), line


def test_unexpected_errors_keep_their_traceback(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # a bug is not an input error: main() must not turn it into one line
    def broken(*_args: object, **_kw: object) -> None:
        raise TypeError("a bug")

    monkeypatch.setattr(uvms.cycle_log, "run_closed_loop", broken)
    with pytest.raises(TypeError, match="a bug"):
        main(["run", "paper", "--duration", "0.01", "--out", str(tmp_path)])


def test_singularity_json_unwritable_is_one_line(
    under_a_file: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(uvms.singularity, "run_singular_task", lambda task, tol: {"task": task})
    assert uvms.singularity.main(["--task", "wrist", "--json", str(under_a_file)]) == 1
    err = capsys.readouterr().err
    assert one_error_line(err) == (
        f"python -m uvms.singularity: error: cannot write {under_a_file}: Not a directory"
    )


# --- os.PathLike everywhere ----------------------------------------------------------------
class FsPath:
    """An os.PathLike that is not a pathlib.Path (nor a str)."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def __fspath__(self) -> str:
        return str(self.path)


def case_load_scenario_file(tmp: Path, wrap: Callable[[Path], Any]) -> None:
    assert uvms.load_scenario_file(wrap(PAPER)).name == uvms.load_scenario_file(str(PAPER)).name


def case_load_scenario(tmp: Path, wrap: Callable[[Path], Any]) -> None:
    assert uvms.same_case_study(uvms.load_scenario(wrap(PAPER)), uvms.load_scenario(str(PAPER)))


def case_import_urdf(tmp: Path, wrap: Callable[[Path], Any]) -> None:
    robots = ROOT / "scenarios" / "robots" / "alpha5"
    urdf, hydro = robots / "alpha5.urdf", robots / "alpha5_hydrodynamics.yaml"
    a = uvms.import_urdf(wrap(urdf), "m3_inline_link", "alpha5_tcp", hydrodynamics=wrap(hydro))
    b = uvms.import_urdf(str(urdf), "m3_inline_link", "alpha5_tcp", hydrodynamics=str(hydro))
    assert a.report() == b.report()
    assert [x.mass for x in a.links] == [x.mass for x in b.links]
    assert a.links[1].volume == b.links[1].volume > 0  # the hydrodynamics file was read


def case_dump_scenario(tmp: Path, wrap: Callable[[Path], Any]) -> None:
    cs = uvms.paper_case_study()
    uvms.dump_scenario(cs, wrap(tmp / "s.yaml"))
    assert uvms.same_case_study(uvms.load_scenario(tmp / "s.yaml"), cs)


def case_cycle_log(tmp: Path, wrap: Callable[[Path], Any]) -> None:
    log = uvms.CycleLog({"t": np.arange(3.0)}, {"x": 1}, 0)
    uvms.write_log(wrap(tmp / "l.npz"), log)
    back = uvms.read_log(wrap(tmp / "l.npz"))
    assert np.array_equal(back["t"], log["t"])


def case_run_paper(tmp: Path, wrap: Callable[[Path], Any]) -> None:
    uvms.run_paper(wrap(tmp / "p"), comparisons=False, figures=False, duration=0.01)
    assert (tmp / "p" / "metrics.json").is_file()


def case_figures(tmp: Path, wrap: Callable[[Path], Any]) -> None:
    cs = uvms.case_study.configure("paper")
    cs.duration = 0.05
    run = uvms.case_study.run_case(cs)
    import matplotlib.figure

    def save(fig: Any, path: Any, **_kw: Any) -> None:  # the paths, not the pixels (seconds)
        Path(path).write_bytes(b"")

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(matplotlib.figure.Figure, "savefig", save)
        paths = uvms.case_study.write_figures(run, wrap(tmp))
        path = uvms.case_study.write_comparison_figure(run, {"again": run}, wrap(tmp))
    assert [p.name for p in paths] == [f"fig{k}.png" for k in range(1, 9)]
    assert path == tmp / "comparison.png"
    assert all(p.is_file() for p in [*paths, path])


def case_faults(tmp: Path, wrap: Callable[[Path], Any]) -> None:
    paths = uvms.faults.write_fault_scenarios(wrap(tmp / "s"))
    assert len(paths) == len(uvms.faults.FAULTS) - 1
    rows = uvms.faults.run_faults(wrap(tmp / "f"), ["none"], 0.01)
    assert json.loads((tmp / "f" / "faults.json").read_text()) == rows


def case_scenario_faults(tmp: Path, wrap: Callable[[Path], Any]) -> None:
    scenario = PAPER.parent / "bluerov2_alpha5_thrusters.yaml"
    paths = uvms.faults.write_scenario_fault_files(wrap(scenario), wrap(tmp / "s"))
    assert [p.name for p in paths] == [
        f"{f.name}.yaml" for f in uvms.faults.scenario_faults(uvms.load_scenario(scenario))
    ]
    one = uvms.load_scenario_file(tmp / "s" / "thruster_failed_unknown.yaml")
    _, case = uvms.faults.scenario_fault_case(wrap(scenario), "thruster_failed_unknown")
    assert uvms.same_case_study(one, case)
    rows = uvms.faults.run_faults(wrap(tmp / "f"), ["thrusters"], 0.01, scenario=wrap(scenario))
    assert json.loads((tmp / "f" / "faults.json").read_text()) == rows


def case_animate(tmp: Path, wrap: Callable[[Path], Any]) -> None:
    import uvms.animate

    cs = uvms.paper_case_study()
    cs.duration = 0.2
    log, _ = run_closed_loop(cs, "paper")
    uvms.write_log(tmp / "run.npz", log)
    assert uvms.animate.output_kind(wrap(tmp / "a.GIF")) == "gif"
    small = {"fps": 5.0, "size": (64, 64)}
    info = uvms.animate.animate(
        wrap(tmp / "run.npz"), wrap(tmp / "a.gif"), scenario=wrap(PAPER), **small
    )  # through render(scene, out)
    assert Path(info["file"]) == tmp / "a.gif"
    raw = uvms.ClosedLoop(cs).run(200)
    info = uvms.animate.animate_run(cs, raw, wrap(tmp / "b.gif"), **small)
    assert (tmp / "a.gif").stat().st_size > 0
    assert (tmp / "b.gif").stat().st_size > 0


def case_scenario_path(tmp: Path, wrap: Callable[[Path], Any]) -> None:
    assert uvms.cli.scenario_path(wrap(PAPER)) == PAPER
    with pytest.raises(FileNotFoundError, match=r"nope\.yaml"):
        uvms.cli.scenario_path(wrap(tmp / "nope.yaml"))


#: Every public function taking a path, and the case that calls it with one.
PATH_FUNCTIONS: dict[str, Callable[[Path, Callable[[Path], Any]], None]] = {
    "uvms._core.load_scenario_file": case_load_scenario_file,
    "uvms._core.load_scenario": case_load_scenario,
    "uvms._core.dump_scenario": case_dump_scenario,
    "uvms.cycle_log.read_log": case_cycle_log,
    "uvms.cycle_log.write_log": case_cycle_log,
    "uvms._core.import_urdf": case_import_urdf,
    "uvms.case_study.run_paper": case_run_paper,
    "uvms.case_study.write_figures": case_figures,
    "uvms.case_study.write_comparison_figure": case_figures,
    "uvms.faults.write_fault_scenarios": case_faults,
    "uvms.faults.run_faults": case_faults,
    "uvms.faults.write_scenario_fault_files": case_scenario_faults,
    "uvms.cli.scenario_path": case_scenario_path,
    "uvms.animate.animate": case_animate,
    "uvms.animate.animate_run": case_animate,
    "uvms.animate.render": case_animate,
    "uvms.animate.output_kind": case_animate,
}
PATH_NAMES = {"path", "out", "out_dir", "file", "filename", "directory", "dir", "dest", "src"}


def uvms_modules() -> list[Any]:
    """uvms, uvms._core and every Python module of the package (not __main__, which runs)."""
    names = [m.name for m in pkgutil.iter_modules(uvms.__path__) if m.name != "__main__"]
    return [uvms, *(importlib.import_module(f"uvms.{n}") for n in names)]


def path_parameters(fn: Any) -> list[str]:
    """Names of fn's parameters that hold a path (by name), from its signature or, for the C++
    functions, pybind11's docstring signatures (one per overload)."""
    try:
        names = list(inspect.signature(fn).parameters)
    except (TypeError, ValueError):
        names = []
        for line in (fn.__doc__ or "").splitlines():
            if re.match(rf"^(\d+\. )?{re.escape(fn.__name__)}\(", line):
                names += re.findall(r"[(,]\s*(\w+):", line)
    return [n for n in names if n in PATH_NAMES]


def test_every_function_taking_a_path_is_checked() -> None:
    found = set()
    for mod in uvms_modules():
        for name, fn in vars(mod).items():
            if name.startswith("_") or not callable(fn) or isinstance(fn, type):
                continue
            if getattr(fn, "__module__", mod.__name__) != mod.__name__:
                continue  # imported from elsewhere
            if path_parameters(fn):
                found.add(f"{mod.__name__}.{name}")
    assert found == set(PATH_FUNCTIONS)
    for name in found:  # the Python ones say so in their annotations
        mod_name, fn_name = name.rsplit(".", 1)
        fn = getattr(sys.modules[mod_name], fn_name)
        if mod_name != "uvms._core":
            for p in path_parameters(fn):
                assert "PathLike" in str(inspect.signature(fn).parameters[p].annotation), name


CASES = sorted(set(PATH_FUNCTIONS.values()), key=lambda f: f.__name__)
SLOW_CASES = {case_figures, case_animate}
WRAPS = {"Path": Path, "PathLike": FsPath, "str": str}


@pytest.mark.parametrize(
    ("case", "wrap"),
    # the figures and animations take seconds to lay out: once, with a pathlib.Path
    [(c, w) for c in CASES for w in WRAPS if c not in SLOW_CASES or w == "Path"],
)
def test_paths_accept_os_pathlike(
    case: Callable[[Path, Callable[[Path], Any]], None], wrap: str, tmp_path: Path
) -> None:
    case(tmp_path, WRAPS[wrap])


def test_a_bad_path_type_is_a_type_error() -> None:
    for fn in (uvms.load_scenario_file, uvms.load_scenario):
        with pytest.raises(TypeError):
            fn(None)  # type: ignore[arg-type]
        with pytest.raises(TypeError):
            fn(3)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="path: must not contain a NUL byte"):
        uvms.load_scenario(Path("a\0b"))
    assert uvms.load_scenario_file(os.fsencode(PAPER)).name == "paper"  # bytes, as open()
