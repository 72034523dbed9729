"""One entry point for both stability methods (what the CLI and the report call)."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from flexpkm._validation import check_choice, check_int, check_real
from flexpkm.analysis.chatter._process import MillingProcess
from flexpkm.analysis.chatter._result import StabilityLobes
from flexpkm.analysis.chatter.sdm import DEFAULT_STEPS_PER_CYCLE, sdm_lobes
from flexpkm.analysis.chatter.zoa import zoa_lobes
from flexpkm.errors import InputError

#: Stability methods by name.
METHODS = ("zoa", "sdm")


def stability_lobes(
    dynamics: Any,
    process: MillingProcess,
    rpm: ArrayLike,
    *,
    method: str = "sdm",
    steps: int | None = None,
    steps_per_cycle: float = DEFAULT_STEPS_PER_CYCLE,
    depth_max: float | None = None,
    refine_min: bool = True,
) -> StabilityLobes:
    """Stability lobe diagram by the zero-order approximation or the semi-discretisation.

    Parameters
    ----------
    dynamics : ModalSystem or ToolTipFRF
        Tool-tip receptance (F_x, F_y) -> (x, y); ``"sdm"`` needs a ModalSystem.
    process : MillingProcess
    rpm : array_like, shape (n_speed,)
        Spindle speeds [rev/min], strictly increasing.
    method : {"sdm", "zoa"}
        ``"sdm"``: :func:`~flexpkm.analysis.chatter.sdm_lobes` (time domain, Hopf and flip
        lobes); ``"zoa"``: :func:`~flexpkm.analysis.chatter.zoa_lobes` (frequency domain).
    steps, steps_per_cycle, depth_max
        Options of :func:`~flexpkm.analysis.chatter.sdm_lobes` (``"sdm"`` only).
    refine_min : bool
        Locate the lowest critical depth between the speeds
        (:func:`refine_lobe_minimum`): the minimum over the speed range, not only over the
        speeds analysed.

    Returns
    -------
    StabilityLobes

    References
    ----------
    Altintas and Budak (1995); Insperger and Stépán (2004).
    """
    check_choice("method", method, METHODS)
    if method == "zoa":
        if steps is not None or depth_max is not None:
            raise InputError("steps and depth_max apply to method 'sdm' only, got method 'zoa'")
        lobes = zoa_lobes(dynamics, process, rpm)
    else:
        lobes = sdm_lobes(
            dynamics,
            process,
            rpm,
            steps=steps,
            steps_per_cycle=steps_per_cycle,
            depth_max=depth_max,
        )
    if not refine_min:
        return lobes
    return refine_lobe_minimum(
        dynamics, process, lobes, steps=steps, steps_per_cycle=steps_per_cycle
    )


#: Most local minima of the sampled diagram that :func:`refine_lobe_minimum` refines, the
#: lowest first (a 200-speed diagram of the benchmarks has 5-10 lobe bottoms; the cap
#: bounds the cost of a fine grid, whose SDM depths carry bisection noise).
MAX_MINIMA = 12

#: Relative tolerance in spindle speed of :func:`refine_lobe_minimum` [-]: near a smooth
#: lobe bottom the depth error is quadratic in it.
RPM_RTOL = 1e-5


def refine_lobe_minimum(
    dynamics: Any,
    process: MillingProcess,
    lobes: StabilityLobes,
    *,
    steps: int | None = None,
    steps_per_cycle: float = DEFAULT_STEPS_PER_CYCLE,
    xtol: float = RPM_RTOL,
    max_minima: int = MAX_MINIMA,
) -> StabilityLobes:
    """The lobe diagram with its lowest critical depth located between the speeds.

    The envelope of the lobes is smooth at each lobe bottom and has cusps only where two
    lobes cross (local maxima), so every local minimum of the sampled ``critical_depth``
    (the ends of the range included) brackets a lobe bottom between its neighbouring
    speeds.  The ``max_minima`` lowest of them are each refined by a bounded Brent
    search (:func:`scipy.optimize.minimize_scalar`) that evaluates the same method at
    single speeds; the lowest of those and of the grid is kept in
    :attr:`StabilityLobes.refined_minimum`.  On a 200-speed grid the semi-discretisation
    of the 1-DOF benchmark (a/D = 1) overestimates the minimum by 0.6 % without it.

    Parameters
    ----------
    dynamics, process
        As for :func:`stability_lobes`.
    lobes : StabilityLobes
        The sampled diagram (``method`` and ``depth_max`` are taken from it).
    steps, steps_per_cycle
        The semi-discretisation's options the diagram was computed with.
    xtol : float
        Relative tolerance of the speed of each minimum [-].
    max_minima : int
        Most local minima refined, the lowest grid values first.

    Returns
    -------
    StabilityLobes
        A copy with ``refined_minimum`` set (the arrays are those of ``lobes``).

    References
    ----------
    R. P. Brent, *Algorithms for Minimization without Derivatives*, Prentice-Hall 1973,
    ch. 5; Altintas and Budak (1995); Insperger and Stépán (2004).
    """
    from scipy.optimize import minimize_scalar

    if not isinstance(lobes, StabilityLobes):
        raise InputError(f"lobes must be a StabilityLobes, got {type(lobes).__name__}")
    xtol = check_real("xtol", xtol, lo=0.0, lo_open=True)
    max_minima = check_int("max_minima", max_minima, lo=1)
    d = np.asarray(lobes.critical_depth)
    r = np.asarray(lobes.rpm)
    n = d.size
    if n == 0 or not np.any(np.isfinite(d)):
        return lobes
    cache: dict[float, tuple[float, str]] = {}

    def at(speed: float) -> tuple[float, str]:
        if speed not in cache:
            one = stability_lobes(
                dynamics,
                process,
                [speed],
                method=lobes.method,
                steps=steps if lobes.method == "sdm" else None,
                steps_per_cycle=steps_per_cycle,
                depth_max=lobes.depth_max if lobes.method == "sdm" else None,
                refine_min=False,
            )
            cache[speed] = (float(one.critical_depth[0]), one.kind[0])
        return cache[speed]

    def depth(speed: float) -> float:
        v = at(float(speed))[0]
        return v if math.isfinite(v) else 1e300

    i0 = int(np.argmin(d))
    best = (float(d[i0]), float(r[i0]), lobes.kind[i0])
    left = np.concatenate([[np.inf], d[:-1]])
    right = np.concatenate([d[1:], [np.inf]])
    local = np.flatnonzero(np.isfinite(d) & (d <= left) & (d <= right))
    for j in local[np.argsort(d[local], kind="stable")][:max_minima]:
        lo, hi = float(r[max(j - 1, 0)]), float(r[min(j + 1, n - 1)])
        if not hi > lo:
            continue
        res = minimize_scalar(
            depth, bounds=(lo, hi), method="bounded", options={"xatol": xtol * hi}
        )
        v, kind = at(float(res.x))
        if v < best[0]:
            best = (v, float(res.x), kind)
    return dataclasses.replace(lobes, refined_minimum=best)
