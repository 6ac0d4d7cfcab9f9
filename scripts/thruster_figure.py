"""The README's figures of thrust per thruster: the fault table's thruster rows (the paper's case
study on the 8-thruster test layout of python/uvms/faults.py, or with --scenario the rows of
`uvms faults --scenario FILE` on that scenario), saturated, and with thruster 4 failing at 20 s,
told to the allocator (reconfigured) or not (unknown).

    python scripts/thruster_figure.py [--out docs/img/thrusters.png] [--duration 40]
    python scripts/thruster_figure.py --scenario scenarios/bluerov2_alpha5_thrusters.yaml \
        --out docs/img/bluerov2_thrusters.png
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import uvms.faults as uf

ROWS = ["thrusters_saturated", "thruster_failed_reconfigured", "thruster_failed_unknown"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="docs/img/thrusters.png")
    ap.add_argument("--duration", type=float, default=40.0)
    ap.add_argument("--scenario", default=None, help="the rows of uvms faults --scenario FILE")
    args = ap.parse_args()
    fig, axes = plt.subplots(len(ROWS), 1, figsize=(9, 8), sharex=True)
    for ax, name in zip(axes, ROWS, strict=True):
        run = uf.run_fault(name, duration=args.duration, log_every=10, scenario=args.scenario)
        t, u = run.log["t"], run.log["thrust"]
        for i in range(u.shape[1]):
            ax.plot(t, u[:, i], lw=0.9, label=f"T{i}")
        limited = run.log["dofs_limited"] > 0
        if limited.any():
            ax.fill_between(
                t,
                0,
                1,
                where=limited,
                transform=ax.get_xaxis_transform(),
                color="0.85",
                label="DOF limited",
            )
        ep = np.linalg.norm(run.log["e_p"], axis=1)
        ax.set_title(
            f"{name} ({run.fault.description}): final |e_p| {1e3 * ep[-1]:.1f} mm", fontsize=9
        )
        ax.set_ylabel("thrust [N]")
    axes[-1].set_xlabel("t [s]")
    axes[0].legend(ncol=5, fontsize=7, loc="upper right")
    fig.tight_layout()
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=110)
    print(args.out)


if __name__ == "__main__":
    main()
