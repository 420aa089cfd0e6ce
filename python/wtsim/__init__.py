"""wtsim from Python: the simulator's outputs as pandas DataFrames, and its runs, trims and linear
models computed in-process by the C++ core (README "Python").

    import wtsim
    d = wtsim.load("results")                        # a `wtsim run` directory
    d.summary, d.comparison, d.history("19-03", "fog_analog")
    h = wtsim.simulate("config/table4.yaml", "19-03", "fog_analog", overrides={"sas.pitch.k_rate_s": 0.5})
    t = wtsim.trim("config/table4.yaml", 30.0)       # dict: wtsim trim's YAML keys
    lm = wtsim.linearize("config/table4.yaml", 35.0, sas=False)   # lm.A ... lm.modes

Units are in the column and key names, as in the files (deg, deg/s, m, N); the matrices of
`linearize` are in SI units (m, m/s, rad, rad/s), as `wtsim stability --matrices` writes them.

`overrides` is a dict of key path -> value, each applied as `--set key.path=value` is on the
command line: numbers at full precision, lists as [a,b], bools as true/false, strings as they are.
A config error raises ConfigError (a ValueError) with the loader's message: file:line:column, the
key path, what was expected and what was found.
"""
import json
import numbers
import os
import warnings

import numpy as np
import pandas as pd

from ._core import ConfigError, RunDirError
from . import _core

__version__ = _core.__version__
__all__ = ["ConfigError", "RunDirError", "RunDir", "LinearModel", "load", "simulate", "trim", "linearize"]


def _yaml_text(value):
    """A value as the text after `=` of a --set: what YAML reads back as the same value."""
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        return repr(float(value))  # the shortest text that reads back as the same double
    if isinstance(value, str):
        return value
    if value is None:
        return "null"  # the loader refuses it, with the key path
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k}: {_yaml_text(v)}" for k, v in value.items()) + "}"
    if isinstance(value, (list, tuple, np.ndarray)):
        return "[" + ",".join(_yaml_text(v) for v in value) + "]"
    raise TypeError(f"override value {value!r}: expected a number, bool, string, list or dict")


def _sets(overrides):
    """The --set texts of an overrides dict (None: none), in the dict's order."""
    if overrides is None:
        return []
    if not isinstance(overrides, dict):
        raise TypeError(f"overrides: expected a dict of key path -> value, found {type(overrides).__name__}")
    return [f"{key}={_yaml_text(value)}" for key, value in overrides.items()]


def _path(p):
    return os.fspath(p)


class RunDir:
    """A finished `wtsim run` (or `wtsim merge`) directory, checked as `wtsim identify` checks it:
    the manifest present and valid, every file it lists present with its SHA-256 (RunDirError
    otherwise).

    summary, comparison: DataFrames of summary.csv and comparison.csv (comparison None when the
    reference IMU was not flown); manifest: manifest.json as a dict."""

    def __init__(self, directory):
        self.path = _path(directory)
        _core.verify_run_dir(self.path)
        with open(os.path.join(self.path, "manifest.json")) as f:
            self.manifest = json.load(f)
        self.summary = _read_table(os.path.join(self.path, "summary.csv"))
        comparison = os.path.join(self.path, "comparison.csv")
        self.comparison = _read_table(comparison) if os.path.isfile(comparison) else None

    def history_file(self, case, imu, seed=1):
        """The run file of (case, imu) at global seed `seed` (None: the batch's first, its --seed),
        as the manifest lists it: runs/<case>__<imu>.csv, or runs/<case>__<imu>__s<seed>.csv when
        the batch flew several seeds. KeyError when the directory has no such run or no history."""
        if seed is None:
            seed = self.manifest["seed"]
        stem = f"runs/{case}__{imu}"
        for run in self.manifest["runs"]:
            if run["case"] == case and run["imu"] == imu and run["global_seed"] == seed:
                for name in run.get("files", {}):
                    if name in (stem + ".csv", f"{stem}__s{seed}.csv"):
                        return os.path.join(self.path, name)
                raise KeyError(f"{self.path}: run {case} x {imu} at seed {seed} has no time history (--no-history)")
        raise KeyError(f"{self.path}: no run {case} x {imu} at seed {seed} in the manifest")

    def history(self, case, imu, seed=1):
        """The time history of a run as a DataFrame (float64, the file's column names)."""
        return _read_history(self.history_file(case, imu, seed))

    def __repr__(self):
        return f"RunDir({self.path!r}: {len(self.summary)} runs)"


# Text columns of summary.csv and comparison.csv: read as text even where a value looks like a
# number (a case id "21" would otherwise become an integer).
_TEXT_COLUMNS = {"case": str, "imu": str, "reference": str, "surface": str, "input": str, "status": str,
                 "metric": str, "message": str}


def _read_table(path):
    with open(path) as f:
        header = f.readline().rstrip("\n").split(",")
    dtypes = {c: t for c, t in _TEXT_COLUMNS.items() if c in header}
    df = pd.read_csv(path, dtype=dtypes, keep_default_na=True, float_precision="round_trip")
    if "message" in df.columns:
        df["message"] = df["message"].fillna("")
    return df


def _read_history(path):
    return pd.read_csv(path, dtype=np.float64, float_precision="round_trip")


def load(directory):
    """A finished `wtsim run` directory: .summary, .comparison, .manifest, .history(case, imu)."""
    return RunDir(directory)


def simulate(config, case, imu, overrides=None, seed=1):
    """One run of `case` with sensor variant `imu`, as `wtsim run CONFIG --cases CASE --imu IMU
    --seed SEED` flies it (seed None: the config's run.seed, what `wtsim run` flies without --seed;
    the run's own seed is derived from the global seed and the case id). Returns its time history as a DataFrame
    with the run file's columns and, to the file's 9 digits, its values; attrs holds status,
    message, sim_s, global_seed and seed. A run that ends early (status not "ok") warns."""
    columns, data, info = _core.simulate(_path(config), str(case), str(imu), _sets(overrides),
                                         None if seed is None else int(seed))
    df = pd.DataFrame(data, columns=columns)
    df.attrs.update(info)
    if info["status"] != "ok":
        warnings.warn(f"run {case} x {imu}: {info['status']}: {info['message']}", RuntimeWarning, stacklevel=2)
    return df


def trim(config, wind_mps, overrides=None):
    """The trim at `wind_mps` with the SAS engaged, as `wtsim trim --wind` prints it: a dict with
    its keys (wind_mps, alpha_deg, beta_deg, phi_deg, theta_deg, psi_deg, de_deg, da_deg, dr_deg,
    x_m, y_m, z_m, T_<cable>_N, residual_max, iterations), the values at full precision."""
    return _core.trim(_path(config), float(wind_mps), _sets(overrides))


class LinearModel:
    """The linear model about a trim: A, B, C, D (numpy, SI units), the names of its states,
    inputs and outputs, and its modes as a DataFrame with `wtsim stability --format csv`'s columns
    (sas, model, imu, real_1_s, imag_rad_s, freq_hz, damping, mode, z_real, z_imag, z_period_s,
    clock, phase_fraction), one row per real eigenvalue or complex pair."""

    def __init__(self, d, wind_mps, sas):
        self.A, self.B, self.C, self.D = d["A"], d["B"], d["C"], d["D"]
        self.states, self.inputs, self.outputs = d["states"], d["inputs"], d["outputs"]
        self.step_disagreement = d["step_disagreement"]
        self.modes = pd.DataFrame(d["modes"])
        self.wind_mps, self.sas = wind_mps, sas

    def __repr__(self):
        return (f"LinearModel({len(self.states)} states, {len(self.inputs)} inputs, {len(self.outputs)} outputs, "
                f"wind {self.wind_mps} m/s, SAS {'on' if self.sas else 'off'})")


def linearize(config, wind_mps, sas=True, imu="ideal", overrides=None):
    """The linear model about the trim at `wind_mps`, as `wtsim stability` computes it.

    sas True: the continuous loop the SAS closes (the plant's 15 states and the law's position
    integrators int_z, int_y where in use; inputs are surface commands added to the law's), its
    modes those of `wtsim stability`'s `sas on, continuous` rows, then (imu not None) the sampled
    loop's with that sensor variant (`sas on, sampled` rows). sas False: the plant (its modes the
    `sas off, continuous` rows; imu is then not used)."""
    wind = float(wind_mps)
    d = _core.linearize(_path(config), wind, bool(sas), "" if imu is None else str(imu), _sets(overrides))
    return LinearModel(d, wind, bool(sas))
