"""wtsim.trim and wtsim.linearize against `wtsim trim` and `wtsim stability`, and the modes
against numpy's own eigenvalues of the matrices."""
import csv
import io

import numpy as np
import pytest
import yaml

import wtsim
from conftest import CONFIG, cli
from test_runs import cell


def cli_yaml(*args):
    """The CLI's YAML with every scalar as its text (BaseLoader: no number parsing)."""
    return yaml.load(cli(*args), Loader=yaml.BaseLoader)


def assert_trim_is_the_cli(t, printed):
    assert list(t) == list(printed)  # same keys, same order
    for key, text in printed.items():
        if key == "iterations":
            assert isinstance(t[key], int) and str(t[key]) == text
        else:
            assert cell(t[key]) == text, f"{key}: {t[key]!r} prints as {cell(t[key])}, the CLI {text}"


def test_trim_is_what_wtsim_trim_prints():
    t = wtsim.trim(CONFIG, 30.0)
    assert_trim_is_the_cli(t, cli_yaml("trim", CONFIG, "--wind", "30"))
    assert t["residual_max"] < 1e-6
    assert {"T_front_N", "T_rear_N"} <= set(t)  # config/rig.yaml's two cables


def test_trim_applies_overrides_as_set_does():
    t = wtsim.trim(CONFIG, 30.0, overrides={"airframe.mass_kg": 31.5})
    assert_trim_is_the_cli(t, cli_yaml("trim", CONFIG, "--wind", "30", "--set", "airframe.mass_kg=31.5"))
    # A heavier model needs more lift at the same wind, so more incidence.
    assert t["alpha_deg"] > wtsim.trim(CONFIG, 30.0)["alpha_deg"]


def test_override_values_read_back_as_the_same_values():
    from wtsim import _yaml_text
    for x in (0.1 + 0.2, 1e-5, -2.5e16, 1 / 3, 30.0):
        assert float(_yaml_text(x)) == x
    assert _yaml_text(True) == "true" and _yaml_text(np.bool_(False)) == "false"
    assert _yaml_text(3) == "3" and _yaml_text(np.int64(-4)) == "-4"
    assert _yaml_text([1, 2.5, "a"]) == "[1,2.5,a]"
    assert _yaml_text({}) == "{}"
    with pytest.raises(TypeError):
        _yaml_text(object())


def stability_rows(wind, imu):
    text = cli("stability", CONFIG, "--wind", wind, "--imu", imu, "--format", "csv")
    return list(csv.DictReader(io.StringIO(text)))


def num(v):
    """As `wtsim stability` prints a number (printf "%.6g")."""
    return "%.6g" % v


def assert_rows_are_the_cli(modes, rows):
    assert rows and list(modes.columns) == list(rows[0])
    assert len(modes) == len(rows)
    for (_, m), r in zip(modes.iterrows(), rows):
        for key in ("sas", "model", "imu", "mode", "clock"):
            assert m[key] == r[key], (key, m[key], r[key])
        for key in ("real_1_s", "imag_rad_s", "freq_hz", "damping", "z_real", "z_imag", "z_period_s"):
            assert num(m[key]) == r[key], (key, r["mode"], m[key], r[key])
        assert (r["phase_fraction"] == "") if m["model"] == "continuous" else (num(m["phase_fraction"]) == r["phase_fraction"])
        assert str(m["unstable"]) == r["unstable"] and (m["unstable"] == 1) == (m["real_1_s"] > 0)


def assert_modes_are_eigenvalues(A, modes):
    """One row per real eigenvalue or complex pair of A (numpy's, independently of Eigen), each
    row's s within the 6 printed digits' rounding."""
    lam = np.linalg.eigvals(A)
    upper = lam[lam.imag > -1e-9]
    assert len(modes) == len(upper)
    scale = np.linalg.norm(A, 2)
    for _, m in modes.iterrows():
        s = complex(m["real_1_s"], m["imag_rad_s"])
        err = np.min(np.abs(upper - s))
        assert err <= 1e-8 * abs(s) + 1e-10 * scale, f"{m['mode']}: s = {s}, nearest eigenvalue {err:.3g} away"


def test_plant_modes_are_what_wtsim_stability_prints():
    lm = wtsim.linearize(CONFIG, 35.0, sas=False)
    n = len(lm.states)
    assert lm.A.shape == (n, n) and lm.B.shape == (n, 3) and lm.C.shape == (9, n) and lm.D.shape == (9, 3)
    assert lm.inputs == ["de_cmd", "da_cmd", "dr_cmd"] and lm.outputs[:3] == ["p", "q", "r"]
    rows = [r for r in stability_rows("35", "ideal") if r["sas"] == "off"]
    assert_rows_are_the_cli(lm.modes, rows)
    assert_modes_are_eigenvalues(lm.A, lm.modes)


def test_sas_loop_modes_are_what_wtsim_stability_prints():
    lm = wtsim.linearize(CONFIG, 35.0, sas=True, imu="fog_analog")
    plant = wtsim.linearize(CONFIG, 35.0, sas=False)
    n = len(lm.states)
    assert lm.states[:15] == plant.states and set(lm.states[15:]) <= {"int_z", "int_y"}
    assert lm.A.shape == (n, n) and lm.B.shape == (n, 3) and lm.C.shape == (9, n)
    # The commands enter where the plant's do, and the law's integrators are not measured.
    assert np.array_equal(lm.B[:15], plant.B) and not lm.B[15:].any()
    assert np.array_equal(lm.C[:, :15], plant.C) and not lm.C[:, 15:].any()
    rows = [r for r in stability_rows("35", "fog_analog") if r["sas"] == "on"]
    assert_rows_are_the_cli(lm.modes, rows)
    continuous = lm.modes[lm.modes["model"] == "continuous"]
    assert_modes_are_eigenvalues(lm.A, continuous)
    assert (lm.modes["model"] == "sampled").any()


def test_matrices_are_what_wtsim_stability_writes(tmp_path):
    path = tmp_path / "m.yaml"
    cli("stability", CONFIG, "--wind", "35", "--matrices", path)
    m = yaml.load(open(path), Loader=yaml.BaseLoader)
    lm = wtsim.linearize(CONFIG, 35.0, sas=False)
    assert m["states"] == lm.states and m["inputs"] == lm.inputs and m["outputs"] == lm.outputs
    for name in "ABCD":
        ours = [[cell(v, 12) for v in row] for row in getattr(lm, name)]
        assert ours == m[name], name
