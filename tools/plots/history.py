#!/usr/bin/env python3
"""Time histories of run CSVs (`wtsim plot`, `wtsim compare`'s overlays).

  history.py quick OUT.png TITLE RUN.csv [COLUMN...]
      one run: the columns given, one panel per unit (the name's suffix: q_deg_s and q_meas_deg_s
      share a panel); without columns, the true and measured rates and the surfaces.
  history.py overlay OUT.png TITLE LABEL_A A.csv LABEL_B B.csv COLUMN...
      the same columns of two runs over each other, A solid and B dashed.

Where the record's sas_on column is 0 (control OFF) the background is shaded, in every panel.
A column the file does not have is an error (exit 2) naming it and the columns it does have.
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

UNITS = [("_deg_s", "deg/s"), ("_deg", "deg"), ("_mps", "m/s"), ("_m", "m"), ("_g", "g"), ("_N", "N"),
         ("_Nm", "N m"), ("_s", "s")]
DEFAULT = ["p_deg_s", "p_meas_deg_s", "q_deg_s", "q_meas_deg_s", "r_deg_s", "r_meas_deg_s", "de_deg", "da_deg",
           "dr_deg"]


def unit_of(name):
    for suffix, unit in sorted(UNITS, key=lambda u: -len(u[0])):
        if name.endswith(suffix):
            return unit
    return "-"


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        sys.exit(f"history.py: {path}: empty")
    head, body = rows[0], rows[1:]
    cols = {h: [] for h in head}
    for r in body:
        if len(r) != len(head):
            continue
        for h, v in zip(head, r):
            try:
                cols[h].append(float(v))
            except ValueError:
                cols[h].append(float("nan"))
    return cols


def need(cols, names, path):
    missing = [n for n in names if n not in cols]
    if missing:
        print(f"history.py: {path}: expected the columns {', '.join(missing)}, found only: "
              f"{', '.join(c for c in cols)}", file=sys.stderr)
        sys.exit(2)


def panels(names):
    """Columns grouped by unit, in the order first met; rates before surfaces for the default."""
    groups = {}
    for n in names:
        key = unit_of(n)
        if n.startswith(("de_", "da_", "dr_")):
            key = "surface " + key
        groups.setdefault(key, []).append(n)
    return list(groups.items())


def shade_off(ax, cols):
    t, on = cols.get("t_s"), cols.get("sas_on")
    if not t or not on:
        return False
    start = None
    shaded = False
    for ti, s in zip(t + [t[-1]], on + [1.0]):
        if s == 0 and start is None:
            start = ti
        elif s != 0 and start is not None:
            ax.axvspan(start, ti, color="0.88", zorder=0, label=None if shaded else "control OFF")
            shaded = True
            start = None
    return shaded


def draw(out, title, runs, names):
    groups = panels(names)
    fig, axes = plt.subplots(len(groups), 1, figsize=(9, 2.4 * len(groups) + 0.6), sharex=True, squeeze=False)
    for (unit, cols), ax in zip(groups, axes[:, 0]):
        shade_off(ax, runs[0][1])
        for k, (label, data) in enumerate(runs):
            for c in cols:
                name = c if len(runs) == 1 else f"{c} ({label})"
                ax.plot(data["t_s"], data[c], lw=1.0, ls="-" if k == 0 else "--", label=name)
        ax.set_ylabel(unit.replace("surface ", ""))
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=7, loc="upper right", ncol=2)
    axes[-1, 0].set_xlabel("t [s]")
    axes[0, 0].set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main(argv):
    if len(argv) >= 4 and argv[1] == "quick":
        out, title, path, names = argv[2], argv[3], argv[4], argv[5:]
        data = read(path)
        names = names or [n for n in DEFAULT if n in data]
        need(data, ["t_s"] + names, path)
        draw(out, title, [("", data)], names)
        return 0
    if len(argv) >= 8 and argv[1] == "overlay":
        out, title, la, pa, lb, pb, names = argv[2], argv[3], argv[4], argv[5], argv[6], argv[7], argv[8:]
        a, b = read(pa), read(pb)
        need(a, ["t_s"] + names, pa)
        need(b, ["t_s"] + names, pb)
        draw(out, title, [(la, a), (lb, b)], names)
        return 0
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv))
