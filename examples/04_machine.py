"""Whole-machine dynamics of a 3xPPRS PKM: kinematics, frame model, modes, tool-tip FRF.

Prototype III (thesis ch. 3.2) in configuration AA of Table 3.2:

1. solve the configuration (forward kinematics of the joint values) and its Jacobians;
2. build the frame model (links as Timoshenko tubes, joints as releases, platform as a
   rigid body with the tool tip "tcp"), assemble it and compute the modes;
3. compute the 3x3 receptance at the tool tip (eq. 3.2) and its minimum dynamic stiffness;
4. compare two configurations' dominant peaks (Table 3.3 style) and save a figure.

Runs in a few seconds and writes ``machine_frf.png`` in the current directory.
"""

from __future__ import annotations

import numpy as np

from flexpkm.analysis.dynamic_stiffness import frf_modal
from flexpkm.analysis.machine import configuration_frfs
from flexpkm.analysis.modal import modal_analysis
from flexpkm.fem import assemble
from flexpkm.fem.pkm import machine_frame
from flexpkm.kinematics import jacobians, machine_from_model, resolve_configuration
from flexpkm.models import load_model
from flexpkm.plotting import save_figure

model = load_model("prototype3")

# 1. kinematics: joint values of Table 3.2 -> pose; Jacobians at that pose
cfg = resolve_configuration(model, "AA")
print("AA pose:", {k: round(v, 4) for k, v in cfg.to_dict()["pose"].items()})
J = jacobians(machine_from_model(model), cfg.state)
print(f"active Jacobian condition number: {J.active_condition:.3g}")

# 2. frame model and modes
mf = machine_frame(model, cfg)
fe = assemble(mf.frame)
modes = modal_analysis(fe, 12)
top = slice(0, 5)
for f, part, d in zip(
    modes.freq_hz[top], modes.dominant_group[top], modes.dominant_direction[top], strict=True
):
    print(f"  {f:8.1f} Hz  {part:10s} {d}")

# 3. tool-tip receptance and minimum dynamic stiffness (thesis section 3.1)
omega = 2 * np.pi * np.linspace(1.0, 1000.0, 800)
frf = frf_modal(modes, omega)
print(
    "min dynamic stiffness [N/m]:", {k: f"{v:.3g}" for k, v in frf.min_dynamic_stiffness().items()}
)

# 4. configuration dependence of the dominant peak
study = configuration_frfs(model, ["Home", "AA"], omega, n_modes=20)
for name, f, d in zip(
    study.configurations, study.dominant_hz, study.dominant_direction, strict=True
):
    print(f"  {name}: dominant peak {f:.1f} Hz along {d}")
ax = frf.plot()
save_figure(ax.figure, "machine_frf.png")
