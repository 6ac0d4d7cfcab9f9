"""Bad input found by an audit of the bindings and the Python functions and by fuzzing the scenario
loader: each raises ValueError or TypeError naming the argument or field and the value, before any
work. Before the fix these were NaN results, out-of-bounds reads, hangs or empty messages.
"""

from __future__ import annotations

import io
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
import uvms

NAN = math.nan


@pytest.fixture(scope="module")
def model() -> uvms.ChainModel:
    return uvms.model("paper")


@pytest.fixture
def ik(model: uvms.ChainModel) -> uvms.InverseKinematics:
    return uvms.InverseKinematics(model, uvms.paper_case_study().ik)


# --- the controller's and the simulator's inputs ------------------------------------------------
def test_ik_reset_rejects_a_zero_quaternion(ik: uvms.InverseKinematics) -> None:
    with pytest.raises(ValueError, match=r"Q0: must be a unit quaternion .*\[0; 0; 0; 0\]"):
        ik.reset([0, 0, 0], [0, 0, 0, 0], np.zeros(6))
    with pytest.raises(ValueError, match=r"q: must have shape \(6,\)"):
        ik.reset([0, 0, 0], [1, 0, 0, 0], np.zeros(2))


@pytest.mark.parametrize("field", ["p", "v", "a", "omega", "omega_dot"])
def test_ik_step_rejects_a_non_finite_reference(ik: uvms.InverseKinematics, field: str) -> None:
    r = uvms.PoseReference()
    setattr(r, field, [0.0, NAN, 0.0])
    with pytest.raises(ValueError, match=rf"r\.{field}: must be finite \(got \[0; nan; 0\]\)"):
        ik.step(r, 1e-3)


def test_ik_step_rejects_a_zero_quaternion(ik: uvms.InverseKinematics) -> None:
    r = uvms.PoseReference()
    r.Q = [0, 0, 0, 0]
    with pytest.raises(ValueError, match=r"r\.Q: must be a unit quaternion"):
        ik.step(r, 1e-3)


@pytest.mark.parametrize("n", [0, 2, 7])
def test_case_study_initial_state_must_fit_the_model(n: int) -> None:
    """Used to run the forward kinematics on q of the wrong size (an out-of-bounds read)."""
    cs = uvms.paper_case_study()
    cs.initial = uvms.State(n)
    with pytest.raises(ValueError, match=rf"state\.q: must have size n = 6 \(got {n}\)"):
        uvms.case_study_trajectory(cs)
    with pytest.raises(ValueError, match=r"state\.q: must have size n = 6"):
        uvms.ClosedLoop(cs)


def test_case_study_initial_zero_quaternion() -> None:
    cs = uvms.paper_case_study()
    x = cs.initial
    x.Q0 = [0, 0, 0, 0]
    cs.initial = x
    with pytest.raises(ValueError, match=r"state\.Q0: must be a unit quaternion"):
        uvms.case_study_trajectory(cs)


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: uvms.Desired(-1), r"n: must be in \[0, 9999\] \(got -1\)"),
        (lambda: uvms.State(10000), r"n: must be in \[0, 9999\] \(got 10000\)"),
        (lambda: uvms.nps_auv2_chain_parameters(10**9), r"n_links: must be in \[0, 9999\]"),
        (lambda: uvms.nps_auv2_body(NAN), r"rho: must be finite \(got nan\)"),
        (lambda: uvms.smart3s_link_body(0, -1.0), r"rho: must be >= 0 \(got -1\)"),
        (lambda: uvms.dh_transform(uvms.JointParameters(), NAN), r"q: must be finite"),
        (lambda: uvms.dh_transform(uvms.JointParameters(a=math.inf), 0.0), r"j\.a: must be"),
        (
            lambda: uvms.twist_transport_matrix(uvms.Transform(r=[NAN, 0, 0])),
            r"X\.r: must be finite",
        ),
        (
            lambda: uvms.transport_wrench(uvms.Transform(R=np.full((3, 3), NAN)), np.zeros(6)),
            r"X\.R: must be finite",
        ),
        (lambda: uvms.regressor(np.full((3, 3), NAN)), r"R_W: must be finite"),
        (lambda: uvms.regressor_times(np.eye(3), np.zeros(8)), r"theta: must have shape \(9,\)"),
        (
            lambda: uvms.regressor_transpose_times(np.eye(3), [0, 0, 0, 0, 0, math.inf]),
            r"s: must be finite",
        ),
        (
            lambda: uvms.paper_controller_config(uvms.model("paper"), NAN),
            r"estimate_factor: must be finite",
        ),
        (
            lambda: uvms.WaypointTrajectory.line(
                uvms.Pose([0, 0, 0], [1, 0, 0, 0]), [1, 0, 0], 2**31 - 1, 1.0
            ),
            r"n_travels: must be in \[1, 1000000\]",
        ),
        (
            lambda: uvms.ClosedLoop(uvms.paper_case_study()).run(2**62),
            r"n_steps: its log would need .* GB, more than the machine's memory",
        ),
        (
            lambda: uvms.Simulator(uvms.model("paper")).run(2**62, np.zeros(6), np.zeros(6)),
            r"n_steps: its log would need",
        ),
        (lambda: uvms.load_scenario_file("\0"), r"path: must not contain a NUL byte"),
        (lambda: uvms.load_scenario_string("x", "\0"), r"source: must not contain a NUL byte"),
    ],
)
def test_value_errors_name_the_argument(call: Callable[[], object], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        call()


# --- the Python functions ---------------------------------------------------------------------
def test_write_log_wants_a_cycle_log(tmp_path: Path) -> None:
    with pytest.raises(TypeError, match=r"log: must be a CycleLog \(got NoneType\)"):
        uvms.write_log(tmp_path / "x", None)


def _npz(**arrays: np.ndarray) -> bytes:
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    return buf.getvalue()


@pytest.mark.parametrize(
    ("blob", "why"),
    [
        (b"UVMSRTLG\x02\x00\x00\x00{}", r"UnpicklingError|ValueError"),  # not an NPZ
        (b"PK\x03\x04\x14\x00", r"BadZipFile"),  # a cut zip
        (_npz(t=np.zeros(3)), r"no 'meta' member"),
        (_npz(t=np.zeros(3), meta=np.array("null")), r"meta is not a JSON object"),
        (_npz(meta=np.array('{"format": "uvms-rt-log", "version": 1}')), r"unsupported log"),
        (
            _npz(
                t=np.zeros(3),
                meta=np.array(
                    '{"format": "uvms-cycle-log", "version": 2, "n_links": 0, "rows": 5, '
                    '"columns": [{"name": "t", "shape": [], "dtype": "<f8"}], "meta": {}}'
                ),
            ),
            r"column 't': <f8 \(3,\), the header announces <f8 \(5,\) \(truncated\?\)",
        ),
    ],
)
def test_read_log_rejects_what_is_not_a_log(tmp_path: Path, blob: bytes, why: str) -> None:
    p = tmp_path / "bad.npz"
    p.write_bytes(blob)
    with pytest.raises(ValueError, match=r"bad\.npz: not a readable uvms log \(.*(" + why + ")"):
        uvms.read_log(p)


def test_run_closed_loop_wants_a_case_study() -> None:
    with pytest.raises(TypeError, match=r"cs: must be a Scenario \(got str\)"):
        uvms.run_closed_loop("paper")


@pytest.mark.parametrize("duration", [math.inf, NAN, -1.0, 0.0])
def test_run_paper_rejects_a_bad_duration(tmp_path: Path, duration: float) -> None:
    with pytest.raises(ValueError, match=r"duration: must be finite and > 0 s"):
        uvms.run_paper(tmp_path, comparisons=False, figures=False, duration=duration)


# --- the scenario loader and writer (found by tests/fuzz/fuzz_scenario.cpp) -----------------------
def test_a_cyclic_alias_is_an_error_not_a_stack_overflow() -> None:
    with pytest.raises(ValueError, match=r"\(top level\): must be a mapping \(got \[\[\["):
        uvms.load_scenario_string("&a [*a]\n", "cyclic.yaml")


def test_an_exponential_alias_is_shown_cut_short() -> None:
    """A list whose k-th entry holds 8 aliases of entry k - 1: 8^12 numbers when unfolded."""
    text = "- &a0 [1, 1, 1, 1, 1, 1, 1, 1]\n"
    for k in range(1, 12):
        text += f"- &a{k} [{', '.join([f'*a{k - 1}'] * 8)}]\n"
    with pytest.raises(ValueError, match=r"\(top level\): must be a mapping .*\.\.\.") as e:
        uvms.load_scenario_string(text, "alias.yaml")
    assert len(str(e.value)) < 1000


def test_a_vehicle_without_an_arm_round_trips() -> None:
    """The writer wrote `joints:` with nothing after it for n = 0, which reads back as null."""
    cs = uvms.paper_case_study()
    p = uvms.nps_auv2_chain_parameters(0)
    cs.plant = p
    cs.nominal = p
    cs.controller = uvms.paper_controller_config(uvms.ChainModel(p))
    cs.initial = uvms.State(0)
    back = uvms.load_scenario_string(uvms.scenario_to_yaml(cs, "vehicle_only"))
    assert uvms.same_case_study(cs, back.cs)


@pytest.mark.parametrize(
    "name",
    ["", "a: b", "# not a comment", "null", "~", "[1]", 'say "hi"', "tab\there", "é", "\x01"],
)
def test_names_round_trip(name: str) -> None:
    """Names were written unquoted: '' and 'null' read back as null, 'a: b' as a mapping."""
    cs = uvms.paper_case_study()
    p = cs.plant
    p.name = name
    v = p.vehicle
    v.name = name
    p.vehicle = v
    cs.plant = p
    back = uvms.load_scenario_string(uvms.scenario_to_yaml(cs, name))
    assert back.name == name
    assert back.cs.plant.name == name
    assert back.cs.plant.vehicle.name == name
    assert uvms.same_case_study(cs, back.cs)
