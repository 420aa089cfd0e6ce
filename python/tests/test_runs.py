"""wtsim.load and wtsim.simulate against the files `wtsim run` writes.

The CLI is the independent reference: simulate() must give the run file's columns and, formatted as
the CSV writer formats a number (9 significant digits, -0 as 0), its every cell; load() must read
the same files back, and the summary's figures must follow from the history it summarises."""
import csv
import math
import os
import threading

import numpy as np
import pytest

import wtsim
from conftest import CONFIG, cli


def cell(v, digits=9):
    """A number as sim/io/csv.cpp's format_number writes it: "%.*g", -0 as 0, nan, inf, -inf."""
    if math.isnan(v):
        return "nan"
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    if v == 0:
        return "0"
    return "%.*g" % (digits, v)


def read_cells(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def assert_same_cells(df, path):
    """Every value of `df` printed as the CSV prints it equals the file's text; the first
    difference of each column is named."""
    header, rows = read_cells(path)
    assert list(df.columns) == header
    assert len(df) == len(rows), f"{len(df)} rows in memory, {len(rows)} in {path}"
    values = df.to_numpy()
    bad = []
    for j, name in enumerate(header):
        for i, row in enumerate(rows):
            if cell(values[i, j]) != row[j]:
                bad.append(f"{name} row {i}: {cell(values[i, j])} != {row[j]}")
                break
    assert not bad, "; ".join(bad)


def test_simulate_gives_the_run_file_of_the_cli(run_dir):
    # Same config, case, IMU and (default) seed as the CLI's run: the same rows.
    h = wtsim.simulate(CONFIG, "19-03", "ideal")
    assert h.attrs["status"] == "ok"
    assert h.attrs["global_seed"] == 1  # config/run.yaml leaves run.seed at 1
    assert_same_cells(h, os.path.join(run_dir, "runs", "19-03__ideal.csv"))
    # 20 s at 200 Hz, both ends included (config: duration_s 20, run.log_rate_hz 200).
    assert len(h) == 4001
    assert h["t_s"].iloc[-1] == pytest.approx(20.0)


def test_simulate_with_a_seed_gives_the_seeded_run_file(seeds_dir):
    d = wtsim.load(seeds_dir)
    path = d.history_file("19-03", "ideal", seed=2)
    assert os.path.basename(path) == "19-03__ideal__s2.csv"  # sim/run_dir.hpp run_file with a seed
    h2 = wtsim.simulate(CONFIG, "19-03", "ideal", seed=2)
    assert_same_cells(h2, path)
    # The seed reaches the turbulence: seed 1 flies another gust history.
    h1 = d.history("19-03", "ideal", seed=1)
    assert not np.array_equal(h1["ug_mps"].to_numpy(), h2["ug_mps"].to_numpy())
    assert list(d.summary["seed"]) == [1, 2]
    # seed None is the config's run.seed, as `wtsim run` without --seed flies it.
    h = wtsim.simulate(CONFIG, "19-03", "ideal", overrides={"run.seed": 2}, seed=None)
    assert h.attrs["global_seed"] == 2
    assert np.array_equal(h.to_numpy(), h2.to_numpy())


def test_simulate_applies_overrides_as_set_does(tmp_path):
    sets = {"tunnel.turbulence.intensity_pct": 0, "cases[3].amplitude_deg": 2.5}
    out = tmp_path / "out"
    cli("run", CONFIG, "--cases", "19-03", "--imu", "ideal", "--out", out,
        "--set", "tunnel.turbulence.intensity_pct=0", "--set", "cases[3].amplitude_deg=2.5")
    h = wtsim.simulate(CONFIG, "19-03", "ideal", overrides=sets)
    assert_same_cells(h, os.path.join(out, "runs", "19-03__ideal.csv"))
    # Smooth flow: the gust columns are zero throughout.
    assert (h[["ug_mps", "vg_mps", "wg_mps"]] == 0).all().all()
    # The 3211's largest step is its amplitude (case 19-03 is the config's fourth case).
    assert h["input_deg"].abs().max() == pytest.approx(2.5)


def test_load_gives_the_files_cell_for_cell(run_dir):
    # summary.csv and the run file read back: every number printed as the CSV prints it is the
    # file's text, every text cell the same text, an empty cell NaN (or "" for the message).
    d = wtsim.load(run_dir)
    header, rows = read_cells(os.path.join(run_dir, "summary.csv"))
    assert list(d.summary.columns) == header and len(d.summary) == len(rows)
    for (_, got), row in zip(d.summary.iterrows(), rows):
        for name, text in zip(header, row):
            v = got[name]
            if isinstance(v, str):
                assert v == text, (name, v, text)
            elif text == "":
                assert math.isnan(v), (name, v)
            else:
                assert cell(float(v)) == text, (name, v, text)
    for imu in ("ideal", "conventional"):
        assert_same_cells(d.history("19-03", imu), os.path.join(run_dir, "runs", f"19-03__{imu}.csv"))


def test_load_reads_summary_comparison_and_manifest(run_dir):
    d = wtsim.load(run_dir)
    assert d.manifest["seeds"] == 1 and len(d.manifest["runs"]) == 2
    s = d.summary.set_index("imu")
    assert list(s.index) == ["conventional", "ideal"]  # sorted by case, IMU, seed
    assert (s["case"] == "19-03").all() and (s["status"] == "ok").all()
    # The summary's peak true pitch rate is the largest |q| of the history (both from the same
    # rows; the file holds 9 digits).
    for imu in ("ideal", "conventional"):
        h = d.history("19-03", imu)
        assert s.loc[imu, "peak_q_deg_s"] == pytest.approx(h["q_deg_s"].abs().max(), rel=1e-8)
    # comparison.csv: ideal against the reference conventional; with one seed the means are the
    # summary's values and diff their difference.
    c = d.comparison.set_index("metric")
    assert (c["imu"] == "ideal").all() and (c["reference"] == "conventional").all()
    row = c.loc["peak_q_deg_s"]
    assert row["seeds"] == 1
    assert row["mean"] == pytest.approx(s.loc["ideal", "peak_q_deg_s"], rel=1e-8)
    assert row["reference_mean"] == pytest.approx(s.loc["conventional", "peak_q_deg_s"], rel=1e-8)
    assert row["diff"] == pytest.approx(row["mean"] - row["reference_mean"], rel=1e-6, abs=1e-9)


def test_load_refuses_an_unfinished_directory(run_dir, tmp_path):
    (tmp_path / "runs").mkdir()
    with pytest.raises(wtsim.RunDirError, match="manifest"):
        wtsim.load(tmp_path)
    with pytest.raises(KeyError, match="no run 19-03 x fog_analog"):
        wtsim.load(run_dir).history("19-03", "fog_analog")


def test_runs_on_two_threads_give_the_same_rows_as_one():
    # The C++ run releases the GIL; two at once must not share anything.
    alone = wtsim.simulate(CONFIG, "19-03", "conventional", seed=3)
    out = [None, None]

    def fly(k):
        out[k] = wtsim.simulate(CONFIG, "19-03", "conventional", seed=3)

    threads = [threading.Thread(target=fly, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for h in out:
        assert np.array_equal(h.to_numpy(), alone.to_numpy())
