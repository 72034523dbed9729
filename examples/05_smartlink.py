"""Smart link (thesis ch. 4): resonances and residues of a collocated PZT pair versus tip
mass (Table 5.1), the state-space / python-control forms, and controllability (Fig. 4.8).

Run: ``python examples/05_smartlink.py`` (writes smartlink_example.png in the cwd)
"""

import numpy as np

from flexpkm.analysis.controllability import controllability_sweep
from flexpkm.models import load_model
from flexpkm.piezo import build_smartlink, collocated_family

model = load_model("smartlink", kind="smartlink")  # the embedded [E] smart link

# Plant family of pair 1 for the nominal (13.2 g) and 4x tip mass: Table 5.1.
plants = collocated_family(model, [1.0, 4.0], pair=1, n_modes=3)
for k, s in enumerate(plants.parameter):
    print(f"tip mass x{s:g}: omega = {np.round(plants.omega[k], 1)} rad/s")
    print(f"             F_r   = {np.round(plants.residues[k], 1)}")

# One smart link: modal model, eq. (4.16) state space and the python-control object.
link = build_smartlink(model, tip_mass_scale=1.0, n_modes=3)
ss = link.system.to_state_space()
sys_c = ss.to_control()
print(f"state space: {ss.A.shape[0]} states, {ss.B.shape[1]} actuators, {ss.C.shape[0]} sensors")
w = np.array([100.0, 1000.0])
print("|G11(i w)| =", np.abs(link.system.frf(w)[0, 0]).round(4), "(python-control:",
      np.abs(sys_c(1j * w)[0, 0]).round(4), ")")  # fmt: skip

# Controllability of each pair versus tip mass.  The model file's horizon (0.05 s) and
# output point (L/4) are tuned estimates (chosen on the first [E] plant so that Fig. 4.8's
# trends appeared; with the preferred plant pair 2's state index no longer falls).
sweep = controllability_sweep(model, [0.0, 1.0, 4.0, 10.0])
print("state controllability index (rows: 0x, 1x, 4x, 10x; columns: pairs 1-3)")
print(np.array2string(sweep.state_index[0], precision=3))

from flexpkm.plotting import new_figure, save_figure  # noqa: E402

fig, ax = new_figure()
sweep.plot(ax)
save_figure(fig, "smartlink_example.png")
