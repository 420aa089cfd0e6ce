#!/usr/bin/env python3
"""`wtsim sweep --axis`'s figure: one summary metric over the grid, from sweep.csv.

  sweep_axes.py SWEEP.csv OUT.png METRIC AXIS [AXIS2]

One axis: the metric's mean against the axis value, one line per case x IMU, the 95 % interval
as error bars (numeric axis values on a linear scale, others as categories in the grid's order).
Two axes: a heat map of the mean per case x IMU (at most 6 panels), the first axis down, the
second across, each cell annotated. A metric sweep.csv does not have is an error (exit 2).
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from findings import _num  # noqa: E402  tools/plots/findings.py


num = _num  # findings.py: a finite float, else None


def main(argv):
    if len(argv) not in (5, 6):
        print(__doc__, file=sys.stderr)
        return 2
    path, out, metric, axes = argv[1], argv[2], argv[3], argv[4:]
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows or metric + "_mean" not in rows[0]:
        have = sorted(k[:-5] for k in (rows[0] if rows else {}) if k.endswith("_mean"))
        print(f"sweep_axes.py: {path}: expected the metric {metric}, found only: {', '.join(have)}", file=sys.stderr)
        return 2
    groups = {}
    for r in rows:
        groups.setdefault((r["case"], r["imu"]), []).append(r)
    if len(axes) == 1:
        ax_key = axes[0]
        fig, ax = plt.subplots(figsize=(8, 4.5))
        values = []
        for r in rows:
            if r[ax_key] not in values:
                values.append(r[ax_key])
        numeric = all(num(v) is not None for v in values)
        for (case, imu), rs in sorted(groups.items()):
            xs, ys, lo, hi = [], [], [], []
            for r in rs:
                y = num(r[metric + "_mean"])
                if y is None:
                    continue
                xs.append(num(r[ax_key]) if numeric else values.index(r[ax_key]))
                ys.append(y)
                l, h = num(r[metric + "_ci95_low"]), num(r[metric + "_ci95_high"])
                lo.append(y - l if l is not None else 0.0)
                hi.append(h - y if h is not None else 0.0)
            ax.errorbar(xs, ys, yerr=[lo, hi], marker="o", capsize=3, label=f"{case} {imu}")
        if not numeric:
            ax.set_xticks(range(len(values)), values)
        ax.set_xlabel(ax_key)
        ax.set_ylabel(metric + " (mean, 95 % interval)")
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=7)
    else:
        a1, a2 = axes
        keys = sorted(groups)[:6]
        v1, v2 = [], []
        for r in rows:
            if r[a1] not in v1:
                v1.append(r[a1])
            if r[a2] not in v2:
                v2.append(r[a2])
        cols = min(3, len(keys))
        nrows = (len(keys) + cols - 1) // cols
        fig, axs = plt.subplots(nrows, cols, figsize=(4.2 * cols, 3.6 * nrows), squeeze=False)
        for k, key in enumerate(keys):
            ax = axs[k // cols][k % cols]
            grid = [[float("nan")] * len(v2) for _ in v1]
            for r in groups[key]:
                y = num(r[metric + "_mean"])
                if y is not None:
                    grid[v1.index(r[a1])][v2.index(r[a2])] = y
            im = ax.imshow(grid, aspect="auto", cmap="viridis")
            for i in range(len(v1)):
                for j in range(len(v2)):
                    if not math.isnan(grid[i][j]):
                        ax.text(j, i, f"{grid[i][j]:.3g}", ha="center", va="center", fontsize=7, color="w")
            ax.set_xticks(range(len(v2)), v2, fontsize=7)
            ax.set_yticks(range(len(v1)), v1, fontsize=7)
            ax.set_xlabel(a2, fontsize=8)
            ax.set_ylabel(a1, fontsize=8)
            ax.set_title(f"{key[0]} {key[1]}", fontsize=8)
            fig.colorbar(im, ax=ax)
        for k in range(len(keys), nrows * cols):
            axs[k // cols][k % cols].axis("off")
    fig.suptitle(f"{metric} over the sweep ({path})", fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
