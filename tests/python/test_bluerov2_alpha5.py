"""The second platform, BlueROV2 Heavy + Reach Alpha 5 (cpp/include/uvms/model/bluerov2_alpha5.hpp):
its numbers against the published ones (shared/reference/bluerov2_alpha5.md), its DH table
against the public URDF's joint chain, its buoyancy, and its closed-loop task
(scenarios/bluerov2_alpha5.yaml) with adaptation on and off.

Energy conservation and the Pinocchio agreement of the dry model are parametrised over the named
models in test_sim.py and test_dynamics_vs_pinocchio.py."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import uvms
from uvms.case_study import configure, error_metrics, run_case

SCENARIO = Path(__file__).parents[2] / "scenarios" / "bluerov2_alpha5.yaml"
G = 9.82  # von Benzon's g


@pytest.fixture(scope="module")
def params() -> uvms.ChainParameters:
    return uvms.parameters_by_name("bluerov2_alpha5")


def test_named_model_and_its_dry_variant(params):
    m = uvms.model("bluerov2_alpha5")
    assert m.n_links == 4
    assert m.nv == 10
    assert params.name == "bluerov2_alpha5"
    dry = uvms.model("bluerov2_alpha5_dry").parameters
    assert dry.environment.rho == 0.0
    assert np.all(np.asarray(dry.vehicle.M_A) == 0.0)
    with pytest.raises(ValueError, match="bluerov2_alpha5"):
        uvms.parameters_by_name("bluerov2_alpha6")


def test_links_in_dh_frames_match_the_reference_table(params):
    """The data sheet's Tables 2-3 re-expressed in the DH frames (reference §2.4, computed there
    independently and rounded to the digits printed)."""
    r_G = [
        (-0.01225, -0.02116, -0.00011),
        (-0.07714, 0.00009, 0.00073),
        (-0.00881, -0.00015, -0.01666),
        (-0.00003, 0.07912, 0.00148),
    ]
    r_B = [(-0.018, -0.0152, 0.004), (-0.0747, 0.0, 0.001), (-0.018, -0.029, -0.004), (0, 0.083, 0)]
    inertia = [  # xx, yy, zz; xy, xz, yz (tensor entries)
        (1.09469e-4, 4.3987e-5, 1.22362e-4, -2.9828e-5, 8.08e-7, 5.44e-7),
        (8.2697e-5, 8.47148e-4, 8.68483e-4, -7.4836e-5, -1.866e-6, -3.17e-7),
        (6.3596e-5, 7.5158e-5, 4.0651e-5, -8.02e-7, 2.1363e-5, 3.37e-7),
        (6.15921e-4, 6.2574e-5, 6.25307e-4, 7.916e-6, 6.7e-8, -4.28e-7),
    ]
    masses, volumes = (0.161, 0.38, 0.142, 0.355), (3.2e-5, 2.18e-4, 3.2e-5, 1.34e-4)
    for k, b in enumerate(params.links):
        assert b.mass == masses[k]
        assert b.volume == pytest.approx(volumes[k], rel=1e-12)
        np.testing.assert_allclose(b.r_G, r_G[k], atol=6e-6, err_msg=f"link {k + 1} r_G")
        np.testing.assert_allclose(b.r_B, r_B[k], atol=5e-5, err_msg=f"link {k + 1} r_B")
        xx, yy, zz, xy, xz, yz = inertia[k]
        expected = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
        np.testing.assert_allclose(b.I_G, expected, atol=1e-12, err_msg=f"link {k + 1} I_G")


def _rz(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _ry(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _T(R: np.ndarray, p) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    return T


def urdf_frame4(q: np.ndarray) -> np.ndarray:
    """DH frame 4 in the arm's m3_inline_link frame by the public URDF's joint chain (RDML
    `reach` alpha_5, reference §2.1) and the frame-4 placement in m1_link (§3); q_DH = q_URDF."""
    T = _T(np.eye(3), [0, 0, 0.014]) @ _T(_rz(q[0]), [0, 0, 0])  # axis_e, about z
    T = T @ _T(np.eye(3), [-0.02, 0, 0.033]) @ _T(_ry(q[1]), [0, 0, 0])  # axis_d, about y
    T = T @ _T(_rz(np.pi), [-0.04, 0, -0.1453]) @ _T(_ry(q[2]), [0, 0, 0])  # axis_c, about y
    T = T @ _T(_rz(2 * np.pi / 3), [0.02, 0, 0.033]) @ _T(_rz(-q[3]), [0, 0, 0])  # axis_b, -z
    c30, s30 = np.cos(np.pi / 6), 0.5
    R4 = np.array([[-c30, 0.0, -s30], [s30, 0.0, -c30], [0.0, -1.0, 0.0]])  # columns x4 y4 z4
    return T @ _T(R4, [0, 0, 0.147])


def test_dh_table_reproduces_the_urdf_chain(params, rng):
    """Data sheet DH (d1 = 46.2 mm) against the URDF (14 + 33 = 47.0 mm): frame 4 agrees up to
    the 0.8 mm along the base axis z0 that is the sources' one disagreement (reference §3).
    The arm's base frame m3_inline_link is DH frame 0 (FLU mount rpy (pi, 0, 0) = R = I NED)."""
    model = uvms.ChainModel(params)
    np.testing.assert_array_equal(params.mount.R, np.eye(3))
    mount = _T(np.asarray(params.mount.R), np.asarray(params.mount.r))
    for _ in range(50):
        q = rng.uniform(-np.pi, np.pi, 4)
        frames = uvms.forward_kinematics(model, uvms.State(4, q=q))
        T04 = np.linalg.inv(mount) @ frames[4]
        U = urdf_frame4(q)
        np.testing.assert_allclose(U[:3, 3] - T04[:3, 3], [0, 0, 0.0008], atol=1e-9)
        np.testing.assert_allclose(U[:3, :3], T04[:3, :3], atol=1e-12)
        # tool frame: Rz(-pi/2) of frame 4, x5 along the approach (+z of m1_link)
        T45 = np.linalg.inv(frames[4]) @ frames[5]
        np.testing.assert_allclose(T45[:3, :3], _rz(-np.pi / 2), atol=1e-15)


def test_link_cylinders_match_the_reference_table(params):
    """The ASSUMED cylinder hydrodynamics against the reference's §2.5 table (computed there,
    rounded): transverse added mass and added inertia about the cylinder's centre, transverse
    drag; link 4 adds the jaws (0.13 kg, 3.24 N s^2/m^2) and its free end's axial drag."""
    centres = [(-0.020, -0.0165, 0), (-0.0755, 0, 0), (0, 0, -0.0165), (0, 0.092, 0)]
    added_mass = (0.050, 0.188, 0.050, 0.138)
    added_inertia = (6.7e-6, 3.5e-4, 6.7e-6, 1.4e-4)
    drag = (0.88, 3.30, 0.88, 2.42)
    for k, b in enumerate(params.links):
        c = np.array(centres[k], dtype=float)
        S = np.array([[0, -c[2], c[1]], [c[2], 0, -c[0]], [-c[1], c[0], 0]])
        X_inv = np.eye(6)
        X_inv[:3, 3:] = S  # the inverse of the twist map origin -> centre
        M_c = X_inv.T @ np.asarray(b.M_A) @ X_inv  # the added mass about the centre
        jaw = 0.13 if k == 3 else 0.0
        trans = np.sort(np.linalg.eigvalsh(M_c[:3, :3]))
        np.testing.assert_allclose(trans, [0, added_mass[k] + jaw, added_mass[k] + jaw], atol=6e-4)
        if k < 3:  # link 4's jaws sit off the centre, coupling its rotations
            rot = np.sort(np.linalg.eigvalsh(M_c[3:, 3:]))
            np.testing.assert_allclose(
                rot, [0, added_inertia[k], added_inertia[k]], rtol=0.05, atol=1e-15
            )
        transverse = np.sort(np.asarray(b.damping.D_quad[:3]))[1:]
        expected = drag[k] + (0.5 * 1000 * 1.2 * 0.0054 if k == 3 else 0.0)
        np.testing.assert_allclose(transverse, [expected, expected], atol=0.006)
    assert params.links[3].damping.D_quad[1] == pytest.approx(0.50, abs=0.005)  # free end
    np.testing.assert_array_equal(np.asarray(params.links[3].damping.r_D)[[0, 2]], [0, 0])


def test_buoyancy_figures_as_published(params):
    """von Benzon: W = 132.57 N, B = 131.59 N (B - W = -0.98 N); the data sheet's arm (housing
    and links) weighs 1.272 kg and displaces 0.573 L; the trim float cancels the arm's wet
    weight, so the whole system is as buoyant as the vehicle alone."""
    model = uvms.ChainModel(params)
    W = sum(model.body(i).weight for i in range(model.n_bodies))
    B = sum(model.body(i).buoyancy for i in range(model.n_bodies))
    assert pytest.approx(131.59 - 132.57, abs=0.005) == B - W
    arm_mass = 0.234 + sum(b.mass for b in params.links)  # housing + links 1-4
    assert arm_mass == pytest.approx(1.272, abs=1e-12)
    link_volume = sum(b.volume for b in params.links)
    assert link_volume + 0.157e-3 == pytest.approx(0.573e-3, rel=1e-12)
    assert params.vehicle.mass == pytest.approx(13.5 + 0.234, rel=1e-15)
    float_volume = params.vehicle.volume - 0.0134 - 0.157e-3
    assert 1000.0 * float_volume == pytest.approx(1.272 - 0.573, rel=1e-9)  # 0.699 kg wet
    # links 1-4 wet weight (reference §2.4, at g = 9.81): 1.27, 1.59, 1.08, 2.17 N
    wet = [model.body(i).weight - model.body(i).buoyancy for i in range(1, 5)]
    np.testing.assert_allclose(np.array(wet) * 9.81 / G, [1.27, 1.59, 1.08, 2.17], atol=0.006)


def test_vehicle_numbers_of_von_benzon(params):
    v = params.vehicle
    np.testing.assert_array_equal(np.diag(v.M_A), [6.36, 7.12, 18.68, 0.189, 0.135, 0.222])
    np.testing.assert_array_equal(np.diag(v.damping.D_lin), [13.7, 0, 33.0, 0, 0.8, 0])
    np.testing.assert_array_equal(v.damping.D_quad, [141, 217, 190, 1.19, 0.47, 1.5])
    # I_G: the vehicle's diag(0.26, 0.23, 0.37) plus the housing (0.234 kg at ~0.2 m)
    extra = np.diag(np.asarray(v.I_G)) - [0.26, 0.23, 0.37]
    assert np.all(extra > 0)
    assert np.all(extra < 0.01)


def test_dissipation_with_damping(params, rng, make_state):
    """No gravity or current, damping and friction on: the kinetic energy (with the added
    fluid's) never increases and falls; dT/dt = -(damping and friction power) <= 0."""
    p = params.copy()
    p.environment.g = 0.0
    p.environment.current_W = [0.0, 0.0, 0.0]
    model = uvms.ChainModel(p)
    sim = uvms.Simulator(model)
    sim.set_state(make_state(model, rng, speed=0.5))
    T = [sim.kinetic_energy()]
    for _ in range(500):
        sim.step(np.zeros(6), np.zeros(4))
        T.append(sim.kinetic_energy())
    T = np.array(T)
    assert np.all(np.diff(T) <= 1e-12 * T[0])
    assert T[-1] < 0.5 * T[0]


# --- the task -------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def scenario():
    return uvms.load_scenario_file(SCENARIO)


def test_scenario_plant_is_the_named_model_in_a_current(scenario, params, rng, make_state):
    """The scenario reads its arm from the URDF (tests/python/test_urdf.py compares every number
    with the named model's to 1e-12): its plant's dynamics are the named model's in the current,
    M(q) and the inverse dynamics (with the current's relative velocity) to 1e-12 relative."""
    plant = scenario.cs.plant
    expected = params.copy()
    expected.environment.current_W = plant.environment.current_W
    assert np.linalg.norm(plant.environment.current_W) > 0.1
    assert plant.name == "bluerov2_alpha5"
    assert not np.any(scenario.cs.nominal.environment.current_W)  # the controller does not know it
    ours, ref = uvms.ChainModel(plant), uvms.ChainModel(expected)
    for k in range(10):
        x = make_state(ref, rng)
        a = rng.normal(size=ref.nv)
        M, M_ref = uvms.mass_matrix(ours, x), uvms.mass_matrix(ref, x)
        assert np.linalg.norm(M - M_ref) <= 1e-12 * np.linalg.norm(M_ref), k
        h = uvms.inverse_dynamics(ours, x, a[:6], a[6:])
        h_ref = uvms.inverse_dynamics(ref, x, a[:6], a[6:])
        assert np.linalg.norm(h - h_ref) <= 1e-12 * np.linalg.norm(h_ref), k


@pytest.fixture(scope="module")
def runs(scenario):
    return {
        name: run_case(configure(name, base=scenario.cs), name)
        for name in ("paper", "adaptation_off")
    }


def test_task_converges_with_adaptation(runs):
    """Bounds from a run of the scenario as shipped (RMS 9.4 mm during the motion, max 14.3 mm,
    final 1e-6 m, orientation final < 1e-6), with margin."""
    m = error_metrics(runs["paper"])
    assert m["ee_position_error_rms_m"] < 0.015
    assert m["ee_position_error_max_m"] < 0.025
    assert m["ee_position_error_final_m"] < 1e-4
    assert m["ee_orientation_error_final"] < 1e-4
    assert m["vehicle_force_peak_N"] < 30.0  # within a BlueROV2 Heavy's thrust (measured 16.4 N)
    assert m["joint_torque_peak_Nm"] < 2.0  # measured 0.99 N m


def test_adaptation_beats_thirty_percent_wrong_estimates(runs):
    """Same controller, 9 parameters per body, estimates 30 % off (and 0 for the current):
    adaptation off keeps a steady error (measured 18.5 mm), adaptation removes it."""
    on, off = error_metrics(runs["paper"]), error_metrics(runs["adaptation_off"])
    assert off["ee_position_error_final_m"] > 0.01
    assert on["ee_position_error_final_m"] < 0.01 * off["ee_position_error_final_m"]
    assert on["ee_position_error_rms_m"] < 0.7 * off["ee_position_error_rms_m"]
    cfg = runs["paper"].case.controller
    assert len(cfg.bodies) == 5
    assert all(b.adapt for b in cfg.bodies)
    assert runs["paper"].log["theta_hat"].shape[1] == 45  # 9 per body, nothing new per body


def test_uvms_run_writes_the_figures(tmp_path):
    from uvms.cli import main

    assert (
        main(
            [
                "run",
                str(SCENARIO),
                "--duration",
                "0.5",
                "--out",
                str(tmp_path),
                "--figures",
                "--quiet",
            ]
        )
        == 0
    )
    for k in range(1, 9):
        assert (tmp_path / f"fig{k}.png").stat().st_size > 1000
    assert (tmp_path / "log.npz").exists()


def test_uvms_paper_runs_the_study_on_the_scenario(tmp_path):
    from uvms.cli import main

    assert (
        main(
            [
                "paper",
                "--scenario",
                str(SCENARIO),
                "--duration",
                "1",
                "--no-figures",
                "--out",
                str(tmp_path),
                "--quiet",
            ]
        )
        == 0
    )
    table = (tmp_path / "comparison.md").read_text()
    assert "adaptive (the scenario's gains)" in table
    assert "adaptation_off" in table
    assert "literal" not in table  # that run concerns only the paper's Eq. (20)
