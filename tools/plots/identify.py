#!/usr/bin/env python3
"""Identification errors per sensor variant from `wtsim identify`'s identify.csv (issue 9).

One panel per method: for each derivative, |estimate - true| in percent of the true value, one bar
per variant, on a log scale with the memo's 1 % goal drawn across; a derivative the data do not
identify gets an 'x' at the top of the panel instead of a bar (it has no number).
Usage: identify.py IDENTIFY.csv OUT.png
"""
import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def identified(r):
    return str(r.get("identifiable", "")).strip().lower() in ("1", "true", "yes")


def summary(rows):
    """Per (imu, method): identifiable count, mean and worst |error| [%], count within 1 %, the
    derivative with the worst error and the ones not identifiable."""
    out = {}
    for r in rows:
        key = (r["imu"], r["method"])
        s = out.setdefault(key, {"n": 0, "errors": [], "worst_name": "", "not_identifiable": [], "total": 0})
        s["total"] += 1
        if identified(r) and r["error_pct"] not in ("", None):
            e = abs(float(r["error_pct"]))
            s["n"] += 1
            s["errors"].append(e)
            if e >= max(s["errors"]):
                s["worst_name"] = r["derivative"]
        else:
            s["not_identifiable"].append(r["derivative"])
    for s in out.values():
        s["mean"] = sum(s["errors"]) / len(s["errors"]) if s["errors"] else float("nan")
        s["worst"] = max(s["errors"]) if s["errors"] else float("nan")
        s["within_1pct"] = sum(1 for e in s["errors"] if e <= 1.0)
    return out


def plot(rows, out_png):
    methods = [m for m in ("equation_error", "output_error", "filter_error") if any(r["method"] == m for r in rows)]
    imus = []
    derivs = []
    for r in rows:
        if r["imu"] not in imus:
            imus.append(r["imu"])
        if r["derivative"] not in derivs:
            derivs.append(r["derivative"])
    fig, axes = plt.subplots(len(methods), 1, figsize=(max(9, 0.5 * len(derivs) + 2), 3.8 * len(methods)), squeeze=False)
    width = 0.8 / max(len(imus), 1)
    for ax, m in zip(axes[:, 0], methods):
        by = {(r["imu"], r["derivative"]): r for r in rows if r["method"] == m}
        top = 1e4
        for i, imu in enumerate(imus):
            xs, ys, xn = [], [], []
            for j, d in enumerate(derivs):
                r = by.get((imu, d))
                if r is None:
                    continue
                x = j + (i - (len(imus) - 1) / 2) * width
                if identified(r) and r["error_pct"] != "":
                    xs.append(x)
                    ys.append(max(abs(float(r["error_pct"])), 1e-3))
                else:
                    xn.append(x)
            ax.bar(xs, ys, width=width, color=f"C{i}", label=imu)
            if xn:
                ax.plot(xn, [top * 0.2] * len(xn), "x", color=f"C{i}", ms=6)
        ax.axhline(1.0, color="k", ls="--", lw=1)
        ax.text(-0.5, 1.1, "1 % goal", ha="left", va="bottom", fontsize=8)
        ax.set_yscale("log")
        ax.set_ylim(1e-3, top)
        ax.set_xticks(range(len(derivs)), derivs, rotation=60, ha="right", fontsize=8)
        ax.set_xlim(-0.6, len(derivs) - 0.4)
        ax.set_ylabel("|error| [% of true]")
        ax.set_title(f"{m.replace('_', ' ')}: identification error per variant (x: not identifiable)")
        ax.grid(axis="y", alpha=0.3, which="both")
        ax.legend(fontsize=8, ncol=len(imus), loc="lower left")
    fig.tight_layout()
    fig.savefig(out_png, dpi=100)
    plt.close(fig)


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: identify.py IDENTIFY.csv OUT.png")
    rows = read(sys.argv[1])
    if not rows:
        sys.exit(f"{sys.argv[1]}: no rows")
    plot(rows, sys.argv[2])
    for (imu, m), s in sorted(summary(rows).items()):
        print(f"{imu:14s} {m:15s} identifiable {s['n']:2d}/{s['total']:2d}  mean |error| {s['mean']:.2f} %  "
              f"worst {s['worst']:.2f} % ({s['worst_name']})  within 1 %: {s['within_1pct']}")
    print(sys.argv[2])


if __name__ == "__main__":
    main()
