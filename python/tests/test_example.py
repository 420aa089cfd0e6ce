"""tools/examples/memo_figure.py draws its figure (skipped without matplotlib)."""
import os
import subprocess
import sys

import pytest

from conftest import ROOT

pytest.importorskip("matplotlib")


def test_memo_figure_writes_a_png(tmp_path):
    png = tmp_path / "fig.png"
    p = subprocess.run([sys.executable, os.path.join(ROOT, "tools", "examples", "memo_figure.py"), str(png)],
                       cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr[-2000:]
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
