"""A campaign's report (success rates with Wilson intervals, percentiles of the metrics, the
worst cases, figures) and the replay of one case.

``write_report(OUT)`` writes ``OUT/report/summary.md``, ``summary.json`` and the figures
``errors.png`` (distributions of the end-effector errors), ``vs_parameters.png`` (the success
metric against each numeric parameter, failures marked) and ``worst.png`` (the worst cases by
``case_id``). Rows are grouped by each parameter with few values (a grid, an explicit list or a
choice of at most :data:`MAX_GROUPS` values), e.g. adaptation on and off.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .results import read_frame, read_meta
from .spec import CampaignSpec, load_campaign
from .stats import wilson_interval

MAX_GROUPS = 10
PERCENTILES = (5, 25, 50, 75, 95)
N_WORST = 10


@dataclass
class Summary:
    """``rates``: one row per group (all cases, then each value of each grouping parameter):
    n, ok, diverged, error, successes, success_rate, ci_low, ci_high. ``percentiles``: per
    group and metric, p5 ... p95 and max over the finite values. ``worst``: the worst cases."""

    rates: Any
    percentiles: Any
    worst: Any
    confidence: float
    success: dict[str, dict[str, float]]
    group_by: list[str]


def _group_params(meta: dict[str, Any], df: Any) -> list[str]:
    names = []
    for p in meta["parameters"]:
        few = df[p["name"]].nunique(dropna=False) <= MAX_GROUPS
        if (p["kind"] in ("grid", "values") or p["dist"] == "choice") and few:
            names.append(p["name"])
    return names


def _groups(df: Any, by: list[str]) -> list[tuple[str, Any]]:
    out = [("all", df)]
    for name in by:
        for value, sub in df.groupby(name, sort=True):
            out.append((f"{name} = {value}", sub))
    return out


def _worst_key(meta: dict[str, Any]) -> tuple[str, bool]:
    """The metric that orders the worst cases (the success rule's first) and its direction."""
    for metric, rule in meta["success"].items():
        return metric, "max" in rule
    return "ee_position_error_final_m", True


def summarize(out: str | os.PathLike[str], confidence: float = 0.95) -> Summary:
    """Success rates (with the Wilson interval), percentiles and the worst cases of a campaign's
    results (pandas DataFrames)."""
    import pandas as pd

    meta = read_meta(out)
    df = read_frame(out)
    by = _group_params(meta, df)
    rates = []
    pcts = []
    metrics = [m for m in meta["metrics"] if m != "theta_hat_bounded"]
    for label, sub in _groups(df, by):
        n = len(sub)
        k = int(sub["success"].sum())
        lo, hi = wilson_interval(k, n, confidence)
        rates.append(
            {
                "group": label,
                "n": n,
                "ok": int((sub["status"] == "ok").sum()),
                "diverged": int((sub["status"] == "diverged").sum()),
                "error": int((sub["status"] == "error").sum()),
                "successes": k,
                "success_rate": k / n if n else math.nan,
                "ci_low": lo,
                "ci_high": hi,
            }
        )
        for m in metrics:
            v = sub[m].to_numpy(dtype=float)
            v = v[np.isfinite(v)]
            row: dict[str, Any] = {"group": label, "metric": m, "n": int(v.size)}
            for q in PERCENTILES:
                row[f"p{q}"] = float(np.percentile(v, q)) if v.size else math.nan
            row["max"] = float(v.max()) if v.size else math.nan
            pcts.append(row)
    key, larger_is_worse = _worst_key(meta)
    order = df.assign(
        _bad=(df["status"] != "ok").astype(int),
        _key=df[key].astype(float).fillna(math.inf if larger_is_worse else -math.inf),
    ).sort_values(["_bad", "_key"], ascending=[False, not larger_is_worse], kind="stable")
    cols = ["case_id", *(p["name"] for p in meta["parameters"]), "status", key, "success"]
    worst = order[cols].head(N_WORST).reset_index(drop=True)
    return Summary(pd.DataFrame(rates), pd.DataFrame(pcts), worst, confidence, meta["success"], by)


def _fmt(v: Any) -> str:
    if isinstance(v, bool | np.bool_):
        return "yes" if v else "no"
    if isinstance(v, float | np.floating):
        return "-" if not math.isfinite(v) else f"{v:.4g}"
    return str(v)


def _table(df: Any) -> str:
    head = "| " + " | ".join(map(str, df.columns)) + " |\n"
    sep = "|" + "---|" * len(df.columns) + "\n"
    body = "".join("| " + " | ".join(_fmt(v) for v in row) + " |\n" for row in df.itertuples(False))
    return head + sep + body


def summary_markdown(s: Summary, meta: dict[str, Any]) -> str:
    rule = ", ".join(
        f"{m} {'≤' if k == 'max' else '≥'} {v:g}"
        for m, r in s.success.items()
        for k, v in r.items()
    )
    rates = s.rates.copy()
    rates["success rate [CI]"] = [
        f"{r:.3f} [{lo:.3f}, {hi:.3f}]"
        for r, lo, hi in zip(rates.success_rate, rates.ci_low, rates.ci_high, strict=True)
    ]
    rates = rates[["group", "n", "ok", "diverged", "error", "successes", "success rate [CI]"]]
    text = (
        f"# Campaign {meta['name']}: {meta['n_cases']} cases\n\n"
        f"Success: status ok and {rule}; interval: Wilson, {100 * s.confidence:g} %.\n\n"
        + _table(rates)
        + "\n## Percentiles of the metrics\n\n"
        + _table(s.percentiles)
        + "\n## Worst cases (replay: `uvms campaign replay CAMPAIGN CASE_ID --out DIR`)\n\n"
        + _table(s.worst)
    )
    return text


def _plot_setup() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def write_figures(df: Any, meta: dict[str, Any], s: Summary, out: Path) -> list[Path]:
    """errors.png, vs_parameters.png, worst.png (see the module's docstring)."""
    plt = _plot_setup()
    paths: list[Path] = []
    colour_by = s.group_by[0] if s.group_by else None
    groups = (
        [(f"{colour_by} = {v}", sub) for v, sub in df.groupby(colour_by, sort=True)]
        if colour_by
        else [("all", df)]
    )
    fin = df[df["status"] == "ok"]
    # distributions of the errors
    pairs = [
        ("ee_position_error_max_m", "max |e_p| [m]"),
        ("ee_position_error_final_m", "final |e_p| [m]"),
        ("ee_orientation_error_max", "max |e_o|"),
        ("ee_orientation_error_final", "final |e_o|"),
    ]
    pairs = [p for p in pairs if p[0] in df.columns]
    if pairs:
        fig, axes = plt.subplots(1, len(pairs), figsize=(3.2 * len(pairs), 3.0), dpi=100)
        for ax, (m, label) in zip(np.atleast_1d(axes), pairs, strict=True):
            v_all = fin[m].to_numpy(dtype=float)
            v_all = v_all[np.isfinite(v_all) & (v_all > 0)]
            if v_all.size:
                bins = np.geomspace(v_all.min(), v_all.max() * 1.0001, 25)
                for glabel, sub in groups:
                    v = sub[sub["status"] == "ok"][m].to_numpy(dtype=float)
                    v = v[np.isfinite(v) & (v > 0)]
                    ax.hist(v, bins=bins, alpha=0.6, label=glabel)
                ax.set_xscale("log")
            for metric, rule in s.success.items():
                if metric == m:
                    for v in rule.values():
                        ax.axvline(v, color="k", linestyle="--", linewidth=1)
            ax.set_xlabel(label)
            ax.set_ylabel("cases")
            ax.grid(True, alpha=0.3)
        np.atleast_1d(axes)[0].legend(fontsize=7)
        fig.suptitle(f"{meta['name']}: distributions of the end-effector errors", fontsize=10)
        fig.tight_layout()
        paths.append(out / "errors.png")
        fig.savefig(paths[-1])
        plt.close(fig)
    # the success metric against each numeric parameter
    key, _ = _worst_key(meta)
    numeric = [
        p["name"]
        for p in meta["parameters"]
        if p["name"] not in s.group_by and df[p["name"]].dtype.kind in "fi"
    ]
    if numeric and key in df.columns:
        ncol = min(3, len(numeric))
        nrow = math.ceil(len(numeric) / ncol)
        fig, axes = plt.subplots(nrow, ncol, figsize=(3.6 * ncol, 2.9 * nrow), dpi=100)
        for ax, name in zip(np.atleast_1d(axes).ravel(), numeric, strict=False):
            for glabel, sub in groups:
                good = sub[sub["success"]]
                bad = sub[~sub["success"]]
                (line,) = ax.plot(good[name], good[key], ".", markersize=4, label=glabel)
                ax.plot(bad[name], bad[key], "x", markersize=5, color=line.get_color())
            for rule in (s.success.get(key) or {}).values():
                ax.axhline(rule, color="k", linestyle="--", linewidth=1)
            ax.set_yscale("log")
            ax.set_xlabel(name)
            ax.set_ylabel(key)
            ax.grid(True, alpha=0.3)
        for ax in np.atleast_1d(axes).ravel()[len(numeric) :]:
            ax.set_visible(False)
        np.atleast_1d(axes).ravel()[0].legend(fontsize=7)
        fig.suptitle(f"{meta['name']}: {key} against the parameters (x: failed)", fontsize=10)
        fig.tight_layout()
        paths.append(out / "vs_parameters.png")
        fig.savefig(paths[-1])
        plt.close(fig)
    # the worst cases
    w = s.worst
    if len(w) and key in w.columns:
        fig, ax = plt.subplots(figsize=(7.0, 0.35 * len(w) + 1.2), dpi=100)
        vals = w[key].astype(float).to_numpy()
        shown = np.where(np.isfinite(vals), vals, np.nanmax(np.r_[vals[np.isfinite(vals)], 1.0]))
        labels = [f"{cid} ({st})" for cid, st in zip(w["case_id"], w["status"], strict=True)]
        ax.barh(range(len(w))[::-1], shown, color=["C3" if not s_ else "C0" for s_ in w["success"]])
        ax.set_yticks(range(len(w))[::-1], labels, fontsize=7, family="monospace")
        ax.set_xscale("log")
        ax.set_xlabel(key)
        ax.set_title(f"{meta['name']}: worst cases (red: failed)", fontsize=10)
        ax.grid(True, axis="x", alpha=0.3)
        fig.tight_layout()
        paths.append(out / "worst.png")
        fig.savefig(paths[-1])
        plt.close(fig)
    return paths


def write_report(
    out: str | os.PathLike[str],
    report_dir: str | os.PathLike[str] | None = None,
    confidence: float = 0.95,
) -> dict[str, Any]:
    """Write summary.md, summary.json and the figures; returns the summary as plain data."""
    out = Path(out)
    rdir = Path(report_dir) if report_dir is not None else out / "report"
    rdir.mkdir(parents=True, exist_ok=True)
    meta = read_meta(out)
    s = summarize(out, confidence)
    df = read_frame(out)
    (rdir / "summary.md").write_text(summary_markdown(s, meta))
    data = {
        "name": meta["name"],
        "n_cases_campaign": meta["n_cases"],
        "n_rows": len(df),
        "confidence": confidence,
        "success": s.success,
        "group_by": s.group_by,
        "rates": s.rates.to_dict(orient="records"),
        "percentiles": s.percentiles.to_dict(orient="records"),
        "worst": s.worst.to_dict(orient="records"),
    }
    (rdir / "summary.json").write_text(json.dumps(data, indent=2, default=_json_default) + "\n")
    figures = write_figures(df, meta, s, rdir)
    data["figures"] = [str(p) for p in figures]
    data["summary_md"] = str(rdir / "summary.md")
    return data


def _json_default(o: Any) -> Any:
    if isinstance(o, np.generic):
        return o.item()
    raise TypeError(f"not JSON: {type(o).__name__}")


def replay(
    spec: CampaignSpec | str | os.PathLike[str], case_id: str, out: str | os.PathLike[str]
) -> dict[str, Any]:
    """Re-create one case exactly and write, in ``out``: ``scenario.yaml`` (``uvms run`` reads
    it back to the same case), ``row.json`` (the case's result row, as in the campaign),
    ``log.npz`` (every control period, the log of ``uvms run``) and ``fig1.png`` ...
    ``fig8.png`` (the figures of ``uvms paper``)."""
    from ..case_study import Run, write_figures
    from ..cycle_log import run_closed_loop, run_end, write_log
    from .runner import build_case, payload_of, run_case, scenario_text

    if not isinstance(spec, CampaignSpec):
        spec = load_campaign(spec)
    case = spec.find(case_id)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    text = scenario_text(spec.applier, case)
    header = (
        f"# Case {case.case_id} of campaign {spec.name} ({spec.source}): index {case.index}, "
        f"draw {case.draw}, seed {case.seed}\n# parameters: {json.dumps(case.values)}\n"
    )
    (out / "scenario.yaml").write_text(header + text)
    row = run_case(payload_of(spec), case)
    (out / "row.json").write_text(json.dumps(row, indent=2, default=_json_default) + "\n")
    if row["status"] == "error":
        return row
    cs = build_case(spec.applier, case)
    log, _wall = run_closed_loop(cs, f"{spec.name}/{case.case_id}")
    log.meta["scenario_file"] = str((out / "scenario.yaml").resolve())  # for uvms animate
    write_log(out / "log.npz", log)
    from .. import _core

    loop = _core.ClosedLoop(cs)
    raw = loop.run(round(cs.duration / cs.dt), 10)
    if all(np.isfinite(np.asarray(a)).all() for a in raw.values()):
        write_figures(Run(case.case_id, cs, raw, row["wall_time_s"], run_end(loop)), out)
    return row
