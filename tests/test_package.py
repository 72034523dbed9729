"""Package hygiene: importing flexpkm prints nothing and loads no plotting backend."""

from __future__ import annotations

import subprocess
import sys


def test_import_is_quiet_and_light() -> None:
    code = (
        "import sys, warnings; f = list(warnings.filters); import flexpkm, flexpkm.cli; "
        "assert 'matplotlib.pyplot' not in sys.modules, 'pyplot imported'; "
        "assert list(warnings.filters) == f, 'warning filters changed'"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=False)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == ""
    assert proc.stderr == ""
