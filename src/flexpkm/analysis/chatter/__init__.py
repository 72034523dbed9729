"""Milling stability (chatter): stability lobes from the tool-tip dynamics.

Two methods on one process model (:class:`MillingProcess`) and one tool-tip model (a
:class:`~flexpkm.systems.ModalSystem` with inputs ``(F_x, F_y)`` and outputs ``(x, y)``,
or, for the zero-order method, a sampled :class:`ToolTipFRF`):

* :func:`zoa_lobes` — zero-order approximation (Altintas and Budak 1995), frequency
  domain, Hopf lobes only;
* :func:`sdm_lobes` — first-order semi-discretisation (Insperger and Stépán 2004), time
  domain, Floquet multipliers of the periodic delay equation: Hopf *and* flip
  (period-doubling) lobes, which matter at low radial immersion.

:func:`stability_lobes` chooses by name.  Where the tool-tip dynamics come from:

* a milling model file: :func:`milling_from_model` (the cut and the file's modes;
  :func:`process_from_model` for the cut alone);
* a machine model in a configuration: :func:`tool_tip_system_from_fe` (the x-y block of
  the FE modes' tool-tip receptance in the cutting frame, optionally with the residual
  compliance of the truncated modes for the zero-order method);
* a measurement: :func:`tool_tip_frf` (the 2 x 2 x-y FRF of the tool-tip channels) and
  :func:`tool_tip_system_from_modal_constants` (a real-mode model from identified modal
  constants), with :func:`receptance_fit_error` for the fit's quality.

Over the machine's workspace: :func:`configuration_stability` (one configuration, the
per-point analysis of a sweep), :func:`stability_map` (an x-y grid of poses),
:func:`stability_roll_study` and :func:`stability_roll_path` (the redundant roll that cuts
deepest, at a pose and along a tool path).

Layer: analysis (imports systems, models, kinematics, fem, its sibling analyses and the
layers below; never control, ema or plotting — a result's ``plot()`` delegates lazily to
:mod:`flexpkm.plotting.chatter`).
"""

from flexpkm.analysis.chatter._dynamics import (
    ToolTipFRF,
    check_tool_tip_system,
    tool_tip_system,
)
from flexpkm.analysis.chatter._lobes import METHODS, refine_lobe_minimum, stability_lobes
from flexpkm.analysis.chatter._machine import (
    check_axes,
    residual_share,
    rotation_about_z,
    tool_tip_system_from_fe,
)
from flexpkm.analysis.chatter._measured import (
    receptance_fit_error,
    tool_tip_frf,
    tool_tip_node,
    tool_tip_system_from_modal_constants,
)
from flexpkm.analysis.chatter._model import milling_from_model, process_from_model
from flexpkm.analysis.chatter._process import (
    MillingProcess,
    directional_matrix,
    mean_directional_matrix,
)
from flexpkm.analysis.chatter._result import (
    AbsoluteStabilityLimit,
    ConfigurationStability,
    StabilityLobes,
    StabilityMap,
    StabilityRollPath,
    StabilityRollStudy,
    ZOALobeCurves,
)
from flexpkm.analysis.chatter._workspace import (
    DEFAULT_N_MODES,
    configuration_stability,
    cutting_axes,
    stability_map,
    stability_roll_path,
    stability_roll_study,
)
from flexpkm.analysis.chatter.sdm import (
    DEFAULT_STEPS_PER_CYCLE,
    discretisation_steps,
    dominant_multiplier,
    monodromy_matrix,
    sdm_lobes,
)
from flexpkm.analysis.chatter.zoa import zoa_absolute_limit, zoa_lobe_curves, zoa_lobes

__all__ = [
    "DEFAULT_N_MODES",
    "DEFAULT_STEPS_PER_CYCLE",
    "METHODS",
    "AbsoluteStabilityLimit",
    "ConfigurationStability",
    "MillingProcess",
    "StabilityLobes",
    "StabilityMap",
    "StabilityRollPath",
    "StabilityRollStudy",
    "ToolTipFRF",
    "ZOALobeCurves",
    "check_axes",
    "check_tool_tip_system",
    "configuration_stability",
    "cutting_axes",
    "directional_matrix",
    "discretisation_steps",
    "dominant_multiplier",
    "mean_directional_matrix",
    "milling_from_model",
    "monodromy_matrix",
    "process_from_model",
    "receptance_fit_error",
    "refine_lobe_minimum",
    "residual_share",
    "rotation_about_z",
    "sdm_lobes",
    "stability_lobes",
    "stability_map",
    "stability_roll_path",
    "stability_roll_study",
    "tool_tip_frf",
    "tool_tip_node",
    "tool_tip_system",
    "tool_tip_system_from_fe",
    "tool_tip_system_from_modal_constants",
    "zoa_absolute_limit",
    "zoa_lobe_curves",
    "zoa_lobes",
]
