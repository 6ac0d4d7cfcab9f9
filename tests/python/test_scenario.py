"""Scenario files through the bindings: the one C++ loader (io/scenario_reader.hpp) serves
Python; the shipped scenarios/paper.yaml is the case study; every bad value is an error naming
the file, the key path and the value."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import uvms
from uvms.cli import main

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "scenarios" / "paper.yaml"


def test_paper_file_is_the_case_study():
    cs = uvms.load_scenario(str(PAPER))
    assert uvms.same_case_study(cs, uvms.paper_case_study())
    sc = uvms.load_scenario_file(str(PAPER))
    assert sc.name == "paper"
    assert sc.mode == "realtime"


def test_dump_load_round_trip(tmp_path):
    cs = uvms.paper_case_study(uvms.KThetaReading.Literal)
    cfg = cs.controller
    cfg.tau_max = np.full(6, 500.0)
    cs.controller = cfg
    cs.duration = 3.5
    path = tmp_path / "literal.yaml"
    uvms.dump_scenario(cs, str(path), "literal", "lockstep")
    back = uvms.load_scenario_file(str(path))
    assert uvms.same_case_study(back.cs, cs)
    assert back.name == "literal"
    assert back.mode == "lockstep"
    assert uvms.scenario_to_yaml(back.cs, "literal", "lockstep") == path.read_text()


def test_ik_limits_are_scenario_keys(tmp_path):
    """The IK's clamp and rate limits (IkConfig.max_error_p/o, qdot_max, qddot_max) and the
    exact-σ_min switch go through the file; .inf means no limit; 0 is refused by name."""
    cs = uvms.paper_case_study()
    ik = cs.ik
    ik.qdot_max = 0.75
    ik.max_error_o = float("inf")
    ik.exact_sigma_min = True
    cs.ik = ik
    path = tmp_path / "limits.yaml"
    uvms.dump_scenario(cs, str(path), "limits")
    text = path.read_text()
    assert "  qdot_max: 0.75" in text
    assert "  max_error_o: .inf" in text
    back = uvms.load_scenario(str(path))
    assert back.ik.qdot_max == 0.75
    assert back.ik.max_error_o == float("inf")
    assert back.ik.exact_sigma_min
    assert uvms.same_case_study(back, cs)
    path.write_text(text.replace("  qdot_max: 0.75", "  qdot_max: 0"))
    with pytest.raises(ValueError, match=r"limits\.yaml: ik\.qdot_max.*must be > 0"):
        uvms.load_scenario(str(path))


def test_loaded_scenario_runs_like_the_built_in_case_study():
    a = uvms.paper_case_study()
    b = uvms.load_scenario(str(PAPER))
    a.duration = b.duration = 0.2
    la = uvms.ClosedLoop(a).run(200)
    lb = uvms.ClosedLoop(b).run(200)
    for k in la:
        assert np.array_equal(la[k], lb[k]), k


@pytest.mark.parametrize(
    ("old", "new", "fragments"),
    [
        ("lambda_p0: 0.4", "lamda_p0: 0.4", ["controller.lamda_p0: unknown key"]),
        ("  lambda_o0: 0.6  # Eq. (10) [1/s]\n", "", ["controller.lambda_o0: missing key"]),
        ("r_G: [0, 0, 0.061]", "r_G: [0, 0]", ["plant.vehicle.r_G: must have 3 entries", "[0, 0]"]),
        ("mass: 5454.54", "mass: .nan", ["plant.vehicle.mass: must be finite", "(got .nan)"]),
        ("mass: 80", "mass: 0", ["plant.links[0].mass: must be > 0", "(got 0)"]),
        (
            "I_G: {diagonal: [100, 30, 100]}",
            "I_G: {diagonal: [100, 30, -1]}",
            ["plant.links[0].I_G: must be symmetric positive definite", "-1"],
        ),
        (
            "K_v: {diagonal: [9100, 9100, 9100, 9800, 9800, 9800]}",
            "K_v: {diagonal: [9100, 9100, 9100, 9800, 9800, -9800]}",
            ["controller.bodies[0].K_v: must be symmetric positive definite"],
        ),
        (
            "Q0: [1, 0, 0, 0]",
            "Q0: [0.9, 0, 0, 0]",
            ["initial.Q0: must be a unit", "[0.9, 0, 0, 0]"],
        ),
        ("dt: 0.001", "dt: 2", ["run.dt: must be in", "(got 2)"]),
        ("plant_substeps: 1", "plant_substeps: 5000", ["run.plant_substeps", "(got 5000)"]),
    ],
)
def test_bad_values_are_named(tmp_path, old, new, fragments):
    text = PAPER.read_text()
    assert old in text
    bad = tmp_path / "paper.yaml"
    bad.write_text(text.replace(old, new, 1))
    with pytest.raises(ValueError, match=r"paper\.yaml: ") as err:
        uvms.load_scenario(str(bad))
    for f in fragments:
        assert f in str(err.value)


def test_missing_file():
    with pytest.raises(ValueError, match=r"nope\.yaml: cannot open"):
        uvms.load_scenario("nope.yaml")


def test_cli_run_writes_a_log(tmp_path, capsys):
    assert main(["run", str(PAPER), "--out", str(tmp_path), "--duration", "0.05", "--json"]) == 0
    log = uvms.read_log(tmp_path / "log.npz")
    assert log.rows == 50
    assert log["q"].shape == (50, 6)
    assert log["theta_hat"].shape == (50, 63)
    assert np.array_equal(log["q"][0], uvms.paper_case_study().initial.q)
    assert (tmp_path / "summary.json").exists()
    assert '"cycles": 50' in capsys.readouterr().out


def test_cli_run_bad_scenario_is_an_error(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text(PAPER.read_text().replace("mass: 80", "mass: -80", 1))
    assert main(["run", str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "bad.yaml: plant.links[0].mass: must be > 0 (got -80)" in err


@pytest.mark.parametrize(
    ("section", "fragments"),
    [
        ("  payload_mas: 20\n", ["faults.payload_mas: unknown key"]),
        ("  noise_qdot: [0.001, 0.001]\n", ["faults.noise_qdot: must have 6 entries"]),
        ("  lost_joint: 0\n", ["faults.lost_joint: must be in [1, 6]", "(got 0)"]),
        ("  current_step_time: -3\n", ["faults.current_step_time: must be >= 0", "(got -3)"]),
        ("  noise_attitude: [0, .inf, 0]\n", ["faults.noise_attitude[1]: must be finite"]),
    ],
)
def test_bad_fault_values_are_named(tmp_path, section, fragments):
    bad = tmp_path / "paper.yaml"
    bad.write_text(PAPER.read_text() + "\nfaults:\n" + section)
    with pytest.raises(ValueError, match=r"paper\.yaml: ") as err:
        uvms.load_scenario(str(bad))
    for f in fragments:
        assert f in str(err.value)


def test_faults_round_trip_and_run_from_the_cli(tmp_path):
    cs = uvms.paper_case_study()
    f = uvms.FaultConfig()
    f.seed = 7
    f.noise_q = np.full(6, 1e-4)
    f.lost_joint = 3
    f.lost_joint_time = 0.01
    cs.faults = f
    cs.duration = 0.03
    path = tmp_path / "faulted.yaml"
    uvms.dump_scenario(cs, str(path), "faulted")
    assert "\nfaults:\n" in path.read_text()
    assert uvms.same_case_study(uvms.load_scenario(str(path)), cs)
    assert main(["run", str(path), "--out", str(tmp_path / "o")]) == 0
    log = uvms.read_log(tmp_path / "o" / "log.npz")
    assert np.all(log["tau"][11:, 2] == 0.0)
    assert np.all(log["tau"][:10, 2] != 0.0)


def test_base_merges_mappings_and_replaces_lists(tmp_path):
    """`base:` (relative to the file): mappings merge key by key, lists replace the base's."""
    (tmp_path / "sub").mkdir()
    child = tmp_path / "sub" / "child.yaml"
    child.write_text(
        f"base: {PAPER.as_posix()}\nname: child\nik:\n  K_p: 5\n"
        "controller:\n  lambda: [1, 1, 1, 1, 1, 1]\n"
    )
    sc = uvms.load_scenario_file(child)
    want = uvms.paper_case_study()
    want.ik.K_p = 5.0
    want.controller.lambda_ = np.ones(6)
    assert uvms.same_case_study(sc, want)
    assert sc.name == "child"
    assert sc.ik.K_o == 20.0  # the base's, beside the changed key
    grandchild = tmp_path / "grandchild.yaml"
    grandchild.write_text("base: sub/child.yaml\nrun:\n  duration: 2\n")
    g = uvms.load_scenario(grandchild)
    assert g.duration == 2.0
    assert g.ik.K_p == 5.0
    assert g.dt == 0.001


def test_base_cycles_and_missing_bases_name_the_files(tmp_path):
    a, b = tmp_path / "a.yaml", tmp_path / "b.yaml"
    a.write_text("base: b.yaml\n")
    b.write_text("base: a.yaml\n")
    with pytest.raises(ValueError, match=r"base: a cycle of bases") as err:
        uvms.load_scenario(a)
    assert f"{a} -> {b} -> {a}" in str(err.value)
    orphan = tmp_path / "orphan.yaml"
    orphan.write_text("base: gone.yaml\n")
    with pytest.raises(ValueError, match=r"orphan\.yaml: base: .*gone\.yaml: cannot open"):
        uvms.load_scenario(orphan)


def test_a_delta_against_a_base_loads_back_exactly(tmp_path):
    base = uvms.load_scenario(PAPER)
    sc = base.copy()
    sc.name = "changed"
    sc.controller.feedforward = True
    sc.initial.q = np.array([0.1, -0.5, 0.5, 0.0, 0.8, 0.0])
    text = uvms.scenario_to_yaml(sc, base=base, base_path=PAPER.as_posix())
    assert text.startswith(f"base: {PAPER.as_posix()}\n")
    assert "plant" not in text
    assert "feedforward: true" in text
    path = tmp_path / "changed.yaml"
    path.write_text(text)
    back = uvms.load_scenario_file(path)
    assert uvms.same_case_study(back, sc)
    assert back.name == "changed"


def test_scenario_is_the_case_study_class():
    """One concept, one class: CaseStudy is Scenario's former name; `.cs` gives the scenario."""
    assert uvms.CaseStudy is uvms.Scenario
    sc = uvms.load_scenario_file(PAPER)
    assert isinstance(sc, uvms.Scenario)
    assert sc.cs is not None
    sc.cs.ik.K_p = 7.0
    assert sc.ik.K_p == 7.0  # .cs is the scenario itself, a live view
