"""Campaigns on a real Dask cluster (a LocalCluster of 2 worker processes on loopback): results
equal to the same cases run directly, resume without duplicates or holes, a killed worker, a case
that always fails, bad campaign files rejected before any work, the report and the replay."""

from __future__ import annotations

import functools
import hashlib
import io
import json
import math
import os
import signal
import sys
from pathlib import Path
from typing import Any

import cloudpickle
import dask
import numpy as np
import pandas as pd
import pyarrow as pa
import pytest
import uvms
import uvms.campaign as uc
from distributed import Client
from uvms.campaign import runner, spec
from uvms.cli import main

# The workers unpickle the case functions below: send them by value (this module is not
# importable on the workers' sys.path).
cloudpickle.register_pickle_by_value(sys.modules[__name__])

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "scenarios" / "paper.yaml"

# pyproject turns warnings into errors. Dask warns when a worker process dies (the killed-worker
# tests kill them on purpose) and when the cluster's processes are torn down.
pytestmark = [
    pytest.mark.filterwarnings("ignore:.*[Ww]orker.*:UserWarning"),
    pytest.mark.filterwarnings("ignore:.*[Nn]anny.*:UserWarning"),
    pytest.mark.filterwarnings("ignore::ResourceWarning"),
]

SMALL = f"""\
uvms_campaign: 1
name: small
base: {PAPER}
overrides: {{run.duration: 0.5}}
seed: 11
draws: 12
parameters:
  adaptation: {{path: "controller.bodies.*.adapt", grid: [true, false]}}
  buoyancy_error: {{path: faults.buoyancy_error, dist: uniform, low: -0.03, high: 0.03}}
  estimate_factor: {{path: "controller.bodies.*.theta_hat0", op: scale,
                     dist: uniform, low: 0.5, high: 1.5}}
  current_speed: {{dist: uniform, low: 0, high: 0.6}}
  current_direction_deg: {{dist: uniform, low: 0, high: 360}}
derived:
  plant.environment.current_W: {{horizontal_polar: [current_speed, current_direction_deg]}}
success: {{ee_position_error_final_m: {{max: 0.03}}}}
log_every: 10
"""

VOLATILE = ("wall_time_s", "worker")


@pytest.fixture(scope="module")
def client() -> Any:
    # no retry by Dask of a task whose worker died (the default 3 would make the always-killing
    # case kill 4 workers at each of its 3 attempts: batch, single, alone); the campaign's own
    # retries still run every case again. The scheduler runs here and reads it when created.
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
        cluster = uc.local_cluster(2, host="127.0.0.1")  # what `uvms campaign run` starts
        c = Client(cluster)
        try:
            yield c
        finally:
            c.close()
            cluster.close()


@pytest.fixture(autouse=True)
def _workers_back(request: pytest.FixtureRequest) -> None:
    """Each cluster test starts with both workers up (the killed-worker tests kill some; their
    nannies restart them)."""
    if "client" in request.fixturenames:
        request.getfixturevalue("client").wait_for_workers(2, timeout=120)


def write(tmp: Path, text: str, name: str = "campaign.yaml") -> Path:
    p = tmp / name
    p.write_text(text)
    return p


@pytest.fixture(scope="module")
def small(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write(tmp_path_factory.mktemp("small"), SMALL)


@pytest.fixture(scope="module")
def direct(small: Path) -> pd.DataFrame:
    """The campaign's cases run directly in this process, one after the other."""
    return pd.DataFrame(uc.run_direct(uc.load_campaign(small)))


def same_rows(got: pd.DataFrame, want: pd.DataFrame) -> None:
    """Bit-for-bit equal rows (NaN == NaN), in case order, but for the timing columns."""
    cols = [c for c in want.columns if c not in VOLATILE]
    g = got.sort_values("index").reset_index(drop=True)[cols]
    w = want.sort_values("index").reset_index(drop=True)[cols]
    assert list(g["case_id"]) == list(w["case_id"])
    for c in cols:
        a, b = g[c].to_numpy(), w[c].to_numpy()
        if a.dtype.kind == "f" or b.dtype.kind == "f":
            a, b = a.astype(float), b.astype(float)
            assert np.array_equal(a, b, equal_nan=True), c
        else:
            assert [None if (isinstance(x, float) and math.isnan(x)) else x for x in a] == [
                None if (isinstance(x, float) and math.isnan(x)) else x for x in b
            ], c


# --- the file, the cases and their ids --------------------------------------------------------


def test_cases_grid_draws_and_values(small: Path) -> None:
    s = uc.load_campaign(small)
    cases = list(s.cases())
    assert s.n_cases() == len(cases) == 24
    assert [c.index for c in cases] == list(range(24))
    assert len({c.case_id for c in cases}) == 24
    # draw-major, the grid inside: each draw's random values shared by adaptation on and off
    for a, b in zip(cases[::2], cases[1::2], strict=True):
        assert (a.values["adaptation"], b.values["adaptation"]) == (True, False)
        assert a.draw == b.draw
        assert a.seed == b.seed
        assert {k: v for k, v in a.values.items() if k != "adaptation"} == {
            k: v for k, v in b.values.items() if k != "adaptation"
        }
    # the draws follow the documented generator, one stream per parameter
    c5 = cases[10]
    key = int.from_bytes(hashlib.sha256(b"buoyancy_error").digest()[:4], "little")
    want = np.random.default_rng([11, c5.draw, key]).uniform(-0.03, 0.03)
    assert c5.values["buoyancy_error"] == want
    # a second reading gives the same ids; the id is the documented hash
    assert [c.case_id for c in uc.load_campaign(small).cases()] == [c.case_id for c in cases]
    base = spec.load_yaml(PAPER.read_text(), "paper")
    base["run"]["duration"] = 0.5
    digest = hashlib.sha256(
        json.dumps(base, sort_keys=True, separators=(",", ":")).encode()
    ).hexdigest()
    text = json.dumps(
        {"base": digest, "parameters": c5.values, "seed": c5.seed},
        sort_keys=True,
        separators=(",", ":"),
    )
    assert c5.case_id == hashlib.sha256(text.encode()).hexdigest()[:16]


def test_shipped_example_campaign() -> None:
    """campaigns/paper_robustness.yaml is what the README says: 200 draws of the current, the
    buoyancy error, the initial estimates and the noise seed, each run with adaptation on and
    off (400 cases of 60 s, the pair sharing its draw), and its cases build."""
    s = uc.load_campaign(ROOT / "campaigns" / "paper_robustness.yaml")
    assert s.name == "paper_robustness"
    assert s.draws == 200
    assert s.duration == 60.0
    cases = list(s.cases())
    assert s.n_cases() == len(cases) == 400
    assert len({c.case_id for c in cases}) == 400
    names = {"current_speed", "current_direction_deg", "buoyancy_error", "estimate_factor"}
    assert set(s.parameter_names) == names | {"adaptation", "noise_seed"}
    for a, b in zip(cases[::2], cases[1::2], strict=True):
        assert (a.values["adaptation"], b.values["adaptation"]) == (True, False)
        assert a.draw == b.draw
        assert {k: a.values[k] for k in names} == {k: b.values[k] for k in names}
        assert a.values["noise_seed"] == b.values["noise_seed"]
    col = {k: np.array([c.values[k] for c in cases]) for k in names | {"noise_seed"}}
    assert col["current_speed"].min() >= 0.0
    assert col["current_speed"].max() <= 0.5
    assert col["current_speed"].max() > 0.45  # the draws span the range
    assert np.abs(col["buoyancy_error"]).max() <= 0.02
    assert col["estimate_factor"].min() >= 0.5
    assert col["estimate_factor"].max() <= 1.5
    assert len(set(col["noise_seed"])) > 190  # a different noise seed in (nearly) every draw
    assert s.success == {
        "ee_position_error_final_m": {"max": 0.02},
        "ee_position_error_max_m": {"max": 0.15},
    }
    # its base is written over another file (`base: projection.yaml`): the campaign's data of
    # it is the whole scenario, as the C++ loader reads the file
    base_file = ROOT / "scenarios" / "faults" / "sensor_noise.yaml"
    assert "base" in spec.load_yaml(base_file.read_text(), "sensor_noise")
    flat = uvms.load_scenario_string(spec.dump_yaml(s.applier.base), "flat").cs
    assert uvms.same_case_study(flat, uvms.load_scenario_file(str(base_file)).cs)
    for case in (cases[0], cases[1], cases[-1]):
        cs = uc.build_case(s.applier, case)
        assert cs.duration == 60.0
        assert [b.adapt for b in cs.controller.bodies] == [case.values["adaptation"]] * len(
            cs.controller.bodies
        )
        speed = float(np.linalg.norm(np.asarray(cs.plant.environment.current_W)[:2]))
        assert speed == pytest.approx(case.values["current_speed"], abs=1e-12)


def test_case_scenario_matches_the_bindings(small: Path) -> None:
    """The scenario a case runs, built from its paths, equals the case study changed through the
    bindings; its metrics agree with a log of every period."""
    s = uc.load_campaign(small)
    case = list(s.cases())[3]
    v = case.values
    cs = uc.build_case(s.applier, case)
    ref = uvms.load_scenario_file(str(PAPER)).cs
    ref.duration = 0.5
    plant = ref.plant
    env = plant.environment
    psi = math.radians(v["current_direction_deg"])
    env.current_W = np.array(
        [v["current_speed"] * math.cos(psi), v["current_speed"] * math.sin(psi), 0.0]
    )
    plant.environment = env
    ref.plant = plant
    f = uvms.FaultConfig()
    f.buoyancy_error = v["buoyancy_error"]
    ref.faults = f
    cfg = ref.controller
    bodies = cfg.bodies
    for b in bodies:
        b.adapt = v["adaptation"]
    cfg.bodies = bodies
    cfg.theta_hat0 = [np.asarray(t) * v["estimate_factor"] for t in cfg.theta_hat0]
    ref.controller = cfg
    assert uvms.same_case_study(cs, ref)
    row = uc.run_case(uc.payload_of(s), case)
    loop = uvms.ClosedLoop(ref)
    log = loop.run(500, 1)  # every period: the campaign's rows are periods 0, 10, 20, ...
    ep = np.linalg.norm(log["e_p"], axis=1)
    ep_end = np.linalg.norm(loop.end_effector_error()[0])  # the state after the last period
    assert row["status"] == "ok"
    assert row["ee_position_error_final_m"] == ep_end
    assert row["ee_position_error_max_m"] <= max(ep.max(), ep_end)
    assert row["ee_position_error_max_m"] == max(ep[::10].max(), ep_end)
    assert row["joint_torque_peak_Nm"] == np.abs(log["tau"][::10]).max()
    assert row["sim_time_s"] == loop.time
    assert row["saturation_time_s"] == 0.0  # no limits in the paper's scenario
    assert row["success"] == (row["ee_position_error_final_m"] <= 0.03)


def test_metrics_of_a_diverged_and_a_saturated_log() -> None:
    cs = uvms.load_scenario_file(str(PAPER)).cs
    cfg = cs.controller
    cfg.h0_max = np.array([1e9, 1e9, 10.0, 1e9, 1e9, 1e9])
    cs.controller = cfg
    n = len(cs.initial.q)
    rows = 6
    log = {
        "t": np.arange(1, rows + 1) * 0.01,
        "e_p": np.tile([0.0, 0.3, 0.4], (rows, 1)),
        "e_o": np.zeros((rows, 3)),
        "h0": np.zeros((rows, 6)),
        "tau": np.zeros((rows, n)),
        "theta_hat": np.zeros((rows, 9 * (n + 1))),
    }
    log["h0"][1:3, 2] = -10.0  # two rows at the heave limit
    log["e_p"][4, 0] = np.nan  # non-finite from row 4
    m = runner.case_metrics(cs, log, 10)
    assert m["status"] == "diverged"
    assert m["diverged_time_s"] == log["t"][4]
    assert m["ee_position_error_max_m"] == 0.5
    assert m["saturation_time_s"] == pytest.approx(2 * cs.dt * 10)
    assert m["theta_hat_bounded"] is False  # a diverged run is not bounded


def test_metrics_of_a_run_stopped_by_the_loop() -> None:
    """A loop that raises at a non-finite value (its rows before it attached) is diverged."""

    class Stopped(RuntimeError):
        time = 0.035
        rows: dict[str, np.ndarray] | None = None

    cs = uvms.load_scenario_file(str(PAPER)).cs
    n = len(cs.initial.q)
    e = Stopped("non-finite nu0[0] at t = 0.035 s")
    e.rows = {
        "t": np.array([0.01, 0.02, 0.03]),
        "e_p": np.array([[0.0, 0.0, 0.1], [0.0, 0.0, 0.2], [0.0, 0.0, 0.15]]),
        "e_o": np.zeros((3, 3)),
        "h0": np.ones((3, 6)),
        "tau": np.ones((3, n)),
        "theta_hat": np.zeros((3, 9 * (n + 1))),
    }
    m = runner._diverged(cs, e, 10)
    assert m["status"] == "diverged"
    assert m["diverged_time_s"] == 0.035
    assert m["ee_position_error_max_m"] == 0.2
    assert m["ee_position_error_final_m"] == 0.15
    assert m["sim_time_s"] == 0.03
    assert m["theta_hat_bounded"] is False
    assert "non-finite nu0[0]" in m["message"]
    e.rows = None
    m = runner._diverged(cs, e, 10)
    assert m["status"] == "diverged"
    assert math.isnan(m["ee_position_error_final_m"])


@pytest.mark.parametrize(
    ("change", "where"),
    [
        (("draws: 12", "drawz: 12"), "drawz: unknown key"),
        (("faults.buoyancy_error", "faults.buoyancy_eror"), "parameters.buoyancy_error.path"),
        (("plant.environment.current_W", "plant.environmnt.current_W"), "derived.plant.environmnt"),
        (("dist: uniform, low: -0.03", "dist: unifrom, low: -0.03"), "buoyancy_error.dist"),
        (
            ("low: -0.03, high: 0.03", "low: 0.03, high: -0.03"),
            "buoyancy_error.high: must be > low",
        ),
        (("low: 0, high: 0.6", "low: 0, hihg: 0.6"), "current_speed.hihg: unknown key"),
        (("bodies.*.adapt", "bodies.9.adapt"), "index 9 at controller.bodies.9"),
        (("max: 0.03", "mx: 0.03"), "success.ee_position_error_final_m.mx"),
        (("{run.duration: 0.5}", "{run.durations: 0.5}"), "overrides.run.durations"),
        (("horizontal_polar", "polar"), "unknown derivation"),
        (("grid: [true, false]", "grid: []"), "adaptation.grid"),
    ],
)
def test_bad_campaign_file_names_the_key(
    tmp_path: Path, change: tuple[str, str], where: str
) -> None:
    assert change[0] in SMALL
    path = write(tmp_path, SMALL.replace(change[0], change[1]))
    out = tmp_path / "out"
    with pytest.raises(ValueError, match=r"campaign\.yaml: ") as e:
        uc.run_campaign(path, out)  # no cluster: the error comes first
    assert where in str(e.value)
    assert not out.exists()  # no work started


def test_cli_bad_file_is_a_clear_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = write(tmp_path, SMALL.replace("faults.buoyancy_error", "faults.buoyancy_eror"))
    assert main(["campaign", "run", str(path), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "parameters.buoyancy_error.path" in err
    assert "buoyancy_eror" in err
    assert "unknown key" in err


def test_wilson_interval() -> None:
    lo, hi = uc.wilson_interval(5, 10)
    assert (lo, hi) == pytest.approx((0.2366, 0.7634), abs=1e-4)  # the textbook value
    lo, hi = uc.wilson_interval(0, 10)
    z2 = 1.959963984540054**2
    assert lo == pytest.approx(0.0, abs=1e-15)
    assert hi == pytest.approx(z2 / (10 + z2))  # closed form at p = 0
    lo, hi = uc.wilson_interval(10, 10)
    assert hi == 1.0
    assert lo == pytest.approx(10 / (10 + z2))
    assert uc.wilson_interval(0, 0) == (0.0, 1.0)
    with pytest.raises(ValueError, match="successes"):
        uc.wilson_interval(3, 2)


def test_progress_line_has_rate_and_eta() -> None:
    buf = io.StringIO()
    p = runner.Progress("x", 10, 2, buf)
    p.t0 -= 2.0  # as if started 2 s ago
    p.update(4, 1)
    line = buf.getvalue()
    assert "6/10" in line
    assert "cases/s" in line
    assert "ETA" in line
    assert "failed 1" in line
    rate = float(line.split("cases/s")[0].split()[-1])
    assert rate == pytest.approx(2.0, rel=0.1)


# --- on the cluster --------------------------------------------------------------------------


def test_campaign_equals_direct_run(
    client: Any, small: Path, direct: pd.DataFrame, tmp_path: Path
) -> None:
    r = uc.run_campaign(small, tmp_path / "out", client=client, batch_size=3)
    assert (r.total, r.ran, r.skipped) == (24, 24, 0)
    df = uc.results(tmp_path / "out")
    assert len(df) == 24
    assert df["case_id"].is_unique
    same_rows(df, direct)
    table = uc.results_table(tmp_path / "out")
    assert isinstance(table, pa.Table)
    assert table.num_rows == 24
    assert table.schema.field("adaptation").type == pa.bool_()
    # rerunning finds every case done
    again = uc.run_campaign(small, tmp_path / "out", client=client)
    assert (again.ran, again.skipped) == (0, 24)
    assert len(uc.results(tmp_path / "out")) == 24


class _Stop(Exception):
    pass


def _stop_after(n: int) -> Any:
    seen = [0]

    def on_batch(done: int, _pending: int) -> None:
        seen[0] += done
        if seen[0] >= n:
            raise _Stop

    return on_batch


def test_resume_after_interruption(
    client: Any, small: Path, direct: pd.DataFrame, tmp_path: Path
) -> None:
    out = tmp_path / "out"
    with pytest.raises(_Stop):
        uc.run_campaign(
            small, out, client=client, batch_size=2, flush_rows=4, on_batch=_stop_after(9)
        )
    first = uc.results(out)
    assert 9 <= len(first) < 24
    assert first["case_id"].is_unique
    # a part file whose write was cut off is not read
    (out / "parts" / "part-000099.parquet.123.tmp").write_bytes(b"PAR1 cut off")
    r = uc.run_campaign(small, out, client=client, batch_size=2)
    assert r.skipped == len(first)
    assert r.ran == 24 - len(first)
    df = uc.results(out)
    assert len(df) == 24
    assert df["case_id"].is_unique
    same_rows(df, direct)


def test_more_draws_add_the_new_cases(
    client: Any, small: Path, direct: pd.DataFrame, tmp_path: Path
) -> None:
    """The same campaign file with more draws, rerun into the same directory, runs only the new
    draws' cases: the first draws keep their values and ids."""
    out = tmp_path / "out"
    fewer = write(tmp_path, SMALL.replace("draws: 12", "draws: 3"), "fewer.yaml")
    r = uc.run_campaign(fewer, out, client=client)
    assert (r.total, r.ran) == (6, 6)
    same_rows(uc.results(out), direct[direct["draw"] < 3])
    r = uc.run_campaign(small, out, client=client)
    assert (r.total, r.skipped, r.ran) == (24, 6, 18)
    df = uc.results(out)
    assert df["case_id"].is_unique
    same_rows(df, direct)


def test_own_local_cluster(small: Path, direct: pd.DataFrame, tmp_path: Path) -> None:
    """Without a client or a scheduler (what `uvms campaign run` does by default) the campaign
    starts its own LocalCluster of `workers` processes and closes it at the end."""
    import psutil

    fewer = write(tmp_path, SMALL.replace("draws: 12", "draws: 2"), "fewer.yaml")
    before = {p.pid for p in psutil.Process().children(recursive=True)}
    r = uc.run_campaign(fewer, tmp_path / "out", workers=2)
    assert (r.n_workers, r.ran) == (2, 4)
    same_rows(uc.results(tmp_path / "out"), direct[direct["draw"] < 2])
    left = [
        p
        for p in psutil.Process().children(recursive=True)
        if p.pid not in before and p.is_running() and p.status() != psutil.STATUS_ZOMBIE
    ]
    for p in left:  # the multiprocessing resource tracker may outlive the cluster
        assert "resource_tracker" in " ".join(p.cmdline()), p.cmdline()


def test_bad_case_value_is_an_error_row(client: Any, tmp_path: Path) -> None:
    text = SMALL.replace("draws: 12", "draws: 1").replace(
        "  adaptation:", "  duration: {path: run.duration, values: [0.3, -1.0, 0.2]}\n  adaptation:"
    )
    r = uc.run_campaign(write(tmp_path, text), tmp_path / "out", client=client)
    df = uc.results(tmp_path / "out")
    assert r.ran == len(df) == 6
    bad = df[df["duration"] == -1.0]
    assert len(bad) == 2
    assert (bad["status"] == "error").all()
    assert bad["message"].str.contains("run.duration: must be in").all()
    good = df[df["duration"] != -1.0]
    assert (good["status"] == "ok").all()
    assert set(good["sim_time_s"].round(9)) == {0.3, 0.2}


def test_stop_rule(client: Any, tmp_path: Path) -> None:
    text = SMALL.replace("{max: 0.03}", "{max: 100.0}") + (
        "stop: {ci_width: 0.6, confidence: 0.95, min_cases: 4}\n"
    )
    r = uc.run_campaign(write(tmp_path, text), tmp_path / "out", client=client, batch_size=1)
    df = uc.results(tmp_path / "out")
    assert r.stopped_by_rule
    assert 4 <= len(df) < 24
    assert df["success"].all()
    lo, hi = uc.wilson_interval(4, 4)
    assert hi - lo <= 0.6  # why it could stop at 4


def test_cli_run_report_replay_on_a_scheduler(
    client: Any, small: Path, direct: pd.DataFrame, tmp_path: Path, capsys: Any
) -> None:
    out = tmp_path / "out"
    cmd = ["campaign", "run", str(small), "--out", str(out), "--quiet", "--json"]
    assert main([*cmd, "--scheduler", client.scheduler.address]) == 0
    done = json.loads(capsys.readouterr().out)
    assert done["ran"] == 24
    assert done["workers"] == 2
    same_rows(uc.results(out), direct)

    # the report: rates counted independently, figures written
    assert main(["campaign", "report", str(out), "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert len(rep["figures"]) == 3
    rates = {r["group"]: r for r in rep["rates"]}
    assert rates["all"]["n"] == 24
    assert rates["all"]["successes"] == int((direct["ee_position_error_final_m"] <= 0.03).sum())
    on = direct[direct["adaptation"]]
    assert rates["adaptation = True"]["successes"] == int(
        (on["ee_position_error_final_m"] <= 0.03).sum()
    )
    lo, hi = uc.wilson_interval(rates["all"]["successes"], 24)
    assert (rates["all"]["ci_low"], rates["all"]["ci_high"]) == (lo, hi)
    summary = uc.summarize(out)
    pct = summary.percentiles
    p50 = pct[(pct.group == "all") & (pct.metric == "ee_position_error_max_m")]["p50"].item()
    assert p50 == np.percentile(direct["ee_position_error_max_m"], 50)
    for f in ("errors.png", "vs_parameters.png", "worst.png", "summary.md", "summary.json"):
        assert (out / "report" / f).stat().st_size > 500
    worst = summary.worst
    assert worst["ee_position_error_final_m"].iloc[0] == direct["ee_position_error_final_m"].max()

    # replay re-creates the worst case exactly
    cid = worst["case_id"].iloc[0]
    case_dir = tmp_path / "case"
    assert main(["campaign", "replay", str(small), cid, "--out", str(case_dir), "--json"]) == 0
    row = json.loads(capsys.readouterr().out)
    want = direct[direct["case_id"] == cid].iloc[0]
    for k, v in row.items():
        if k not in VOLATILE and v is not None and not (isinstance(v, float) and math.isnan(v)):
            assert v == want[k], k
    replayed = uvms.load_scenario_file(str(case_dir / "scenario.yaml")).cs
    s = uc.load_campaign(small)
    assert uvms.same_case_study(replayed, uc.build_case(s.applier, s.find(cid)))
    assert uvms.read_log(case_dir / "log.npz").rows == 500
    assert (case_dir / "fig1.png").exists()
    assert main(["campaign", "replay", str(small), "0000000000000000", "--out", str(tmp_path)]) == 2
    assert "no case with case_id '0000000000000000'" in capsys.readouterr().err


def test_other_campaign_in_the_same_directory_is_refused(
    client: Any, small: Path, tmp_path: Path
) -> None:
    other = write(tmp_path, SMALL.replace("draws: 12", "draws: 1").replace("seed: 11", "seed: 12"))
    uc.run_campaign(other, tmp_path / "out", client=client)
    with pytest.raises(ValueError, match="another campaign"):
        uc.run_campaign(small, tmp_path / "out", client=client)


# --- last: these kill workers (their nannies restart them) --------------------------------


def _kill_once(marker: str, target: str, payload: Any, case: Any) -> dict[str, Any]:
    """Kill this worker process the first time it runs the target case."""
    if case.case_id == target and not os.path.exists(marker):
        Path(marker).write_text(str(os.getpid()))
        os.kill(os.getpid(), signal.SIGKILL)
    return runner.run_case(payload, case)


def _kill_always(target: str, payload: Any, case: Any) -> dict[str, Any]:
    if case.case_id == target:
        os.kill(os.getpid(), signal.SIGKILL)
    return runner.run_case(payload, case)


def test_killed_worker_loses_no_result(
    client: Any, small: Path, direct: pd.DataFrame, tmp_path: Path
) -> None:
    target = direct["case_id"].iloc[7]
    marker = tmp_path / "killed"
    fn = functools.partial(_kill_once, str(marker), target)
    r = uc.run_campaign(small, tmp_path / "out", client=client, batch_size=3, case_fn=fn)
    assert marker.exists()  # a worker died in the middle of a task
    df = uc.results(tmp_path / "out")
    assert r.ran == 24
    assert len(df) == 24
    assert df["case_id"].is_unique
    same_rows(df, direct)
    killed_pid = marker.read_text()
    assert not df.loc[df.case_id == target, "worker"].item().endswith(f":{killed_pid}")


def test_case_that_always_fails_is_recorded(
    client: Any, small: Path, direct: pd.DataFrame, tmp_path: Path
) -> None:
    target = direct["case_id"].iloc[4]
    fn = functools.partial(_kill_always, target)
    uc.run_campaign(small, tmp_path / "out", client=client, batch_size=3, case_fn=fn)
    df = uc.results(tmp_path / "out")
    assert len(df) == 24
    assert df["case_id"].is_unique
    bad = df[df.case_id == target].iloc[0]
    assert bad["status"] == "error"
    assert not bad["success"]
    assert "died" in bad["message"]
    assert "KilledWorker" in bad["message"]
    assert math.isnan(bad["ee_position_error_final_m"])
    same_rows(df[df.case_id != target], direct[direct.case_id != target])


def test_local_cluster_settings_reach_the_workers(client: Any) -> None:
    """The campaign's LocalCluster runs one thread per worker process and its housekeeping at
    the slower pace of LOCAL_CLUSTER_CONFIG, in the workers too (their nannies pass the
    settings on); a restarted worker (the killed-worker tests) keeps them."""
    keys = list(uc.LOCAL_CLUSTER_CONFIG)
    assert set(client.nthreads().values()) == {1}
    seen = client.run(lambda: {k: dask.config.get(k) for k in keys})
    assert len(seen) == 2
    for got in seen.values():
        assert got == uc.LOCAL_CLUSTER_CONFIG
    # Dask's defaults differ (the test would pass without the settings otherwise)
    for k, v in uc.LOCAL_CLUSTER_CONFIG.items():
        assert dask.config.get(k) != v, k
    # the lean=False cluster of the benchmark's comparison does get Dask's defaults
    with uc.local_cluster(1, lean=False, host="127.0.0.1") as cluster, Client(cluster) as c:
        (got,) = c.run(lambda: dask.config.get("distributed.worker.profile.enabled")).values()
        assert got is True
