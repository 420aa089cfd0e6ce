"""The report's AHRS section (issue 21): whether an on-board FOG-AHRS (a variant whose attitude chain
is of type ahrs) holds the model as well as the vertical gyro over the Table 4 cases flown, with
paired statistics over the cases and seeds from summary.csv, and which of its errors dominates.
Every figure is read from the directory; the rules and margins are stated with them.
Usage as a module: ahrs.section(DIR) returns the report's lines; as a script: ahrs.py DIR prints them."""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from findings import RunDir, _num, paired_ci, fmt_ci  # noqa: E402  tools/plots/findings.py

# The AHRS variants of config/sensors.yaml and the VG variant with the same gyro chain, which
# isolates the AHRS: (AHRS variant, its VG twin, what differs in the gyro).
PAIRS = [("fog_ahrs", "fog_analog", "the OFG-3's 8-bit, 5 ms analog path; complementary filter"),
         ("fog_ahrs_kalman", "fog_analog", "the same gyros; Kalman filter"),
         ("fog_ahrs_14bit_1ms", "fog_14bit_1ms", "the memo's remedy, 14 bit and 1 ms; complementary filter")]
IDEAL_AHRS = "ahrs_ideal_imu"  # ideal gyros and accelerometers (at the JA-5's place) feeding the AHRS
IDEAL_AHRS_CM = "ahrs_ideal_imu_at_cm"  # the same with the accelerometers at the centre of mass
# "As well as the VG": the paired 95 % interval of the relative change of each loop metric lies
# below this margin (the same ±15 % as finding 4's "equivalent"), and every run is ok.
HOLD_MARGIN = 0.15
LOOP_METRICS = [("osc_index_deg_s", "settled RMS rate of the test axis"), ("max_offset_m", "largest offset"),
                ("max_attitude_deg", "largest attitude excursion")]
ERROR_METRICS = [("attitude_error_rms_deg", "RMS"), ("attitude_error_peak_deg", "peak"),
                 ("attitude_error_settled_rms_deg", "settled RMS"), ("attitude_error_input_rms_deg", "during the input")]


def _pairs(rd, metric, a, b, relative=False):
    """Differences a − b (or (a − b)/|b|) over the (case, seed) pairs where both are ok."""
    va = {(r["case"], r["seed"]): _num(r.get(metric)) for r in rd.rows if r["imu"] == a and r["status"] == "ok"}
    vb = {(r["case"], r["seed"]): _num(r.get(metric)) for r in rd.rows if r["imu"] == b and r["status"] == "ok"}
    out = []
    for k in sorted(set(va) & set(vb)):
        x, y = va[k], vb[k]
        if x is None or y is None:
            continue
        if relative:
            if y == 0:
                continue
            out.append((x - y) / abs(y))
        else:
            out.append(x - y)
    return out


def _mean(rd, imu, metric, pred=lambda r: True):
    v = [_num(r.get(metric)) for r in rd.rows if r["imu"] == imu and pred(r)]
    v = [x for x in v if x is not None]
    return sum(v) / len(v) if v else None


def _rms(rd, imu, metric):
    v = [_num(r.get(metric)) for r in rd.rows if r["imu"] == imu]
    v = [x for x in v if x is not None]
    return math.sqrt(sum(x * x for x in v) / len(v)) if v else None


def drift_share(d):
    """fog_ahrs's gyro drift through its complementary filter, b τ (the filter's steady error for a
    bias b, models/sensors/ahrs.hpp), b the Gauss-Markov σ of its gyro chain, from the run's own
    configuration (config.resolved.yaml); None when that is not at hand."""
    path = os.path.join(d, "config.resolved.yaml")
    try:
        import yaml
        with open(path) as f:
            cfg = yaml.safe_load(f)
        v = cfg["imus"]["fog_ahrs"]
        a = v["vertical_gyro"]
        if a.get("type") != "ahrs" or a.get("filter", "complementary") != "complementary":
            return None
        tau = float(a.get("tilt_tau_s", 10.0))
        sigmas = [max(st["gauss_markov"]["sigma_deg_s"]) for st in v["gyro"]["stages"]
                  if st.get("type") == "error_model" and "gauss_markov" in st]
        if not sigmas:
            return None
        b = max(sigmas)
        return ("the OFG-3's drift (Table 2's ±10 deg/h)", b * tau,
                f"analytic: its Gauss-Markov σ {b:.3g} deg/s times `fog_ahrs`'s τ = {tau:g} s, from config.resolved.yaml")
    except (OSError, ImportError, KeyError, TypeError, ValueError):
        return None


def section(d):
    rd = RunDir(d)
    ahrs = [a for a, _, _ in PAIRS if a in rd.imus] + [i for i in (IDEAL_AHRS, IDEAL_AHRS_CM) if i in rd.imus]
    md = ["## AHRS: the on-board FOG-AHRS against the vertical gyro", "",
          "The memo's future work (sec. 4): attitude and heading from the IMU's own gyros and accelerometers "
          "(strapdown, levelled by the measured specific force, heading aided by the ground tracker; "
          "models/sensors/ahrs.hpp), no vertical gyro. `attitude_error_*_deg`: the largest of |φ, θ, ψ measured − "
          "true| of what the control computer read (README \"Metrics\").", ""]
    if not ahrs:
        return md + ["No AHRS variant (`" + "`, `".join(a for a, _, _ in PAIRS) + "`) was flown in this directory.", ""]
    if "attitude_error_rms_deg" not in (rd.rows[0] if rd.rows else {}):
        return md + ["This directory's summary.csv has no attitude_error columns (written before them).", ""]
    ncases = len({r["case"] for r in rd.rows})
    md += [f"Attitude error per variant, mean over the {ncases} cases flown ({len(rd.seeds)} seed(s)), deg:", "",
           "| IMU | attitude | " + " | ".join(w for _, w in ERROR_METRICS) + " | runs ok |",
           "|---|---|" + "---|" * (len(ERROR_METRICS) + 1)]
    shown = ahrs + [v for _, v, _ in PAIRS if v in rd.imus] + [i for i in ("conventional", "ideal") if i in rd.imus]
    for imu in dict.fromkeys(shown):
        runs = [r for r in rd.rows if r["imu"] == imu]
        kind = "AHRS" if imu in ahrs else "VG" if imu != "ideal" else "truth"
        cells = [(lambda m: "n/a" if m is None else f"{m:.3g}")(_mean(rd, imu, k)) for k, _ in ERROR_METRICS]
        ok = sum(1 for r in runs if r["status"] == "ok" and str(r.get("guard_reengaged", "0")) in ("0", "false"))
        md.append(f"| {imu} | {kind} | " + " | ".join(cells) + f" | {ok}/{len(runs)} |")
    md.append("")

    md += [f"**Does the AHRS hold the model as well as the VG?** Rule: against the VG variant with the same gyro "
           f"chain, paired over every (case, seed) both flew `ok`, the 95 % interval of the mean relative change of "
           f"each loop metric ({', '.join(f'`{k}`' for k, _ in LOOP_METRICS)}) lies below +{HOLD_MARGIN:.0%}, and "
           "no AHRS run failed or tripped the envelope guard: **as well**; else **not as well**, naming the metric.", ""]
    for a, v, what in PAIRS:
        if a not in rd.imus:
            continue
        if v not in rd.imus:
            md += [f"- `{a}` ({what}): its VG twin `{v}` was not flown here; not evaluated.", ""]
            continue
        bad = [f"{r['case']}/s{r['seed']}" for r in rd.rows if r["imu"] == a and
               (r["status"] != "ok" or str(r.get("guard_reengaged", "0")) not in ("0", "false"))]
        worse, lines = [], []
        for k, what_k in LOOP_METRICS:
            ci = paired_ci(_pairs(rd, k, a, v, relative=True))
            if ci is None:
                lines.append(f"  - {what_k} (`{k}`): fewer than 2 pairs")
                continue
            if ci[2] > HOLD_MARGIN:
                worse.append(k)
            lines.append(f"  - {what_k} (`{k}`): relative change {fmt_ci((100 * ci[0], 100 * ci[1], 100 * ci[2], ci[3]), ' %')}")
        err = paired_ci(_pairs(rd, "attitude_error_rms_deg", a, v))
        if err:
            lines.append(f"  - attitude error RMS, AHRS − VG: {fmt_ci(err, ' deg')}")
        verdict = "not as well" if bad or worse else "as well"
        why = (f"{len(bad)} run(s) not ok or guard-tripped: {', '.join(bad[:6])}" if bad else "") + \
              ("; " if bad and worse else "") + (f"worse in {', '.join(worse)}" if worse else "")
        md += [f"- `{a}` against `{v}` ({what}): **{verdict}**" + (f" ({why})" if why else "")] + lines
        sweep = [c for c in sorted({r["case"] for r in rd.rows if r.get("input") == "alpha_sweep"})]
        if sweep:
            e = _mean(rd, a, "attitude_error_rms_deg", lambda r: r["case"] in sweep)
            if e is not None:
                md.append(f"  - α-sweeps ({', '.join(sweep)}), where the attitude follows the changing trim: attitude "
                          f"error RMS {e:.3g} deg")
        md.append("")

    # Which error dominates: the variants differ in one error source each, and RMS errors of
    # independent sources add in quadrature.
    md += ["**Which error dominates.** The AHRS variants differ in one source each, and independent errors add in "
           "quadrature over the record (RMS over all runs of a variant):", ""]
    e_fog, e_rem, e_id, e_cm = (_rms(rd, i, "attitude_error_rms_deg")
                                for i in ("fog_ahrs", "fog_ahrs_14bit_1ms", IDEAL_AHRS, IDEAL_AHRS_CM))
    shares = []
    if e_cm is not None:
        shares.append(("the cable modes' acceleration of the centre of mass, through the levelling", e_cm,
                       f"`{IDEAL_AHRS_CM}`: ideal gyros, ideal accelerometers at the CM (and the tracker's heading)"))
    if e_id is not None and e_cm is not None:
        shares.append(("the accelerometers' lever arm (ω̇ × r, ω × (ω × r) at the JA-5's place)",
                       math.sqrt(max(e_id ** 2 - e_cm ** 2, 0)), f"`{IDEAL_AHRS}` less `{IDEAL_AHRS_CM}`"))
    elif e_id is not None:
        shares.append(("the model's own accelerations (cable modes, lever arm) through the levelling", e_id,
                       f"`{IDEAL_AHRS}`: ideal gyros and accelerometers, so its error is the levelling's (and the tracker's)"))
    if e_rem is not None:
        rest = math.sqrt(max(e_rem ** 2 - (e_id or 0) ** 2, 0))
        below = e_id is not None and e_rem <= e_id
        shares.append(("the remedy's gyro (drift, 14-bit steps, 1 ms)" + ("" if e_id is not None else " with the accelerations"),
                       rest, f"`fog_ahrs_14bit_1ms`{' less the accelerations' if e_id is not None else ''}"
                       + ("; its total is no larger than theirs here, so this share is not resolved" if below else "")))
    if e_fog is not None and e_rem is not None:
        shares.append(("the OFG-3's 8-bit quantisation (0.78 deg/s) and 5 ms update", math.sqrt(max(e_fog ** 2 - e_rem ** 2, 0)),
                       "`fog_ahrs` less `fog_ahrs_14bit_1ms` (the same drift)"))
    drift = drift_share(d)
    if drift:
        shares.append(drift)
    for what, v, how in shares:
        md.append(f"- {what}: {v:.3g} deg ({how})")
    if shares:
        top = max(shares, key=lambda s: s[1])
        md += ["", f"Dominant: {top[0]} ({top[1]:.3g} deg RMS)."]
    md.append("")
    return md


if __name__ == "__main__":
    print("\n".join(section(sys.argv[1])))
