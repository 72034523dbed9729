"""Regenerate the fitted [E] values of ``models/data/prototype3_smartlink.toml``.

What the thesis lost and Fig. 5.13 constrains: three sets of modes of the collocated
pair-1 plant over the four configurations of Table 5.2, at [153-229] Hz, [368-465] Hz and
[1296-1342] Hz.  Three parameters of the model move one set each:

* ``link.beam.thickness`` (the smart link's depth in its bending plane) -> the bending set;
* ``revolute_rotational_stiffness`` (pre-sliding stiffness of the revolute bearings) ->
  the first set (platform modes in which the links turn about their revolutes);
* ``machine.structure.rail_stiffness`` (rail-carriage guides) -> the second set (the smart
  link's chain rocking on its carriage).

The fit: least squares in the logarithms of the three parameters so that the geometric
mean of each set's frequency over the four configurations equals the geometric centre of
its measured range.  The spread of each set over the configurations is NOT fitted: it is
the model's prediction, compared with Fig. 5.13 in the report.  Run from the repository
root::

    .venv/bin/python -m tests.reference.pkmlink_fit

It prints the fitted values (rounded to three significant digits for the model file) and
the sets they give.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np
from scipy.optimize import least_squares

from flexpkm.models import load_model, with_overrides
from flexpkm.piezo.machine_link import pkm_link_family

CONFIGS = ("T52-Home", "T52-AA", "T52-BB", "T52-CC")
KEYS = ("link.beam.thickness", "revolute_rotational_stiffness", "machine.structure.rail_stiffness")


def set_frequencies(values: np.ndarray) -> np.ndarray:
    """Mode-set frequencies (n_configs, n_sets) [Hz] for the three parameter values."""
    base = load_model("prototype3_smartlink", kind="pkmlink")
    model = with_overrides(base, dict(zip(KEYS, (float(v) for v in values), strict=True)))
    return np.asarray(pkm_link_family(model, CONFIGS).set_freq_hz)


def main() -> None:
    base = load_model("prototype3_smartlink", kind="pkmlink")
    target = np.array([np.sqrt(s.thesis_hz[0] * s.thesis_hz[1]) for s in base.mode_sets])
    x0 = np.log([0.0256, 4.0e4, 2.4e7])

    def residual(x: np.ndarray) -> np.ndarray:
        f = set_frequencies(np.exp(x))
        return np.log(np.exp(np.mean(np.log(f), axis=0)) / target)

    sol = least_squares(residual, x0, diff_step=1e-3, xtol=1e-6)
    fitted = np.exp(sol.x)
    rounded = np.array([float(f"{v:.3g}") for v in fitted])
    print("fitted:", dict(zip(KEYS, fitted.tolist(), strict=True)))
    print("model file (3 significant digits):", dict(zip(KEYS, rounded.tolist(), strict=True)))
    f = set_frequencies(rounded)
    for name, row in zip(CONFIGS, f, strict=True):
        print(f"  {name:9s}", "  ".join(f"{v:8.1f}" for v in row), "Hz")
    print("  targets  ", "  ".join(f"{v:8.1f}" for v in target), "Hz (geometric centres)")


if __name__ == "__main__":
    main()
