"""tools/identify_spread on synthetic data, without flying (CTest: tools_identify_spread).

The statistics (tools/identify_spread_stats.py) on draws from known normals, each expectation
derived from the draw's own distribution; then the script end to end with a stand-in for wtsim
that writes identify.csv files of known spread, one seed failing.
"""
import csv
import math
import os
import subprocess
import sys
import tempfile
import textwrap
import unittest

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tools"))
import identify_spread_stats as st  # noqa: E402

SCRIPT = os.path.join(ROOT, "tools", "identify_spread")


class Statistics(unittest.TestCase):
    def test_a_hand_computed_derivative(self):
        # x = 1, 2, 3, 4: mean 2.5, sample variance (2.25 + 0.25 + 0.25 + 2.25) / 3 = 5/3; standard
        # errors all 1, so ratio = sqrt(5/3); true 2: bias 0.5, bias_z = 0.5 / 1, bias_t = 0.5 /
        # (sqrt(5/3) / sqrt(4)).
        s = st.derivative_stats([1, 2, 3, 4], [1, 1, 1, 1], 2.0)
        self.assertEqual(s["n_seeds"], 4)
        self.assertAlmostEqual(s["mean_estimate"], 2.5, places=14)
        self.assertAlmostEqual(s["spread"], math.sqrt(5 / 3), places=14)
        self.assertAlmostEqual(s["ratio"], math.sqrt(5 / 3), places=14)
        self.assertAlmostEqual(s["bias_z"], 0.5, places=14)
        self.assertAlmostEqual(s["bias_t"], 0.5 / (math.sqrt(5 / 3) / 2), places=14)
        # Errors -1, 0, 1, 2: mean square 6 / 4.
        self.assertAlmostEqual(s["rms_error_z"], math.sqrt(1.5), places=14)

    def test_the_accuracy_of_two_methods_is_compared_on_what_both_identify(self):
        # Seed rows (derivative, estimate, se, true, identifiable): a identifies x and y, b y and z;
        # in common only y: a's |error| 10 % (1.1 against 1), b's 30 % (1.3).
        a = [("x", 2.0, 0.1, 1.0, True), ("y", 1.1, 0.1, 1.0, True), ("z", 5.0, 0.1, 1.0, False)]
        b = [("x", 9.0, 0.1, 1.0, False), ("y", 1.3, 0.1, 1.0, True), ("z", 1.0, 0.1, 1.0, True)]
        ea, eb, n = st.mean_abs_error_pct(a, b)
        self.assertEqual(n, 1)
        self.assertAlmostEqual(ea, 10.0, places=12)
        self.assertAlmostEqual(eb, 30.0, places=12)
        self.assertEqual(st.mean_abs_error_pct(a, [("q", 1.0, 0.1, 1.0, True)]), (None, None, 0))
        # Paired differences 1, 2, 3, 4 (a = b + d, b anything): mean 2.5; every resample's mean lies
        # in [1, 4], and with 2000 resamples of 4 the 95 % percentile interval is well inside and
        # around 2.5 (its standard error sqrt(1.25 / 4) = 0.56: the interval about ±1.1).
        base = [7.0, -3.0, 0.5, 100.0]
        mean, lo, hi = st.paired_difference([x + d for x, d in zip(base, (1, 2, 3, 4))], base)
        self.assertAlmostEqual(mean, 2.5, places=12)
        self.assertTrue(1.0 <= lo < 2.5 < hi <= 4.0, (lo, hi))
        self.assertLess(abs((hi - lo) / 2 - 1.96 * math.sqrt(1.25 / 4)), 0.35)

    # J independent derivatives over n seeds, each estimate normal with standard deviation sigma_j
    # and reported standard error c sigma_j: ratio_j^2 = s_j^2 / (c sigma_j)^2, so pooled^2 =
    # chi2(J (n - 1)) / (J (n - 1)) / c^2, mean 1 / c^2 and standard deviation sqrt(2 / (J (n - 1)))
    # / c^2; pooled's own standard deviation is then about sqrt(1 / (2 J (n - 1))) / c. With n = 50
    # and J = 20 that is 0.0226 / c: the tolerance is five of those.
    N, J = 50, 20

    def draws(self, se_factor, seed):
        rng = np.random.default_rng(seed)
        sigma = np.linspace(0.001, 2.0, self.J)  # scales of very different derivatives
        est = 3.0 + rng.standard_normal((self.N, self.J)) * sigma
        se = np.tile(se_factor * sigma, (self.N, 1))
        return est, se

    def pooled_sd(self, c):
        return math.sqrt(1 / (2 * self.J * (self.N - 1))) / c

    def test_honest_standard_errors_give_a_pooled_ratio_near_one(self):
        est, se = self.draws(1.0, 1)
        self.assertLess(abs(st.pooled_ratio(est, se) - 1.0), 5 * self.pooled_sd(1.0))

    def test_standard_errors_half_the_scatter_give_a_pooled_ratio_near_two(self):
        est, se = self.draws(0.5, 2)
        self.assertLess(abs(st.pooled_ratio(est, se) - 2.0), 2.0 * 5 * self.pooled_sd(1.0))

    def test_the_bootstrap_interval_brackets_the_estimate_with_the_width_chi_square_predicts(self):
        est, se = self.draws(1.0, 3)
        pooled = st.pooled_ratio(est, se)
        lo, hi = st.bootstrap_interval(est, se, resamples=2000, rng_seed=20)
        self.assertLess(lo, pooled)
        self.assertGreater(hi, pooled)
        # Independent derivatives: the 95 % interval is about 2 x 1.96 standard deviations wide;
        # the percentile bootstrap of a standard deviation is rougher than that, so a factor 2.
        expected = 2 * 1.96 * self.pooled_sd(1.0)
        self.assertGreater(hi - lo, expected / 2)
        self.assertLess(hi - lo, expected * 2)
        # Fixed RNG seed: the same interval again, to the bit.
        self.assertEqual((lo, hi), st.bootstrap_interval(est, se, resamples=2000, rng_seed=20))

    def test_a_bias_of_half_a_standard_error_gives_bias_z_one_half(self):
        # n = 400 draws of N(true + 0.5 sigma, sigma), se = sigma: bias_z = (mean - true) / sigma
        # has standard deviation 1 / sqrt(400) = 0.05; tolerance four of those.
        rng = np.random.default_rng(4)
        sigma, true = 0.2, -1.0
        x = true + 0.5 * sigma + sigma * rng.standard_normal(400)
        s = st.derivative_stats(x, np.full(400, sigma), true)
        self.assertLess(abs(s["bias_z"] - 0.5), 4 * 0.05)
        self.assertLess(abs(s["bias_t"] - 0.5 * math.sqrt(400)), 4.0)  # t's standard deviation is about 1
        # Mean square error sigma^2 (1 + 0.5^2): rms_error_z = sqrt(1.25), its own standard
        # deviation about sqrt(2 (1 + 2 x 0.25) / 400) / (2 sqrt(1.25)) = 0.0387; four of those.
        self.assertLess(abs(s["rms_error_z"] - math.sqrt(1.25)), 4 * 0.0387)

    def test_chi_square_quantiles_match_the_tables(self):
        # Abramowitz & Stegun table 26.8 / any chi-square table: 49 degrees of freedom 31.555 and
        # 70.222 at 2.5 % and 97.5 %; 1 degree of freedom, 95 %: 1.95996^2 = 3.8415.
        self.assertAlmostEqual(st.chi2_quantile(0.025, 49), 31.555, places=3)
        self.assertAlmostEqual(st.chi2_quantile(0.975, 49), 70.222, places=3)
        self.assertAlmostEqual(st.chi2_quantile(0.95, 1), 1.959964 ** 2, places=4)
        lo, hi = st.chi2_ratio_interval(1.0, 49)
        self.assertAlmostEqual(lo, math.sqrt(49 / 70.222), places=4)
        self.assertAlmostEqual(hi, math.sqrt(49 / 31.555), places=4)

    def test_the_band_rules(self):
        self.assertEqual(st.accepted(1.0, 0.9, 1.1), {"point_within_0.8_1.25": 1, "interval_overlaps_0.8_1.25": 1,
                                                      "interval_within_0.8_1.25": 1})
        self.assertEqual(st.accepted(1.3, 1.2, 1.4), {"point_within_0.8_1.25": 0, "interval_overlaps_0.8_1.25": 1,
                                                      "interval_within_0.8_1.25": 0})
        self.assertEqual(st.accepted(1.5, 1.3, 1.7), {"point_within_0.8_1.25": 0, "interval_overlaps_0.8_1.25": 0,
                                                      "interval_within_0.8_1.25": 0})


# A stand-in for wtsim: `run` writes DIR/manifest.json with the seed (and fails for seed 3);
# `identify` writes identify.csv for two methods, three derivatives each, one estimate per
# derivative drawn from N(true, sigma) with the seed and given to both methods, the reported
# standard error sigma for equation error and sigma / 2 for output error; Cn_da has information but
# is never identifiable, Cl_da has no information.
FAKE_WTSIM = textwrap.dedent("""\
    #!/usr/bin/python3
    import json, os, random, sys
    args = sys.argv[1:]
    out = args[args.index("--out") + 1]
    if args[0] == "run":
        seed = int(args[args.index("--seed") + 1])
        if seed == 3:
            sys.exit(1)
        os.makedirs(out, exist_ok=True)
        json.dump({"seed": seed}, open(os.path.join(out, "manifest.json"), "w"))
        sys.exit(0)
    seed = json.load(open(os.path.join(args[1], "manifest.json")))["seed"]
    assert "--all-estimates" in args
    rng = random.Random(seed)
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "identify.csv"), "w") as f:
        f.write("imu,method,derivative,estimate,std_error,true_value,identifiable\\n")
        for name, true, sigma, ident in (("Cm_q", -8.0, 0.1, 1), ("Cm_alpha", -1.2, 0.01, 1),
                                         ("Cn_da", 0.01, 0.001, 0)):
            x = rng.gauss(true, sigma)
            for method, c in (("equation_error", 1.0), ("output_error", 0.5)):
                f.write(f"ideal,{method},{name},{x!r},{c * sigma!r},{true},{ident}\\n")
        for method in ("equation_error", "output_error"):
            f.write(f"ideal,{method},Cl_da,,,0.1,0\\n")
    """)


class Script(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory(prefix="wtsim-identify-spread-")
        self.fake = os.path.join(self.tmp.name, "fake_wtsim")
        with open(self.fake, "w") as f:
            f.write(FAKE_WTSIM)
        os.chmod(self.fake, 0o755)

    def tearDown(self):
        self.tmp.cleanup()

    def study(self, out, *extra):
        return subprocess.run([sys.executable, SCRIPT, "--out", out, "--wtsim", self.fake, *extra],
                              capture_output=True, text=True)

    def read(self, path):
        with open(path, newline="") as f:
            return list(csv.DictReader(f))

    def test_a_failing_seed_is_recorded_and_left_out_and_the_output_is_deterministic(self):
        a, b = os.path.join(self.tmp.name, "a"), os.path.join(self.tmp.name, "b")
        r = self.study(a, "--seeds", "12", "--jobs", "2")
        self.assertEqual(r.returncode, 0, r.stderr)
        seeds = self.read(os.path.join(a, "seeds.csv"))
        self.assertEqual([s["seed"] for s in seeds], [str(k) for k in range(1, 13)])
        self.assertEqual(seeds[2]["status"], "run failed")
        self.assertEqual(seeds[2]["run_rc"], "1")
        self.assertEqual(sum(s["status"] == "ok" for s in seeds), 11)
        summary = {(s["method"], s["derivatives"]): s for s in self.read(os.path.join(a, "spread_summary.csv"))}
        # Two identifiable derivatives (Cm_q, Cm_alpha); Cn_da joins them among the estimated, and
        # Cl_da, without a number, is in neither.
        self.assertEqual(summary[("equation_error", "identifiable")]["n_derivatives"], "2")
        self.assertEqual(summary[("equation_error", "estimated")]["n_derivatives"], "3")
        self.assertEqual(summary[("equation_error", "estimated")]["n_seeds"], "11")
        # Output error has the same estimates with half the standard error: every ratio, and so
        # the pooled one and its bootstrap interval (the same resamples), exactly doubled, to the
        # six digits of the CSV.
        for key in ("pooled_ratio", "ci_low", "ci_high"):
            for subset in ("identifiable", "estimated"):
                ee = float(summary[("equation_error", subset)][key])
                oe = float(summary[("output_error", subset)][key])
                self.assertAlmostEqual(oe / ee, 2.0, delta=2e-5, msg=f"{key} {subset}")
        spread = {(s["method"], s["derivative"]): s for s in self.read(os.path.join(a, "spread.csv"))}
        self.assertEqual(spread[("equation_error", "Cl_da")]["n_seeds"], "0")
        self.assertEqual(spread[("equation_error", "Cl_da")]["ratio"], "")
        self.assertEqual(spread[("equation_error", "Cn_da")]["n_identifiable"], "0")
        self.assertEqual(spread[("equation_error", "Cn_da")]["in_estimated_set"], "1")
        self.assertEqual(spread[("equation_error", "Cn_da")]["in_identifiable_set"], "0")
        # The same estimates, so the same errors: output error against equation error differs by 0.
        acc = {(r["method_a"], r["method_b"]): r for r in self.read(os.path.join(a, "accuracy.csv"))}
        oe_ee = acc[("output_error", "equation_error")]
        self.assertEqual(oe_ee["n_seeds"], "11")
        self.assertEqual(float(oe_ee["difference_pct"]), 0.0)
        self.assertEqual(oe_ee["mean_abs_error_pct_a"], oe_ee["mean_abs_error_pct_b"])
        # Same inputs, same bytes, whatever --jobs.
        r = self.study(b, "--seeds", "12", "--jobs", "1")
        self.assertEqual(r.returncode, 0, r.stderr)
        for name in ("seeds.csv", "spread.csv", "spread_summary.csv", "accuracy.csv", "spread.md"):
            with open(os.path.join(a, name), "rb") as fa, open(os.path.join(b, name), "rb") as fb:
                self.assertEqual(fa.read(), fb.read(), name)

    def test_bad_options_exit_2(self):
        out = os.path.join(self.tmp.name, "bad")
        for extra in (["--seeds", "1"], ["--seeds", "x"], ["--jobs", "0"], ["--seed", "-1"],
                      ["--config", os.path.join(self.tmp.name, "none.yaml")]):
            r = self.study(out, *extra)
            self.assertEqual(r.returncode, 2, extra)
            self.assertIn("identify_spread: error:", r.stderr)
        r = subprocess.run([sys.executable, SCRIPT, "--seeds", "3"], capture_output=True, text=True)
        self.assertEqual(r.returncode, 2)  # no --out
        r = subprocess.run([sys.executable, SCRIPT, "--out", out, "--wtsim", os.path.join(self.tmp.name, "none")],
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 2)
        r = subprocess.run([sys.executable, SCRIPT, "--help"], capture_output=True, text=True)
        self.assertEqual(r.returncode, 0)
        self.assertIn("--seeds", r.stdout)


if __name__ == "__main__":
    unittest.main()
