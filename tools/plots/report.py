#!/usr/bin/env python3
"""The comparison report of a `wtsim run` output directory (issue 4): figures like the memo's
figs. 16, 18 and 19, the α-sweep against the quasi-static trim, a metrics table, and the memo's
findings as verdicts computed by stated rules (findings.py), the on-board AHRS against the vertical
gyro (ahrs.py). Usage: report.py DIR WTSIM CONFIG"""
import csv
import os
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from progress import Progress  # noqa: E402  tools/plots/progress.py

AXIS = {"elevator": ("q_deg_s", "q_meas_deg_s", "de_deg", "pitch rate q", "elevator"),
        "aileron": ("p_deg_s", "p_meas_deg_s", "da_deg", "roll rate p", "aileron"),
        "rudder": ("r_deg_s", "r_meas_deg_s", "dr_deg", "yaw rate r", "rudder"),
        "none": ("q_deg_s", "q_meas_deg_s", "de_deg", "pitch rate q", "elevator")}


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def col(rows, name):
    return [float(r[name]) for r in rows]


def num(x, fmt="{:.3g}"):
    try:
        return fmt.format(float(x))
    except (TypeError, ValueError):
        return "n/a"


def identification_section(d, figdir, figs):
    """Issue 9: the derivative identification of `wtsim identify DIR` (DIR/identify/identify.csv,
    or DIR/identify.csv), with its error plot and which input identifies which derivative best."""
    src = next((p for p in (os.path.join(d, "identify", "identify.csv"), os.path.join(d, "identify.csv"))
                if os.path.isfile(p)), None)
    if src is None:
        return []
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import identify as ident  # tools/plots/identify.py
    rows = read(src)
    if not rows:
        return []
    f = os.path.join(figdir, "identify_errors.png")
    ident.plot(rows, f)
    figs.append(("Identification error per variant", f))
    summ = ident.summary(rows)
    md = ["## Aerodynamic derivative identification", "",
          f"From `{os.path.relpath(src, d)}` (`wtsim identify`): per variant, the derivatives identified from what that "
          "variant recorded (measured rates, specific force, attitude, position, surfaces, tensions), against the config's "
          "true values. A derivative is identifiable when its correlation with the others is at most 0.98 and its "
          "standard error (corrected for residual autocorrelation) at most 5 % of it; the others have no number.", "",
          "| IMU | method | identifiable | mean abs. error | worst | within 1 % |", "|---|---|---|---|---|---|"]
    for (imu, m), s in sorted(summ.items()):
        md.append(f"| {imu} | {m.replace('_', ' ')} | {s['n']}/{s['total']} | {s['mean']:.2f} % | "
                  f"{s['worst']:.2f} % ({s['worst_name']}) | {s['within_1pct']} |")
    md.append("")
    for (imu, m), s in sorted(summ.items()):
        if s["not_identifiable"]:
            md.append(f"- {imu}, {m.replace('_', ' ')}: not identifiable: {', '.join(s['not_identifiable'])}.")
    md.append("")
    keys = ["Cm_alpha", "Cm_q", "Cm_de", "Cl_p", "Cn_beta", "Cn_r"]
    imus = sorted({r["imu"] for r in rows})
    by = {(r["imu"], r["method"], r["derivative"]): r for r in rows}
    methods = [m for m in ("equation_error", "output_error", "filter_error") if any(r["method"] == m for r in rows)]
    md += ["Key derivatives (estimate ± standard error, error against the true value):", "",
           "| derivative | true | method | " + " | ".join(imus) + " |", "|---|---|---|" + "---|" * len(imus)]
    for k in keys:
        for m in methods:
            cells = []
            for imu in imus:
                r = by.get((imu, m, k))
                if r is None:
                    cells.append("")
                elif ident.identified(r):
                    cells.append(f"{float(r['estimate']):.4g} ± {float(r['std_error']):.2g} ({float(r['error_pct']):+.2f} %)")
                else:
                    cells.append(f"not identifiable: {r.get('reason') or 'ρ = ' + r['max_correlation']}")
            t = next((by[(i, m, k)]["true_value"] for i in imus if (i, m, k) in by), "")
            md.append(f"| {k} | {t} | {m.replace('_', ' ')} | " + " | ".join(cells) + " |")
    md.append("")
    if ("ideal", "equation_error") in summ:
        s = summ[("ideal", "equation_error")]
        if s["worst"] > 1.0 or "Cn_r" in s["not_identifiable"]:
            md.append("With the ideal IMU every record is exact, so what keeps it from 1 % is the tunnel turbulence: the gusts "
                      "change α and β (about 0.17 deg rms at 0.3 %) where attitude and position do not see it, process noise "
                      "that no IMU removes. It weighs most on the lateral axis, whose inputs move β by only about 1 deg. "
                      "Flown without turbulence (`wtsim run --set tunnel.turbulence.intensity_pct=0`, then `wtsim identify "
                      "--set` the same), the ideal IMU's records give every derivative to better than 1 % (README).")
            md.append("")
    # Against the memo's 1 % goal, per IMU and method (issue 20): in turbulence the filter-error
    # method models the gusts the other two leave in the residual.
    goal = []
    for (imu, m), s in sorted(summ.items()):
        goal.append(f"{imu} {m.replace('_', ' ')} {s['within_1pct']} of {s['total']}")
    if goal:
        md.append("Derivatives within the memo's 1 % goal (identifiable and |error| <= 1 %): " + "; ".join(goal) + ".")
        md.append("")
    plan_csv = next((p for p in (os.path.join(d, "plan", "plan.csv"), os.path.join(os.path.dirname(src), "plan.csv"))
                     if os.path.isfile(p)), None)
    if plan_csv:
        pl = read(plan_csv)
        md += [f"Predicted before flying (`{os.path.relpath(plan_csv, d)}`, `wtsim plan`: the Cramér-Rao bound of each "
               "case alone) against the standard errors the pooled fits reached:", "",
               "| case | IMU | derivative | predicted bound | filter error | output error |", "|---|---|---|---|---|---|"]
        for r in pl:
            cells = []
            for m in ("filter_error", "output_error"):
                x = by.get((r["imu"], m, r["derivative"]))
                cells.append(f"{float(x['std_error']):.3g}" if x is not None and ident.identified(x) else "-")
            md.append(f"| {r['case']} | {r['imu']} | {r['derivative']} | {r['crb_std_error']} | " + " | ".join(cells) + " |")
        md.append("")
    fog, t1 = summ.get(("fog_analog", "equation_error")), summ.get(("table1", "equation_error"))
    if fog and t1:
        md.append(f"`fog_analog` against `table1` (equation error): mean error {fog['mean']:.2f} % against {t1['mean']:.2f} %, "
                  f"{fog['n']} against {t1['n']} derivatives identifiable: the 8-bit staircase (0.78 deg/s) and 7.5 ms of "
                  "hold and latency of the FOG's analog path bias the rate derivatives (the regressors and ω̇ lag the "
                  "surfaces) — the reason for Table 1's resolution and phase lines.")
        md.append("")
    rk_path = os.path.join(os.path.dirname(src), "input_ranking.csv")
    if os.path.isfile(rk_path):
        rk = read(rk_path)
        ref = "ideal" if any(r["imu"] == "ideal" for r in rk) else rk[0]["imu"]
        best = {}
        for r in rk:
            if r["imu"] == ref and r["best"] == "1":
                best.setdefault(r["input"], []).append(r["derivative"])
        md.append(f"**Which input identifies which derivative best** ({ref}; the equation-error fit repeated on the records "
                  "of one surface and input shape, compared by standard error × √(seconds of record), i.e. per second of "
                  "test; the amplitudes are Table 4's, 4 deg doublets against 3 deg 3211s and 2 deg M-sequences):")
        md.append("")
        for inp, ds in sorted(best.items()):
            md.append(f"- {inp}: {', '.join(ds)}")
        ref_best = {r["derivative"]: r["input"] for r in rk if r["imu"] == ref and r["best"] == "1"}
        agree = []
        for imu in sorted({r["imu"] for r in rk} - {ref}):
            other = {r["derivative"]: r["input"] for r in rk if r["imu"] == imu and r["best"] == "1"}
            agree.append(f"{imu} {sum(1 for k, v in ref_best.items() if other.get(k) == v)}/{len(ref_best)}")
        if agree:
            md.append(f"- the same best input with the other variants: {', '.join(agree)} derivatives.")
        md.append("")
        md.append("The aileron has only doublets in Table 4, so the roll derivatives have no comparison; the rudder "
                  "M-sequence (8 s with the control OFF) carries the most information per second for the rudder "
                  "derivatives. `input_ranking.csv` has every fit's standard error.")
        md.append("")
    return md


def save(fig, path):
    """dpi 100; no Software entry, so the same run gives the same bytes whatever matplotlib wrote it."""
    fig.savefig(path, dpi=100, bbox_inches="tight", metadata={"Software": None})
    plt.close(fig)


def memo_pair(imus):
    """The memo's pair (figs. 16(b)-(c), 18, 19): the FOG-IMU, fog_analog or else the first fog_*
    variant, and the conventional IMU; None unless both were flown."""
    fog = "fog_analog" if "fog_analog" in imus else next((i for i in imus if i.startswith("fog")), None)
    return [fog, "conventional"] if fog and "conventional" in imus else None


def off_intervals(h):
    """(start, end) [s] of each stretch with the SAS OFF (sas_on 0)."""
    t, on = col(h, "t_s"), col(h, "sas_on")
    out, t0 = [], None
    for ti, s in zip(t, on):
        if s == 0 and t0 is None:
            t0 = ti
        elif s != 0 and t0 is not None:
            out.append((t0, ti))
            t0 = None
    return out + ([(t0, t[-1])] if t0 is not None else [])


def draw_variants(path, title, flown, panels):
    """Stacked panels over time, each variant of `flown` ((imu, rows)) in each, the first on top; a panel is
    (y label, [(column, line style, what)]): the first column solid, the others drawn unless they equal it
    (the ideal IMU measures the true rate). SAS OFF shaded; legends right of the axes, clear of the data."""
    fig, axes = plt.subplots(len(panels), 1, figsize=(9, 1.2 + 2.1 * len(panels)), sharex=True, squeeze=False)
    offs = {imu: off_intervals(h) for imu, h in flown}
    ref = flown[0][0]
    shade = "SAS OFF" if all(o == offs[ref] for o in offs.values()) else f"SAS OFF ({ref}; others differ)"
    for ax, (ylabel, series) in zip(axes[:, 0], panels):
        for j, (a, b) in enumerate(offs[ref]):
            ax.axvspan(a, b, color="0.88", lw=0, label=shade if j == 0 else None)
        unrecorded = []
        for ci, (imu, h) in enumerate(flown):  # colours by place in this figure: the most distinct ones
            t, first = col(h, "t_s"), None
            for name, ls, what in series:
                if name not in h[0]:
                    unrecorded.append(name)
                    continue
                y = col(h, name)
                if first is not None and y == first[0]:
                    first[1].set_label(f"{first[1].get_label()} = {what}")
                    continue
                # The solid lines broad, pale and on top, so that neither a noisy measurement nor
                # another variant hides them; among each kind the first variant (the pair's FOG) on top.
                sty = dict(lw=2.0, alpha=0.5, zorder=3 - ci / len(flown)) if first is None else \
                    dict(lw=0.9, zorder=2 - ci / len(flown))
                line, = ax.plot(t, y, color=f"C{ci}", ls=ls, label=f"{imu} {what}", **sty)
                first = first or (y, line)
        n = len(ax.get_legend_handles_labels()[0])
        leg = ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0, ncol=1 + n // 9)
        if unrecorded:  # an older run file: say what is not drawn rather than guess it
            leg.set_title(f"not drawn, not in the run file: {', '.join(sorted(set(unrecorded)))}", prop={"size": 7})
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    axes[0, 0].set_title(title, fontsize=10)
    axes[-1, 0].set_xlabel("time [s]")
    axes[-1, 0].set_xlim(col(flown[0][1], "t_s")[0], col(flown[0][1], "t_s")[-1])
    save(fig, path)


def case_figures(stem, caption, title, panels, imus, hist, figdir, figs):
    """FIGDIR/STEM.png with the memo pair and FIGDIR/STEM_variants.png with every other variant flown
    (all of them when the pair was not), each only when it has a time history to draw."""
    pair = memo_pair(imus)
    groups = [("", pair, f"memo pair: FOG-IMU {pair[0]} against conventional")] if pair else []
    rest = [i for i in imus if i not in (pair or [])]
    if rest:
        groups.append(("_variants", rest, "other variants" if pair else "variants flown (memo pair not flown)"))
    for suffix, group, what in groups:
        flown = [(i, hist(i)) for i in group if hist(i)]
        if flown:
            f = os.path.join(figdir, f"{stem}{suffix}.png")
            draw_variants(f, f"{title}\n{what}", flown, panels)
            figs.append((f"{caption}, {what.split(':')[0]}: {', '.join(i for i, _ in flown)}", f))


def off_on_figures(cases, imus, by, run, seed_note, figdir, figs, progress):
    """Control OFF -> ON transients (fig. 16): P, Q, R and rudder of each static case."""
    for c in cases:
        r0 = by[(c, imus[0])]
        if r0["input"] != "hold":
            continue
        progress.advance()
        panels = [(f"{lab} [deg/s]", [(f"{a}_deg_s", "-", "true"), (f"{a}_meas_deg_s", "--", "measured")])
                  for a, lab in (("p", "roll rate P"), ("q", "pitch rate Q"), ("r", "yaw rate R"))]
        panels.append(("rudder [deg]", [("dr_deg", "-", "deflection"), ("dr_cmd_deg", ":", "command")]))
        case_figures(f"off_on_{c}", f"Case {c} control OFF -> ON",
                     f"Case {c}: control OFF -> ON, static, wind {r0['wind_mps']} m/s; {seed_note}",
                     panels, imus, lambda imu: run(c, imu), figdir, figs)


TRIM_POINTS = 22  # the trim curve of the α-sweep figure, 30 to 40.5 m/s


def alpha_sweep_figure(sweeps, imus, run, wtsim, config, figdir, figs, progress):
    """α against wind in the α-sweeps, over the quasi-static trim curve of `wtsim trim`."""
    if sweeps:
        vs = [30 + 0.5 * k for k in range(TRIM_POINTS)]
        trim = []
        for v in vs:
            progress.advance()
            p = subprocess.run([wtsim, "trim", config, "--wind", str(v)], capture_output=True, text=True)
            a = [ln.split(":")[1] for ln in p.stdout.splitlines() if ln.startswith("alpha_deg:")]
            trim.append(float(a[0]) if p.returncode == 0 and a else float("nan"))
        fig, ax = plt.subplots(figsize=(8, 5))
        ax.plot(vs, trim, "k-", lw=2.5, alpha=0.5, label="quasi-static trim (wtsim trim)")
        for c in sweeps:
            for i, imu in enumerate(imus):
                h = run(c, imu)
                if h:
                    ax.plot(col(h, "wind_mps"), col(h, "alpha_deg"), lw=0.8, color=f"C{i}", label=f"{c} {imu}")
        ax.set_xlabel("wind speed [m/s]")
        ax.set_ylabel("angle of attack α [deg]")
        ax.set_title("α-sweep 40.4 -> 30 m/s, control ON")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0)
        f = os.path.join(figdir, "alpha_sweep.png")
        save(fig, f)
        figs.append(("α against wind speed", f))


def metrics_table(summ):
    """The metrics side by side, one row per run."""
    md = ["## Metrics", "", "Definitions in the README (\"Metrics\"). Units deg/s unless named.", ""]
    keys = [("peak", "peak_q_deg_s"), ("peak transient", "peak_transient_deg_s"), ("osc (settled, test axis)", "osc_index_deg_s"),
            ("t_peak s", "time_to_peak_s"), ("rate err", "rate_rms_error_deg_s"), ("surface rate", "surface_rate_rms_deg_s"),
            ("vs ideal", "diff_vs_ideal_deg_s"), ("meas step", "meas_step_deg_s"), ("q settled", "q_settled_rms_deg_s"),
            ("θ settled deg", "theta_settled_rms_deg"), ("r settled", "r_settled_rms_deg_s"),
            ("rudder rate settled", "dr_rate_settled_rms_deg_s"), ("rudder levels", "dr_cmd_levels_settled"),
            ("limit cycle q", "limit_cycle_q_deg_s"), ("attitude err deg", "attitude_error_rms_deg")]
    md.append("| case | IMU | status | " + " | ".join(k for k, _ in keys) + " |")
    md.append("|---|---|---|" + "---|" * len(keys))
    for r in summ:
        pk = {"aileron": "peak_p_deg_s", "rudder": "peak_r_deg_s"}.get(r["surface"], "peak_q_deg_s")
        vals = [num(r[pk])] + [num(r.get(k)) for _, k in keys[1:]]
        md.append(f"| {r['case']} | {r['imu']} | {r['status']} | " + " | ".join(vals) + " |")
    return md + [""]


def main():
    d, wtsim, config = sys.argv[1], sys.argv[2], sys.argv[3]
    summ = read(os.path.join(d, "summary.csv"))
    # A run of several global seeds (wtsim run --seeds N): the figures show the first seed's runs;
    # comparison.csv holds the statistics over all of them.
    seeds = sorted({int(r["seed"]) for r in summ if r.get("seed")})
    suffix = ""
    if len(seeds) > 1:
        summ = [r for r in summ if r["seed"] == str(seeds[0])]
        suffix = f"__s{seeds[0]}"
    figdir = os.path.join(d, "figures")
    os.makedirs(figdir, exist_ok=True)
    cases, imus = [], []
    for r in summ:
        if r["case"] not in cases:
            cases.append(r["case"])
        if r["imu"] not in imus:
            imus.append(r["imu"])
    by = {(r["case"], r["imu"]): r for r in summ}
    runs = {}

    def run(case, imu):
        if (case, imu) not in runs:
            p = os.path.join(d, "runs", f"{case}__{imu}{suffix}.csv")
            runs[(case, imu)] = read(p) if os.path.isfile(p) else None
        return runs[(case, imu)]

    md = ["# wtsim comparison report", "", f"Source: `{d}` ({len(summ)} runs, variants: {', '.join(imus)}).", ""]
    figs = []
    # The figures are of one seed's runs; say which, since the findings read all of them.
    seed_note = (f"seed {seeds[0]} (the first of {len(seeds)} flown)" if len(seeds) > 1 else
                 f"seed {seeds[0]} (the only one flown)") if seeds else "the run's one seed"
    # Progress in steps: a figure per response or static case, a trim point, the findings, the
    # identification section.
    inputs = [by[(c, imus[0])]["input"] for c in cases]
    steps = sum(i in ("doublet", "3211", "mseq", "hold") for i in inputs) + 2
    steps += TRIM_POINTS if "alpha_sweep" in inputs else 0
    progress = Progress("wtsim report", steps, "steps")
    # Response cases: true and measured rate on the test axis, surface and its command (figs. 18, 19).
    for c in cases:
        r0 = by[(c, imus[0])]
        if r0["input"] not in ("doublet", "3211", "mseq"):
            continue
        progress.advance()
        rate, meas, surf, label, sname = AXIS[r0["surface"]]
        panels = [(f"{label} [deg/s]", [(rate, "-", "true"), (meas, "--", "measured")]),
                  (f"{sname} [deg]", [(surf, "-", "deflection"), (surf.replace("_deg", "_cmd_deg"), ":", "command")])]
        case_figures(f"response_{c}", f"Case {c} response",
                     f"Case {c}: {sname} {r0['input']}, amplitude {r0['amplitude_deg']} deg, pulse width "
                     f"{r0['pulse_width_s']} s, wind {r0['wind_mps']} m/s; {seed_note}",
                     panels, imus, lambda imu: run(c, imu), figdir, figs)
    off_on_figures(cases, imus, by, run, seed_note, figdir, figs, progress)
    alpha_sweep_figure([c for c in cases if by[(c, imus[0])]["input"] == "alpha_sweep"], imus, run, wtsim, config,
                       figdir, figs, progress)
    sweep_png = os.path.join(d, "sweep", "sweep_osc_index.png")

    # The memo's findings, each a verdict computed from the directory by its stated rule
    # (tools/plots/findings.py), over every seed, not just the first's figures.
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import findings  # tools/plots/findings.py
    md += findings.section(d)
    import ahrs  # tools/plots/ahrs.py: the on-board AHRS against the vertical gyro (issue 21)
    md += ahrs.section(d)
    progress.advance()

    md += identification_section(d, figdir, figs)
    progress.advance()
    progress.finish()

    md += metrics_table(summ)
    md += ["## Figures", ""]
    if memo_pair(imus) is None:
        md += [f"The memo pair (the FOG-IMU, `fog_analog` or another `fog_*` variant, against `conventional`) was not "
               f"flown here (variants: {', '.join(imus)}): each case has only its `_variants` figure.", ""]
    for title, f in figs:
        md.append(f"### {title}\n\n![{title}]({os.path.relpath(f, d)})\n")
    if os.path.isfile(sweep_png):
        md.append(f"### Trade study\n\n![sweep]({os.path.relpath(sweep_png, d)})\n")
    tmp = os.path.join(d, ".report.md.tmp")
    with open(tmp, "w") as f:
        f.write("\n".join(md) + "\n")
    os.replace(tmp, os.path.join(d, "report.md"))
    print(os.path.join(d, "report.md"))


if __name__ == "__main__":
    main()
