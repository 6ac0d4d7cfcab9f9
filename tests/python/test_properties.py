"""Property-based tests of the whole Python API: random shapes, dtypes (int, float32,
complex, object, bool), NaN, inf, huge and tiny values and wrong types for every public function,
constructor and method of ``uvms._core`` and the Python functions of ``uvms``.

The property: a call either works, and then returns finite values when every input was finite and
sane (a unit quaternion where one is expected, a rotation matrix, sizes that fit the model, ...),
or raises ValueError or TypeError with a non-empty message (IndexError for an index out of range,
OSError for a path that cannot be read). Sane inputs must work. The interpreter never crashes:
the calls that once read out of bounds also run in a subprocess (test_no_crash_*).

Every public callable must have a case here: test_every_public_callable_is_covered fails when a
new function, class or method appears without one. Profiles: ``ci`` (CI=true: fixed seed, fewer
examples), ``dev`` (the default) and ``thorough`` (HYPOTHESIS_PROFILE=thorough).
"""

from __future__ import annotations

import atexit
import inspect
import math
import os
import shutil
import subprocess
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import uvms
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from uvms import _core

settings.register_profile(
    "ci",
    max_examples=12,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
settings.register_profile(
    "dev",
    max_examples=20,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
settings.register_profile(
    "thorough",
    max_examples=500,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
settings.load_profile(
    os.environ.get("HYPOTHESIS_PROFILE") or ("ci" if os.environ.get("CI") == "true" else "dev")
)

ROOT = Path(__file__).resolve().parents[2]
PAPER_YAML = ROOT / "scenarios" / "paper.yaml"

# --- fixed models (built once; every one is immutable) ------------------------------------------
CHAINS = {n: uvms.nps_auv2_chain_parameters(n) for n in (0, 1, 2, 6)}
MODELS = {n: uvms.ChainModel(p) for n, p in CHAINS.items()}
PAPER_MODEL = uvms.ChainModel(uvms.paper_parameters())
PAPER_TEXT = PAPER_YAML.read_text()

# --- values -------------------------------------------------------------------------------------
FIN = st.floats(-10.0, 10.0, allow_nan=False, allow_infinity=False)
SPECIAL = st.sampled_from(
    [math.nan, math.inf, -math.inf, 1e308, -1e308, 5e-324, -5e-324, 1e-300, 0.0, -0.0]
)
NOT_A_NUMBER = st.sampled_from([None, "x", "1.0", b"1", [], {}, object(), 1 + 2j, [1.0, 2.0]])
BAD_FLOAT = st.one_of(SPECIAL, NOT_A_NUMBER, st.integers(2**64, 2**80))
BAD_INT = st.sampled_from(
    [-1, -(2**31), 2**31 - 1, 2**31, 2**63, 2**70, 1.5, math.nan, "3", None, [1], 1 + 1j]
)
BAD_OBJ = st.sampled_from([None, 0, 1.5, "x", b"y", [], {}, np.zeros(3), object()])
# never a relative path that could be written: the tests must not litter the working directory
BAD_PATH = st.sampled_from([None, 0, 1.5, [], {}, object(), "", "/nonexistent-uvms-dir/x"])
BAD_STR = st.one_of(st.sampled_from([None, 1, 2.5, b"bytes", [], {}, object()]), st.text())
DTYPES = [np.int64, np.int32, np.float32, np.float64, np.complex128, np.bool_, object]


def vec(n: int) -> st.SearchStrategy[np.ndarray]:
    return hnp.arrays(np.float64, (n,), elements=FIN)


@st.composite
def unit_quat(draw: st.DrawFn) -> np.ndarray:
    q = draw(vec(4))
    if np.linalg.norm(q) < 1e-3:
        q = np.array([1.0, 0.0, 0.0, 0.0])
    return q / np.linalg.norm(q)


@st.composite
def rotation(draw: st.DrawFn) -> np.ndarray:
    return np.asarray(uvms.quat_to_rotation(draw(unit_quat())))


@st.composite
def spd(draw: st.DrawFn, k: int) -> np.ndarray:
    A = draw(hnp.arrays(np.float64, (k, k), elements=FIN))
    return A @ A.T + np.eye(k)


@st.composite
def sym(draw: st.DrawFn, k: int) -> np.ndarray:
    A = draw(hnp.arrays(np.float64, (k, k), elements=FIN))
    return A + A.T


@st.composite
def bad_array(draw: st.DrawFn, shape: tuple[int, ...]) -> Any:
    """Anything but a finite float array of `shape`: other shapes, dtypes, specials, non-arrays."""
    kind = draw(st.integers(0, 5))
    if kind == 0:  # another shape (maybe empty, maybe 0-d, maybe 3-d)
        other = draw(hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=7))
        if other == shape:
            other = (*shape, 1)
        return draw(hnp.arrays(np.float64, other, elements=FIN))
    if kind == 1:  # the right shape with specials somewhere
        a = draw(hnp.arrays(np.float64, shape, elements=FIN)).copy()
        if a.size == 0:
            return draw(hnp.arrays(np.float64, (*shape, 2), elements=SPECIAL))
        flat = a.reshape(-1)
        for k in draw(st.lists(st.integers(0, flat.size - 1), min_size=1, max_size=3)):
            flat[k] = draw(SPECIAL)
        return a
    if kind == 2:  # the right shape in another dtype
        dt = draw(st.sampled_from(DTYPES))
        if dt is object:
            return np.array(draw(st.lists(st.sampled_from(["a", None, 1.0]), min_size=1)), object)
        return draw(hnp.arrays(dt, shape))
    if kind == 3:  # huge or tiny, finite
        return np.full(shape, draw(st.sampled_from([1e308, -1e308, 1e200, 5e-324, 1e-310])))
    if kind == 4:  # nested lists of the wrong depth or ragged
        return draw(st.sampled_from([[[1.0, 2.0], [3.0]], [[[]]], [1.0, [2.0]], [None, 1.0]]))
    return draw(NOT_A_NUMBER)


@dataclass
class Arg:
    """One argument: a strategy of sane values and one of bad values."""

    sane: st.SearchStrategy[Any]
    bad: st.SearchStrategy[Any]


def V(n: int) -> Arg:
    return Arg(vec(n), bad_array((n,)))


def M(r: int, c: int, sane: st.SearchStrategy[Any] | None = None) -> Arg:
    return Arg(
        sane if sane is not None else hnp.arrays(np.float64, (r, c), elements=FIN),
        bad_array((r, c)),
    )


Q = Arg(unit_quat(), st.one_of(bad_array((4,)), st.just(np.zeros(4))))
R = Arg(rotation(), bad_array((3, 3)))
F = Arg(FIN, BAD_FLOAT)
POS = Arg(st.floats(1e-3, 10.0), st.one_of(BAD_FLOAT, st.sampled_from([0.0, -1.0])))
DT = Arg(st.floats(1e-4, 1e-2), st.one_of(BAD_FLOAT, st.sampled_from([0.0, -1e-3, 2.0])))


def I(lo: int, hi: int) -> Arg:  # noqa: E743
    return Arg(st.integers(lo, hi), BAD_INT)


def S(values: list[str]) -> Arg:
    return Arg(st.sampled_from(values), BAD_STR)


def obj(sane: st.SearchStrategy[Any]) -> Arg:
    return Arg(sane, BAD_OBJ)


# --- sane objects -------------------------------------------------------------------------------
@st.composite
def state(draw: st.DrawFn, n: int) -> Any:
    return uvms.State(
        n,
        p0_W=draw(vec(3)),
        Q0=draw(unit_quat()),
        nu0=draw(vec(6)) * 0.1,
        q=draw(vec(n)),
        qdot=draw(vec(n)) * 0.1,
    )


@st.composite
def bad_state(draw: st.DrawFn, n: int) -> Any:
    """A State that does not fit a model of n joints: a wrong size, NaN or a zero quaternion."""
    x = draw(state(n))
    kind = draw(st.integers(0, 4))
    if kind == 0:
        return uvms.State(n + draw(st.integers(1, 3)))
    if kind == 1:
        x.Q0 = np.zeros(4)
    elif kind == 2:
        x.nu0 = np.full(6, draw(SPECIAL))
    elif kind == 3 and n > 0:
        q = np.array(x.q)
        q[0] = math.nan
        x.q = q
    else:
        x.p0_W = np.array([math.inf, 0.0, 0.0])
    return x


def STATE(n: int) -> Arg:
    return Arg(state(n), st.one_of(bad_state(n), BAD_OBJ))


@st.composite
def transform(draw: st.DrawFn) -> Any:
    return uvms.Transform(draw(rotation()), draw(vec(3)))


@st.composite
def bad_transform(draw: st.DrawFn) -> Any:
    return uvms.Transform(r=np.array([draw(SPECIAL), 0.0, 0.0]))


X = Arg(transform(), st.one_of(bad_transform(), BAD_OBJ))


@st.composite
def desired(draw: st.DrawFn, n: int) -> Any:
    d = uvms.Desired(n)
    d.p0_W = draw(vec(3))
    d.Q0 = draw(unit_quat())
    d.q = draw(vec(n))
    d.qdot = draw(vec(n)) * 0.1
    return d


@st.composite
def bad_desired(draw: st.DrawFn, n: int) -> Any:
    d = draw(desired(n))
    kind = draw(st.integers(0, 2))
    if kind == 0:
        return uvms.Desired(n + 1)
    if kind == 1:
        d.Q0 = np.zeros(4)
    else:
        d.nu0 = np.full(6, math.nan)
    return d


def DESIRED(n: int) -> Arg:
    return Arg(desired(n), st.one_of(bad_desired(n), BAD_OBJ))


@st.composite
def reference(draw: st.DrawFn) -> Any:
    r = uvms.PoseReference()
    r.p = draw(vec(3))
    r.v = draw(vec(3)) * 0.1
    r.Q = draw(unit_quat())
    return r


@st.composite
def bad_reference(draw: st.DrawFn) -> Any:
    r = draw(reference())
    field = draw(st.sampled_from(["p", "v", "a", "Q", "omega", "omega_dot"]))
    setattr(r, field, np.zeros(4) if field == "Q" else np.full(3, draw(SPECIAL)))
    if field != "Q" and np.all(np.isfinite(getattr(r, field))):
        r.Q = np.zeros(4)
    return r


REF = Arg(reference(), st.one_of(bad_reference(), BAD_OBJ))


@st.composite
def joint(draw: st.DrawFn) -> Any:
    return uvms.JointParameters(
        type=draw(st.sampled_from(["revolute", "prismatic"])),
        a=draw(FIN),
        alpha=draw(FIN),
        d=draw(FIN),
        theta=draw(FIN),
    )


@st.composite
def bad_joint(draw: st.DrawFn) -> Any:
    return uvms.JointParameters(a=draw(SPECIAL), alpha=math.nan)


@st.composite
def damping(draw: st.DrawFn) -> Any:
    return uvms.Damping(
        D_lin=draw(spd(6)), D_quad=np.abs(draw(vec(6))), drag_norm=1.0, r_D=draw(vec(3))
    )


@st.composite
def body_params(draw: st.DrawFn) -> Any:
    return uvms.BodyParameters(
        mass=draw(st.floats(0.1, 100.0)),
        r_G=draw(vec(3)) * 0.1,
        I_G=draw(spd(3)),
        volume=draw(st.floats(1e-3, 0.1)),
        r_B=draw(vec(3)) * 0.1,
    )


@st.composite
def bad_body_params(draw: st.DrawFn) -> Any:
    b = draw(body_params())
    kind = draw(st.integers(0, 3))
    if kind == 0:
        b.mass = draw(st.sampled_from([0.0, -1.0, math.nan, math.inf]))
    elif kind == 1:
        b.I_G = -np.eye(3)
    elif kind == 2:
        b.M_A = np.full((6, 6), math.nan)
    else:
        b.volume = -1.0
    return b


@st.composite
def chain_params(draw: st.DrawFn) -> Any:
    return CHAINS[draw(st.sampled_from(sorted(CHAINS)))]


@st.composite
def bad_chain_params(draw: st.DrawFn) -> Any:
    p = uvms.nps_auv2_chain_parameters(2)
    kind = draw(st.integers(0, 3))
    if kind == 0:
        p.vehicle = draw(bad_body_params())
    elif kind == 1:
        p.links = [*p.links, draw(body_params())]  # one link more than joints
    elif kind == 2:
        p.environment = uvms.Environment(rho=draw(st.sampled_from([-1.0, math.nan])))
    else:
        p.mount = uvms.Transform(R=np.full((3, 3), draw(SPECIAL)))
    return p


@st.composite
def case_study(draw: st.DrawFn) -> Any:
    cs = uvms.paper_case_study()
    cs.duration = draw(st.floats(0.001, 0.05))
    return cs


@st.composite
def bad_case_study(draw: st.DrawFn) -> Any:
    cs = uvms.paper_case_study()
    kind = draw(st.integers(0, 6))
    if kind == 0:
        cs.initial = uvms.State(draw(st.sampled_from([0, 2, 7])))  # wrong size: read OOB before
    elif kind == 1:
        x = cs.initial
        x.Q0 = np.zeros(4)
        cs.initial = x
    elif kind == 2:
        cs.dt = draw(st.sampled_from([0.0, -1e-3, math.nan, math.inf]))
    elif kind == 3:
        cs.plant_substeps = draw(st.sampled_from([0, -1]))
    elif kind == 4:
        cs.nominal = uvms.nps_auv2_chain_parameters(2)
    elif kind == 5:
        c = cs.controller
        c.lambda_p0 = math.nan
        cs.controller = c
    else:
        cs.plant = draw(bad_chain_params())
    return cs


CS = Arg(case_study(), st.one_of(bad_case_study(), BAD_OBJ))


def controller() -> st.SearchStrategy[Any]:
    return st.builds(
        lambda: uvms.AdaptiveController(PAPER_MODEL, uvms.paper_controller_config(PAPER_MODEL))
    )


def ik() -> st.SearchStrategy[Any]:
    return st.builds(lambda: uvms.InverseKinematics(PAPER_MODEL, uvms.paper_case_study().ik))


@st.composite
def poses(draw: st.DrawFn) -> list[Any]:
    k = draw(st.integers(1, 4))
    return [uvms.Pose(draw(vec(3)), draw(unit_quat())) for _ in range(k)]


# --- cases --------------------------------------------------------------------------------
@dataclass
class Call:
    fn: Callable[..., Any]
    args: list[Any]
    kwargs: dict[str, Any]
    sane: bool
    errors: tuple[type[BaseException], ...] = (ValueError, TypeError)
    #: what a ValueError's message must contain (the offending field, the value, the file)
    message: tuple[str, ...] = ()
    #: an invariant of the result of a sane call (raises AssertionError)
    post: Callable[[Any], None] | None = None


def call(
    draw: st.DrawFn, fn: Callable[..., Any], *args: Arg, errors: tuple[type, ...] = ()
) -> Call:
    """Draw every argument sane, or (half the time) some of them bad."""
    bad = [False] * len(args)
    if args and draw(st.booleans()):
        bad = draw(st.lists(st.booleans(), min_size=len(args), max_size=len(args)))
    values = [draw(a.bad if b else a.sane) for a, b in zip(args, bad, strict=True)]
    return Call(fn, values, {}, not any(bad), (ValueError, TypeError, *errors))


def n_model(draw: st.DrawFn) -> tuple[int, Any]:
    n = draw(st.sampled_from(sorted(MODELS)))
    return n, MODELS[n]


def dyn(fn: Callable[..., Any], *extra: Callable[[int], Arg]) -> Callable[[st.DrawFn], Call]:
    """A case f(model, state, *extra(n)) on a drawn model."""

    def case(draw: st.DrawFn) -> Call:
        n, m = n_model(draw)
        return call(draw, fn, obj(st.just(m)), STATE(n), *(e(n) for e in extra))

    return case


def on(make: st.SearchStrategy[Any], method: str, *args: Arg, **kw: Any) -> Callable:
    """A case instance.method(*args) on a sane instance drawn from `make`."""

    def case(draw: st.DrawFn) -> Call:
        inst = draw(make)
        return call(draw, getattr(inst, method), *args, **kw)

    return case


def simple(fn: Callable[..., Any], *args: Arg, **kw: Any) -> Callable[[st.DrawFn], Call]:
    return lambda draw: call(draw, fn, *args, **kw)


def model_case(fn: Callable[..., Any], *args: Callable[[int], Arg], **kw: Any) -> Callable:
    def case(draw: st.DrawFn) -> Call:
        n, m = n_model(draw)
        return call(draw, fn, obj(st.just(m)), *(a(n) for a in args), **kw)

    return case


def ctrl_case(method: str, *args: Arg) -> Callable[[st.DrawFn], Call]:
    return on(controller(), method, *args)


def sim_case(
    method: str, *args: Callable[[int], Arg], errors: tuple[type, ...] = ()
) -> Callable[[st.DrawFn], Call]:
    def case(draw: st.DrawFn) -> Call:
        n, m = n_model(draw)
        sim = uvms.Simulator(m, 1e-3)
        return call(draw, getattr(sim, method), *(a(n) for a in args), errors=errors)

    return case


def speed_limits_case(draw: st.DrawFn) -> Call:
    """Simulator.stable_speed_limits(): +inf is a limit (an axis without quadratic damping), so
    the finiteness check sees it as 0; a NaN or -inf still fails it."""
    sim = uvms.Simulator(n_model(draw)[1], draw(DT.sane))

    def limits() -> np.ndarray:
        lim = sim.stable_speed_limits()
        return np.where(np.isposinf(lim), 0.0, lim)

    return Call(limits, [], {}, True)


# finite but absurd inputs (1e308) drive the plant past the integrator's stability limit: the
# step raises DivergenceError (a RuntimeError naming the step and the value), never NaN
DIVERGES = (uvms.DivergenceError,)


def loop_case(method: str, *args: Arg) -> Callable[[st.DrawFn], Call]:
    def case(draw: st.DrawFn) -> Call:
        return call(draw, getattr(uvms.ClosedLoop(uvms.paper_case_study()), method), *args)

    return case


def no_constructor(cls: type) -> Callable[[st.DrawFn], Call]:
    """Classes made only by the library: calling them raises TypeError."""
    return lambda draw: Call(cls, [], {}, False)


def const(a: Arg) -> Callable[[int], Arg]:
    return lambda _n: a


def path_arg(tmp: Path) -> Arg:
    return Arg(
        st.just(str(PAPER_YAML)),
        st.one_of(
            st.sampled_from(["/nonexistent/x.yaml", "/", str(tmp), "", "\0"]),
            BAD_PATH,
        ),
    )


N_STEPS = Arg(st.integers(0, 30), st.sampled_from([-1, -(2**62), 2**62, 2**70, 1.5, "3", None]))
LOG_EVERY = Arg(st.integers(1, 5), st.sampled_from([0, -1, 2**31 - 1, 2**40, "1", None]))
READING = Arg(st.sampled_from(list(uvms.KThetaReading.__members__.values())), BAD_OBJ)
BAD_DIR = Path("/nonexistent-uvms-dir")


def rtlog_write_case(draw: st.DrawFn) -> Call:
    log = uvms.CycleLog({"t": np.zeros(3)}, {}, 0)
    dest = Arg(st.just(str(_TMP / "log.npz")), BAD_PATH)
    return call(draw, uvms.write_log, dest, obj(st.just(log)), errors=(OSError,))


def rtlog_read_case(draw: st.DrawFn) -> Call:
    good = _TMP / "good.npz"
    uvms.write_log(good, uvms.CycleLog({"t": np.arange(3.0)}, {}, 0))
    junk = _TMP / "junk.npz"
    junk.write_bytes(b"UVMSRTLG" + draw(st.binary(max_size=40)))
    bad = st.one_of(st.just(str(junk)), st.just("/etc/hostname"), st.just(str(BAD_DIR)), BAD_PATH)
    return call(draw, uvms.read_log, Arg(st.just(str(good)), bad), errors=(OSError,))


_TMP = Path(os.environ.get("TMPDIR", "/tmp")) / f"uvms_properties_{os.getpid()}"
_TMP.mkdir(parents=True, exist_ok=True)
atexit.register(shutil.rmtree, _TMP, ignore_errors=True)

HEAVY = uvms.bluerov2_heavy_thrusters()
UNIT3 = st.sampled_from([[1.0, 0.0, 0.0], [0.0, 0.7071, 0.7071], [0.0, 0.0, -1.0]])
HEALTH = Arg(
    st.just([uvms.ThrusterHealth()] * 8),
    st.one_of(st.just([uvms.ThrusterHealth.stuck(1e9)] * 8), st.just([]), BAD_OBJ),
)
# --- the URDF importer ------------------------------------------------------------------------
ALPHA5 = ROOT / "scenarios" / "robots" / "alpha5" / "alpha5.urdf"
ALPHA5_HYDRO = ALPHA5.with_name("alpha5_hydrodynamics.yaml")
INDUSTRIAL = ROOT / "tests" / "data" / "industrial7.urdf"
#: URDF file, the links of a serial path in it (root first), its hydrodynamics file (or None)
URDF_PATHS = [
    (
        ALPHA5,
        ["m3_inline_link", "m2_1_1_link", "m2_link", "m2_1_3_link", "m1_link", "alpha5_tcp"],
        ALPHA5_HYDRO,
    ),
    (
        INDUSTRIAL,
        [
            "base_link",
            "flange",
            "link_1",
            "link_2",
            "link_3",
            "elbow_cover",
            "link_4",
            "link_5",
            "link_6",
            "link_7",
            "tool0",
        ],
        None,
    ),
]
URDF_JUNK = ["<", ">", '"', "&", "nan", "-1", "1e999", "</link>", "<link name='x'/>", "<robot>"]
URDF_JUNK += ['<joint name="j" type="fixed"/>', '<inertial><mass value="-1"/></inertial>']


def urdf_masses(path: Path) -> dict[str, float]:
    """The mass of every link of a URDF file, read with ElementTree (independently of uvms)."""
    import xml.etree.ElementTree as ET

    out = {}
    for link in ET.parse(path).getroot().iter("link"):
        m = link.find("inertial/mass")
        out[link.get("name")] = 0.0 if m is None else float(m.get("value"))
    return out


def is_pose(X: Any) -> bool:
    R, r = np.asarray(X.R), np.asarray(X.r)
    finite = bool(np.all(np.isfinite(R)) and np.all(np.isfinite(r)))
    return finite and np.allclose(R.T @ R, np.eye(3), atol=1e-12) and np.linalg.det(R) > 0


def one_bad(draw: st.DrawFn, *args: Arg) -> tuple[list[Any], int | None]:
    """Every argument sane, or (half the time) exactly one of them bad, whose index is returned."""
    k = draw(st.integers(0, len(args) - 1)) if args and draw(st.booleans()) else None
    return [draw(a.bad if i == k else a.sane) for i, a in enumerate(args)], k


def urdf_arm_invariants(path: Path, chain: list[str], hydro: Any, beyond: str) -> Callable:
    """What a sane import must give: one DH joint and one body per moving joint of the path, every
    link of the path in one group, the URDF's mass kept, bodies that validate, rigid base and tool
    transforms, a report naming every joint."""

    def post(arm: Any) -> None:
        n = len(arm.joints)
        assert len(arm.joint_names) == len(arm.links) == n
        assert len(arm.link_groups) == n + 1
        grouped = [name for g in arm.link_groups for name in g]
        assert len(set(grouped + arm.ignored_links)) == len(grouped) + len(arm.ignored_links)
        assert set(chain) <= set(grouped), (chain, arm.link_groups)
        assert set(arm.folded_beyond_tip) <= set(arm.link_groups[-1])
        assert beyond == "fold" or not arm.folded_beyond_tip
        if hydro is None:
            assert sorted(arm.dry_links) == sorted(grouped)
        masses = urdf_masses(path)
        found = arm.base_load.mass + sum(b.mass for b in arm.links)
        assert found == pytest.approx(sum(masses[name] for name in grouped), rel=1e-12, abs=1e-15)
        for k, b in enumerate(arm.links):
            b.validate(f"links[{k}]")
        assert is_pose(arm.base_dh0)
        assert is_pose(arm.tool)
        text = arm.report()
        assert all(name in text for name in arm.joint_names), text

    return post


def import_urdf_case(draw: st.DrawFn) -> Call:
    """import_urdf on a path of a test URDF (base at or above tip, hydrodynamics or none, the
    gripper ignored or folded); bad: one argument at a time (a missing, unreadable or mutated file,
    a link name not in the file, a bad option), whose ValueError names it and its value."""
    path, chain, hydro_file = draw(st.sampled_from(URDF_PATHS))
    i = draw(st.integers(0, len(chain) - 1))
    j = draw(st.integers(i, len(chain) - 1))
    mutated = _TMP / "mutated.urdf"
    text = path.read_text()
    junk = st.one_of(st.sampled_from(URDF_JUNK), st.text(max_size=20))
    mutate = st.builds(lambda k, s: text[:k] + s + text[k:], st.integers(0, len(text)), junk)
    bad_file = st.sampled_from(["/nonexistent-uvms-dir/x.urdf", "/", str(_TMP), "/etc/hostname"])
    # the hydrodynamics file's links are at and below the root, and folding two of its damped
    # links into one body is an error (damping acts at one point per body): the whole arm only
    hydro = st.just(hydro_file) if i == 0 and j >= len(chain) - 2 else st.none()
    args = [
        Arg(st.just(path), st.one_of(bad_file, st.just("mutated"), BAD_PATH, st.just("\0"))),
        Arg(st.just(chain[i]), BAD_STR),
        Arg(st.just(chain[j]), BAD_STR),
        Arg(st.one_of(st.none(), hydro), st.one_of(bad_file, BAD_PATH.filter(bool))),
        S(["ignore", "fold"]),
    ]
    (p, base, tip, h, beyond), k = one_bad(draw, *args)
    if p == "mutated":
        mutated.write_text(draw(mutate))
        p = str(mutated)
    message: tuple[str, ...] = ()
    field = {1: "base_link", 2: "tip_link", 4: "beyond_tip"}
    if k in field:
        value = (p, base, tip, h, beyond)[k]
        message = (field[k],) + ((value,) if isinstance(value, str) and "\0" not in value else ())
    elif k == 0 and isinstance(p, str):
        message = ("path",) if "\0" in p else (p,) if p else ("cannot open",)
    elif k == 3 and isinstance(h, str):
        message = (h,)
    c = Call(
        uvms.import_urdf, [p, base, tip], {"hydrodynamics": h, "beyond_tip": beyond}, k is None
    )
    c.message = message
    c.post = urdf_arm_invariants(path, chain[i : j + 1], h, beyond)
    return c


URDF_ARMS = st.sampled_from(
    [
        (ALPHA5, "m3_inline_link", "alpha5_tcp", ALPHA5_HYDRO, "ignore"),
        (ALPHA5, "m3_inline_link", "m1_link", None, "fold"),
        (INDUSTRIAL, "base_link", "tool0", None, "fold"),
        (INDUSTRIAL, "flange", "link_5", None, "ignore"),
    ]
).map(lambda a: uvms.import_urdf(*a[:3], hydrodynamics=a[3], beyond_tip=a[4]))


@st.composite
def non_rotation(draw: st.DrawFn) -> Any:
    R = draw(st.sampled_from([2.0 * np.eye(3), np.diag([1.0, 1.0, -1.0]), np.ones((3, 3))]))
    return uvms.Transform(R, draw(vec(3)))


FLU = Arg(transform(), st.one_of(bad_transform(), non_rotation(), BAD_OBJ))
RX_PI = np.diag([1.0, -1.0, -1.0])  # FLU -> NED


def flu_mount(arm: Any, X: Any) -> tuple[np.ndarray, np.ndarray]:
    """The engine's mount of `arm` for base_link at X in the vehicle's FLU frame, by hand."""
    R0, r0 = np.asarray(arm.base_dh0.R), np.asarray(arm.base_dh0.r)
    return RX_PI @ X.R @ R0, RX_PI @ (X.R @ r0 + X.r)


def urdf_mount_case(draw: st.DrawFn) -> Call:
    arm = draw(URDF_ARMS)
    (X,), k = one_bad(draw, FLU)

    def post(out: Any) -> None:
        R, r = flu_mount(arm, X)
        assert is_pose(out)
        np.testing.assert_allclose(out.R, R, rtol=0, atol=1e-12)
        np.testing.assert_allclose(out.r, r, rtol=0, atol=1e-12)

    return Call(arm.mount, [X], {}, k is None, message=("base_in_vehicle_flu",), post=post)


def urdf_attach_case(draw: st.DrawFn) -> Call:
    arm = draw(URDF_ARMS)
    params = Arg(chain_params(), st.one_of(bad_chain_params(), BAD_OBJ))
    (p, X, fold), k = one_bad(draw, params, FLU, Arg(st.booleans(), BAD_OBJ))
    n_before = len(p.joints) if k != 0 else 0

    def post(out: Any) -> None:
        assert len(out.joints) == len(out.links) == len(arm.joints)
        assert [j.a for j in out.joints] == [j.a for j in arm.joints]
        assert [b.mass for b in out.links] == [b.mass for b in arm.links]
        R, r = flu_mount(arm, X)
        np.testing.assert_allclose(out.mount.R, R, rtol=0, atol=1e-12)
        np.testing.assert_allclose(out.mount.r, r, rtol=0, atol=1e-12)
        base = arm.base_load.mass if fold else 0.0
        assert out.vehicle.mass == pytest.approx(p.vehicle.mass + base, rel=1e-14)
        assert len(p.joints) == len(p.links) == n_before  # params itself is left as it was
        uvms.ChainModel(out)  # a valid chain

    message = ("base_in_vehicle_flu",) if k == 1 else ()
    return Call(arm.attach, [p, X, fold], {}, k is None, message=message, post=post)


def urdf_report_case(draw: st.DrawFn) -> Call:
    arm = draw(URDF_ARMS)

    def post(text: str) -> None:
        assert arm.source in text
        assert all(name in text for name in arm.joint_names)
        assert all(name in text for name in arm.dry_links)
        assert str(arm) == text

    return Call(arm.report, [], {}, True, post=post)


CASES: dict[str, Callable[[st.DrawFn], Call]] = {
    # spatial
    "skew": simple(uvms.skew, V(3)),
    "unskew": simple(uvms.unskew, M(3, 3)),
    "quat_to_rotation": simple(uvms.quat_to_rotation, Q),
    "rotation_to_quat": simple(uvms.rotation_to_quat, R),
    "quat_multiply": simple(uvms.quat_multiply, Q, Q),
    "quat_conjugate": simple(uvms.quat_conjugate, Q),
    "quat_error": simple(uvms.quat_error, Q, Q),
    "quat_derivative": simple(uvms.quat_derivative, Q, V(3)),
    "quat_exp": simple(uvms.quat_exp, V(3)),
    "quat_from_axis_angle": simple(uvms.quat_from_axis_angle, V(3), F),
    "Transform": simple(uvms.Transform, R, V(3)),
    "Transform.inverse": on(transform(), "inverse"),
    "Transform.matrix": on(transform(), "matrix"),
    "wrench_transport": simple(uvms.wrench_transport, R, V(3)),
    "transport_wrench": simple(uvms.transport_wrench, X, V(6)),
    "transport_twist": simple(uvms.transport_twist, X, V(6)),
    "transport_inertia": simple(uvms.transport_inertia, X, M(6, 6)),
    "motion_cross": simple(uvms.motion_cross, V(6), V(6)),
    "force_cross": simple(uvms.force_cross, V(6), V(6)),
    "coriolis_matrix": simple(uvms.coriolis_matrix, M(6, 6, sym(6)), V(6)),
    "cycle_log_schema": simple(uvms.cycle_log_schema, I(0, 20), I(0, 12)),
    "shift_inertia": simple(uvms.shift_inertia, M(6, 6), V(3)),
    # model
    "Environment": lambda draw: Call(
        uvms.Environment, [], {"rho": draw(st.one_of(FIN, BAD_FLOAT))}, False
    ),
    "Damping": lambda draw: Call(uvms.Damping, [], {"D_quad": draw(bad_array((6,)))}, False),
    "relative_twist": simple(uvms.relative_twist, V(6), R, V(3)),
    "damping_wrench": simple(uvms.damping_wrench, obj(damping()), V(6)),
    "restoring_wrench": simple(uvms.restoring_wrench, R, F, F, V(3), V(3)),
    "rigid_body_mass_matrix": simple(uvms.rigid_body_mass_matrix, POS, V(3), M(3, 3, spd(3))),
    "BodyParameters": lambda draw: Call(
        uvms.BodyParameters,
        [],
        {"mass": draw(st.one_of(FIN, BAD_FLOAT)), "I_G": draw(bad_array((3, 3)))},
        False,
    ),
    "BodyParameters.validate": simple(
        lambda b, prefix: b.validate(prefix), Arg(body_params(), bad_body_params()), S(["b"])
    ),
    "BodyModel": no_constructor(uvms.BodyModel),
    "BodyModel.bias": on(st.just(PAPER_MODEL.body(0)), "bias", V(6), R, V(3)),
    "BodyModel.kinetic_energy": on(st.just(PAPER_MODEL.body(1)), "kinetic_energy", V(6), R, V(3)),
    "BodyModel.restoring_parameters": on(st.just(PAPER_MODEL.body(2)), "restoring_parameters"),
    "JointType": simple(uvms.JointType, I(0, 1)),
    "JointParameters": lambda draw: Call(
        uvms.JointParameters,
        [],
        {"type": draw(st.one_of(st.sampled_from(["revolute", "prismatic", "helical"]), BAD_OBJ))},
        False,
    ),
    "ChainParameters": lambda draw: Call(
        uvms.ChainParameters, [], {"vehicle": draw(st.one_of(body_params(), BAD_OBJ))}, False
    ),
    "dh_transform": simple(uvms.dh_transform, Arg(joint(), st.one_of(bad_joint(), BAD_OBJ)), F),
    "ChainModel": simple(
        uvms.ChainModel, Arg(chain_params(), st.one_of(bad_chain_params(), BAD_OBJ))
    ),
    "ChainModel.body": on(st.just(PAPER_MODEL), "body", I(0, 6), errors=(IndexError,)),
    "ChainModel.joint": on(st.just(PAPER_MODEL), "joint", I(1, 6), errors=(IndexError,)),
    "ChainModel.joint_axis": on(st.just(PAPER_MODEL), "joint_axis", I(1, 6), errors=(IndexError,)),
    "ChainModel.joint_transform": on(
        st.just(PAPER_MODEL), "joint_transform", I(1, 6), F, errors=(IndexError,)
    ),
    "State": lambda draw: call(draw, uvms.State, I(0, 8)),
    "State.copy": on(state(2), "copy"),
    # independent copies of the plain-data classes (their attributes are views of them)
    **{
        f"{name}.copy": on(st.builds(getattr(uvms, name)), "copy")
        for name in (
            "Transform",
            "Environment",
            "Damping",
            "BodyParameters",
            "JointParameters",
            "ChainParameters",
            "BodyGains",
            "ControllerConfig",
            "Desired",
            "Pose",
            "PoseReference",
            "IkConfig",
            "Scenario",
            "FaultConfig",
            "ThrusterLayout",
            "ThrusterHealth",
            "AllocatorConfig",
            "ThrusterFault",
            "ThrusterConfig",
        )
    },
    # live views of the lists inside a plain-data object (made by its attributes only)
    "JointParametersList": no_constructor(_core.JointParametersList),
    "BodyParametersList": no_constructor(_core.BodyParametersList),
    "BodyGainsList": no_constructor(_core.BodyGainsList),
    "ArrayList": no_constructor(_core.ArrayList),
    "JointParametersList.copy": on(st.builds(lambda: uvms.paper_parameters().joints), "copy"),
    "BodyParametersList.copy": on(st.builds(lambda: uvms.paper_parameters().links), "copy"),
    "BodyGainsList.copy": on(st.builds(lambda: uvms.paper_case_study().controller.bodies), "copy"),
    "ArrayList.copy": on(st.builds(lambda: uvms.paper_case_study().controller.theta_hat0), "copy"),
    "validate_state": dyn(uvms.validate_state),
    "smart3s_link_body": simple(
        uvms.smart3s_link_body, I(0, 20), Arg(st.floats(0, 1100), BAD_FLOAT)
    ),
    "nps_auv2_body": simple(uvms.nps_auv2_body, Arg(st.floats(0, 1100), BAD_FLOAT)),
    "nps_auv2_chain_parameters": simple(uvms.nps_auv2_chain_parameters, I(0, 8)),
    "paper_parameters": simple(uvms.paper_parameters),
    "make_dry": simple(uvms.make_dry, obj(chain_params())),
    "parameters_by_name": simple(
        uvms.parameters_by_name, S(["paper", "paper_dry", "paper_chain_3", "paper_chain_2_dry"])
    ),
    # dynamics
    "twist_transport_matrix": simple(uvms.twist_transport_matrix, X),
    "forward_kinematics": dyn(uvms.forward_kinematics),
    "body_twists": dyn(uvms.body_twists),
    "end_effector_twist": dyn(uvms.end_effector_twist),
    "jacobian": dyn(uvms.jacobian),
    "jacobian_world": dyn(uvms.jacobian_world),
    "inverse_dynamics": dyn(uvms.inverse_dynamics, lambda n: V(6), V),
    "mass_matrix": dyn(uvms.mass_matrix),
    "forward_dynamics": dyn(uvms.forward_dynamics, lambda n: V(6), V),
    "kinetic_energy": dyn(uvms.kinetic_energy),
    "body_bias": dyn(uvms.body_bias),
    # control
    "regressor": simple(uvms.regressor, R),
    "regressor_times": simple(uvms.regressor_times, R, V(9)),
    "regressor_transpose_times": simple(uvms.regressor_transpose_times, R, V(6)),
    "BodyGains": simple(uvms.BodyGains),
    "ControllerConfig": simple(uvms.ControllerConfig),
    "ControllerConfig.validate": on(
        st.builds(lambda: uvms.paper_controller_config(PAPER_MODEL)), "validate", I(6, 6)
    ),
    "FaultConfig": simple(uvms.FaultConfig),
    "FaultConfig.any": on(st.builds(uvms.FaultConfig), "any"),
    "FaultConfig.validate": on(st.builds(uvms.FaultConfig), "validate", I(6, 6)),
    "Desired": lambda draw: call(draw, uvms.Desired, I(0, 8)),
    "AdaptiveController": simple(
        uvms.AdaptiveController,
        obj(st.just(PAPER_MODEL)),
        Arg(
            st.builds(lambda: uvms.paper_controller_config(PAPER_MODEL)),
            st.one_of(st.builds(uvms.ControllerConfig), BAD_OBJ),
        ),
    ),
    "AdaptiveController.compute": ctrl_case("compute", STATE(6), DESIRED(6)),
    "AdaptiveController.adapt": ctrl_case("adapt", DT),
    "AdaptiveController.step": ctrl_case("step", STATE(6), DESIRED(6), DT),
    "AdaptiveController.body_rotation": ctrl_case("body_rotation", I(0, 6)),
    "AdaptiveController.set_theta_hat": ctrl_case("set_theta_hat", M(7, 9)),
    "QuinticLaw": no_constructor(uvms.QuinticLaw),
    "quintic": simple(uvms.quintic, F, POS),
    "Pose": simple(uvms.Pose, V(3), Q),
    "PoseReference": simple(uvms.PoseReference),
    "WaypointTrajectory": lambda draw: (
        lambda wps: call(
            draw,
            uvms.WaypointTrajectory,
            obj(st.just(wps)),
            Arg(
                st.lists(st.floats(0.1, 5.0), min_size=len(wps) - 1, max_size=len(wps) - 1),
                st.one_of(st.lists(BAD_FLOAT, min_size=len(wps) - 1, max_size=len(wps)), BAD_OBJ),
            ),
        )
    )(draw(poses())),
    "WaypointTrajectory.evaluate": on(
        st.builds(lambda: uvms.case_study_trajectory(uvms.paper_case_study())),
        "evaluate",
        Arg(st.floats(-5.0, 100.0), BAD_FLOAT),
    ),
    "WaypointTrajectory.line": simple(
        uvms.WaypointTrajectory.line,
        obj(st.builds(lambda p, q: uvms.Pose(p, q), vec(3), unit_quat())),
        V(3),
        I(1, 6),
        POS,
    ),
    "IkMode": simple(uvms.IkMode, I(0, 1)),
    "IkConfig": simple(uvms.IkConfig),
    "InverseKinematics": simple(
        uvms.InverseKinematics, obj(st.just(PAPER_MODEL)), obj(st.builds(uvms.IkConfig))
    ),
    "InverseKinematics.reset": on(ik(), "reset", V(3), Q, V(6)),
    "InverseKinematics.step": on(ik(), "step", REF, DT),
    "InverseKinematics.end_effector_pose": on(ik(), "end_effector_pose"),
    "KThetaReading": simple(uvms.KThetaReading, I(0, 1)),
    "CaseStudy": simple(uvms.CaseStudy),
    "paper_case_study": simple(uvms.paper_case_study, READING),
    "paper_controller_config": model_case(uvms.paper_controller_config, const(F), const(READING)),
    "true_restoring_parameters": model_case(uvms.true_restoring_parameters),
    "case_study_trajectory": simple(uvms.case_study_trajectory, CS),
    "ClosedLoop": simple(uvms.ClosedLoop, CS),
    "ClosedLoop.reset": loop_case("reset", STATE(6)),
    "ClosedLoop.step": loop_case("step"),
    "ClosedLoop.run": loop_case("run", N_STEPS, LOG_EVERY),
    "ClosedLoop.end_effector_error": loop_case("end_effector_error"),
    "ClosedLoop.end_effector_pose": loop_case("end_effector_pose"),
    # sim
    "Integrator": simple(uvms.Integrator, I(0, 1)),
    "integrator_from_string": simple(
        uvms.integrator_from_string, S(["rk4", "semi_implicit_euler"])
    ),
    "Simulator": model_case(uvms.Simulator, const(DT), const(S(["rk4", "semi_implicit_euler"]))),
    "Simulator.step": sim_case("step", const(V(6)), V, errors=DIVERGES),
    "Simulator.run": sim_case("run", const(N_STEPS), const(V(6)), V, errors=DIVERGES),
    "Simulator.run_inputs": lambda draw: (
        lambda k: sim_case("run_inputs", const(M(k, 6)), lambda n: M(k, n), errors=DIVERGES)(draw)
    )(draw(st.integers(0, 20))),
    "Simulator.set_state": sim_case("set_state", STATE),
    "Simulator.set_dt": sim_case("set_dt", const(DT)),
    "Simulator.set_time": sim_case("set_time", const(F)),
    "Simulator.kinetic_energy": sim_case("kinetic_energy"),
    "Simulator.stable_speed_limits": speed_limits_case,
    "Simulator.speed_ratio": sim_case("speed_ratio"),
    # io
    "Scenario": simple(uvms.Scenario),  # CaseStudy's name now (the same class)
    "load_scenario_file": simple(uvms.load_scenario_file, path_arg(_TMP)),
    "load_scenario": simple(uvms.load_scenario, path_arg(_TMP)),
    "load_scenario_string": lambda draw: call(
        draw,
        uvms.load_scenario_string,
        Arg(
            st.just(PAPER_TEXT),
            st.one_of(
                st.text(max_size=200),
                st.builds(
                    lambda k, s: PAPER_TEXT[:k] + s + PAPER_TEXT[k:],
                    st.integers(0, len(PAPER_TEXT)),
                    st.sampled_from([": .nan", "\n- x", "]", ": [", "&a", "*a", "\t", "1e999"]),
                ),
                BAD_OBJ,
            ),
        ),
        Arg(st.just("paper.yaml"), BAD_OBJ),
    ),
    "scenario_to_yaml": simple(uvms.scenario_to_yaml, CS, S(["s"]), S(["realtime", "lockstep"])),
    "dump_scenario": simple(
        uvms.dump_scenario,
        CS,
        Arg(st.just(str(_TMP / "dump.yaml")), BAD_PATH),
    ),
    "same_case_study": simple(uvms.same_case_study, CS, CS),
    # thrusters and allocation
    "Thruster": lambda draw: Call(
        uvms.Thruster,
        ["t", draw(st.one_of(vec(3), bad_array((3,)))), draw(st.one_of(UNIT3, bad_array((3,))))],
        {"max_forward": draw(st.one_of(POS.sane, POS.bad))},
        False,
    ),
    "ThrusterLayout": lambda draw: Call(
        uvms.ThrusterLayout,
        [draw(st.one_of(st.just("x"), BAD_STR))],
        {"thrusters": draw(st.one_of(st.just(HEAVY.thrusters.copy()), BAD_OBJ))},
        False,
    ),
    "ThrusterLayout.validate": on(st.builds(uvms.bluerov2_heavy_thrusters), "validate"),
    "ThrusterList": no_constructor(_core.ThrusterList),
    "Thruster.copy": on(st.builds(lambda: HEAVY.thrusters[0]), "copy"),
    "ThrusterList.copy": on(st.builds(lambda: uvms.bluerov2_heavy_thrusters().thrusters), "copy"),
    "ThrusterState": simple(uvms.ThrusterState, I(0, 3)),
    "ThrusterHealth": simple(uvms.ThrusterHealth, S(["healthy", "failed", "stuck", "degraded"])),
    "ThrusterHealth.failed": simple(uvms.ThrusterHealth.failed),
    "ThrusterHealth.stuck": simple(uvms.ThrusterHealth.stuck, F),
    "ThrusterHealth.degraded": simple(uvms.ThrusterHealth.degraded, F),
    "AllocatorConfig": simple(uvms.AllocatorConfig),
    "AllocatorConfig.validate": on(st.builds(uvms.AllocatorConfig), "validate", I(0, 32)),
    "ThrusterFault": simple(uvms.ThrusterFault),
    "ThrusterFaultList": no_constructor(_core.ThrusterFaultList),
    "ThrusterFaultList.copy": on(st.builds(lambda: uvms.ThrusterConfig().faults), "copy"),
    "ThrusterConfig": simple(uvms.ThrusterConfig),
    "ThrusterConfig.validate": on(st.builds(uvms.ThrusterConfig), "validate"),
    "allocation_matrix": simple(uvms.allocation_matrix, obj(st.just(HEAVY))),
    "bluerov2_heavy_thrusters": simple(uvms.bluerov2_heavy_thrusters),
    "thruster_layout": simple(uvms.thruster_layout, S(["ideal", "bluerov2_heavy"])),
    "analyse_layout": simple(uvms.analyse_layout, obj(st.just(HEAVY)), HEALTH),
    "LayoutAnalysis": no_constructor(uvms.LayoutAnalysis),
    "AllocationReport": no_constructor(uvms.AllocationReport),
    "Allocator": simple(
        uvms.Allocator,
        obj(st.just(HEAVY)),
        Arg(st.builds(uvms.AllocatorConfig), BAD_OBJ),
    ),
    "Allocator.allocate": on(st.builds(lambda: uvms.Allocator(HEAVY)), "allocate", V(6)),
    "Allocator.set_health": on(st.builds(lambda: uvms.Allocator(HEAVY)), "set_health", HEALTH),
    "Allocator.reset": on(st.builds(lambda: uvms.Allocator(HEAVY)), "reset"),
    "ThrusterBank": simple(uvms.ThrusterBank, obj(st.just(HEAVY))),
    "ThrusterBank.step": on(st.builds(lambda: uvms.ThrusterBank(HEAVY)), "step", V(8), DT),
    "ThrusterBank.set_health": on(
        st.builds(lambda: uvms.ThrusterBank(HEAVY)), "set_health", HEALTH
    ),
    "ThrusterBank.reset": on(st.builds(lambda: uvms.ThrusterBank(HEAVY)), "reset"),
    "import_urdf": import_urdf_case,
    "UrdfArm": no_constructor(uvms.UrdfArm),
    "UrdfArm.report": urdf_report_case,
    "UrdfArm.mount": urdf_mount_case,
    "UrdfArm.attach": urdf_attach_case,
    # Python functions of uvms
    "model": simple(uvms.model, S(["paper", "paper_dry", "paper_chain_2"])),
    "CycleLog": lambda draw: Call(
        uvms.CycleLog, [draw(st.one_of(st.just({}), BAD_OBJ))], {}, False
    ),
    "read_log": rtlog_read_case,
    "write_log": rtlog_write_case,
    "run_closed_loop": simple(uvms.run_closed_loop, CS, S(["x"])),
    "run_paper": lambda draw: Call(
        uvms.run_paper,
        [str(_TMP / "paper")],
        {
            "comparisons": False,
            "figures": False,
            "duration": draw(st.sampled_from([-1.0, math.nan, math.inf, "x", None])),
        },
        False,
    ),
}

# Not called here, and why.
EXEMPT = {
    "DivergenceError": "an exception class (tests/python/test_divergence.py)",
    "HAVE_YAML": "a constant",
    "HAVE_URDF": "a constant",
    "__version__": "a constant",
}

# These take a long time with sane arguments: fewer examples.
SLOW = {
    "run_paper",
    "ClosedLoop",
    "run_closed_loop",
    "case_study_trajectory",
    "ClosedLoop.run",
}


# --- the checks ---------------------------------------------------------------------------
def public_callables() -> set[str]:
    """Every public function, class and class method of uvms._core and the functions of uvms."""
    names: set[str] = set()
    for name, o in vars(_core).items():
        if name.startswith("_") or not callable(o):
            continue
        names.add(name)
        if isinstance(o, type) and not issubclass(o, int):
            for attr, v in vars(o).items():
                if attr.startswith("_") or isinstance(v, property):
                    continue
                if callable(v) or isinstance(v, staticmethod):
                    names.add(f"{name}.{attr}")
    for name in uvms.__all__:
        o = getattr(uvms, name)
        mod = getattr(o, "__module__", "")
        if callable(o) and (mod == "uvms" or mod.startswith("uvms.")) and name[0] != "_":
            names.add(name)
    # enum members are values, not callables with arguments
    return {n for n in names if not any(n == f"{e}.{m}" for e, m in _enum_members())}


def _enum_members() -> list[tuple[str, str]]:
    out = []
    for name, o in vars(_core).items():
        members = getattr(o, "__members__", None)
        if isinstance(o, type) and isinstance(members, dict):
            out += [(name, m) for m in members]
            out += [(name, m) for m in ("name", "value")]
    return out


# Results whose every number must be finite (configuration objects hold .inf limits by design).
VALUE_TYPES = {"Pose", "PoseReference", "Desired", "State", "Transform", "QuinticLaw"}


def all_finite(x: Any, depth: int = 0) -> bool:
    """Whether every number reachable from x (arrays, floats, sequences, dicts, uvms objects'
    array and float attributes) is finite."""
    if x is None or isinstance(x, bool | str | bytes | int):
        return True
    if isinstance(x, float):
        return math.isfinite(x)
    if isinstance(x, np.ndarray):
        return x.dtype.kind not in "fc" or bool(np.all(np.isfinite(x)))
    if isinstance(x, list | tuple):
        return all(all_finite(v, depth + 1) for v in x)
    if isinstance(x, dict):
        return all(all_finite(v, depth + 1) for v in x.values())
    if depth < 2 and type(x).__name__ in VALUE_TYPES:
        for attr, v in inspect.getmembers(type(x)):
            if isinstance(v, property) and not attr.startswith("_"):
                try:
                    val = getattr(x, attr)
                except Exception:  # a property may need a state the object lacks
                    continue
                if isinstance(val, np.ndarray | float) and not all_finite(val, depth + 1):
                    return False
    return True


def check(c: Call) -> None:
    err: BaseException | None = None
    try:
        out = c.fn(*c.args, **c.kwargs)
    except c.errors as e:
        err = e
    if err is not None:
        assert str(err).strip(), f"{type(err).__name__} without a message"
        assert not c.sane, f"sane inputs raised {type(err).__name__}: {err}"
        if isinstance(err, ValueError):
            for part in c.message:
                assert part in str(err), f"the message does not name {part!r}: {err}"
    elif c.sane:
        assert all_finite(out), f"finite, sane inputs gave a non-finite result: {out!r}"
        if c.post is not None:
            c.post(out)


def test_every_public_callable_is_covered() -> None:
    missing = sorted(public_callables() - set(CASES) - set(EXEMPT))
    assert not missing, f"public callables without a property case in {__file__}: {missing}"
    stale = sorted(set(CASES) - public_callables())
    assert not stale, f"cases of callables that no longer exist: {stale}"


@pytest.mark.parametrize("name", sorted(CASES))
def test_property(name: str) -> None:
    case = CASES[name]
    cfg = (
        settings(max_examples=max(3, settings.default.max_examples // 4))
        if name in SLOW
        else settings()
    )

    @cfg
    @given(st.data())
    def run(data: st.DataObject) -> None:
        check(data.draw(st.composite(lambda draw: case(draw))()))

    run()


@pytest.mark.parametrize(
    "cls", sorted(n for n, o in vars(_core).items() if isinstance(o, type) and n[0] != "_")
)
@given(data=st.data())
def test_property_setters(cls: str, data: st.DataObject) -> None:
    """Assigning anything to a writable attribute works or raises ValueError/TypeError."""
    t = getattr(_core, cls)
    writable = [a for a, v in vars(t).items() if isinstance(v, property) and v.fset is not None]
    if not writable:
        return
    try:
        inst = t()
    except TypeError:
        return  # no default constructor: its constructor case covers it
    attr = data.draw(st.sampled_from(writable))
    value = data.draw(
        st.one_of(
            bad_array((3,)), bad_array((6, 6)), BAD_FLOAT, BAD_OBJ, st.lists(BAD_OBJ, max_size=2)
        )
    )
    message = "ok"
    try:
        setattr(inst, attr, value)
    except (ValueError, TypeError) as e:
        message = str(e).strip()
    assert message, "an error without a message"


# --- former out-of-bounds reads, in a fresh interpreter ------------------------------------
CRASHERS = {
    "case_study_trajectory_wrong_size": (
        "cs = uvms.paper_case_study(); cs.initial = uvms.State(2); uvms.case_study_trajectory(cs)"
    ),
    "closed_loop_wrong_size": (
        "cs = uvms.paper_case_study(); cs.initial = uvms.State(0); uvms.ClosedLoop(cs)"
    ),
    "desired_negative_size": "uvms.Desired(-1)",
    "state_huge_size": "uvms.State(2**31 - 1)",
    "chain_huge": "uvms.nps_auv2_chain_parameters(10**9)",
    "closed_loop_run_huge": "uvms.ClosedLoop(uvms.paper_case_study()).run(2**62)",
    "simulator_run_huge": "uvms.Simulator(uvms.model('paper')).run(2**62, [0]*6, [0]*6)",
    "line_huge": (
        "uvms.WaypointTrajectory.line(uvms.Pose([0,0,0],[1,0,0,0]), [1,0,0], 2**31 - 1, 1.0)"
    ),
}


@pytest.mark.parametrize("name", sorted(CRASHERS))
def test_no_crash_in_subprocess(name: str) -> None:
    code = (
        "import sys, uvms\n"
        "try:\n"
        f"    {CRASHERS[name]}\n"
        "except ValueError as e:\n"
        "    print(e); sys.exit(10)\n"
    )
    p = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=False
    )
    assert p.returncode == 10, f"exit {p.returncode}: {p.stdout} {p.stderr[-2000:]}"
    assert p.stdout.strip()
