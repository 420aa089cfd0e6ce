#!/usr/bin/env python3
"""Phase margin and least governed damping against the SAS gain scale, from `wtsim gains`.
Usage: gains_map.py GAINS.csv SUMMARY.csv OUT.png [TITLE].
Top: each loop's phase margin, the reference solid and each variant at its rule clock (worst for
random chains) dashed. Bottom: the least-damped governed sampled mode's damping ratio per variant
and clock, the onset threshold (1 - drop) x the reference's, the design floor 0.2 and each
variant's onset (gains_summary.csv) marked. Exit 3 without matplotlib (the command then says the
figure was skipped). The PNG is written beside OUT and renamed onto it, so it appears whole."""
import csv
import math
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: E402
except ImportError:
    print("gains_map.py: matplotlib not found", file=sys.stderr)
    sys.exit(3)

DROP = 0.25  # sim/analysis/gain_study.hpp kOnsetDrop
FLOOR = 0.2  # kDampingFloor


def num(text):
    try:
        return float(text)
    except ValueError:
        return math.nan


def main():
    rows = list(csv.DictReader(open(sys.argv[1])))
    summary = list(csv.DictReader(open(sys.argv[2])))
    out = sys.argv[3]
    title = sys.argv[4] if len(sys.argv) > 4 else "SAS gain scale"
    imus = []
    for r in rows:
        if r["imu"] not in imus:
            imus.append(r["imu"])
    ref = next(r["imu"] for r in rows if r["role"] == "reference")
    clocks = {i: sorted({r["clock"] for r in rows if r["imu"] == i}) for i in imus}
    rule_clock = {i: ("worst" if "worst" in clocks[i] else clocks[i][0]) for i in imus}
    colour = {i: f"C{k}" for k, i in enumerate(imus)}
    loop_style = {"pitch": "o", "roll": "s", "yaw": "^"}

    def series(imu, clock, key, loop=None):
        pts = sorted(
            {(num(r["gain_scale"]), num(r[key])) for r in rows
             if r["imu"] == imu and r["clock"] == clock and (loop is None or r["loop"] == loop)})
        return [p[0] for p in pts], [p[1] for p in pts]

    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(10, 8), sharex=True)
    for imu in imus:
        for loop, marker in loop_style.items():
            x, y = series(imu, rule_clock[imu], "phase_margin_deg", loop)
            ax1.plot(x, y, marker=marker, ms=4, color=colour[imu], ls="-" if imu == ref else "--",
                     label=f"{loop}, {imu} ({rule_clock[imu]})")
    ax1.set_ylabel("phase margin [deg]")
    ax1.axhline(0, color="k", lw=0.6)
    ax1.grid(alpha=0.3)
    ax1.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, title="loop, imu (clock)")

    for imu in imus:
        for clock in clocks[imu]:
            x, y = series(imu, clock, "min_governed_damping")
            ax2.plot(x, y, marker=".", color=colour[imu], ls="-" if clock in ("worst", "given") else ":",
                     label=f"{imu} ({clock})")
    x, y = series(ref, rule_clock[ref], "min_governed_damping")
    ax2.plot(x, [(1 - DROP) * v for v in y], color=colour[ref], ls="-.", lw=1,
             label=f"onset threshold: (1 - {DROP:g}) x {ref}")
    ax2.axhline(FLOOR, color="grey", ls="--", lw=1, label=f"design floor zeta = {FLOOR:g}")
    ax2.axhline(0, color="k", lw=0.6)
    for s in summary:
        if s["onset_scale"]:
            xs, z = num(s["onset_scale"]), num(s["min_governed_damping"])
            ax2.axvline(xs, color=colour.get(s["imu"], "k"), lw=0.8, alpha=0.6)
            ax2.plot([xs], [z], marker="*", ms=14, color=colour.get(s["imu"], "k"), ls="none",
                     label=f"onset {s['imu']}: s = {xs:g}, {s['loop']} PM {num(s['reference_phase_margin_deg']):.1f} / "
                           f"{num(s['phase_margin_deg']):.1f} deg")
            ax1.axvline(xs, color=colour.get(s["imu"], "k"), lw=0.8, alpha=0.6)
    ax2.set_xlabel("SAS gain scale s (pitch, roll, yaw k_rate_s and k_attitude)")
    ax2.set_ylabel("least governed damping ratio [-]")
    lo = min([num(r["min_governed_damping"]) for r in rows] + [0.0])
    ax2.set_ylim(max(lo, -0.5) - 0.02, None)
    ax2.grid(alpha=0.3)
    ax2.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    tmp = os.path.join(os.path.dirname(out) or ".", f".{os.path.basename(out)}.tmp.{os.getpid()}")
    try:
        fig.savefig(tmp, dpi=110, format="png", bbox_inches="tight")
        os.replace(tmp, out)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


if __name__ == "__main__":
    main()
