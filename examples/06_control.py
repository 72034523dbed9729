"""Robust IRC on the smart link: the tip-mass set, the sampled 4 kHz loop, the thesis's
comparison restated, and the exported controller.

Run: ``python examples/06_control.py`` (writes control_study.png and standard_irc.{json,h}).
"""

from flexpkm.control import (
    TuningOptions,
    compare_schemes,
    export_c_header,
    export_json,
    smartlink_tip_mass_set,
)
from flexpkm.models import load_model
from flexpkm.plotting.control import save_study_plot

model = load_model("smartlink", kind="smartlink")
# every tip mass between 1x and 4x, every modal damping in 0.005-0.02, static correction
plants = smartlink_tip_mass_set(model, pair=1)
print(f"sup G(0) over the set: {plants.dc_gain_bound().value:.4f} V/V (exact)")
study = compare_schemes(plants, options=TuningOptions(n_check=100), rate_search=False)
for d in study.designs:
    ev = d.evaluation
    att = ", ".join(f"mode {m} {ev.worst(m)[0]:5.2f} dB" for m in ev.target_modes)
    print(
        f"{d.controller.scheme:22s} worst case (4 kHz sampled): {att};  "
        f"lambda = {ev.dc.loop_gain:.3f}, stable for all plants: {ev.stable_for_all_plants}"
    )
for f in study.findings:
    print("-", f)

std = study.design("standard-irc").evaluation.discrete
export_json(std, "standard_irc.json")
export_c_header(std, "standard_irc.h", name="standard_irc")
save_study_plot(study, "control_study.png")
