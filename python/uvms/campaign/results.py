"""A campaign's results on disk: ``OUT/campaign.yaml`` (the campaign file, as run),
``OUT/campaign.json`` (what the report needs: parameters, metrics, success rule, case count) and
``OUT/parts/part-NNNNNN.parquet``, one row per case, written atomically (``.tmp``, then renamed).

Columns: ``case_id`` (str), ``index``, ``draw``, ``seed`` (int64), one column per parameter
(bool, int64, float64 or string: a JSON text for values that are lists or mappings),
``status`` (ok / diverged / error), ``message`` (str or null), ``diverged_time_s``,
``sim_time_s``, the metrics (float64; ``theta_hat_bounded`` bool), ``success`` (bool),
``wall_time_s`` (float64) and ``worker`` (host:pid).
"""

from __future__ import annotations

import json
import os
import re
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from .spec import BOOKKEEPING, CampaignSpec, Parameter, canonical_json

PART_RE = re.compile(r"^part-(\d{6,})\.parquet$")


def parts_dir(out: Path) -> Path:
    return out / "parts"


def part_paths(out: Path) -> list[Path]:
    """The complete part files (a ``.tmp`` left by an interrupted write is not one)."""
    d = parts_dir(out)
    if not d.is_dir():
        return []
    return sorted(p for p in d.iterdir() if PART_RE.match(p.name))


def _param_type(p: Parameter) -> pa.DataType:
    if p.kind == "dist" and p.dist in ("uniform", "loguniform", "normal"):
        return pa.float64()
    if p.kind == "dist" and p.dist == "integers":
        return pa.int64()
    vals = p.values
    if all(isinstance(v, bool) for v in vals):
        return pa.bool_()
    if all(isinstance(v, int) and not isinstance(v, bool) for v in vals):
        return pa.int64()
    if all(isinstance(v, int | float) and not isinstance(v, bool) for v in vals):
        return pa.float64()
    if all(isinstance(v, str) for v in vals):
        return pa.string()
    return pa.string()  # lists, mappings, mixtures: their canonical JSON


def _param_value(p: Parameter, t: pa.DataType, v: Any) -> Any:
    if t == pa.string() and not isinstance(v, str):
        return canonical_json(v)
    if t == pa.float64():
        return float(v)
    return v


def schema(spec: CampaignSpec) -> pa.Schema:
    """The Parquet schema of a campaign's rows."""
    fields = [
        pa.field("case_id", pa.string()),
        pa.field("index", pa.int64()),
        pa.field("draw", pa.int64()),
        pa.field("seed", pa.int64()),
    ]
    fields += [pa.field(p.name, _param_type(p)) for p in spec.parameters]
    fields += [
        pa.field("status", pa.string()),
        pa.field("message", pa.string()),
        pa.field("diverged_time_s", pa.float64()),
        pa.field("sim_time_s", pa.float64()),
    ]
    fields += [
        pa.field(m, pa.bool_() if m == "theta_hat_bounded" else pa.float64()) for m in spec.metrics
    ]
    fields += [
        pa.field("success", pa.bool_()),
        pa.field("wall_time_s", pa.float64()),
        pa.field("worker", pa.string()),
    ]
    return pa.schema(fields)


def rows_to_table(spec: CampaignSpec, rows: list[dict[str, Any]]) -> pa.Table:
    sch = schema(spec)
    types = {p.name: sch.field(p.name).type for p in spec.parameters}
    cols: dict[str, list[Any]] = {f.name: [] for f in sch}
    for r in rows:
        for name in cols:
            v = r[name]
            if name in types:
                v = _param_value(next(p for p in spec.parameters if p.name == name), types[name], v)
            cols[name].append(v)
    return pa.Table.from_pydict(cols, schema=sch)


def write_part(spec: CampaignSpec, out: Path, rows: list[dict[str, Any]]) -> Path:
    """Write rows as the next part file, atomically."""
    d = parts_dir(out)
    d.mkdir(parents=True, exist_ok=True)
    existing = [int(m.group(1)) for p in part_paths(out) if (m := PART_RE.match(p.name))]
    seq = max(existing, default=-1) + 1
    path = d / f"part-{seq:06d}.parquet"
    tmp = d / f"part-{seq:06d}.parquet.{os.getpid()}.tmp"
    pq.write_table(rows_to_table(spec, rows), tmp)
    os.replace(tmp, path)
    return path


def meta_of(spec: CampaignSpec) -> dict[str, Any]:
    return {
        "format": "uvms-campaign-results",
        "version": 1,
        "name": spec.name,
        "source": spec.source,
        "base": str(spec.base_path),
        "base_digest": spec.base_digest,
        "seed": spec.seed,
        "draws": spec.draws,
        "n_cases": spec.n_cases(),
        "parameters": [
            {
                "name": p.name,
                "kind": p.kind,
                "path": ".".join(map(str, p.path)) if p.path else None,
                "op": p.op,
                "dist": p.dist or None,
            }
            for p in spec.parameters
        ],
        "metrics": list(spec.metrics),
        "success": spec.success,
        "stop": spec.stop,
        "log_every": spec.log_every,
        "duration_s": spec.duration,
        "columns": [f.name for f in schema(spec)],
        "bookkeeping": list(BOOKKEEPING),
    }


def write_meta(spec: CampaignSpec, out: Path) -> None:
    """Write campaign.yaml and campaign.json; refuse a directory holding another campaign."""
    out.mkdir(parents=True, exist_ok=True)
    meta = meta_of(spec)
    mpath = out / "campaign.json"
    if mpath.exists():
        old = json.loads(mpath.read_text())
        same = all(old.get(k) == meta[k] for k in ("base_digest", "parameters", "metrics", "seed"))
        if not same:
            raise ValueError(
                f"{out}: holds the results of another campaign ({old.get('name')!r}: different "
                f"base scenario, parameters, metrics or seed); use another --out"
            )
    (out / "campaign.yaml").write_text(spec.text)
    mpath.write_text(json.dumps(meta, indent=2) + "\n")


def read_meta(out: str | os.PathLike[str]) -> dict[str, Any]:
    path = Path(out) / "campaign.json"
    if not path.exists():
        raise ValueError(f"{out}: not a campaign results directory (no campaign.json)")
    meta: dict[str, Any] = json.loads(path.read_text())
    return meta


def existing_rows(out: Path) -> dict[str, list[Any]]:
    """case_id and success of the rows already written (for resuming and the stop rule)."""
    ids: list[Any] = []
    ok: list[Any] = []
    for p in part_paths(out):
        t = pq.read_table(p, columns=["case_id", "success"])
        ids += t.column("case_id").to_pylist()
        ok += t.column("success").to_pylist()
    return {"case_id": ids, "success": ok}


def read_table(out: str | os.PathLike[str]) -> pa.Table:
    """All the rows of a campaign's results, sorted by case index (a pyarrow Table)."""
    out = Path(out)
    read_meta(out)
    paths = part_paths(out)
    if not paths:
        raise ValueError(f"{out}: no results yet (no part files in {parts_dir(out)})")
    table = pa.concat_tables([pq.read_table(p) for p in paths])
    return table.sort_by("index")


def read_frame(out: str | os.PathLike[str]) -> Any:
    """All the rows as a pandas DataFrame, sorted by case index."""
    return read_table(out).to_pandas().reset_index(drop=True)
