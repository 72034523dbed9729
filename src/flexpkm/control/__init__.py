"""Robust vibration control of the smart link: IRC over plant sets, judged in the sampled loop.

Layer ``control`` (see shared/design.md): builds on :mod:`flexpkm.systems`.

* Plant sets (:mod:`~flexpkm.control.sets`): :class:`BoxSet` (``table51_box()``,
  ``load_plant_ranges(path)``), :class:`TipMassSet` (``smartlink_tip_mass_set(model)``),
  :class:`ConfigurationSet` (a finite set, e.g. the PKM link's configurations:
  :func:`flexpkm.control.pkm_link.configuration_set`),
  each with the largest static gain over the whole set (``dc_gain_bound()``).
* IRC schemes (:mod:`~flexpkm.control.irc`): :class:`IRCController` -- every scheme is
  ``K_fb(s) = K - k_int/(s + p_eq)`` (``feedback_gains``).
* Guaranteed continuous-time stability over a set: :func:`dc_stability`,
  :func:`dc_loop_gain`, :func:`dc_stable_range` (negative-imaginary DC condition).
* The sampled loop (:mod:`~flexpkm.control.sampled`): :class:`SampledLoop`,
  :func:`sample_plants`; :func:`discretise`, :func:`discrete_loop`.
* Robust design (:mod:`~flexpkm.control.robust`): :func:`tune_robust`,
  :func:`evaluate_design`, :func:`lowest_sample_rate`, :class:`TuningOptions`.
* The thesis's comparison (:mod:`~flexpkm.control.study`): :func:`compare_schemes`,
  :func:`thesis_procedure`, :func:`qft_view`.
* All three pairs and the tip output: :mod:`flexpkm.control.mimo`.

References
----------
Thesis chapter 5, section 6.2.
"""

from flexpkm.control.closed_loop import (
    ClosedLoopFRF,
    TimeResponse,
    attenuation_db,
    chirp,
    closed_loop_frf,
    default_omega,
    time_response,
)
from flexpkm.control.discrete import (
    MAX_FS_HZ,
    DiscreteController,
    DiscreteLoop,
    bessel_filter,
    check_fs_hz,
    discrete_loop,
    discretise,
    sample_rate_warnings,
)
from flexpkm.control.export import c_header, export_c_header, export_json
from flexpkm.control.irc import (
    SCHEMES,
    GainRange,
    IRCController,
    closed_loop_matrices,
    closed_loop_poles,
    equivalent_plant_modal,
    stable_gain_range,
)
from flexpkm.control.robust import (
    DCStability,
    DesignEvaluation,
    RobustDesign,
    SampleRateResult,
    TuningOptions,
    check_sample_rate,
    dc_loop_gain,
    dc_stability,
    dc_stable_range,
    evaluate_design,
    lowest_sample_rate,
    tune_robust,
)
from flexpkm.control.sampled import SampledLoop, SampledPlants, sample_plants
from flexpkm.control.sets import (
    BoxSet,
    ConfigurationSet,
    DCGainBound,
    PlantSet,
    TipMassSet,
    load_plant_ranges,
    smartlink_tip_mass_set,
    table51_box,
    table51_family,
)
from flexpkm.control.study import (
    ControlComparison,
    QFTView,
    ThesisProcedure,
    compare_schemes,
    qft_view,
    sampled_gain_margin,
    thesis_procedure,
)
from flexpkm.control.tuning import (
    SingleModeOptimum,
    check_target_modes,
    choose_feedthrough,
    feedthrough_limit,
    irc_zero,
    single_mode_optimum,
)

__all__ = [
    "MAX_FS_HZ",
    "SCHEMES",
    "BoxSet",
    "ClosedLoopFRF",
    "ConfigurationSet",
    "ControlComparison",
    "DCGainBound",
    "DCStability",
    "DesignEvaluation",
    "DiscreteController",
    "DiscreteLoop",
    "GainRange",
    "IRCController",
    "PlantSet",
    "QFTView",
    "RobustDesign",
    "SampleRateResult",
    "SampledLoop",
    "SampledPlants",
    "SingleModeOptimum",
    "ThesisProcedure",
    "TimeResponse",
    "TipMassSet",
    "TuningOptions",
    "attenuation_db",
    "bessel_filter",
    "c_header",
    "check_fs_hz",
    "check_sample_rate",
    "check_target_modes",
    "chirp",
    "choose_feedthrough",
    "closed_loop_frf",
    "closed_loop_matrices",
    "closed_loop_poles",
    "compare_schemes",
    "dc_loop_gain",
    "dc_stability",
    "dc_stable_range",
    "default_omega",
    "discrete_loop",
    "discretise",
    "equivalent_plant_modal",
    "evaluate_design",
    "export_c_header",
    "export_json",
    "feedthrough_limit",
    "irc_zero",
    "load_plant_ranges",
    "lowest_sample_rate",
    "qft_view",
    "sample_plants",
    "sample_rate_warnings",
    "sampled_gain_margin",
    "single_mode_optimum",
    "smartlink_tip_mass_set",
    "stable_gain_range",
    "table51_box",
    "table51_family",
    "thesis_procedure",
    "time_response",
    "tune_robust",
]
