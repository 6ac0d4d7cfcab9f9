"""Campaign files: a base scenario, the varied parameters, the metrics to keep, a success rule.

A campaign file is YAML, read with the conventions of the scenario files (unknown keys, missing
keys and bad values are errors naming the file, the key path and the value, before any case
runs)::

    uvms_campaign: 1
    name: paper_robustness
    base: ../scenarios/faults/sensor_noise.yaml   # a scenario file, relative to this file
    overrides: {run.duration: 60}                 # fixed changes of every case (optional)
    seed: 2026                                    # seed of the random draws
    draws: 200                                    # number of random draws
    parameters:                                   # name: how it varies
      adaptation: {path: "controller.bodies.*.adapt", grid: [true, false]}
      buoyancy_error: {path: faults.buoyancy_error, dist: uniform, low: -0.03, high: 0.03}
      estimate_factor: {path: "controller.bodies.*.theta_hat0", op: scale,
                        dist: uniform, low: 0.5, high: 1.5}
      current_speed: {dist: uniform, low: 0, high: 0.6}           # used by `derived`
      current_direction_deg: {dist: uniform, low: 0, high: 360}
    derived:                                      # scenario keys computed from parameters
      plant.environment.current_W: {horizontal_polar: [current_speed, current_direction_deg]}
    metrics: [ee_position_error_final_m, ...]     # the metrics to keep (default: all)
    success: {ee_position_error_final_m: {max: 0.01}}   # every criterion must hold
    stop: {ci_width: 0.05, confidence: 0.95, min_cases: 50}   # optional stop rule
    log_every: 10                                 # metrics from every 10th control period
    batch_size: auto                              # cases per Dask task

A parameter varies in exactly one way: ``grid: [values]`` (every value; grids are crossed),
``values: [values]`` (an explicit list; all ``values`` parameters are zipped, so they must have
the same length), or ``dist: NAME`` with its arguments (one random value per draw; see
:data:`DISTRIBUTIONS`). The cases are draws × grid × list, draw-major. ``path`` is a dotted path
into the scenario (``faults.buoyancy_error``, ``controller.bodies.0.adapt``; ``*`` means every
element of a list; a base written over another scenario file, ``base: FILE``, is first
flattened by the C++ loader, so every key of the whole scenario has a path); ``op`` is ``set``
(default), ``scale`` (multiply the base value, elementwise) or ``add``. Random values are drawn
from ``numpy.random.default_rng([seed, draw, key(name)])``, so a parameter's values do not
change when another parameter is added.

Every case has a ``case_id``: the first 16 hex digits of the SHA-256 of the canonical JSON of the
base scenario (after the overrides), the case's parameter values and its seed, so the same case
has the same id on every machine and in every run, and ``uvms campaign replay`` re-creates it.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
import os
import re
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

FORMAT = 1

#: The metrics every case computes (see :mod:`uvms.campaign.runner`), in table order.
METRICS: tuple[str, ...] = (
    "ee_position_error_max_m",
    "ee_position_error_rms_m",
    "ee_position_error_final_m",
    "ee_orientation_error_max",
    "ee_orientation_error_rms",
    "ee_orientation_error_final",
    "vehicle_force_peak_N",
    "vehicle_moment_peak_Nm",
    "joint_torque_peak_Nm",
    "saturation_time_s",
    "theta_hat_max_abs",
    "theta_hat_bounded",
)

#: Columns of every result row besides the parameters and the metrics.
BOOKKEEPING: tuple[str, ...] = (
    "case_id",
    "index",
    "draw",
    "seed",
    "status",
    "message",
    "diverged_time_s",
    "sim_time_s",
    "wall_time_s",
    "worker",
)

#: Default success rule: the end effector within 1 cm of its reference at the end of the run.
DEFAULT_SUCCESS: dict[str, dict[str, float]] = {"ee_position_error_final_m": {"max": 0.01}}

#: Distributions of random parameters and their arguments (all required).
DISTRIBUTIONS: dict[str, tuple[str, ...]] = {
    "uniform": ("low", "high"),  # [low, high)
    "loguniform": ("low", "high"),  # exp(uniform(log low, log high)), 0 < low < high
    "normal": ("mean", "std"),  # std >= 0
    "integers": ("low", "high"),  # integers in [low, high)
    "choice": ("values",),  # one of the values, equally likely
}

#: Scenario values computed from parameters: name -> number of parameters it takes.
DERIVATIONS: dict[str, int] = {
    # [s cos(psi), s sin(psi), z]: a horizontal vector from a speed and a direction in degrees
    # (NED: 0 = north, 90 = east); z is the base value's third entry.
    "horizontal_polar": 2,
}

_TOP_KEYS = {
    "required": ("uvms_campaign", "base", "parameters"),
    "optional": (
        "name",
        "overrides",
        "seed",
        "draws",
        "derived",
        "metrics",
        "success",
        "stop",
        "log_every",
        "batch_size",
    ),
}
_OPS = ("set", "scale", "add")


class _Loader(yaml.SafeLoader):
    """YAML 1.1 reads ``1e-04`` (no dot) as a string; the scenario files (YAML 1.2 numbers,
    yaml-cpp) read it as a number. This loader does too, so a base value can be scaled."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


def load_yaml(text: str, source: str) -> Any:
    """Parse YAML text; ValueError naming the source on a syntax error."""
    try:
        return yaml.load(text, Loader=_Loader)
    except yaml.YAMLError as e:
        raise ValueError(f"{source}: not valid YAML: {e}") from None


def dump_yaml(data: Any) -> str:
    """YAML text of plain data (floats in their shortest round-trip form)."""
    dumper = getattr(yaml, "CSafeDumper", yaml.SafeDumper)
    return str(yaml.dump(data, Dumper=dumper, sort_keys=False, default_flow_style=None))


def canonical_json(data: Any) -> str:
    """The canonical JSON of plain data: sorted keys, no spaces, floats by repr."""
    return json.dumps(data, sort_keys=True, separators=(",", ":"), allow_nan=True)


class CampaignError(ValueError):
    """A bad campaign file: the message names the file, the key path and the value."""


@dataclass(frozen=True)
class Parameter:
    """One varied parameter of a campaign."""

    name: str
    kind: str  # "grid", "values" or "dist"
    path: tuple[str | int, ...] | None  # None: only used by `derived`
    op: str = "set"
    values: tuple[Any, ...] = ()  # grid / values / choice
    dist: str = ""
    args: tuple[tuple[str, float], ...] = ()

    def draw(self, rng: np.random.Generator) -> Any:
        """One random value (kind ``dist``)."""
        a = dict(self.args)
        if self.dist == "uniform":
            return float(rng.uniform(a["low"], a["high"]))
        if self.dist == "loguniform":
            return float(math.exp(rng.uniform(math.log(a["low"]), math.log(a["high"]))))
        if self.dist == "normal":
            return float(rng.normal(a["mean"], a["std"]))
        if self.dist == "integers":
            return int(rng.integers(int(a["low"]), int(a["high"])))
        if self.dist == "choice":
            return self.values[int(rng.integers(0, len(self.values)))]
        raise AssertionError(self.dist)  # unreachable: checked when the file is read


@dataclass(frozen=True)
class Derived:
    """A scenario value computed from parameters (see :data:`DERIVATIONS`)."""

    path: tuple[str | int, ...]
    function: str
    inputs: tuple[str, ...]


@dataclass(frozen=True)
class Case:
    """One case of a campaign: its id, position, draw, seed and parameter values."""

    case_id: str
    index: int
    draw: int
    seed: int
    values: dict[str, Any]


@dataclass(frozen=True)
class Applier:
    """What a worker needs to build any case's scenario: the base (after the overrides), the
    parameters' paths and operations and the derived values. Plain data (pickled to workers)."""

    base: dict[str, Any]
    parameters: tuple[Parameter, ...]
    derived: tuple[Derived, ...]

    def scenario(self, values: Mapping[str, Any]) -> dict[str, Any]:
        """The scenario data of a case: a copy of the base with the parameters set."""
        sc = copy.deepcopy(self.base)
        for p in self.parameters:
            if p.path is not None:
                _apply(sc, p.path, p.op, values[p.name], p.name)
        for d in self.derived:
            _derive(sc, d, values)
        return sc


@dataclass
class CampaignSpec:
    """A campaign file, read and checked. ``cases()`` lists its cases (lazily)."""

    source: str
    name: str
    base_path: Path
    applier: Applier
    seed: int
    draws: int
    metrics: tuple[str, ...]
    success: dict[str, dict[str, float]]
    stop: dict[str, float] | None
    log_every: int
    batch_size: int | None  # None: auto
    text: str = ""  # the campaign file's text (copied next to the results)
    base_digest: str = field(default="", init=False)

    def __post_init__(self) -> None:
        self.base_digest = hashlib.sha256(
            canonical_json(self.applier.base).encode("utf-8")
        ).hexdigest()

    @property
    def parameters(self) -> tuple[Parameter, ...]:
        return self.applier.parameters

    @property
    def parameter_names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.applier.parameters)

    @property
    def duration(self) -> float:
        return float(self.applier.base["run"]["duration"])

    def n_cases(self) -> int:
        grid = [len(p.values) for p in self.parameters if p.kind == "grid"]
        listed = [len(p.values) for p in self.parameters if p.kind == "values"]
        n_draws = self.draws if any(p.kind == "dist" for p in self.parameters) else 1
        return n_draws * math.prod(grid) * (listed[0] if listed else 1)

    def draw_seed(self, draw: int) -> int:
        """The seed of a draw: 63 bits from (campaign seed, draw)."""
        state = np.random.SeedSequence([self.seed, draw]).generate_state(2, np.uint32)
        return int((int(state[0]) << 31) ^ int(state[1]))

    def cases(self) -> Iterator[Case]:
        """The cases, draw-major, then the grid (first parameter slowest), then the list."""
        grid = [p for p in self.parameters if p.kind == "grid"]
        listed = [p for p in self.parameters if p.kind == "values"]
        random = [p for p in self.parameters if p.kind == "dist"]
        n_draws = self.draws if random else 1
        n_list = len(listed[0].values) if listed else 1
        index = 0
        for draw in range(n_draws):
            seed = self.draw_seed(draw)
            drawn = {
                p.name: p.draw(np.random.default_rng([self.seed, draw, _name_key(p.name)]))
                for p in random
            }
            for combo in itertools.product(*(p.values for p in grid)):
                for k in range(n_list):
                    values: dict[str, Any] = {}
                    for p in self.parameters:  # in file order
                        if p.kind == "grid":
                            values[p.name] = combo[grid.index(p)]
                        elif p.kind == "values":
                            values[p.name] = p.values[k]
                        else:
                            values[p.name] = drawn[p.name]
                    yield Case(self.case_id(values, seed), index, draw, seed, values)
                    index += 1

    def case_id(self, values: Mapping[str, Any], seed: int) -> str:
        """The stable id of a case (see the module's docstring)."""
        text = canonical_json({"base": self.base_digest, "parameters": dict(values), "seed": seed})
        return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]

    def find(self, case_id: str) -> Case:
        """The case with this id (ValueError naming the campaign otherwise)."""
        for c in self.cases():
            if c.case_id == case_id:
                return c
        raise ValueError(
            f"{self.source}: no case with case_id {case_id!r} (the campaign has "
            f"{self.n_cases()} cases; ids are listed in the results' case_id column)"
        )


def _name_key(name: str) -> int:
    return int.from_bytes(hashlib.sha256(name.encode("utf-8")).digest()[:4], "little")


# --- paths into the scenario ------------------------------------------------------------------


def parse_path(text: Any, where: str, fail: Any) -> tuple[str | int, ...]:
    """'a.b.0.c' or 'a.*.b' -> ('a', 'b', 0, 'c'); '*' stays a string."""
    if not isinstance(text, str) or not text.strip():
        fail(where, "must be a dotted path such as faults.buoyancy_error", repr(text))
    parts: list[str | int] = []
    for piece in text.split("."):
        if piece == "":
            fail(where, "has an empty component", repr(text))
        parts.append(int(piece) if piece.isdigit() else piece)
    return tuple(parts)


def path_text(path: Sequence[str | int]) -> str:
    return ".".join(str(p) for p in path)


def _targets(
    node: Any, path: Sequence[str | int], create: bool, done: tuple[str | int, ...] = ()
) -> list[tuple[Any, str | int]]:
    """(container, key) pairs the path designates; KeyError/IndexError/TypeError with a message
    naming the component otherwise. With ``create``, a missing final mapping key is allowed and
    missing intermediate mappings are made."""
    head, rest = path[0], path[1:]
    here = path_text((*done, head))
    if head == "*":
        if not isinstance(node, list):
            raise TypeError(f"'*' at {here}: {path_text(done) or 'the top'} is not a list")
        keys: list[str | int] = list(range(len(node)))
    elif isinstance(head, int):
        if not isinstance(node, list):
            raise TypeError(f"index {head} at {here}: {path_text(done) or 'the top'} is not a list")
        if head >= len(node):
            raise IndexError(f"index {head} at {here}: out of range (the list has {len(node)})")
        keys = [head]
    else:
        if not isinstance(node, dict):
            raise TypeError(f"key {head!r} at {here}: {path_text(done) or 'the top'} is a value")
        if head not in node:
            if not create:
                known = ", ".join(map(str, node))
                raise KeyError(f"no key {head!r} at {path_text(done) or 'the top'} (has {known})")
            if rest:
                node[head] = {}
        keys = [head]
    if not rest:
        return [(node, k) for k in keys]
    out: list[tuple[Any, str | int]] = []
    for k in keys:
        out.extend(_targets(node[k], rest, create, (*done, k)))
    return out


def _combine(base: Any, op: str, value: Any, name: str) -> Any:
    if op == "set":
        return copy.deepcopy(value)
    if isinstance(base, list):
        return [_combine(b, op, value, name) for b in base]
    if isinstance(base, bool) or not isinstance(base, int | float):
        raise TypeError(
            f"parameter {name}: '{op}' needs a number or a list of numbers (got {base!r})"
        )
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise TypeError(f"parameter {name}: '{op}' needs a numeric value (got {value!r})")
    return base * value if op == "scale" else base + value


def _apply(sc: Any, path: tuple[str | int, ...], op: str, value: Any, name: str) -> None:
    for container, key in _targets(sc, path, create=(op == "set")):
        base = container[key] if (not isinstance(container, dict) or key in container) else None
        container[key] = _combine(base, op, value, name)


def _derive(sc: Any, d: Derived, values: Mapping[str, Any]) -> None:
    if d.function == "horizontal_polar":
        speed = float(values[d.inputs[0]])
        psi = math.radians(float(values[d.inputs[1]]))
        for container, key in _targets(sc, d.path, create=False):
            z = container[key][2] if isinstance(container[key], list) else 0.0
            container[key] = [speed * math.cos(psi), speed * math.sin(psi), z]
    else:  # unreachable: checked when the file is read
        raise AssertionError(d.function)


# --- reading a campaign file ------------------------------------------------------------------


def load_campaign(path: str | os.PathLike[str]) -> CampaignSpec:
    """Read and check a campaign file (ValueError naming the file, key path and value)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as e:
        raise CampaignError(f"{path}: cannot read the campaign file ({e.strerror})") from None
    return parse_campaign(text, str(path), p.parent)


def parse_campaign(
    text: str, source: str = "<string>", root: str | os.PathLike[str] = "."
) -> CampaignSpec:
    """Read and check a campaign from YAML text; ``root`` resolves a relative ``base``."""
    from .. import _core

    def fail(where: str, what: str, got: Any) -> None:
        raise CampaignError(f"{source}: {where}: {what} (got {got})")

    doc = load_yaml(text, source)
    if not isinstance(doc, dict):
        fail("(top level)", "must be a mapping", type(doc).__name__)
    _check_keys(doc, "", _TOP_KEYS["required"], _TOP_KEYS["optional"], fail)
    if doc["uvms_campaign"] != FORMAT or isinstance(doc["uvms_campaign"], bool):
        fail("uvms_campaign", f"must be {FORMAT} (the format version)", repr(doc["uvms_campaign"]))

    # the base scenario, loaded by the C++ loader (its own messages), then as data
    base_file = doc["base"]
    if not isinstance(base_file, str):
        fail("base", "must be the path of a scenario file", repr(base_file))
    base_path = Path(base_file)
    if not base_path.is_absolute():
        base_path = Path(root) / base_path
    if not base_path.is_file():
        fail("base", "no such scenario file", repr(str(base_path)))
    base_text = base_path.read_text(encoding="utf-8")
    try:
        _core.load_scenario_string(base_text, str(base_path))
    except ValueError as e:
        raise CampaignError(f"{source}: base: {e}") from None
    base = load_yaml(base_text, str(base_path))
    if isinstance(base, dict) and "base" in base:
        # a scenario written over another (`base: FILE`): flattened by the C++ loader and writer
        # (the merge rules are the loader's), so that the parameters' paths see every key
        flat = _core.scenario_to_yaml(_core.load_scenario_file(str(base_path)))
        base = load_yaml(flat, str(base_path))
    probe_source = f"{source} (base {base_path.name})"

    def probe(sc: Any, where: str) -> None:
        """Load scenario data through the C++ loader; an unknown key is the campaign's error."""
        try:
            _core.load_scenario_string(dump_yaml(sc), probe_source)
        except ValueError as e:
            if "unknown key" in str(e):
                raise CampaignError(f"{source}: {where}: not a scenario key: {e}") from None

    # overrides: fixed changes of every case
    overrides = doc.get("overrides") or {}
    if not isinstance(overrides, dict):
        fail("overrides", "must be a mapping of scenario paths to values", repr(overrides))
    for key, value in overrides.items():
        where = f"overrides.{key}"
        path = parse_path(key, where, fail)
        try:
            _apply(base, path, "set", value, where)
        except (KeyError, IndexError, TypeError) as e:
            fail(where, f"not a scenario path: {_msg(e)}", repr(key))
        probe(base, where)

    seed = doc.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        fail("seed", "must be an integer >= 0", repr(seed))
    draws = doc.get("draws", 1)
    if isinstance(draws, bool) or not isinstance(draws, int) or draws < 1:
        fail("draws", "must be an integer >= 1", repr(draws))

    # the parameters
    params_doc = doc["parameters"]
    if not isinstance(params_doc, dict) or not params_doc:
        fail("parameters", "must be a non-empty mapping of names to parameters", repr(params_doc))
    reserved = set(METRICS) | set(BOOKKEEPING)
    params: list[Parameter] = []
    for name, pd in params_doc.items():
        where = f"parameters.{name}"
        if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name):
            fail(where, "a name must be an identifier (letters, digits, _)", repr(name))
        if name in reserved:
            fail(where, "the name is a result column's (choose another)", repr(name))
        params.append(_parameter(name, pd, where, fail))

    # derived values
    derived: list[Derived] = []
    derived_doc = doc.get("derived") or {}
    if not isinstance(derived_doc, dict):
        fail("derived", "must be a mapping of scenario paths to derivations", repr(derived_doc))
    names = {p.name: p for p in params}
    used: set[str] = set()
    for key, dd in derived_doc.items():
        where = f"derived.{key}"
        path = parse_path(key, where, fail)
        if not isinstance(dd, dict) or len(dd) != 1:
            fail(
                where,
                f"must be one derivation {{NAME: [parameters]}} (known: {', '.join(DERIVATIONS)})",
                repr(dd),
            )
        ((fn, inputs),) = dd.items()
        if fn not in DERIVATIONS:
            fail(f"{where}.{fn}", f"unknown derivation (known: {', '.join(DERIVATIONS)})", repr(fn))
        if (
            not isinstance(inputs, list)
            or len(inputs) != DERIVATIONS[fn]
            or not all(isinstance(i, str) for i in inputs)
        ):
            fail(f"{where}.{fn}", f"must list {DERIVATIONS[fn]} parameter names", repr(inputs))
        for i in inputs:
            if i not in names:
                fail(f"{where}.{fn}", f"unknown parameter (known: {', '.join(names)})", repr(i))
        used.update(inputs)
        derived.append(Derived(path, fn, tuple(inputs)))
    for p in params:
        if p.path is None and p.name not in used:
            fail(f"parameters.{p.name}", "needs a path (or use it in derived)", "no path")
    listed = [p for p in params if p.kind == "values"]
    if listed and len({len(p.values) for p in listed}) != 1:
        lengths = ", ".join(f"{p.name}: {len(p.values)}" for p in listed)
        fail("parameters", "the 'values' lists are zipped and must have the same length", lengths)

    applier = Applier(base, tuple(params), tuple(derived))
    # every path checked on the base before any work: structure in Python, keys by the C++ loader
    sample: dict[str, Any] = {}
    for p in params:
        sample[p.name] = p.values[0] if p.values else p.draw(np.random.default_rng(0))
    for p in params:
        if p.path is None:
            continue
        where = f"parameters.{p.name}.path"
        try:
            sc = copy.deepcopy(base)
            _apply(sc, p.path, p.op, sample[p.name], p.name)
        except (KeyError, IndexError, TypeError) as e:
            fail(where, f"not a scenario path: {_msg(e)}", repr(path_text(p.path)))
        probe(sc, where)
    for d in derived:
        where = f"derived.{path_text(d.path)}"
        try:
            sc = copy.deepcopy(base)
            _derive(sc, d, sample)
        except (KeyError, IndexError, TypeError) as e:
            fail(where, f"not a scenario path: {_msg(e)}", repr(path_text(d.path)))
        probe(sc, where)

    metrics = doc.get("metrics", list(METRICS))
    if not isinstance(metrics, list) or not metrics:
        fail("metrics", "must be a non-empty list of metric names", repr(metrics))
    for i, m in enumerate(metrics):
        if m not in METRICS:
            fail(f"metrics[{i}]", f"unknown metric (known: {', '.join(METRICS)})", repr(m))
    success = doc.get("success", DEFAULT_SUCCESS)
    if not isinstance(success, dict):
        fail("success", "must be a mapping {metric: {max: x} or {min: x}}", repr(success))
    for m, rule in success.items():
        if m not in METRICS:
            fail(f"success.{m}", f"unknown metric (known: {', '.join(METRICS)})", repr(m))
        if not isinstance(rule, dict) or not rule:
            fail(f"success.{m}", "must be {max: x} and/or {min: x}", repr(rule))
        for k, v in rule.items():
            if k not in ("min", "max"):
                fail(f"success.{m}.{k}", "unknown key (known: min, max)", repr(k))
            _number(v, f"success.{m}.{k}", fail)
        if m not in metrics:
            metrics.append(m)
    stop = doc.get("stop")
    if stop is not None:
        if not isinstance(stop, dict):
            fail("stop", "must be a mapping {ci_width, confidence, min_cases}", repr(stop))
        _check_keys(stop, "stop", ("ci_width",), ("confidence", "min_cases"), fail)
        stop = {
            "ci_width": _number(stop["ci_width"], "stop.ci_width", fail, 0.0, 1.0),
            "confidence": _number(stop.get("confidence", 0.95), "stop.confidence", fail, 0.0, 1.0),
            "min_cases": _integer(stop.get("min_cases", 20), "stop.min_cases", fail, 1),
        }
    log_every = _integer(doc.get("log_every", 10), "log_every", fail, 1)
    batch = doc.get("batch_size", "auto")
    batch_size = None if batch == "auto" else _integer(batch, "batch_size", fail, 1)
    name = doc.get("name", Path(source).stem)
    if not isinstance(name, str) or not name:
        fail("name", "must be a non-empty string", repr(name))
    return CampaignSpec(
        source,
        name,
        base_path,
        applier,
        seed,
        draws,
        tuple(metrics),
        success,
        stop,
        log_every,
        batch_size,
        text,
    )


def _msg(e: BaseException) -> str:
    return str(e.args[0]) if e.args else type(e).__name__


def _check_keys(
    d: dict[Any, Any], where: str, required: Sequence[str], optional: Sequence[str], fail: Any
) -> None:
    known = ", ".join((*required, *optional))
    for k in d:
        if k not in required and k not in optional:
            fail(f"{where}.{k}" if where else str(k), f"unknown key (known: {known})", repr(k))
    for k in required:
        if k not in d:
            fail(f"{where}.{k}" if where else k, "missing key", "nothing")


def _number(v: Any, where: str, fail: Any, lo: float = -math.inf, hi: float = math.inf) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        fail(where, "must be a finite number", repr(v))
    if not lo <= v <= hi:
        fail(where, f"must be in [{lo:g}, {hi:g}]", repr(v))
    return float(v)


def _integer(v: Any, where: str, fail: Any, lo: int) -> int:
    if isinstance(v, bool) or not isinstance(v, int) or v < lo:
        fail(where, f"must be an integer >= {lo}", repr(v))
    return int(v)


def _parameter(name: str, pd: Any, where: str, fail: Any) -> Parameter:
    if not isinstance(pd, dict):
        fail(where, "must be a mapping {path, grid | values | dist, ...}", repr(pd))
    kinds = [k for k in ("grid", "values", "dist") if k in pd]
    if len(kinds) != 1:
        fail(where, "needs exactly one of grid, values, dist", ", ".join(kinds) or "none")
    kind = kinds[0]
    common = ("path", "op")
    if kind == "dist":
        dist = pd["dist"]
        if dist not in DISTRIBUTIONS:
            fail(
                f"{where}.dist",
                f"unknown distribution (known: {', '.join(DISTRIBUTIONS)})",
                repr(dist),
            )
        _check_keys(pd, where, ("dist", *DISTRIBUTIONS[dist]), common, fail)
    else:
        _check_keys(pd, where, (kind,), common, fail)
    path = parse_path(pd["path"], f"{where}.path", fail) if "path" in pd else None
    op = pd.get("op", "set")
    if op not in _OPS:
        fail(f"{where}.op", f"unknown operation (known: {', '.join(_OPS)})", repr(op))
    if kind in ("grid", "values"):
        vals = pd[kind]
        if not isinstance(vals, list) or not vals:
            fail(f"{where}.{kind}", "must be a non-empty list of values", repr(vals))
        return Parameter(name, kind, path, op, tuple(vals))
    dist = pd["dist"]
    if dist == "choice":
        vals = pd["values"]
        if not isinstance(vals, list) or not vals:
            fail(f"{where}.values", "must be a non-empty list of values", repr(vals))
        return Parameter(name, "dist", path, op, tuple(vals), dist)
    args = {k: _number(pd[k], f"{where}.{k}", fail) for k in DISTRIBUTIONS[dist]}
    if dist in ("uniform", "loguniform", "integers") and not args["low"] < args["high"]:
        fail(f"{where}.high", "must be > low", f"low {args['low']:g}, high {args['high']:g}")
    if dist == "loguniform" and args["low"] <= 0:
        fail(f"{where}.low", "must be > 0 (loguniform)", repr(pd["low"]))
    if dist == "normal" and args["std"] < 0:
        fail(f"{where}.std", "must be >= 0", repr(pd["std"]))
    if dist == "integers":
        for k in ("low", "high"):
            if not float(args[k]).is_integer():
                fail(f"{where}.{k}", "must be an integer (integers)", repr(pd[k]))
    return Parameter(name, "dist", path, op, (), dist, tuple(args.items()))
