"""Writes through nested attributes of the plain-data classes land in their owner, or raise.

The rule (module docstring of uvms._core): a struct attribute is a live view of its owner, a
list attribute is a live sequence view, an array attribute is a read-only copy. The walk below
finds the classes and their attributes by introspection of uvms._core, follows every nested
path from a root object (a paper case study, paper parameters, a scenario, a default instance
of every class), writes a changed value at each leaf through the whole path and reads it back
from the root."""

from __future__ import annotations

import copy
import enum
import gc
import inspect
import math
import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import uvms
from uvms import _core

ALPHA5_URDF = Path(__file__).resolve().parents[2] / "scenarios/robots/alpha5/alpha5.urdf"

# --- introspection ----------------------------------------------------------------------------

#: Classes that hold a model or a run and hand out snapshots (copies), not plain data: none of
#: their attributes can be assigned (checked below), so no write through them can be lost.
ENGINE = {
    "AdaptiveController",
    "BodyModel",
    "ChainModel",
    "ClosedLoop",
    "InverseKinematics",
    "Simulator",
    "UrdfArm",
    "WaypointTrajectory",
    "Allocator",
    "AllocationReport",
    "LayoutAnalysis",
    "ThrusterBank",
}


def bound_classes() -> dict[str, type]:
    """Every pybind11 class of uvms._core but the enums and the exceptions (no fields)."""
    out = {}
    for name, obj in vars(_core).items():
        if (
            inspect.isclass(obj)
            and obj.__module__ == "uvms._core"
            and "__members__" not in dir(obj)
            and not issubclass(obj, BaseException)
        ):
            out[name] = obj
    return out


def properties(cls: type) -> dict[str, property]:
    """The instance properties of a bound class (static ones, FaultConfig.kNever, left out)."""
    return {k: v for k, v in vars(cls).items() if type(v) is property}


def is_list_view(value: Any) -> bool:
    return type(value).__module__ == "uvms._core" and type(value).__name__.endswith("List")


def is_struct(value: Any) -> bool:
    return type(value).__module__ == "uvms._core" and not is_list_view(value)


def default_instance(cls: type) -> Any | None:
    try:
        return cls()
    except TypeError:
        return None


def with_thrusters() -> Any:
    """The paper's scenario with the BlueROV2 Heavy's thrusters and a stuck thruster."""
    cs = uvms.paper_case_study()
    cs.thrusters.layout = uvms.bluerov2_heavy_thrusters()
    fault = uvms.ThrusterFault()
    fault.health = uvms.ThrusterHealth.stuck(5.0)
    cs.thrusters.faults = [fault]
    cs.thrusters.allocator.thrust_weights = np.ones(8)
    return cs


def roots() -> list[tuple[str, Any]]:
    """Objects to walk from: the realistic nested ones and a default instance of every class."""
    cs = uvms.paper_case_study()
    cs.faults.noise_q = np.full(6, 1e-4)  # non-empty sized arrays
    out = [
        ("paper_case_study()", cs),
        ("paper_parameters()", uvms.paper_parameters()),
        ("load_scenario_string()", uvms.load_scenario_string(uvms.scenario_to_yaml(cs))),
        ("with thrusters", with_thrusters()),
    ]
    out += [("Desired(3)", uvms.Desired(3)), ("State(2)", uvms.State(2))]
    for name, cls in sorted(bound_classes().items()):
        inst = default_instance(cls)
        if inst is not None:
            out.append((f"{name}()", inst))
    return out


# --- paths --------------------------------------------------------------------------------------

Path = tuple[str | int, ...]  # attribute names and list indices


def resolve(root: Any, path: Path) -> Any:
    obj = root
    for step in path:
        obj = obj[step] if isinstance(step, int) else getattr(obj, step)
    return obj


def assign(root: Any, path: Path, value: Any) -> None:
    owner = resolve(root, path[:-1])
    if isinstance(path[-1], int):
        owner[path[-1]] = value
    else:
        setattr(owner, path[-1], value)


def show(path: Path) -> str:
    return "".join(f"[{s}]" if isinstance(s, int) else f".{s}" for s in path)


def changed(value: Any) -> Any:
    """A value of the same kind that differs from value."""
    if isinstance(value, np.ndarray):
        if value.size == 0:
            return np.array([0.25, 0.5])  # a sized-by-n array: any length
        return np.arange(value.size, dtype=float).reshape(value.shape) + 1.5
    if isinstance(value, bool):
        return not value
    if isinstance(value, enum.Enum) or hasattr(type(value), "__members__"):
        members = list(type(value).__members__.values())
        return next(m for m in members if m != value)
    if isinstance(value, int):
        return value + 1
    if isinstance(value, float):
        return 2.0 * value + 1.0 if math.isfinite(value) else 0.75
    if isinstance(value, str):
        return value + "_changed"
    raise AssertionError(f"no changed value for {value!r}")


def same(a: Any, b: Any) -> bool:
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.array_equal(np.asarray(a), np.asarray(b))
    return a == b


def leaves(obj: Any, path: Path = ()) -> Iterator[tuple[Path, Any, bool]]:
    """(path, value, writable) of every leaf below obj: scalars, arrays, list elements."""
    if is_list_view(obj):
        for i in range(len(obj)):
            item = obj[i]
            if isinstance(item, np.ndarray):
                yield (*path, i), item, True
            else:
                yield from leaves(item, (*path, i))
        return
    for name, prop in properties(type(obj)).items():
        value = getattr(obj, name)
        if is_struct(value) or is_list_view(value):
            yield (*path, name), value, prop.fset is not None  # the struct or list itself
            yield from leaves(value, (*path, name))
        else:
            yield (*path, name), value, prop.fset is not None


ROOTS = roots()


@pytest.mark.parametrize(("label", "root"), ROOTS, ids=[r[0] for r in ROOTS])
def test_every_nested_write_lands_in_the_root(label: str, root: Any) -> None:
    n_leaves = 0
    for path, value, writable in list(leaves(root)):
        where = label + show(path)
        if is_struct(value) or is_list_view(value):
            # a nested struct or list: assignable (a copy lands in the owner) or read-only
            if writable:
                assign(root, path, value.copy() if is_list_view(value) else value)
                assert type(resolve(root, path)) is type(value), where
            else:
                with pytest.raises(AttributeError):
                    assign(root, path, value)
            continue
        if isinstance(value, np.ndarray):
            assert not value.flags.writeable, f"{where}: an array attribute must be read-only"
            if value.size:
                with pytest.raises(ValueError, match="read-only"):
                    value.flat[0] = 1.0
        if not writable:
            with pytest.raises(AttributeError):
                assign(root, path, changed(value))
            continue
        new = changed(value)
        assign(root, path, new)
        got = resolve(root, path)
        assert same(got, new), f"{where}: wrote {new!r}, the root has {got!r}"
        n_leaves += 1
    assert n_leaves > 0, label


def test_the_walk_reaches_every_class_and_every_attribute() -> None:
    """No bound class escapes the walk: each is walked from a root or is an engine class."""
    seen: dict[str, set[str]] = {}
    for _, root in ROOTS:
        seen.setdefault(type(root).__name__, set()).update(properties(type(root)))
        for path, value, _ in leaves(root):
            owner = resolve(root, path[:-1])
            if not is_list_view(owner):
                seen.setdefault(type(owner).__name__, set()).add(str(path[-1]))
            if is_list_view(value):
                seen.setdefault(type(value).__name__, set())
    classes = bound_classes()
    missing = set(classes) - set(seen) - ENGINE - {"QuinticLaw"}
    assert not missing, f"classes never walked: {sorted(missing)}"
    for name in seen:
        if name in classes:
            assert seen[name] >= set(properties(classes[name])), name
    # engine objects and results: read-only attributes (a snapshot cannot be written by mistake)
    model = uvms.model("paper")
    cs = uvms.paper_case_study()
    heavy = uvms.bluerov2_heavy_thrusters()
    engine = {
        "ChainModel": model,
        "BodyModel": model.body(0),
        "Simulator": uvms.Simulator(model),
        "ClosedLoop": uvms.ClosedLoop(cs),
        "AdaptiveController": uvms.AdaptiveController(model, cs.controller),
        "InverseKinematics": uvms.InverseKinematics(model, cs.ik),
        "WaypointTrajectory": uvms.case_study_trajectory(cs),
        "UrdfArm": uvms.import_urdf(ALPHA5_URDF, "m3_inline_link", "alpha5_tcp"),
        "QuinticLaw": uvms.quintic(0.5, 1.0),
        "Allocator": uvms.Allocator(heavy),
        "AllocationReport": uvms.Allocator(heavy).allocate([10.0, 0, 0, 0, 0, 0]),
        "LayoutAnalysis": uvms.analyse_layout(heavy),
        "ThrusterBank": uvms.ThrusterBank(heavy),
    }
    assert set(engine) == ENGINE | {"QuinticLaw"}
    for name, obj in engine.items():
        for prop_name, prop in properties(type(obj)).items():
            assert prop.fset is None, f"{name}.{prop_name} is assignable"
            with pytest.raises(AttributeError):
                setattr(obj, prop_name, getattr(obj, prop_name))


# --- the two examples, verbatim ------------------------------------------------------------------


def test_feedforward_through_the_case_study_lands() -> None:
    cs = uvms.paper_case_study()
    cs.controller.feedforward = True
    assert cs.controller.feedforward is True


def test_vehicle_mass_through_the_parameters_lands() -> None:
    p = uvms.paper_parameters()
    p.vehicle.mass = 1.0
    assert p.vehicle.mass == 1.0
    assert uvms.ChainModel(p).body(0).params.mass == 1.0


# --- lists ---------------------------------------------------------------------------------------


def test_list_elements_are_live_and_assignable() -> None:
    p = uvms.paper_parameters()
    p.links[0].mass = 2.0
    p.links[-1].damping.drag_norm = 3.0
    p.joints[2].a = 0.2
    assert (p.links[0].mass, p.links[5].damping.drag_norm, p.joints[2].a) == (2.0, 3.0, 0.2)
    model = uvms.ChainModel(p)
    assert model.body(1).params.mass == 2.0
    assert model.joint(3).a == 0.2
    # element assignment copies into the owner; the assigned object stays independent
    b = uvms.BodyParameters(name="new", mass=7.0)
    p.links[1] = b
    b.mass = 8.0
    assert (p.links[1].name, p.links[1].mass) == ("new", 7.0)
    # sequence protocol
    assert len(p.links) == 6
    assert [link.name for link in p.links] == [p.links[i].name for i in range(6)]
    assert [j.a for j in p.joints[1:3]] == [p.joints[1].a, p.joints[2].a]
    assert p.links[-6].mass == p.links[0].mass
    with pytest.raises(IndexError, match=r"ChainParameters\.links\[6\]: index out of range"):
        p.links[6]
    assert uvms.ChainParameters().joints == []
    cfg = uvms.paper_case_study().controller
    cfg.bodies[3].adapt = False
    cfg.theta_hat0[3] = np.full(9, 0.5)
    assert cfg.bodies[3].adapt is False
    np.testing.assert_array_equal(cfg.theta_hat0[3], np.full(9, 0.5))
    with pytest.raises(ValueError, match="read-only"):
        cfg.theta_hat0[0][0] = 1.0
    with pytest.raises(
        ValueError, match=r"ControllerConfig\.theta_hat0\[0\]: must have shape \(9,\)"
    ):
        cfg.theta_hat0[0] = np.zeros(3)


def test_whole_list_assignment_changes_the_length_and_detaches_old_views() -> None:
    p = uvms.paper_parameters()
    first = p.links[0]
    last = p.links[5]
    damping = p.links[5].damping
    mass = last.mass
    p.links = p.links[:3]
    p.joints = p.joints[:3]
    assert len(p.links) == 3
    assert uvms.ChainModel(p).n_links == 3
    # the old views keep the old elements (their memory is theirs now): safe to read and write
    gc.collect()
    junk = [uvms.BodyParameters(mass=float(k)) for k in range(200)]  # reuse of freed memory
    assert last.mass == mass
    last.mass = 123.0
    damping.drag_norm = 9.0
    assert last.damping.drag_norm == 9.0
    assert first.mass == p.links[0].mass
    assert all(link.mass != 123.0 for link in p.links)
    del junk
    # a whole struct replaced: views of its lists detach too
    cs = uvms.paper_case_study()
    gains = cs.controller.bodies[6]
    cs.controller = uvms.ControllerConfig()
    assert len(cs.controller.bodies) == 0
    np.testing.assert_array_equal(gains.K_v.shape, (6, 6))
    cs.plant = uvms.paper_parameters()  # same shape: fine as well


def test_copy_gives_independent_elements() -> None:
    p = uvms.paper_parameters()
    links = p.links.copy()
    links[0].mass = 5.0
    assert p.links[0].mass != 5.0
    p.links = links
    assert p.links[0].mass == 5.0


# --- arrays --------------------------------------------------------------------------------------


def test_array_attributes_are_read_only_copies() -> None:
    cs = uvms.paper_case_study()
    with pytest.raises(ValueError, match="read-only"):
        cs.faults.current_step_W[0] = 1.0
    x = uvms.State(3)
    with pytest.raises(ValueError, match="read-only"):
        x.q += 1.0
    x.q = x.q + 1.0  # the way: assign the whole array
    np.testing.assert_array_equal(x.q, np.ones(3))
    cs.faults.current_step_W = [0.2, 0.0, 0.0]
    np.testing.assert_array_equal(cs.faults.current_step_W, [0.2, 0.0, 0.0])
    a = cs.plant.vehicle.r_G
    cs.plant.vehicle.r_G = [1.0, 2.0, 3.0]
    assert not np.array_equal(a, [1.0, 2.0, 3.0])  # a copy: it never changes under the user
    with pytest.raises(ValueError, match=r"FaultConfig\.h0_max: must have shape \(6,\)"):
        cs.faults.h0_max = np.ones(5)


# --- lifetime ------------------------------------------------------------------------------------


def test_views_keep_their_owner_alive() -> None:
    expected = uvms.paper_parameters()
    v = uvms.paper_parameters().vehicle
    gc.collect()
    assert v.mass == expected.vehicle.mass
    link = uvms.paper_parameters().links[2]
    links = uvms.paper_parameters().links
    cs = uvms.paper_case_study()
    gains = cs.controller.bodies[1]
    damping = cs.plant.links[4].damping
    ik = cs.ik
    del cs
    gc.collect()
    _ = [uvms.paper_case_study() for _ in range(5)]  # reuse of freed memory
    assert link.mass == expected.links[2].mass
    assert len(links) == 6
    assert links[5].name == expected.links[5].name
    np.testing.assert_array_equal(gains.K_v, uvms.paper_case_study().controller.bodies[1].K_v)
    np.testing.assert_array_equal(damping.D_quad, expected.links[4].damping.D_quad)
    assert ik.K_p == uvms.paper_case_study().ik.K_p


# --- validation still sees what was written through views ---------------------------------------


@pytest.mark.parametrize(
    ("write", "error"),
    [
        (lambda cs: setattr(cs.plant.links[2], "mass", -1.0), r"links\[2\]\.mass"),
        (lambda cs: setattr(cs.plant.vehicle, "volume", -1.0), r"vehicle\.volume"),
        (lambda cs: setattr(cs.plant.joints[1], "friction", -1.0), r"joints\[1\]\.friction"),
        (
            lambda cs: setattr(cs.controller.bodies[0], "K_v", -np.eye(6)),
            r"bodies\[0\]\.K_v",
        ),
        (lambda cs: setattr(cs.controller, "lambda_p0", 0.0), r"lambda_p0"),
        (
            lambda cs: cs.controller.theta_hat0.__setitem__(2, np.full(9, np.nan)),
            r"theta_hat0\[2\]",
        ),
        (lambda cs: setattr(cs.ik, "K_p", -1.0), r"ik\.K_p"),
        (lambda cs: setattr(cs.faults, "delay_periods", -1), r"faults\.delay_periods"),
        (lambda cs: setattr(cs.faults, "buoyancy_error", -2.0), r"faults\.buoyancy_error"),
    ],
)
def test_validation_catches_bad_values_written_through_views(write, error: str) -> None:
    cs = uvms.paper_case_study()
    write(cs)
    with pytest.raises(ValueError, match=error):
        uvms.ClosedLoop(cs)


def test_scenario_case_study_is_a_live_view() -> None:
    sc = uvms.load_scenario_string(uvms.scenario_to_yaml(uvms.paper_case_study()))
    sc.cs.controller.feedforward = True
    sc.cs.plant.links[0].mass = 3.0
    assert sc.cs.controller.feedforward is True
    assert re.search(r"mass: 3\b", uvms.scenario_to_yaml(sc.cs))


def test_copy_gives_an_independent_struct() -> None:
    cs = uvms.paper_case_study()
    for c in (cs.plant.copy(), copy.copy(cs.plant), copy.deepcopy(cs.plant)):
        c.vehicle.mass = 1.0
        c.links[0].mass = 2.0
        assert (cs.plant.vehicle.mass, cs.plant.links[0].mass) != (1.0, 2.0)
    other = cs.copy()
    other.controller.feedforward = True
    assert cs.controller.feedforward is False
    for name, cls in bound_classes().items():
        inst = default_instance(cls)
        if inst is not None and properties(cls):
            assert type(inst.copy()) is cls, name
