"""The statistics of tools/identify_spread: does a method's reported standard error match the
spread of its estimates over independent seeds?

For one method and one derivative flown with n seeds, the estimates x_1..x_n and their reported
standard errors s_1..s_n:

  spread   = sample standard deviation of x (n - 1 in the denominator)
  mean_se  = mean of s
  ratio    = spread / mean_se          (1 for an honest standard error, 2 for one half too small)
  bias_z   = (mean x - true) / mean_se (the bias in units of one estimate's standard error)
  bias_t   = (mean x - true) / (spread / sqrt(n))  (the bias's own t statistic)
  rms_error_z = sqrt(mean (x - true)^2) / mean_se  (the error an estimate actually has, in its
             reported standard errors: 1 for honest and unbiased; about sqrt(ratio^2 + bias_z^2))

A method's pooled ratio is the RMS over its derivatives of their ratios, sqrt(mean_j ratio_j^2);
its interval is a percentile bootstrap over seeds: the seeds drawn with replacement (the same
draw for every derivative, so that their correlation through the shared records is kept), the
pooled ratio recomputed, 2.5 % and 97.5 % of the resampled values. For one derivative with
normal estimates and mean_se taken as exact, (n - 1) ratio_hat^2 / ratio^2 is chi-square with
n - 1 degrees of freedom, which gives ratio_hat's analytic interval (chi2_ratio_interval).

Standard library and numpy only; the bootstrap draws come from Python's random.Random with a
fixed seed (its integer draws do not depend on the numpy version), so the output is the same
bytes for the same inputs.
"""
import math
import random

import numpy as np

ACCEPT_LOW, ACCEPT_HIGH = 0.8, 1.25  # the accepted band of the pooled ratio


def derivative_stats(estimates, std_errors, true_value):
    """Per-derivative figures of one method over n >= 2 seeds: a dict with n_seeds,
    mean_estimate, spread, mean_std_error, ratio, bias_z, bias_t, rms_error_z."""
    x = np.asarray(estimates, dtype=float)
    s = np.asarray(std_errors, dtype=float)
    n = x.size
    if n < 2 or s.size != n:
        raise ValueError("derivative_stats needs at least two seeds and one standard error per estimate")
    mean = float(np.mean(x))
    spread = float(np.std(x, ddof=1))
    mean_se = float(np.mean(s))
    bias = mean - true_value
    return {
        "n_seeds": n,
        "mean_estimate": mean,
        "spread": spread,
        "mean_std_error": mean_se,
        "ratio": spread / mean_se if mean_se > 0 else math.inf,
        "bias_z": bias / mean_se if mean_se > 0 else math.inf,
        "bias_t": bias / (spread / math.sqrt(n)) if spread > 0 else (0.0 if bias == 0 else math.inf),
        "rms_error_z": float(np.sqrt(np.mean((x - true_value) ** 2))) / mean_se if mean_se > 0 else math.inf,
    }


def ratios(est, se):
    """Per-column ratio spread / mean se of a seeds x derivatives pair of arrays."""
    est = np.asarray(est, dtype=float)
    se = np.asarray(se, dtype=float)
    return np.std(est, axis=0, ddof=1) / np.mean(se, axis=0)


def pooled_ratio(est, se):
    """RMS over derivatives (columns) of spread / mean se; est and se are seeds x derivatives."""
    r = ratios(est, se)
    return float(np.sqrt(np.mean(r * r)))


def bootstrap_interval(est, se, resamples=2000, rng_seed=20, level=0.95):
    """Percentile bootstrap interval of pooled_ratio over seeds (rows): each resample draws n rows
    with replacement, the same rows for every column. Returns (low, high)."""
    est = np.asarray(est, dtype=float)
    se = np.asarray(se, dtype=float)
    n = est.shape[0]
    if n < 2:
        raise ValueError("bootstrap_interval needs at least two seeds")
    rng = random.Random(rng_seed)
    values = np.empty(resamples)
    for b in range(resamples):
        rows = [rng.randrange(n) for _ in range(n)]
        e = est[rows]
        # A draw of one seed n times has no spread: its ratio is 0, a legitimate (if rare) value.
        values[b] = pooled_ratio(e, se[rows])
    values.sort()
    alpha = (1.0 - level) / 2.0
    return float(_quantile_sorted(values, alpha)), float(_quantile_sorted(values, 1.0 - alpha))


def _quantile_sorted(v, p):
    """Linear-interpolation quantile of a sorted array (numpy's default method, written out so
    that the result does not depend on the numpy version)."""
    h = (len(v) - 1) * p
    lo = math.floor(h)
    hi = min(lo + 1, len(v) - 1)
    return v[lo] + (h - lo) * (v[hi] - v[lo])


def _gamma_p(a, x):
    """Regularised lower incomplete gamma function P(a, x) (series below a + 1, continued
    fraction above; Numerical Recipes 6.2)."""
    if x <= 0:
        return 0.0
    gln = math.lgamma(a)
    if x < a + 1.0:
        term = total = 1.0 / a
        ap = a
        for _ in range(10000):
            ap += 1.0
            term *= x / ap
            total += term
            if abs(term) < abs(total) * 1e-15:
                break
        return total * math.exp(-x + a * math.log(x) - gln)
    tiny = 1e-300
    b = x + 1.0 - a
    c = 1.0 / tiny
    d = 1.0 / b
    h = d
    for i in range(1, 10000):
        an = -i * (i - a)
        b += 2.0
        d = an * d + b
        d = tiny if abs(d) < tiny else d
        c = b + an / c
        c = tiny if abs(c) < tiny else c
        d = 1.0 / d
        delta = d * c
        h *= delta
        if abs(delta - 1.0) < 1e-15:
            break
    return 1.0 - math.exp(-x + a * math.log(x) - gln) * h


def chi2_cdf(x, dof):
    return _gamma_p(dof / 2.0, x / 2.0)


def chi2_quantile(p, dof):
    """The p-quantile of chi-square with dof degrees of freedom, by bisection on chi2_cdf."""
    if not 0.0 < p < 1.0:
        raise ValueError("chi2_quantile needs 0 < p < 1")
    lo, hi = 0.0, max(1.0, dof)
    while chi2_cdf(hi, dof) < p:
        hi *= 2.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if chi2_cdf(mid, dof) < p:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def chi2_ratio_interval(ratio_hat, dof, level=0.95):
    """Interval of a true ratio sigma / se from ratio_hat = s / se with s a sample standard
    deviation of dof degrees of freedom (dof = n - 1 for one derivative over n seeds), se exact:
    dof ratio_hat^2 / ratio^2 ~ chi2(dof)."""
    alpha = (1.0 - level) / 2.0
    return (ratio_hat * math.sqrt(dof / chi2_quantile(1.0 - alpha, dof)),
            ratio_hat * math.sqrt(dof / chi2_quantile(alpha, dof)))


def accepted(pooled, low, high):
    """The band rules, as 1/0: point estimate inside [0.8, 1.25]; interval overlapping it;
    interval entirely inside it."""
    return {
        "point_within_0.8_1.25": int(ACCEPT_LOW <= pooled <= ACCEPT_HIGH),
        "interval_overlaps_0.8_1.25": int(low <= ACCEPT_HIGH and high >= ACCEPT_LOW),
        "interval_within_0.8_1.25": int(ACCEPT_LOW <= low and high <= ACCEPT_HIGH),
    }


def paired_difference(a, b, resamples=2000, rng_seed=20, level=0.95):
    """Mean of a − b over paired seeds with its percentile bootstrap interval (the pairs resampled
    together, so what the seeds share cancels). Returns (mean, low, high)."""
    d = [x - y for x, y in zip(a, b)]
    n = len(d)
    if n < 2:
        raise ValueError("paired_difference needs at least two seeds")
    rng = random.Random(rng_seed)
    values = sorted(sum(d[rng.randrange(n)] for _ in range(n)) / n for _ in range(resamples))
    alpha = (1.0 - level) / 2.0
    return sum(d) / n, float(_quantile_sorted(values, alpha)), float(_quantile_sorted(values, 1.0 - alpha))


def mean_abs_error_pct(rows_a, rows_b):
    """Per seed, the mean |estimate − true| / |true| in % of method a and of method b over the
    derivatives both identify in that seed. rows_*: [(derivative, estimate, std_error, true,
    identifiable)] of one seed. Returns (mean_a, mean_b, n_common); n_common 0 gives (None, None, 0)."""
    b = {d: (e, t) for d, e, _, t, ok in rows_b if ok and e is not None and t != 0}
    common = [(d, e, t) for d, e, _, t, ok in rows_a if ok and e is not None and t != 0 and d in b]
    if not common:
        return None, None, 0
    ea = sum(abs(e - t) / abs(t) for _, e, t in common) * 100 / len(common)
    eb = sum(abs(b[d][0] - t) / abs(t) for d, _, t in common) * 100 / len(common)
    return ea, eb, len(common)
