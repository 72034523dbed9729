"""Quantitative Feedback Theory: templates, bounds and worst-case magnitudes (section 5.3).

References
----------
Thesis section 5.3; Houpis, Rasmussen, Garcia-Sanz, *Quantitative Feedback Theory*, 2006.
"""

from flexpkm.control.qft.bounds import (
    QFTBounds,
    Template,
    bounds_are_connected,
    disturbance_bounds,
    forbidden_intervals,
    margins_from_mu,
    nichols,
    robust_stability_bounds,
    template,
    worst_case_magnitude,
)

__all__ = [
    "QFTBounds",
    "Template",
    "bounds_are_connected",
    "disturbance_bounds",
    "forbidden_intervals",
    "margins_from_mu",
    "nichols",
    "robust_stability_bounds",
    "template",
    "worst_case_magnitude",
]
