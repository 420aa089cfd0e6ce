#!/usr/bin/env python3
"""The documentation's tables of figures, regenerated from the commands that produce them.

Each table sits between `<!-- table:NAME -->` and `<!-- /table:NAME -->` in README.md or in one of
the files under docs/, and is rebuilt here from `wtsim spec`, `stability`, `trim`, `run`,
`identify`, `plan`, `gains` and the report's AHRS section on the default config, so the
documentation quotes no figure the current code does not print. Each table NAME is looked for in every file given; it must be found exactly
once across them.

  tools/readme_tables.py WTSIM [FILE.md...]          rewrite the tables in place
  tools/readme_tables.py WTSIM [FILE.md...] --check  exit 1 naming each table that differs

FILE.md defaults to README.md. The default config is config/table4.yaml of the tree that holds
the first file (its own directory or the nearest parent with config/table4.yaml).

Exit code 2: a command failed, or a marker is missing, unpaired or found more than once.
"""
import csv
import io
import os
import re
import subprocess
import sys
import tempfile

WINDS = (30, 35, 40)
LOOPS = ("pitch", "roll", "yaw")
SHIPPED = ("conventional", "fog_analog", "fog_analog_eq15", "fog_digital", "fog_14bit_1ms", "fog_14bit_5ms",
           "fog_8bit_1ms", "table1", "ideal")
CHAINS = ("gyro", "accel", "vertical_gyro", "position", "heading")


class Tables:
    def __init__(self, wtsim, config, scratch):
        self.wtsim, self.config, self.scratch = wtsim, config, scratch
        self.flown = {}

    def call(self, *args):
        p = subprocess.run([self.wtsim, *args], capture_output=True, text=True)
        if p.returncode != 0:
            raise SystemExit(f"readme_tables: wtsim {' '.join(args)} exited {p.returncode}: {p.stderr.strip()[-2000:]}")
        return p.stdout

    def identified(self, imus, turbulence_pct, method):
        """identify.csv rows of the response cases flown with seed 1 (each directory flown once)."""
        key = (imus, turbulence_pct, method)
        if key not in self.flown:
            d = os.path.join(self.scratch, f"id{len(self.flown)}")
            sets = [] if turbulence_pct is None else [f"--set=tunnel.turbulence.intensity_pct={turbulence_pct}"]
            self.call("run", self.config, "--cases", "19-*,20-*,23-*", "--imu", imus, "--seed", "1", "--jobs", "2",
                      "--out", d, *sets)
            self.call("identify", d, "--method", method, "--no-ranking", *sets)
            with open(os.path.join(d, "identify", "identify.csv"), newline="") as f:
                self.flown[key] = list(csv.DictReader(f))
        return self.flown[key]

    def csv(self, *args):
        p = subprocess.run([self.wtsim, *args, self.config, "--format", "csv"], capture_output=True, text=True)
        if p.returncode != 0:
            raise SystemExit(f"readme_tables: wtsim {' '.join(args)} exited {p.returncode}: {p.stderr.strip()}")
        return list(csv.DictReader(io.StringIO(p.stdout)))

    def modes(self, wind, imus="ideal", sets=()):
        return self.csv("stability", "--wind", str(wind), "--imu", imus, *sets)

    def margins(self, wind, imus, sets=()):
        return self.csv("stability", "--margins", "--wind", str(wind), "--imu", imus, *sets)

    def trim(self, wind):
        p = subprocess.run([self.wtsim, "trim", self.config, "--wind", str(wind)], capture_output=True, text=True)
        if p.returncode != 0:
            raise SystemExit(f"readme_tables: wtsim trim --wind {wind} exited {p.returncode}: {p.stderr.strip()}")
        return {k.strip(): v.strip() for k, v in (ln.split(":", 1) for ln in p.stdout.splitlines() if ":" in ln)}


def g(x, digits=3):
    """A figure at `digits` significant digits, as the tables print it."""
    return f"{float(x):.{digits}g}"


def governed(r):
    # as sim/analysis/stability.cpp governed(): every mode but the cable's (and the servos', which
    # are real and so never the least damped oscillatory one)
    return "cable" not in r["mode"] and "surge" not in r["mode"] and r["mode"] != "servo"


def oscillatory(r):
    return float(r["imag_rad_s"]) > 0


def least_damped(rows):
    rows = [r for r in rows if governed(r) and oscillatory(r)]
    return min(rows, key=lambda r: float(r["damping"])) if rows else None


def mode_text(r):
    return f"{r['mode']} {g(r['freq_hz'])} Hz, ζ = {g(r['damping'])}"


def spec(t):
    rows = t.csv("spec", "--imu", "all")
    by = {}
    for r in rows:
        by.setdefault(r["imu"], {})[r["item"]] = r
    items = [("rate_range", "range deg/s"), ("rate_accuracy", "accuracy %FS"), ("rate_resolution", "resolution deg/s (D/A)"),
             ("rate_resolution_read", "read deg/s (computer)"), ("rate_sensitivity", "V/100 deg/s"),
             ("gain_10hz", "gain 10 Hz %"), ("phase_10hz", "phase 10 Hz rad"), ("accel_resolution", "accel resolution µG (D/A)"),
             ("accel_resolution_read", "read µG (computer)")]
    first = next(iter(by.values()))
    out = ["| variant | " + " | ".join(h for _, h in items) + " |", "|---" * (len(items) + 1) + "|",
           "| required | " + " | ".join(g(first[k]["required"]) for k, _ in items) + " |"]
    for imu, v in by.items():
        cells = [("n/a" if v[k]["pass"] == "n/a" else g(v[k]["measured"])) for k, _ in items]
        out.append(f"| {imu} | " + " | ".join(cells) + " |")
    return out


def margin_table(t):
    imus = ("fog_analog", "conventional", "fog_14bit_1ms", "fog_digital")
    rows = t.margins(35, ",".join(imus))
    cont = {r["loop"]: r for r in rows if r["model"] == "continuous"}
    # a random clock's mean row; a variant whose clocks are all given has one row
    samp = {(r["loop"], r["imu"]): r for r in rows if r["model"] == "sampled" and r["clock"] in ("mean", "given")}
    out = ["| loop | crossover Hz | continuous PM | " + " | ".join(imus) + " | fog_analog delay margin |",
           "|---" * (len(imus) + 4) + "|"]
    for lp in LOOPS:
        cells = [f"{g(samp[(lp, i)]['phase_margin_deg'])}°" for i in imus]
        out.append(f"| {lp} | {g(cont[lp]['crossover_hz'], 2)} | {g(cont[lp]['phase_margin_deg'])}° | " + " | ".join(cells)
                   + f" | {g(samp[(lp, 'fog_analog')]['delay_margin_ms'])} ms |")
    return out


def clock_table(t):
    locked = [f"--set=imus.fog_analog.{c}.clock.phase_s=0" for c in CHAINS]
    free = {(r["loop"], r["clock"]): r for r in t.margins(35, "fog_analog") if r["model"] == "sampled"}
    lock = {r["loop"]: r for r in t.margins(35, "fog_analog", locked) if r["model"] == "sampled"}
    out = ["| loop | locked (φ = 0) | free-running, mean | free-running, worst | cost of the free clock, mean / worst |",
           "|---|---|---|---|---|"]
    for lp in LOOPS:
        a, m, w = (float(x["phase_margin_deg"]) for x in (lock[lp], free[(lp, "mean")], free[(lp, "worst")]))
        out.append(f"| {lp} | {g(a)}° | {g(m)}° | {g(w)}° | {g(a - m, 2)}° / {g(a - w, 2)}° |")
    return out


def sas_modes(t):
    out = ["| wind | SAS off: least damped governed mode | SAS off: divergent real modes | SAS on: least damped governed mode | cable modes (SAS on) |",
           "|---|---|---|---|---|"]
    for v in WINDS:
        rows = [r for r in t.modes(v) if r["model"] == "continuous"]
        off = [r for r in rows if r["sas"] == "off"]
        on = [r for r in rows if r["sas"] == "on"]
        real = [f"{r['mode']} {float(r['real_1_s']):+.2f} 1/s" for r in off
                if governed(r) and not oscillatory(r) and float(r["real_1_s"]) > 0]
        cable = [f"{r['mode']} {g(r['freq_hz'])} Hz ζ {g(r['damping'], 2)}" for r in on if not governed(r) and oscillatory(r)]
        out.append(f"| {v} m/s | {mode_text(least_damped(off))} | {', '.join(real) or 'none'} | "
                   f"{mode_text(least_damped(on))} | {'; '.join(cable)} |")
    return out


def sampled_floor(t):
    out = ["| variant | least damped governed mode, mean clock | wind | worst clock | wind |", "|---|---|---|---|---|"]
    per = {}
    for v in WINDS:
        for r in t.modes(v, ",".join(SHIPPED)):
            if r["model"] != "sampled" or not governed(r) or not oscillatory(r):
                continue
            kind = "worst" if r["clock"] == "worst" else "mean"  # "given": both
            for k in ((kind,) if r["clock"] != "given" else ("mean", "worst")):
                best = per.get((r["imu"], k))
                if best is None or float(r["damping"]) < float(best[0]["damping"]):
                    per[(r["imu"], k)] = (r, v)
    for imu in SHIPPED:
        (m, vm), (w, vw) = per[(imu, "mean")], per[(imu, "worst")]
        out.append(f"| {imu} | {mode_text(m)} | {vm} m/s | {mode_text(w)} | {vw} m/s |")
    return out


def pretension(t):
    out = ["| front pre-tension | SAS on, 30 m/s, continuous | SAS on, 40 m/s, `fog_digital` sampled (mean clock) |",
           "|---|---|---|"]
    for n in (1950, 2100, 2150, 2250):
        sets = [f"--set=cables.front.pretension_N={n}"]
        c30 = least_damped([r for r in t.modes(30, "ideal", sets) if r["model"] == "continuous" and r["sas"] == "on"])
        d40 = least_damped([r for r in t.modes(40, "fog_digital", sets) if r["model"] == "sampled" and r["clock"] == "mean"])
        label = f"{n} N (default)" if n == 2150 else f"{n} N"
        out.append(f"| {label} | {mode_text(c30)} | {mode_text(d40)} |")
    return out


def trim_table(t):
    out = ["| wind | α | elevator | front cable | rear cable |", "|---|---|---|---|---|"]
    for v in (30, 35, 40.4):
        r = t.trim(v)
        out.append(f"| {v} m/s | {g(r['alpha_deg'])}° | {g(r['de_deg'])}° | {g(r['T_front_N'], 4)} N | {g(r['T_rear_N'], 3)} N |")
    return out


def id_summary(rows, imu, method):
    """identifiable of all, mean |error| and worst over the identifiable, as `wtsim identify` prints."""
    r = [x for x in rows if x["imu"] == imu and x["method"] == method]
    ok = [x for x in r if x["identifiable"] == "1"]
    if not ok:
        return f"0 of {len(r)}"
    worst = max(ok, key=lambda x: abs(float(x["error_pct"])))
    mean = sum(abs(float(x["error_pct"])) for x in ok) / len(ok)
    return f"{len(ok)} of {len(r)}, {mean:.2f} %, {abs(float(worst['error_pct'])):.2f} % ({worst['derivative']})"


def identify_table(t):
    imus = "ideal,table1,fog_analog"
    turb = t.identified(imus, None, "both")
    still = t.identified(imus, 0, "equation-error")
    out = ["| variant | equation error, default turbulence | output error, default turbulence | equation error, no turbulence |",
           "|---|---|---|---|"]
    for imu in imus.split(","):
        out.append(f"| {imu} | {id_summary(turb, imu, 'equation_error')} | {id_summary(turb, imu, 'output_error')} | "
                   f"{id_summary(still, imu, 'equation_error')} |")
    corr = {x["derivative"]: x for x in still if x["imu"] == "ideal" and x["method"] == "equation_error"}
    out += ["", f"With the ideal IMU in still air, the largest correlation of Cm_q with another regressor is "
                f"{float(corr['Cm_q']['max_correlation']):.3f} (with {corr['Cm_q']['correlated_with']})."]
    return out


def identify_turbulence(t):
    out = ["| turbulence | identifiable | worst identifiable | Cn_r: error, relative standard error |", "|---|---|---|---|"]
    for pct in (0.3, 0.1, 0.03, 0.01, 0):
        rows = [x for x in t.identified("ideal", pct, "equation-error") if x["method"] == "equation_error"]
        ok = [x for x in rows if x["identifiable"] == "1"]
        worst = max(ok, key=lambda x: abs(float(x["error_pct"])))
        cn = next(x for x in rows if x["derivative"] == "Cn_r")
        rel = 100 * float(cn["relative_std_error"])
        cn_text = (f"{abs(float(cn['error_pct'])):.2f} %, {rel:.2g} %" if cn["identifiable"] == "1"
                   else f"not identifiable (relative standard error {rel:.2g} %)")
        label = f"{pct:g} %" + (" (default)" if pct == 0.3 else "") if pct else "none"
        out.append(f"| {label} | {len(ok)} of {len(rows)} | {abs(float(worst['error_pct'])):.2f} % ({worst['derivative']}) "
                   f"| {cn_text} |")
    return out


def identify_filter_error(t):
    """The three methods on the ideal IMU's records in the default turbulence."""
    rows = t.identified("ideal", None, "all")
    out = ["| method | identifiable, mean and worst \\|error\\| | rms and max \\|z\\| = \\|estimate − true\\| / standard error |",
           "|---|---|---|"]
    for m in ("equation_error", "output_error", "filter_error"):
        ok = [x for x in rows if x["imu"] == "ideal" and x["method"] == m and x["identifiable"] == "1"]
        z = [(float(x["estimate"]) - float(x["true_value"])) / float(x["std_error"]) for x in ok]
        zt = f"{(sum(v * v for v in z) / len(z)) ** 0.5:.2f}, {max(abs(v) for v in z):.2f}" if z else "-"
        out.append(f"| {m.replace('_', ' ')} | {id_summary(rows, 'ideal', m)} | {zt} |")
    fe = {x["derivative"]: x for x in rows if x["method"] == "filter_error"}
    out_of_reach = [d for d, x in fe.items() if x["identifiable"] != "1"]
    out += ["", "Out of the filter-error method's reach here: " + ", ".join(
        f"{d} ({fe[d]['reason']})" for d in out_of_reach) + "."]
    noise = {}
    for x in fe.values():
        noise.setdefault(x["axis"] in ("CL", "Cm") and "longitudinal" or "lateral", (x["gust_scale"], x["rate_noise_rad_s_rts"]))
    out += ["", "Process noise the likelihood chose: " + "; ".join(
        f"{ax}, gusts at {float(g):.3g} of the configured intensity and {float(r):.3g} (rad/s)/√s on the rate equations"
        for ax, (g, r) in sorted(noise.items())) + "."]
    return out


def plan_table(t):
    """Cn_r's predicted bound: the Table 4 rudder 3211 and the proposed multisine, once and twice pooled."""
    d = os.path.join(t.scratch, "plan")
    t.call("plan", t.config, "--cases", "20-03", "--imu", "ideal,fog_analog", "--out", d + "/t4")
    ms = os.path.join(os.path.dirname(t.config), "multisine.yaml")
    t.call("plan", ms, "--cases", "ms-lat", "--imu", "ideal,fog_analog", "--out", d + "/ms")
    t.call("plan", ms, "--cases", "ms-lat", "--imu", "ideal,fog_analog", "--records", "2", "--out", d + "/ms2")
    out = ["| case | input | records | IMU | Cn_r bound (1 σ) | Cl_p bound | CY_beta bound | Cl_beta bound | Cn_beta bound |",
           "|---|---|---|---|---|---|---|---|---|"]
    for sub, case, what in (("t4", "20-03", "rudder 3211, 1.5 deg, 0.22 s"),
                            ("ms", "ms-lat", "rudder + aileron multisine, 3.8 deg, 40 s"),
                            ("ms2", "ms-lat", "rudder + aileron multisine, 3.8 deg, 40 s")):
        with open(os.path.join(d, sub, "plan.csv"), newline="") as f:
            rows = list(csv.DictReader(f))
        for imu in ("ideal", "fog_analog"):
            b = {x["derivative"]: float(x["crb_relative_pct"]) for x in rows if x["imu"] == imu}
            n = next(x["records"] for x in rows if x["imu"] == imu)
            out.append(f"| {case} | {what} | {n} | {imu} | {b['Cn_r']:.3g} % | {b['Cl_p']:.3g} % | {b['CY_beta']:.3g} % "
                       f"| {b['Cl_beta']:.3g} % | {b['Cn_beta']:.3g} % |")
    return out


def multisine_flown(t):
    """The proposed lateral multisine flown with the FOG-IMU over seeds 1-6: does each record stay in
    the envelope (no guard re-engagement), and how far does the attitude go."""
    d = os.path.join(t.scratch, "multisine")
    ms = os.path.join(os.path.dirname(t.config), "multisine.yaml")
    t.call("run", ms, "--cases", "ms-lat", "--imu", "fog_analog", "--seeds", "6", "--out", d)
    with open(os.path.join(d, "summary.csv"), newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["case"] == "ms-lat"]
    seeds = sorted(int(r["seed"]) for r in rows)
    ok = sum(r["status"] == "ok" for r in rows)
    trips = sum(r["guard_reengaged"] == "1" for r in rows)
    att = [float(r["max_attitude_deg"]) for r in rows]
    return ["| case | IMU | seeds | runs ok | guard re-engaged | largest attitude from trim |",
            "|---|---|---|---|---|---|",
            f"| ms-lat | fog_analog | {seeds[0]}-{seeds[-1]} | {ok} of {len(rows)} | {trips} of {len(rows)} "
            f"| {min(att):.1f} to {max(att):.1f} deg |"]


def rig_alternatives(t):
    """The SAS-off modes of the cable geometries the default was chosen against (docs/defaults.md "Default
    rig"), at 35 m/s: the least stable governed mode, or why there is none to show."""
    alts = [("default: front clamped at the CM station, rear through an eyelet", []),
            ("front through a sliding eyelet at the CM station", ["--set=cables.front.kind=pulley"]),
            ("front through a sliding eyelet 0.8 m ahead of the CM",
             ["--set=cables.front.kind=pulley", "--set=cables.front.attach_m=[-1.10,0,0]"]),
            ("front clamped 0.2 m ahead of the CM", ["--set=cables.front.attach_m=[-1.70,0,0]"]),
            ("front clamped 0.15 m behind the CM", ["--set=cables.front.attach_m=[-2.05,0,0]"]),
            ("rear clamped too", ["--set=cables.rear.kind=fixed"])]
    out = ["| geometry (`--set`) | SAS off, 35 m/s: least stable governed mode |", "|---|---|"]
    for label, sets in alts:
        p = subprocess.run([t.wtsim, "stability", t.config, "--wind", "35", "--imu", "ideal", "--format", "csv", *sets],
                           capture_output=True, text=True)
        if p.returncode != 0:
            why = p.stderr.strip().splitlines()[-1].removeprefix("wtsim stability: ") if p.stderr.strip() else f"exit {p.returncode}"
            out.append(f"| {label} | no trim to linearise about: {why} |")
            continue
        rows = [r for r in csv.DictReader(io.StringIO(p.stdout))
                if r["sas"] == "off" and r["model"] == "continuous" and governed(r)]
        r = max(rows, key=lambda r: float(r["real_1_s"]))
        kind = f"{g(r['freq_hz'])} Hz, ζ = {g(r['damping'])}" if oscillatory(r) else "real"
        out.append(f"| {label} | {r['mode']}, Re s = {float(r['real_1_s']):+.3g} 1/s ({kind}) |")
    return out


def gains_table(t):
    """`wtsim gains` on the default config: the onset of the delay's cost per variant, and the
    roll loop (where the delay costs most) at the grid's whole scales."""
    d = os.path.join(t.scratch, "gains")
    t.call("gains", t.config, "--out", d, "--format", "csv")
    with open(os.path.join(d, "gains.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    with open(os.path.join(d, "gains_summary.csv"), newline="") as f:
        summary = list(csv.DictReader(f))
    f1 = lambda v: f"{float(v):.1f}"  # noqa: E731
    f3 = lambda v: f"{float(v):.3f}"  # noqa: E731
    out = [f"`wtsim gains` (default config, {rows[0]['wind_mps']} m/s, reference `{summary[0]['reference']}`, "
           "variants at their rule clock):", "",
           "| variant | onset | loop | PM there, reference | PM there, variant | ζ reference | ζ variant (mode) "
           "| ζ < 0.2 from s = (variant / reference) |",
           "|---|---|---|---|---|---|---|---|"]
    for s in summary:
        floor = f"{s['below_floor_scale'] or '–'} / {s['reference_below_floor_scale'] or '–'}"
        if s["onset_scale"]:
            out.append(f"| `{s['imu']}` ({s['clock']}) | s = {s['onset_scale']} | {s['loop']} | "
                       f"{f1(s['reference_phase_margin_deg'])}° | {f1(s['phase_margin_deg'])}° | "
                       f"{f3(s['reference_min_governed_damping'])} ({s['reference_min_governed_mode']}) | "
                       f"{f3(s['min_governed_damping'])} ({s['min_governed_mode']}) | {floor} |")
        else:
            out.append(f"| `{s['imu']}` ({s['clock']}) | {s['verdict']} | | | | | | {floor} |")
    imus = list(dict.fromkeys(r["imu"] for r in rows))
    clock = {i: ("worst" if any(r["imu"] == i and r["clock"] == "worst" for r in rows) else "given") for i in imus}
    scales = sorted({float(r["gain_scale"]) for r in rows if float(r["gain_scale"]).is_integer()})
    out += ["", "Roll-loop phase margin [deg] / least governed ζ against the scale:", "",
            "| s | " + " | ".join(f"`{i}` ({clock[i]})" for i in imus) + " |", "|---|" + "---|" * len(imus)]
    for sc in scales:
        cells = []
        for i in imus:
            r = next(r for r in rows if float(r["gain_scale"]) == sc and r["imu"] == i and r["clock"] == clock[i]
                     and r["loop"] == "roll")
            cells.append(f"{f1(r['phase_margin_deg'])} / {f3(r['min_governed_damping'])}")
        out.append(f"| {sc:g} | " + " | ".join(cells) + " |")
    return out


def ahrs_answer(t):
    """The report's AHRS section (tools/plots/ahrs.py) on Table 4 flown with seed 1: the AHRS
    variants, their VG twins and the ideal-sensor AHRS variants that split the error."""
    d = os.path.join(t.scratch, "ahrs")
    t.call("run", t.config, "--imu", "fog_analog,fog_14bit_1ms,fog_ahrs,fog_ahrs_kalman,fog_ahrs_14bit_1ms,"
           "ahrs_ideal_imu,ahrs_ideal_imu_at_cm", "--seed", "1", "--jobs", "2", "--no-history", "--quiet", "--out", d)
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "plots"))
    import ahrs  # noqa: E402  tools/plots/ahrs.py
    lines = ahrs.section(d)
    # The section's own heading and introduction are the report's; the README has its own.
    first = next(i for i, x in enumerate(lines) if x.startswith("Attitude error per variant"))
    out = lines[first:]
    while out and not out[-1].strip():
        out.pop()
    return out


GENERATORS = {"spec": spec, "margins": margin_table, "clock_margins": clock_table, "sas_modes": sas_modes,
              "sampled_floor": sampled_floor, "pretension": pretension, "trim": trim_table,
              "identify": identify_table, "rig_alternatives": rig_alternatives, "gains": gains_table, "identify_turbulence": identify_turbulence,
              "identify_filter_error": identify_filter_error, "plan": plan_table, "multisine_flown": multisine_flown, "ahrs": ahrs_answer}


def tree_root(path):
    """The directory holding config/table4.yaml at or above the file's own."""
    d = os.path.dirname(os.path.abspath(path))
    while True:
        if os.path.isfile(os.path.join(d, "config", "table4.yaml")):
            return d
        up = os.path.dirname(d)
        if up == d:
            return os.path.dirname(os.path.abspath(path))
        d = up


def main(argv):
    args = [a for a in argv[1:] if a != "--check"]
    check = "--check" in argv[1:]
    if not args or args[0] in ("-h", "--help"):
        print(__doc__.strip())
        return 0 if args else 2
    wtsim = args[0]
    files = list(dict.fromkeys(args[1:])) or ["README.md"]
    texts = {}
    for path in files:
        with open(path, encoding="utf-8") as f:
            texts[path] = f.read()
    root = tree_root(files[0])
    # every marker paired, and each table once across the files, before any command runs
    where = {}
    for name in GENERATORS:
        pat = re.compile(rf"(<!-- table:{name} -->\n)(.*?)(<!-- /table:{name} -->)", re.S)
        for path, text in texts.items():
            pairs = len(pat.findall(text))
            opens, closes = text.count(f"<!-- table:{name} -->"), text.count(f"<!-- /table:{name} -->")
            if opens != pairs or closes != pairs:
                print(f"readme_tables: {path}: table {name}: {opens} <!-- table:{name} --> and {closes} "
                      f"<!-- /table:{name} --> markers, {pairs} of them paired", file=sys.stderr)
                return 2
            where.setdefault(name, []).extend([path] * pairs)
        if len(where.get(name, [])) != 1:
            print(f"readme_tables: {', '.join(files)}: table {name}: expected one <!-- table:{name} --> ... "
                  f"<!-- /table:{name} --> pair, found {len(where.get(name, []))}"
                  + (f" (in {', '.join(where[name])})" if where.get(name) else ""), file=sys.stderr)
            return 2
    scratch = tempfile.TemporaryDirectory(prefix="wtsim-readme-")
    t = Tables(wtsim, os.path.join(root, "config", "table4.yaml"), scratch.name)
    stale = []
    for name, make in GENERATORS.items():
        path = where[name][0]
        pat = re.compile(rf"(<!-- table:{name} -->\n)(.*?)(<!-- /table:{name} -->)", re.S)
        found = pat.findall(texts[path])
        body = "\n" + "\n".join(make(t)) + "\n\n"  # blank lines: the table is its own block
        if found[0][1] != body:
            stale.append((path, name))
            texts[path] = pat.sub(lambda m: m.group(1) + body + m.group(3), texts[path])
    if check:
        for path, name in stale:
            print(f"readme_tables: {path}: table {name} is not what the code prints (tools/readme_tables.py "
                  f"{wtsim} {' '.join(files)} rewrites it)", file=sys.stderr)
        return 1 if stale else 0
    for path in dict.fromkeys(p for p, _ in stale):
        tmp = path + ".tmp"
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(texts[path])
        os.replace(tmp, path)
    print(f"readme_tables: {len(stale)} of {len(GENERATORS)} tables rewritten"
          + (f": {', '.join(f'{n} ({p})' for p, n in stale)}" if stale else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
