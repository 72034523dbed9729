"""Shape functions of a PKM link: the beam solver, the named families and a sweep.

Run: ``python examples/02_shapes.py`` (writes ``shapes.png`` in the current directory).
References: thesis ch. 2.1.4, eq. (2.37)-(2.42), Figs 2.7-2.10.
"""

import numpy as np

from flexpkm.beams import (
    Beam,
    EndCondition,
    LinkProperties,
    Segment,
    assumed_mode_matrices,
    shape_modes,
    shape_sweep,
    solve_modes,
)
from flexpkm.models import load_model
from flexpkm.plotting import save_figure
from flexpkm.plotting.shapes import shape_frequency_figure

# 1. Any multi-segment beam: a clamped stepped beam with a tip mass and rotary inertia.
beam = Beam(
    (Segment(0.1, 20.0, 0.5), Segment(0.05, 35.0, 0.9), Segment(0.1, 20.0, 0.5)),
    EndCondition.fixed(),
    EndCondition.with_mass(0.05, J=1e-6),
)
modes = solve_modes(beam, 3)  # Wittrick-Williams-checked roots
print("stepped beam [Hz]:", np.round(modes.freq_hz, 2))
slopes = modes.evaluate(beam.x_nodes, derivative=1)  # (n_points, n_modes)
print("slopes at the segment boundaries, mode 1:", np.round(slopes[:, 0], 3))
mats = assumed_mode_matrices(modes)  # mass-normalised: M = I, K = diag(omega^2)
print("max |M - I| =", f"{np.abs(mats.mass - np.eye(3)).max():.1e}")

# 2. The link of the mMT machine and its fixed-mass (out-of-plane) shape functions.
model = load_model("mmt")
link = LinkProperties.from_model(model)
fm = shape_modes("fixed-mass", link, mass_ratio=model.mass_ratio, n_modes=2)
print(f"fixed-mass at r = {model.mass_ratio:.3f} [Hz]:", np.round(fm.freq_hz, 1))

# 3. A vectorised sweep over the mass ratio, and the figure of thesis Figs 2.7-2.10.
ratios = np.logspace(-3, 2, 100)
sweeps = [shape_sweep(name, ratios, 2) for name in ("fixed-mass", "fixed-pinned", "fixed-free")]
print("fixed-mass beta L at r = 1e-3 and 1e2:", np.round(sweeps[0].beta_l[[0, -1], 0], 4))
save_figure(shape_frequency_figure(sweeps, link, marks=(1 / 300, 2 / 3, 50)), "shapes.png")
print("wrote shapes.png")
