"""The memo's five findings (NAL TM-705 sec. 3.3 and 4; SEED-DIGEST section 8) as verdicts computed
from a `wtsim run` directory: each states the rule that decides it, the numbers it reads from
summary.csv and comparison.csv with their paired 95 % intervals, and one line
`Verdict: reproduced | not reproduced | contradicted | not evaluated (<what is missing>)`.
Nothing here is a measured figure typed by hand: the margins are the rules' own, stated with them.
Usage as a module: findings.section(DIR) returns the report's lines; as a script: findings.py DIR
prints them."""
import csv
import json
import math
import os
import sys

REPRODUCED, NOT_REPRODUCED, CONTRADICTED = "reproduced", "not reproduced", "contradicted"
RESPONSIVE_PEAK = 0.10   # finding 3: "no marked difference": peak within ±10 % of the reference's
RESPONSIVE_TPEAK = 0.10  # [s] and time to peak within ±0.1 s (a third of the 3211's 0.3 s unit)
REMEDY_MARGIN = 0.15     # finding 4: equivalent if within ±15 % of the reference's settled q RMS
STAIRCASE_RATIO = 10.0   # finding 2: FOG's measured-R step at least 10× the reference's
# finding 2: the rudder command's step-weighted step with the FOG at least 3× the reference's. The
# FOG's 0.78 deg/s R step through the yaw rate gain is about nine 0.04 deg command quanta; a
# continuous rate moves the command by one or two: 3× separates the two with room either side.
COMMAND_STAIRCASE_RATIO = 3.0


def _read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def _num(x):
    try:
        v = float(x)
        return v if math.isfinite(v) else None
    except (TypeError, ValueError):
        return None


def _t_cdf(t, df):
    """Student-t CDF through the regularised incomplete beta I_x(df/2, 1/2), x = df/(df+t²)
    (Abramowitz & Stegun 26.7.1), the beta by Lentz's continued fraction (Numerical Recipes 6.4)."""
    x = df / (df + t * t)
    a, b = df / 2.0, 0.5
    lbeta = math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b)
    front = math.exp(lbeta + a * math.log(x) + b * math.log1p(-x)) / a
    f, c, d = 1.0, 1.0, 0.0
    for i in range(400):
        m = i // 2
        if i == 0:
            num = 1.0
        elif i % 2 == 0:
            num = m * (b - m) * x / ((a + 2 * m - 1) * (a + 2 * m))
        else:
            num = -((a + m) * (a + b + m) * x) / ((a + 2 * m) * (a + 2 * m + 1))
        d = 1.0 + num * d
        d = 1.0 / (d if abs(d) > 1e-300 else 1e-300)
        c = 1.0 + num / (c if abs(c) > 1e-300 else 1e-300)
        f *= c * d
        if abs(1.0 - c * d) < 1e-14:
            break
    tail = 0.5 * front * (f - 1.0)  # P(T > |t|)
    return 1.0 - tail if t > 0 else tail


def _t_quantile(p, df):
    lo, hi = 0.0, 1e3
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _t_cdf(mid, df) < p else (lo, mid)
    return 0.5 * (lo + hi)


def paired_ci(diffs):
    """(mean, low, high, n) of the 95 % Student-t interval of the mean difference, the same
    statistic as comparison.csv; with every difference equal the interval is that value (exact for
    these seeds). None with fewer than 2 pairs."""
    n = len(diffs)
    if n < 2:
        return None
    m = sum(diffs) / n
    s = math.sqrt(sum((x - m) ** 2 for x in diffs) / (n - 1))
    h = _t_quantile(0.975, n - 1) * s / math.sqrt(n)
    return m, m - h, m + h, n


class RunDir:
    """A run directory's summary (ok runs), comparison and reference IMU."""

    def __init__(self, d):
        self.rows = _read(os.path.join(d, "summary.csv"))
        cf = os.path.join(d, "comparison.csv")
        self.comp = {(r["case"], r["metric"], r["imu"]): r for r in _read(cf)} if os.path.isfile(cf) else {}
        man = os.path.join(d, "manifest.json")
        self.reference = "conventional"
        if os.path.isfile(man):
            with open(man) as f:
                self.reference = json.load(f).get("reference", "conventional") or "conventional"
        self.imus = sorted({r["imu"] for r in self.rows})
        self.seeds = sorted({r["seed"] for r in self.rows})

    def cases(self, pred):
        return sorted({r["case"] for r in self.rows if pred(r)})

    def values(self, case, imu, metric):
        """{seed: value} over the ok runs where the metric is present."""
        return {r["seed"]: _num(r.get(metric)) for r in self.rows
                if r["case"] == case and r["imu"] == imu and r["status"] == "ok" and _num(r.get(metric)) is not None}

    def pair(self, case, metric, imu, ref):
        """Paired interval of imu − ref over the seeds both have: (mean, low, high, n) or None."""
        a, b = self.values(case, imu, metric), self.values(case, ref, metric)
        return paired_ci([a[s] - b[s] for s in sorted(set(a) & set(b))])

    def vs_ref(self, case, metric, imu):
        """imu − the reference, from comparison.csv (its interval; an empty interval with n >= 2 is
        an exact difference), else paired here from summary.csv."""
        r = self.comp.get((case, metric, imu))
        if r and r.get("reference") == self.reference and (_num(r.get("seeds")) or 0) >= 2 and _num(r["diff"]) is not None:
            lo, hi, dd = _num(r["diff_ci95_low"]), _num(r["diff_ci95_high"]), _num(r["diff"])
            return dd, dd if lo is None else lo, dd if hi is None else hi, int(float(r["seeds"]))
        return self.pair(case, metric, imu, self.reference)

    def mean(self, case, imu, metric):
        v = list(self.values(case, imu, metric).values())
        return sum(v) / len(v) if v else None


def fmt_ci(ci, unit=""):
    m, lo, hi, n = ci
    return f"{m:+.4g} [{lo:+.4g}, {hi:+.4g}]{unit} (n = {n})"


def missing(d, need_imus, cases, what_cases):
    """What keeps a finding from being evaluated, or None."""
    gone = [i for i in need_imus if i not in d.imus]
    if gone:
        return "no " + ", ".join(f"`{i}`" for i in gone) + " variant in the directory"
    if not cases:
        return f"no {what_cases} in the directory"
    if len(d.seeds) < 2:
        return "fewer than 2 seeds (run with --seeds N, N >= 2)"
    return None


def verdict(lines, v, why=None):
    lines.append(f"Verdict: {v}" + (f" ({why})" if why else ""))
    lines.append("")
    return lines


def finding1(d):
    out = ["### Finding 1: control ON stabilises the model (fig. 16)", "",
           "Rule: per IMU flown, over every static OFF→ON case (`hold`) and seed, the 95 % interval of the mean of "
           "ln(`q_settled_rms_deg_s` / `q_off_rms_deg_s`) — the 0.2-2 Hz true pitch-rate RMS settled with the SAS ON "
           "against the same measure over the SAS-OFF interval of the same run — lies below 0 (the motion with the "
           "control ON is smaller) for every IMU: **reproduced**; above 0 for any: **contradicted**; otherwise "
           "**not reproduced**. The log ratio pools the wind speeds on one scale (the free motion grows with the wind).",
           ""]
    cases = d.cases(lambda r: r["input"] == "hold")
    miss = missing(d, [], cases, "static OFF→ON case (21-1..3)")
    if miss:
        return verdict(out, "not evaluated", miss)
    out += ["| IMU | case | OFF [deg/s] | ON settled [deg/s] |", "|---|---|---|---|"]
    pooled, absent = {}, []
    for imu in d.imus:
        for c in cases:
            on, off = d.values(c, imu, "q_settled_rms_deg_s"), d.values(c, imu, "q_off_rms_deg_s")
            both = [s for s in sorted(set(on) & set(off)) if on[s] > 0 and off[s] > 0]
            if not both:
                absent.append(f"{c}/{imu}")
                continue
            pooled.setdefault(imu, []).extend(math.log(on[s] / off[s]) for s in both)
            out.append(f"| {imu} | {c} | {d.mean(c, imu, 'q_off_rms_deg_s'):.4g} | {d.mean(c, imu, 'q_settled_rms_deg_s'):.4g} |")
    out.append("")
    if absent:
        return verdict(out, "not evaluated", "no OFF or settled window of 10 s in " + ", ".join(absent))
    out += ["| IMU | mean ln(ON/OFF), 95 % CI | ON/OFF |", "|---|---|---|"]
    below, above = True, False
    for imu, v in sorted(pooled.items()):
        ci = paired_ci(v)
        if ci is None:
            return verdict(out, "not evaluated", f"fewer than 2 static runs with {imu}")
        below, above = below and ci[2] < 0, above or ci[1] > 0
        out.append(f"| {imu} | {fmt_ci(ci)} | {math.exp(ci[0]):.3f} [{math.exp(ci[1]):.3f}, {math.exp(ci[2]):.3f}] |")
    out.append("")
    return verdict(out, CONTRADICTED if above else REPRODUCED if below else NOT_REPRODUCED)


def finding2(d):
    ref, fog = d.reference, "fog_analog"
    out = ["### Finding 2: the FOG's yaw-rate staircase reaches the rudder and moves the model", "",
           f"Rule: in every rudder case, with `{fog}` against `{ref}`: (a) the measured R is a staircase "
           f"(`{fog}`'s median step `meas_step_deg_s` at least {STAIRCASE_RATIO:g}× the reference's), (b) the rudder "
           "command follows it (`dr_cmd_step_on_deg`, the command's step weighted by step, Σ Δ²/Σ |Δ|, from the "
           f"re-engagement to the record's end: `{fog}`'s mean at least {COMMAND_STAIRCASE_RATIO:g}× the reference's "
           "and the paired 95 % interval above 0: it moves in the staircase's steps, not in command quanta) and (c) "
           "it moves the model (interval of `r_settled_rms_deg_s`, 0.2-2 Hz true yaw rate settled, above 0). All "
           "three in every case: **reproduced**; (c) below 0 in any: **contradicted**; otherwise **not reproduced**. "
           "The rudder's rate RMS is shown, not judged: the reference's own noise also drives the rudder.", ""]
    cases = d.cases(lambda r: r["surface"] == "rudder")
    miss = missing(d, [fog, ref], cases, "rudder case")
    if miss:
        return verdict(out, "not evaluated", miss)
    out += [f"| case | R step {fog} / {ref} [deg/s] | rudder step {fog} / {ref} [deg] | rudder step diff [deg] "
            "| r settled diff [deg/s] | rudder rate diff [deg/s] |",
            "|---|---|---|---|---|---|"]
    ok, contra = True, False
    for c in cases:
        sf, sr = d.mean(c, fog, "meas_step_deg_s"), d.mean(c, ref, "meas_step_deg_s")
        cf, cr = d.mean(c, fog, "dr_cmd_step_on_deg"), d.mean(c, ref, "dr_cmd_step_on_deg")
        step, r, rate = (d.vs_ref(c, m, fog) for m in ("dr_cmd_step_on_deg", "r_settled_rms_deg_s", "dr_rate_settled_rms_deg_s"))
        if None in (sf, sr, cf, cr, step, r, rate):
            return verdict(out, "not evaluated", f"no settled window or fewer than 2 paired seeds in {c}")
        stair = sf >= STAIRCASE_RATIO * sr
        follows = cf >= COMMAND_STAIRCASE_RATIO * cr and step[1] > 0
        ok = ok and stair and follows and r[1] > 0
        contra = contra or r[2] < 0
        out.append(f"| {c} | {sf:.3g} / {sr:.3g} | {cf:.3g} / {cr:.3g} | {fmt_ci(step)} | {fmt_ci(r)} | {fmt_ci(rate)} |")
    out.append("")
    return verdict(out, CONTRADICTED if contra else REPRODUCED if ok else NOT_REPRODUCED)


def finding3(d):
    ref, fog = d.reference, "fog_analog"
    out = ["### Finding 3: elevator 3211: alike in responsiveness, more oscillatory with the FOG", "",
           f"Rule: in every elevator 3211 case, `{fog}` against `{ref}`, paired over the seeds: responsiveness alike "
           f"(the 95 % interval of the transient peak `peak_transient_deg_s` inside ±{RESPONSIVE_PEAK:.0%} of the "
           f"reference's mean, and of `time_to_peak_s` inside ±{RESPONSIVE_TPEAK:g} s) and the settled motion more "
           "oscillatory (interval of `q_settled_rms_deg_s` above 0). Both in every case: **reproduced**; the settled "
           "interval below 0 or a responsiveness interval wholly outside its margin: **contradicted**; otherwise "
           "**not reproduced**.", ""]
    cases = d.cases(lambda r: r["surface"] == "elevator" and r["input"] == "3211")
    miss = missing(d, [fog, ref], cases, "elevator 3211 case")
    if miss:
        return verdict(out, "not evaluated", miss)
    out += ["| case | peak diff [deg/s] (margin) | time-to-peak diff [s] | q settled diff [deg/s] | θ settled diff [deg] |",
            "|---|---|---|---|---|"]
    ok, contra = True, False
    for c in cases:
        pk, tp, q, th = (d.vs_ref(c, m, fog) for m in ("peak_transient_deg_s", "time_to_peak_s", "q_settled_rms_deg_s",
                                                     "theta_settled_rms_deg"))
        ref_peak = d.mean(c, ref, "peak_transient_deg_s")
        if None in (pk, tp, q, th, ref_peak):
            return verdict(out, "not evaluated", f"no transient or settled window, or fewer than 2 paired seeds, in {c}")
        mp = RESPONSIVE_PEAK * abs(ref_peak)
        alike = -mp < pk[1] and pk[2] < mp and -RESPONSIVE_TPEAK < tp[1] and tp[2] < RESPONSIVE_TPEAK
        unlike = pk[1] > mp or pk[2] < -mp or tp[1] > RESPONSIVE_TPEAK or tp[2] < -RESPONSIVE_TPEAK
        ok = ok and alike and q[1] > 0
        contra = contra or unlike or q[2] < 0
        out.append(f"| {c} | {fmt_ci(pk)} (±{mp:.3g}) | {fmt_ci(tp)} | {fmt_ci(q)} | {fmt_ci(th)} |")
    out.append("")
    return verdict(out, CONTRADICTED if contra else REPRODUCED if ok else NOT_REPRODUCED)


def finding4(d):
    ref, fog, fix = d.reference, "fog_analog", "fog_14bit_1ms"
    out = ["### Finding 4: the remedy, about 14 bits and a 1 ms update", "",
           f"Rule: in every elevator 3211 case, `{fix}` brings the settled pitch motion back to the reference's: the "
           f"paired 95 % interval of `q_settled_rms_deg_s` against `{ref}` lies inside ±{REMEDY_MARGIN:.0%} of the "
           "reference's mean (equivalence by two one-sided tests at 2.5 % each), and its interval against "
           f"`{fog}` lies below 0. Both in every case: **reproduced**; the interval against `{ref}` wholly above the "
           f"margin, or against `{fog}` above 0: **contradicted**; otherwise **not reproduced**. Other variants "
           "flown are shown against the same margin.", ""]
    cases = d.cases(lambda r: r["surface"] == "elevator" and r["input"] == "3211")
    miss = missing(d, [fix, fog, ref], cases, "elevator 3211 case")
    if miss:
        return verdict(out, "not evaluated", miss)
    out += ["| case | variant | q settled vs reference [deg/s] | margin | equivalent |", "|---|---|---|---|---|"]
    ok, contra = True, False
    for c in cases:
        base = d.mean(c, ref, "q_settled_rms_deg_s")
        better = d.pair(c, "q_settled_rms_deg_s", fix, fog)
        if base is None or better is None:
            return verdict(out, "not evaluated", f"no settled window or fewer than 2 paired seeds in {c}")
        m = REMEDY_MARGIN * base
        for imu in [fix] + [i for i in d.imus if i not in (fix, ref)]:
            ci = d.vs_ref(c, "q_settled_rms_deg_s", imu)
            if ci is None:
                continue
            eq = -m < ci[1] and ci[2] < m
            out.append(f"| {c} | {imu} | {fmt_ci(ci)} | ±{m:.3g} | {'yes' if eq else 'no'} |")
            if imu == fix:
                ok = ok and eq and better[2] < 0
                contra = contra or ci[1] > m or better[1] > 0
        out.append(f"| {c} | {fix} − {fog} | {fmt_ci(better)} | | |")
    out.append("")
    return verdict(out, CONTRADICTED if contra else REPRODUCED if ok else NOT_REPRODUCED)


def finding5(d):
    fogs = [i for i in d.imus if i.startswith("fog")]
    out = ["### Finding 5: the FOG-IMU is usable inside the control loop", "",
           "Rule: every run of every FOG variant (`fog*`) ends `ok` without an envelope-guard re-engagement, and "
           "flies its settled window with the SAS ON (`q_settled_rms_deg_s` present): **reproduced**; a FOG run "
           "failed or tripped the guard: **contradicted**; a settled window missing: **not reproduced**.", ""]
    if not fogs:
        return verdict(out, "not evaluated", "no FOG variant in the directory")
    runs = [r for r in d.rows if r["imu"] in fogs]
    bad = [f"{r['case']}/{r['imu']}/s{r['seed']}" for r in runs
           if r["status"] != "ok" or str(r.get("guard_reengaged", "1")).strip() not in ("0", "false")]
    unsettled = [f"{r['case']}/{r['imu']}" for r in runs if _num(r.get("q_settled_rms_deg_s")) is None]
    worst = max(runs, key=lambda r: _num(r.get("q_settled_rms_deg_s")) or 0)
    out.append(f"{len(runs)} FOG runs ({', '.join(fogs)}; {len(d.cases(lambda r: True))} cases, {len(d.seeds)} seeds): "
               f"{len(bad)} not ok or guard-tripped{': ' + ', '.join(bad[:8]) if bad else ''}; "
               f"{len(unsettled)} without a settled window. Largest settled q RMS: "
               f"{_num(worst.get('q_settled_rms_deg_s')) or 0:.4g} deg/s ({worst['case']}, {worst['imu']}, seed {worst['seed']}).")
    out.append("")
    return verdict(out, CONTRADICTED if bad else NOT_REPRODUCED if unsettled else REPRODUCED)


def section(d):
    rd = RunDir(d)
    lines = ["## The memo's findings, as computed verdicts", "",
             f"Each finding's rule decides its verdict from this directory ({len(rd.rows)} runs, IMUs "
             f"{', '.join(rd.imus)}, {len(rd.seeds)} seeds, reference `{rd.reference}`). Intervals are paired 95 % "
             "Student-t intervals of the mean difference over the seeds (as in comparison.csv); metrics as defined in "
             "the README (\"Metrics\").", ""]
    for f in (finding1, finding2, finding3, finding4, finding5):
        lines += f(rd)
    return lines


if __name__ == "__main__":
    print("\n".join(section(sys.argv[1])))
