#!/usr/bin/env python3
"""Eigenvalue map (s-plane) from `wtsim stability --format csv` output: SAS off and on, continuous
and sampled per IMU. Usage: eigen_map.py MODES.csv OUT.png [TITLE]"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    rows = list(csv.DictReader(open(sys.argv[1])))
    title = sys.argv[3] if len(sys.argv) > 3 else "Eigenvalues"
    groups = {}
    for r in rows:
        key = f"SAS {r['sas']}, {r['model']}" + (f" ({r['imu']})" if r["imu"] else "")
        groups.setdefault(key, []).append((float(r["real_1_s"]), float(r["imag_rad_s"]), r["mode"]))
    fig, ax = plt.subplots(figsize=(9, 6))
    markers = ["x", "o", "s", "^", "v", "D", "P", "*"]
    for i, (k, pts) in enumerate(groups.items()):
        pts = [p for p in pts if p[0] > -15]  # servo and sensor poles far left would squash the view
        xs = [p[0] for p in pts] + [p[0] for p in pts if p[1] != 0]
        ys = [p[1] for p in pts] + [-p[1] for p in pts if p[1] != 0]
        m = markers[i % len(markers)]
        if m == "x":
            ax.scatter(xs, ys, marker=m, label=k, color=f"C{i}", s=45)
        else:
            ax.scatter(xs, ys, marker=m, label=k, facecolors="none", edgecolors=f"C{i}", s=45)
    for z in (0.1, 0.2, 0.3):  # constant-damping lines
        import math
        w = 40.0
        ax.plot([-z * w, 0, -z * w], [w * math.sqrt(1 - z * z), 0, -w * math.sqrt(1 - z * z)], ":", color="grey", lw=0.8)
        ax.annotate(f"ζ={z}", (-z * 12, 12 * math.sqrt(1 - z * z)), color="grey", fontsize=8)
    ax.axvline(0, color="k", lw=0.8)
    ax.set_xlim(-15, 2)
    ax.set_ylim(-40, 40)
    ax.set_xlabel("real part [1/s]")
    ax.set_ylabel("imaginary part [rad/s]")
    ax.set_title(title + " (poles left of −15 1/s not shown)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)


if __name__ == "__main__":
    main()
