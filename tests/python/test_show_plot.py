"""The README's `fmpy simulate ... --show-plot` works from the venv (plotly pinned).

fmpy 0.3.32 draws the plot with plotly and opens it through Python's webbrowser module, which
fetches the page from a one-shot HTTP server on 127.0.0.1. Headless, the "browser" here is
curl, started in the background by `sh -c` (webbrowser waits for the command it starts), which
saves the page: it must hold one trace per requested variable.

fmpy plots at most 19 variables with a fixed subplot spacing that plotly refuses for more than
17 rows, so with FlexibleJointMrac's 28 outputs the README names the variables to plot.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("plotly")


def test_fmpy_show_plot(require_fmu, tmp_path):
    if shutil.which("curl") is None:
        pytest.skip("curl is needed as the headless browser")
    fmu = require_fmu("FlexibleJointMrac")
    page = tmp_path / "plot.html"
    env = dict(os.environ, BROWSER=f"sh -c 'curl -s --noproxy 127.0.0.1 -o {page} %s &'")
    fmpy = Path(sys.executable).with_name("fmpy")
    proc = subprocess.run([str(fmpy), "simulate", str(fmu), "--output-variables", "x[1]", "qd",
                           "u", "--show-plot"], capture_output=True, text=True, timeout=120,
                          env=env)
    assert proc.returncode == 0, proc.stderr[-2000:]
    for _ in range(100):  # curl finishes writing in the background
        if page.is_file() and page.read_text(errors="replace").rstrip().endswith("</html>"):
            break
        time.sleep(0.1)
    html = page.read_text(errors="replace")
    for name in ("x[1]", "qd", "u"):
        assert f'"name":"{name}"' in html, name
