#!/usr/bin/env python3
"""`wtsim montecarlo`'s figures, from its output directory.

  montecarlo.py DIR METRIC

Flown (DIR/sensitivity.csv present): DIR/mc_hist_METRIC.png, the METRIC of the ok runs as a
histogram per IMU (one panel per case, at most 6), the 5/50/95 % percentiles marked; and
DIR/mc_tornado_METRIC.png, the Spearman rank correlation of METRIC with each drawn value
(largest |rho| on top, at most 15, per case x IMU), its 95 % interval as an error bar.
Stability only: DIR/mc_hist_min_damping.png, the least governed damping ratio per block
(SAS state, model, IMU, clock), with the design floor zeta = 0.2 marked.
Both: DIR/report.md, the figures with the numbers they come from (mc_summary.csv's rows for
METRIC or the stability probabilities, and the five largest rank correlations), every figure
quoted from this directory's files.
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from findings import _num  # noqa: E402  tools/plots/findings.py
from ready import exit_now, wait_until_ready  # noqa: E402  tools/plots/ready.py


num = _num  # findings.py: a finite float, else None


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=100, metadata={"Software": None})
    plt.close(fig)


def flown(d, metric):
    rows = read(os.path.join(d, "samples.csv"))
    if rows and metric not in rows[0]:
        print(f"montecarlo.py: samples.csv has no column {metric}", file=sys.stderr)
        return 2
    cases = []
    for r in rows:
        if r["case"] not in cases:
            cases.append(r["case"])
    cases = cases[:6]
    fig, axes = plt.subplots(len(cases) or 1, 1, figsize=(8, 3 * max(len(cases), 1)), squeeze=False)
    for ax, c in zip(axes[:, 0], cases):
        imus = sorted({r["imu"] for r in rows if r["case"] == c})
        for i, imu in enumerate(imus):
            v = sorted(x for x in (num(r[metric]) for r in rows if r["case"] == c and r["imu"] == imu and r["status"] == "ok")
                       if x is not None)
            if not v:
                continue
            ax.hist(v, bins=min(40, max(5, len(v) // 10)), alpha=0.5, color=f"C{i}", label=f"{imu} (n = {len(v)})")
            for p in (0.05, 0.5, 0.95):
                ax.axvline(v[min(len(v) - 1, int(p * (len(v) - 1)))], color=f"C{i}", ls=":" if p != 0.5 else "--", lw=1)
        ax.set_title(f"case {c}: {metric} over the samples (dashed: median, dotted: 5 and 95 %)", fontsize=9)
        ax.set_xlabel(metric)
        ax.set_ylabel("samples")
        ax.legend(fontsize=8)
    save(fig, os.path.join(d, f"mc_hist_{metric}.png"))

    sens = [r for r in read(os.path.join(d, "sensitivity.csv")) if r["metric"] == metric and num(r["spearman"]) is not None]
    groups = []
    for r in sens:
        if (r["case"], r["imu"]) not in groups:
            groups.append((r["case"], r["imu"]))
    groups = groups[:6]
    if groups:
        fig, axes = plt.subplots(len(groups), 1, figsize=(8, 3.5 * len(groups)), squeeze=False)
        for ax, g in zip(axes[:, 0], groups):
            rs = sorted((r for r in sens if (r["case"], r["imu"]) == g), key=lambda r: abs(num(r["spearman"])))[-15:]
            y = list(range(len(rs)))
            rho = [num(r["spearman"]) for r in rs]
            lo = [rho[i] - (num(r["ci95_low"]) if num(r["ci95_low"]) is not None else rho[i]) for i, r in enumerate(rs)]
            hi = [(num(r["ci95_high"]) if num(r["ci95_high"]) is not None else rho[i]) - rho[i] for i, r in enumerate(rs)]
            ax.barh(y, rho, xerr=[lo, hi], color=["C3" if x < 0 else "C0" for x in rho], capsize=2)
            ax.set_yticks(y)
            ax.set_yticklabels([r["parameter"] for r in rs], fontsize=7)
            ax.axvline(0, color="k", lw=0.8)
            ax.set_xlim(-1, 1)
            ax.set_xlabel(f"rank correlation with {metric}, 95 % interval")
            ax.set_title(f"case {g[0]}, {g[1]}", fontsize=9)
        save(fig, os.path.join(d, f"mc_tornado_{metric}.png"))
    return 0


def stability(d):
    # One pass over the rows, each block's values in row order (a dict keeps first-seen order):
    # a pass per block over a 10,000-sample study's 70,000 rows took longer than drawing.
    blocks = {}
    with open(os.path.join(d, "samples.csv"), newline="") as f:
        rd = csv.reader(f)
        head = next(rd, [])
        if head:
            key = [head.index(c) for c in ("wind_mps", "sas", "model", "imu", "clock")]
            status, zeta = head.index("status"), head.index("min_damping")
            for r in rd:
                if len(r) == len(head) and r[status] == "ok":
                    blocks.setdefault(tuple(r[k] for k in key), []).append(r[zeta])
    fig, ax = plt.subplots(figsize=(8, 5))
    for i, (b, texts) in enumerate(list(blocks.items())[:10]):
        v = [x for x in (num(t) for t in texts) if x is not None]
        label = f"{b[0]} m/s, SAS {b[1]}, {b[2]}" + (f" {b[3]} ({b[4]})" if b[3] else "")
        ax.hist(v, bins=40, histtype="step", lw=1.2, color=f"C{i}", label=label)
    ax.axvline(0.2, color="k", ls="--", lw=1, label="design floor ζ = 0.2")
    ax.axvline(0.0, color="r", ls=":", lw=1, label="ζ = 0")
    ax.set_xlabel("least governed damping ratio ζ")
    ax.set_ylabel("samples")
    ax.legend(fontsize=7)
    save(fig, os.path.join(d, "mc_hist_min_damping.png"))
    return 0


def fmt(x):
    v = num(x)
    return "" if v is None else f"{v:.4g}"


def report(d, metric, is_flown):
    """DIR/report.md: the study's numbers as the files give them, and its figures."""
    md = ["# wtsim montecarlo", "", f"Source: `{d}` (samples.csv, mc_summary.csv"
          + (", sensitivity.csv" if is_flown else "") + "). Intervals are 95 %.", ""]
    summ = read(os.path.join(d, "mc_summary.csv"))
    if is_flown:
        md += [f"## {metric}", "", "| case | IMU | n | mean | interval | sd | p05 | p50 | p95 |", "|---|---|---|---|---|---|---|---|---|"]
        for r in summ:
            if r["metric"] == metric:
                md.append(f"| {r['case']} | {r['imu']} | {r['n']} | {fmt(r['mean'])} | [{fmt(r['ci95_low'])}, "
                          f"{fmt(r['ci95_high'])}] | {fmt(r['sd'])} | {fmt(r['p05'])} | {fmt(r['p50'])} | {fmt(r['p95'])} |")
        md += ["", "## Run status", "", "| case | IMU | status | runs | share | interval |", "|---|---|---|---|---|---|"]
        for r in summ:
            if r["metric"].startswith("status="):
                md.append(f"| {r['case']} | {r['imu']} | {r['metric'][7:]} | {r['n']} | {fmt(r['mean'])} | "
                          f"[{fmt(r['ci95_low'])}, {fmt(r['ci95_high'])}] |")
        sens = [r for r in read(os.path.join(d, "sensitivity.csv")) if r["metric"] == metric and num(r["spearman"]) is not None]
        md += ["", f"## What {metric} depends on most", "",
               "Spearman rank correlation with each dispersion's draw; an interval that excludes 0 is resolved.", "",
               "| case | IMU | parameter | rho | interval |", "|---|---|---|---|---|"]
        for g in sorted({(r["case"], r["imu"]) for r in sens}):
            top = sorted((r for r in sens if (r["case"], r["imu"]) == g), key=lambda r: -abs(num(r["spearman"])))[:5]
            for r in top:
                md.append(f"| {g[0]} | {g[1]} | `{r['parameter']}` | {fmt(r['spearman'])} | [{fmt(r['ci95_low'])}, {fmt(r['ci95_high'])}] |")
        md += ["", f"![histogram](mc_hist_{metric}.png)", "", f"![tornado](mc_tornado_{metric}.png)", ""]
    else:
        md += ["## Robust stability", "", "P(stable): every eigenvalue in the left half plane; P(ζ ≥ 0.2): the least governed "
               "damping ratio at or above the design floor.", "",
               "| wind m/s | SAS | model | IMU | clock | n | P(stable) | interval | P(ζ ≥ 0.2) | interval | ζ p05 | ζ p50 |",
               "|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for r in summ:
            md.append(f"| {r['wind_mps']} | {r['sas']} | {r['model']} | {r['imu']} | {r['clock']} | {r['n']} | "
                      f"{fmt(r['p_stable'])} | [{fmt(r['p_stable_ci95_low'])}, {fmt(r['p_stable_ci95_high'])}] | "
                      f"{fmt(r['p_damping_ge_0_2'])} | [{fmt(r['p_damping_ge_0_2_ci95_low'])}, "
                      f"{fmt(r['p_damping_ge_0_2_ci95_high'])}] | {fmt(r['min_damping_p05'])} | {fmt(r['min_damping_p50'])} |")
        md += ["", "![least damping](mc_hist_min_damping.png)", ""]
    tmp = os.path.join(d, ".report.md.tmp")
    with open(tmp, "w") as f:
        f.write("\n".join(md) + "\n")
    os.replace(tmp, os.path.join(d, "report.md"))


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    d, metric = argv[1], argv[2]
    wait_until_ready()  # started with the study, the imports above done while it ran
    # montecarlo.json says which kind of study wrote the directory (both write sensitivity.csv).
    with open(os.path.join(d, "montecarlo.json")) as f:
        is_flown = json.load(f).get("mode") == "flown"
    rc = flown(d, metric) if is_flown else stability(d)
    if rc == 0:
        report(d, metric, is_flown)
    return rc


if __name__ == "__main__":
    exit_now(main(sys.argv))
