"""The examples stay runnable (the planner-state plot; the sweep takes ~30 s
and is left to the reader)."""
import os
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_plot_planner_state(tmp_path):
    pytest.importorskip("matplotlib")
    out = tmp_path / "state.png"
    env = dict(os.environ, MPLBACKEND="Agg")
    r = subprocess.run([sys.executable, str(ROOT / "examples" / "python" / "plot_planner_state.py"), str(out)],
                       capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr
    assert out.stat().st_size > 10000
