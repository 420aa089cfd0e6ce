"""Shared fixtures of the Python package's tests: the repository, the CLI (build/wtsim, or
$WTSIM_BINARY as ctest sets it), and one `wtsim run` directory the CLI writes for the session."""
import os
import subprocess

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CONFIG = os.path.join(ROOT, "config", "table4.yaml")
BINARY = os.environ.get("WTSIM_BINARY", os.path.join(ROOT, "build", "wtsim"))


def cli(*args):
    """Runs build/wtsim with `args` from the repository's root; its stdout, or a failure with stderr."""
    p = subprocess.run([BINARY, *map(str, args)], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, f"wtsim {' '.join(map(str, args))}: exit {p.returncode}: {p.stderr[-2000:]}"
    return p.stdout


@pytest.fixture(scope="session")
def run_dir(tmp_path_factory):
    """Case 19-03 flown by the CLI with the ideal and the conventional IMU at the default seed."""
    out = tmp_path_factory.mktemp("run") / "out"
    cli("run", CONFIG, "--cases", "19-03", "--imu", "ideal,conventional", "--out", out)
    return out


@pytest.fixture(scope="session")
def seeds_dir(tmp_path_factory):
    """Case 19-03 with the ideal IMU at global seeds 1 and 2 (file names carry the seed)."""
    out = tmp_path_factory.mktemp("seeds") / "out"
    cli("run", CONFIG, "--cases", "19-03", "--imu", "ideal", "--seeds", "2", "--out", out)
    return out
