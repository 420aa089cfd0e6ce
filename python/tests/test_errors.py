"""Config errors come out as wtsim.ConfigError with the loader's message, not as a crash."""
import os
import shutil

import pytest

import wtsim
from conftest import CONFIG, ROOT


def test_a_bad_value_in_a_file_names_the_file_line_column_and_key(tmp_path):
    config = tmp_path / "config"
    shutil.copytree(os.path.join(ROOT, "config"), config)
    airframe = config / "airframe.yaml"
    lines = airframe.read_text().splitlines(keepends=True)
    i = next(k for k, line in enumerate(lines) if line.lstrip().startswith("mass_kg:"))
    lines[i] = lines[i].replace("30.0", "-30", 1)
    airframe.write_text("".join(lines))
    where = f"airframe.yaml:{i + 1}:{lines[i].index('-30') + 1}"  # 1-based line and column of the value
    for call in (lambda: wtsim.trim(config / "table4.yaml", 30.0),
                 lambda: wtsim.simulate(config / "table4.yaml", "19-03", "ideal"),
                 lambda: wtsim.linearize(config / "table4.yaml", 35.0)):
        with pytest.raises(wtsim.ConfigError) as e:
            call()
        msg = str(e.value)
        assert where in msg and "airframe.mass_kg" in msg and "-30" in msg, msg
        assert isinstance(e.value, ValueError)


def test_a_bad_override_names_the_override():
    with pytest.raises(wtsim.ConfigError, match=r"--set airframe\.mass_kg=heavy: airframe\.mass_kg: expected a number"):
        wtsim.trim(CONFIG, 30.0, overrides={"airframe.mass_kg": "heavy"})
    with pytest.raises(wtsim.ConfigError, match="airframe.mass_kg"):
        wtsim.trim(CONFIG, 30.0, overrides={"airframe.mass_kg": -1.0})


def test_a_missing_file_names_it(tmp_path):
    missing = tmp_path / "nowhere.yaml"
    with pytest.raises(wtsim.ConfigError, match="nowhere.yaml"):
        wtsim.trim(missing, 30.0)


def test_unknown_names_and_a_wind_out_of_range_are_value_errors():
    with pytest.raises(ValueError, match=r'unknown case "99-99" \(the config has 19-01'):
        wtsim.simulate(CONFIG, "99-99", "ideal")
    with pytest.raises(ValueError, match=r'unknown sensor variant "gyro9"'):
        wtsim.simulate(CONFIG, "19-03", "gyro9")
    with pytest.raises(ValueError, match=r"wind_mps: expected a finite number in \[0.1, 100\]"):
        wtsim.trim(CONFIG, 0.0)
    with pytest.raises(TypeError, match="overrides"):
        wtsim.trim(CONFIG, 30.0, overrides=["airframe.mass_kg=31"])
