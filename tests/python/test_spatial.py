"""Spatial-algebra bindings: known values (worked by hand in the comments), identities, the
scalar-first quaternion ordering, shapes and copy semantics."""

from __future__ import annotations

import numpy as np
import pytest
import uvms

EXACT = 1e-15  # a handful of flops on O(1) numbers
TIGHT = 1e-12  # products of several rotations


def unit(v):
    return np.asarray(v, dtype=float) / np.linalg.norm(v)


def random_quat(rng):
    return unit(rng.normal(size=4))


# --- S(.) ------------------------------------------------------------------------------------


def test_skew_known_value_and_cross_product(rng):
    # S([1, 2, 3]) = [[0, -3, 2], [3, 0, -1], [-2, 1, 0]]
    np.testing.assert_array_equal(uvms.skew([1, 2, 3]), [[0, -3, 2], [3, 0, -1], [-2, 1, 0]])
    for _ in range(20):
        a, b = rng.normal(size=3), rng.normal(size=3)
        np.testing.assert_allclose(uvms.skew(a) @ b, np.cross(a, b), atol=EXACT)
        np.testing.assert_allclose(uvms.unskew(uvms.skew(a)), a, atol=EXACT)


def test_shapes_ints_and_lists():
    S = uvms.skew(np.array([1, 2, 3], dtype=np.int32))  # ints converted
    assert S.shape == (3, 3)
    assert S.dtype == np.float64
    q = uvms.quat_exp((0.0, 0.0, 0.1))  # tuples too
    assert q.shape == (4,)  # 1-D in, 1-D out
    assert uvms.unskew(S.tolist()).shape == (3,)
    # Fortran-ordered and strided inputs are converted as well
    M = np.asfortranarray(np.arange(9.0).reshape(3, 3))
    np.testing.assert_array_equal(uvms.unskew(M), uvms.unskew(np.ascontiguousarray(M)))
    np.testing.assert_array_equal(uvms.skew(np.arange(6.0)[::2]), uvms.skew([0.0, 2.0, 4.0]))


# --- quaternions, scalar first ------------------------------------------------------------------


def test_quaternion_is_scalar_first():
    # 90 deg about z: [cos 45, 0, 0, sin 45]; R maps x to y
    q = uvms.quat_from_axis_angle([0, 0, 2], np.pi / 2)  # the axis is normalised
    s = np.sqrt(0.5)
    np.testing.assert_allclose(q, [s, 0, 0, s], atol=EXACT)
    R = uvms.quat_to_rotation(q)
    np.testing.assert_allclose(R, [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=EXACT)
    np.testing.assert_allclose(uvms.quat_to_rotation([1, 0, 0, 0]), np.eye(3), atol=0)
    np.testing.assert_allclose(uvms.rotation_to_quat(R), q, atol=EXACT)


def test_quaternion_product_known_values(rng):
    i, j, k = [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]
    np.testing.assert_array_equal(uvms.quat_multiply(i, j), k)  # i j = k
    np.testing.assert_array_equal(uvms.quat_multiply(j, i), np.negative(k))  # j i = -k
    np.testing.assert_array_equal(uvms.quat_multiply(i, i), [-1, 0, 0, 0])
    np.testing.assert_array_equal(uvms.quat_conjugate([1, 2, 3, 4]), [1, -2, -3, -4])
    for _ in range(20):
        a, b = random_quat(rng), random_quat(rng)
        # R(a (x) b) = R(a) R(b)
        np.testing.assert_allclose(
            uvms.quat_to_rotation(uvms.quat_multiply(a, b)),
            uvms.quat_to_rotation(a) @ uvms.quat_to_rotation(b),
            atol=TIGHT,
        )


def test_rotation_to_quat_round_trip_with_positive_scalar(rng):
    for _ in range(50):
        q = random_quat(rng)
        back = uvms.rotation_to_quat(uvms.quat_to_rotation(q))
        assert back[0] >= 0.0
        np.testing.assert_allclose(back, np.sign(q[0]) * q, atol=TIGHT)


def test_quat_error_eq11(rng):
    # identical attitudes: identity error, eps = 0
    q = random_quat(rng)
    np.testing.assert_allclose(uvms.quat_error(q, q), [1, 0, 0, 0], atol=TIGHT)
    # q_d = q (x) delta: the error is delta, expressed in the body frame (Eq. (11))
    delta = uvms.quat_from_axis_angle([1, 0, 0], 0.3)
    q_d = uvms.quat_multiply(q, delta)
    np.testing.assert_allclose(uvms.quat_error(q, q_d), delta, atol=TIGHT)
    # -q_d is the same attitude: same error (eta >= 0, the short way round)
    np.testing.assert_allclose(uvms.quat_error(q, -q_d), delta, atol=TIGHT)
    # 30 deg about body z: eps = [0, 0, sin 15 deg]
    e = uvms.quat_error([1, 0, 0, 0], uvms.quat_from_axis_angle([0, 0, 1], np.pi / 6))
    np.testing.assert_allclose(e, [np.cos(np.pi / 12), 0, 0, np.sin(np.pi / 12)], atol=EXACT)


def test_quat_derivative_matches_finite_differences(rng):
    h = 1e-6
    FD_TOL = 1e-9  # central difference: O(h^2 |omega|^3) truncation + 1e-16 / h round-off
    for _ in range(10):
        q, w = random_quat(rng), rng.normal(size=3)
        qp = uvms.quat_multiply(q, uvms.quat_exp(h * w))
        qm = uvms.quat_multiply(q, uvms.quat_exp(-h * w))
        np.testing.assert_allclose(uvms.quat_derivative(q, w), (qp - qm) / (2 * h), atol=FD_TOL)


def test_quat_exp_known_values_and_small_angles():
    np.testing.assert_array_equal(uvms.quat_exp([0, 0, 0]), [1, 0, 0, 0])
    np.testing.assert_allclose(uvms.quat_exp([np.pi, 0, 0]), [0, 1, 0, 0], atol=EXACT)
    tiny = uvms.quat_exp([1e-14, 0, 0])
    np.testing.assert_allclose(tiny, [1, 5e-15, 0, 0], atol=1e-20)
    assert np.linalg.norm(tiny) == pytest.approx(1.0, abs=EXACT)


# --- transport (Eqs. (1)-(2)) and cross products ----------------------------------------------


def test_wrench_transport_pure_translation_moment_is_r_cross_f():
    r, f = np.array([1.0, 2.0, 3.0]), np.array([0.0, 0.0, 10.0])
    U = uvms.wrench_transport(np.eye(3), r)
    h = U @ np.concatenate([f, np.zeros(3)])
    # moment about o_i of a force f applied at o_{i+1} = r x f = [20, -10, 0]
    np.testing.assert_allclose(h, [0, 0, 10, 20, -10, 0], atol=EXACT)


def test_transport_functions_match_the_matrix(rng):
    for _ in range(20):
        X = uvms.Transform(uvms.quat_to_rotation(random_quat(rng)), rng.normal(size=3))
        U = uvms.wrench_transport(X.R, X.r)
        h, nu = rng.normal(size=6), rng.normal(size=6)
        np.testing.assert_allclose(uvms.transport_wrench(X, h), U @ h, atol=TIGHT)
        np.testing.assert_allclose(uvms.transport_twist(X, nu), U.T @ nu, atol=TIGHT)
        np.testing.assert_allclose(uvms.twist_transport_matrix(X), U.T, atol=0)
        M = rng.normal(size=(6, 6))
        M = M @ M.T
        np.testing.assert_allclose(uvms.transport_inertia(X, M), U @ M @ U.T, atol=1e-11)
        # power is frame independent: (U h) . nu_i = h . (U^T nu_i)
        assert uvms.transport_wrench(X, h) @ nu == pytest.approx(
            h @ uvms.transport_twist(X, nu), abs=TIGHT
        )


def test_cross_products(rng):
    for _ in range(20):
        nu, m, f = rng.normal(size=(3, 6))
        # duality: (nu x* f) . m = -f . (nu x m)
        assert uvms.force_cross(nu, f) @ m == pytest.approx(
            -f @ uvms.motion_cross(nu, m), abs=TIGHT
        )
        # the Coriolis term does no work: nu . (nu x* f) = 0
        assert nu @ uvms.force_cross(nu, f) == pytest.approx(0.0, abs=TIGHT)
        # nu x nu = 0
        np.testing.assert_allclose(uvms.motion_cross(nu, nu), 0.0, atol=TIGHT)
    # known value: pure rotation about z acting on a unit x velocity: w x v = [0, 1, 0]
    np.testing.assert_array_equal(
        uvms.motion_cross([0, 0, 0, 0, 0, 1], [1, 0, 0, 0, 0, 0]), [0, 1, 0, 0, 0, 0]
    )


def test_coriolis_matrix_is_skew_and_gives_the_force_cross(rng):
    for _ in range(20):
        A = rng.normal(size=(6, 6))
        M, nu = A @ A.T, rng.normal(size=6)
        C = uvms.coriolis_matrix(M, nu)
        np.testing.assert_allclose(C, -C.T, atol=0)
        np.testing.assert_allclose(C @ nu, uvms.force_cross(nu, M @ nu), atol=1e-11)


def test_shift_inertia_matches_the_rigid_body_mass_matrix(rng):
    for _ in range(10):
        m, r_G = rng.uniform(1, 10), rng.normal(size=3)
        A = rng.normal(size=(3, 3))
        I_G = A @ A.T + np.eye(3)
        at_cog = uvms.rigid_body_mass_matrix(m, np.zeros(3), I_G)
        np.testing.assert_allclose(
            uvms.shift_inertia(at_cog, r_G), uvms.rigid_body_mass_matrix(m, r_G, I_G), atol=1e-12
        )


# --- Transform --------------------------------------------------------------------------------


def test_transform_composition_inverse_and_matrix(rng):
    a = uvms.Transform(uvms.quat_to_rotation(random_quat(rng)), rng.normal(size=3))
    b = uvms.Transform(R=uvms.quat_to_rotation(random_quat(rng)), r=rng.normal(size=3))
    np.testing.assert_allclose((a * b).matrix(), a.matrix() @ b.matrix(), atol=TIGHT)
    np.testing.assert_allclose((a * a.inverse()).matrix(), np.eye(4), atol=TIGHT)
    np.testing.assert_allclose(a.inverse().matrix(), np.linalg.inv(a.matrix()), atol=TIGHT)
    identity = uvms.Transform()
    np.testing.assert_array_equal(identity.matrix(), np.eye(4))
    assert "Transform(R=" in repr(identity)


def test_transform_returns_copies():
    X = uvms.Transform(np.eye(3), [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="read-only"):
        X.r[0] = 100.0  # a read-only copy
    R = X.R.copy()
    R[0, 0] = -1.0
    np.testing.assert_array_equal(X.r, [1.0, 2.0, 3.0])
    np.testing.assert_array_equal(X.R, np.eye(3))
    M = X.matrix()
    M[:] = 0.0
    np.testing.assert_array_equal(X.matrix()[:3, 3], [1.0, 2.0, 3.0])
    X.r = [4, 5, 6]  # write access, ints converted
    np.testing.assert_array_equal(X.r, [4.0, 5.0, 6.0])
