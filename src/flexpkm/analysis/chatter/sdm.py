"""First-order semi-discretisation (SDM) of milling stability (Insperger and Stépán 2004).

The tool-tip modal model ``q' = A0 q + B u``, ``r = C q`` (states ``q = [eta, eta']``,
outputs ``r = (x, y)``) under the regenerative force ``u = -a K(t) (r(t) - r(t - tau))``
is a periodic delay equation of period and delay ``tau`` (the tooth period).  Its
stability is that of the monodromy (Floquet transition) matrix over one period: stable
while every multiplier lies inside the unit circle.

Discretisation of one tooth period (the first-order, "updated" semi-discretisation):

* the period starts when the first tooth (or, with a helix, its lowest slice) enters the
  cut; the cut lasts ``dphi_c = min(phi_ex - phi_st + c a, 2 pi / N)`` of rotation and is
  divided into ``m`` steps of ``h = dphi_c / (m Omega)``; the rest of the period is free
  vibration, solved exactly in one step (``exp(A0 tau_f)``), so ``m`` resolves only the
  cut (an advantage at low immersion);
* on step ``i`` the periodic coefficient is replaced by its exact average ``W_i``
  (:func:`~flexpkm.analysis.chatter._process.step_matrices`) and the delayed displacement
  by the straight line between the nodes ``r(t_i - tau)`` and ``r(t_{i+1} - tau)`` of the
  previous period (which are nodes of the same grid, since the delay is the period);
* each step is solved exactly for that approximation: ``q_{i+1} = P_i q_i + (R0_i - R1_i)
  r_i^- + R1_i r_{i+1}^-`` with ``P_i = exp(L_i h)``, ``L_i = A0 - B W_i C``, ``R0_i =
  int_0^h exp(L_i (h - s)) ds B W_i`` and ``R1_i = int_0^h exp(L_i (h - s)) (s/h) ds B
  W_i``, all from one block exponential (Van Loan 1978).

Only the two tool-tip displacements are delayed, so the map acts on ``[q(t_0); r_0^-, ...,
r_m^-]`` of size ``2 n_modes + p (m + 1)`` (``p`` = the directions that carry a mode),
however many modes the model has.

The discretisation number ``m`` is chosen per speed by default (20 steps per vibration
cycle of the highest mode during the cut, :func:`discretisation_steps`), because the
method's error grows with the phase the vibration turns through in one step; speeds
sharing an ``m`` are computed together.

The critical depth at a spindle speed is the lowest root of ``|mu|_max(a) = 1`` found by
the scan: the depth grows by a constant ratio from a stable depth (a quarter of the
zero-order absolute limit, lowered further if needed) until a multiplier leaves the unit
circle, and the bracket is shrunk by the Illinois method on ``log |mu|`` over ``log a``,
for all speeds at once (each step exponential and each eigenvalue problem is one batched
numpy call).

References
----------
T. Insperger and G. Stépán, "Updated semi-discretization method for periodic
delay-differential equations with discrete delay", Int. J. Numer. Meth. Eng. 61, 2004,
117–141 (the method and its milling example).
T. Insperger and G. Stépán, *Semi-Discretization for Time-Delay Systems*, Springer, 2011
(the method and its milling chapter).
C. F. Van Loan, "Computing integrals involving the matrix exponential", IEEE Trans.
Autom. Control 23(3), 1978, 395–404.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_array, check_int, check_positive, check_real, readonly
from flexpkm.analysis.chatter._dynamics import check_tool_tip_system
from flexpkm.analysis.chatter._expm import expm_stack
from flexpkm.analysis.chatter._process import MillingProcess, step_matrices
from flexpkm.analysis.chatter._result import StabilityLobes
from flexpkm.analysis.chatter._roots import illinois
from flexpkm.analysis.chatter.zoa import check_rpm, zoa_absolute_limit
from flexpkm.errors import ConvergenceError, InputError
from flexpkm.systems import ModalSystem

__all__ = [
    "DEFAULT_STEPS_PER_CYCLE",
    "discretisation_steps",
    "dominant_multiplier",
    "monodromy_matrix",
    "sdm_lobes",
]

#: Default density of the automatic discretisation: steps per vibration cycle of the
#: highest mode during the cut.  The first-order method's error falls as the square of
#: the step; on the 1-DOF benchmark 20 steps per cycle keep the critical depth within
#: about 1 % (tests/analysis/test_chatter_sdm.py).
DEFAULT_STEPS_PER_CYCLE = 20.0
#: Fewest steps of the automatic discretisation (a short cut still needs its shape).
MIN_AUTO_STEPS = 12
#: Most steps of the automatic discretisation.
MAX_AUTO_STEPS = 400
#: Largest number of steps accepted (the eigenvalue problem grows with it).
MAX_STEPS = 2000
#: A real multiplier: imaginary part below this fraction of its modulus.
_REAL = 1e-9
#: Memory budget of one batch of monodromy matrices [bytes] (many speeds, or many modes,
#: would otherwise allocate gigabytes at once).
_BATCH_BYTES = 64 * 2**20


class _Plant:
    """State-space data of a tool-tip modal system, reduced to the directions with modes."""

    def __init__(self, system: ModalSystem) -> None:
        check_tool_tip_system(system)
        if np.any(system.zeta <= 0):
            raise InputError(
                "dynamics must be damped (zeta > 0 for every mode): an undamped mode "
                f"chatters at any depth of cut; got zeta = {system.zeta.tolist()}"
            )
        ss = system.to_state_space()
        # states [omega eta, eta']: the free motion is a rotation of norm ~omega instead of
        # ~omega^2, which keeps the exponentials accurate (the multipliers do not change)
        t = np.concatenate([system.omega, np.ones(system.n_modes)])
        self.A0 = np.asarray(ss.A, dtype=float) * t[:, None] / t[None, :]
        self.B = np.asarray(ss.B, dtype=float) * t[:, None]
        c = np.asarray(ss.C, dtype=float) / t[None, :]
        self.active = np.flatnonzero(np.any(c != 0, axis=1))
        if self.active.size == 0:
            raise InputError("dynamics has no mode that moves the tool tip in x or y")
        self.C = c[self.active]
        self.n = self.A0.shape[0]
        self.p = int(self.active.size)


def _check_points(
    rpm: ArrayLike, depth: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    n = np.atleast_1d(check_array("rpm", rpm, lo=0.0, lo_open=True))
    a = np.atleast_1d(check_array("depth", depth, lo=0.0, lo_open=True))
    if n.ndim != 1 or a.ndim != 1:
        raise InputError(
            f"rpm and depth must be scalars or 1-D arrays, got shapes {n.shape} and {a.shape}"
        )
    try:
        n_b, a_b = np.broadcast_arrays(n, a)
    except ValueError:
        raise InputError(
            f"rpm and depth must have the same length (or one of them 1), got {n.size} and {a.size}"
        ) from None
    return np.array(n_b, dtype=float), np.array(a_b, dtype=float)


def _monodromy(
    plant: _Plant,
    process: MillingProcess,
    rpm: NDArray[np.float64],
    depth: NDArray[np.float64],
    steps: int,
) -> NDArray[np.float64]:
    """Monodromy matrices of points ``(rpm[k], depth[k])``: (n_points, dim, dim)."""
    npt = rpm.size
    n, p, m = plant.n, plant.p, steps
    omega = rpm * (2.0 * math.pi / 60.0)
    tau = process.pitch_angle / omega
    cut = np.minimum(
        process.exit_angle - process.entry_angle + process.helix_lag_rate * depth,
        process.pitch_angle,
    )
    dphi = cut / m
    h = dphi / omega
    free = np.maximum(tau - cut / omega, 0.0)
    w = step_matrices(process, np.full(npt, process.entry_angle), dphi, m, depth)
    w = w[..., plant.active]  # (P, m, 2, p): force per delayed displacement
    g = np.einsum("ij,pmjk->pmik", plant.B, w)  # (P, m, n, p)
    lmat = plant.A0 - np.einsum("pmik,kj->pmij", g, plant.C)
    hh = h[:, None, None, None]
    lh, gh = lmat * hh, g * hh
    # scale the input block so that the block exponential stays well balanced
    scale = np.maximum(
        np.max(np.abs(gh), axis=(-2, -1)) / np.maximum(np.max(np.abs(lh), axis=(-2, -1)), 1.0),
        1.0,
    )[..., None, None]
    big = np.zeros((npt, m, n + 2 * p, n + 2 * p))
    big[..., :n, :n] = lh
    big[..., :n, n : n + p] = gh / scale
    big[..., n : n + p, n + p :] = np.eye(p)
    e = expm_stack(big)
    pm = e[..., :n, :n]
    r0 = e[..., :n, n : n + p] * scale
    r1 = e[..., :n, n + p :] * scale
    qa, qb = r0 - r1, r1
    dim = n + p * (m + 1)
    x = np.zeros((npt, n, dim))
    x[:, :, :n] = np.eye(n)
    phi = np.zeros((npt, dim, dim))
    for i in range(m):
        phi[:, n + p * i : n + p * (i + 1), :] = plant.C @ x
        x = pm[:, i] @ x
        x[:, :, n + p * i : n + p * (i + 1)] += qa[:, i]
        x[:, :, n + p * (i + 1) : n + p * (i + 2)] += qb[:, i]
    phi[:, n + p * m :, :] = plant.C @ x
    ef = expm_stack(plant.A0 * free[:, None, None])
    phi[:, :n, :] = ef @ x
    return phi


def discretisation_steps(
    system: ModalSystem,
    process: MillingProcess,
    rpm: ArrayLike,
    *,
    steps_per_cycle: float = DEFAULT_STEPS_PER_CYCLE,
) -> NDArray[np.int64]:
    """Automatic discretisation number at each spindle speed.

    ``m = steps_per_cycle f_max t_cut`` rounded up to a ladder of values ~15 % apart (so
    that speeds share a few matrix sizes and stay vectorised), at least
    :data:`MIN_AUTO_STEPS` and at most :data:`MAX_AUTO_STEPS`; ``f_max`` is the highest
    natural frequency of ``system`` and ``t_cut`` the time a tooth spends in the cut per
    tooth pass (without the helix lag).

    Returns
    -------
    ndarray of int, shape (n_speed,)
    """
    plant_omega = check_tool_tip_system(system).omega
    n = check_array("rpm", rpm, ndim=1, lo=0.0, lo_open=True)
    density = check_positive("steps_per_cycle", steps_per_cycle)
    cut = min(process.exit_angle - process.entry_angle, process.pitch_angle)
    cycles = float(plant_omega.max()) / (2 * math.pi) * cut / (n * 2 * math.pi / 60.0)
    want = np.clip(np.ceil(density * cycles), MIN_AUTO_STEPS, MAX_AUTO_STEPS)
    ladder = np.unique(np.ceil(MIN_AUTO_STEPS * 1.15 ** np.arange(60) / 2) * 2)
    ladder = np.append(ladder[ladder < MAX_AUTO_STEPS], MAX_AUTO_STEPS)
    return readonly(ladder[np.searchsorted(ladder, want)].astype(np.int64))


def _steps_of(
    system: ModalSystem,
    process: MillingProcess,
    rpm: NDArray[np.float64],
    steps: int | None,
    steps_per_cycle: float,
) -> NDArray[np.int64]:
    if steps is None:
        return discretisation_steps(system, process, rpm, steps_per_cycle=steps_per_cycle)
    m = check_int("steps", steps, lo=1, hi=MAX_STEPS)
    return np.full(rpm.size, m, dtype=np.int64)


def _dominant_grouped(
    plant: _Plant,
    process: MillingProcess,
    rpm: NDArray[np.float64],
    depth: NDArray[np.float64],
    steps: NDArray[np.int64],
) -> NDArray[np.complex128]:
    """Dominant multipliers of points with per-point step numbers (one batch per size)."""
    out = np.empty(rpm.size, dtype=complex)
    for m in np.unique(steps):
        sel = np.flatnonzero(steps == m)
        # the step exponentials and the monodromy matrix of one point take ~ this many
        # floats: batch the points so that a call never holds more than _BATCH_BYTES
        side = plant.n + 2 * plant.p
        dim = plant.n + plant.p * (int(m) + 1)
        per_point = 8 * (3 * int(m) * side**2 + 4 * dim**2)
        chunk = max(1, _BATCH_BYTES // per_point)
        for start in range(0, sel.size, chunk):
            part = sel[start : start + chunk]
            out[part] = _dominant(_monodromy(plant, process, rpm[part], depth[part], int(m)))
    return out


def _dominant(phi: NDArray[np.float64]) -> NDArray[np.complex128]:
    mu = np.linalg.eigvals(phi).astype(complex)
    k = np.argmax(np.abs(mu), axis=-1)
    top = np.take_along_axis(mu, k[:, None], axis=-1)[:, 0]
    # report the member of a complex pair with the non-negative imaginary part
    out: NDArray[np.complex128] = np.where(top.imag < 0, np.conj(top), top)
    return out


def monodromy_matrix(
    system: ModalSystem,
    process: MillingProcess,
    rpm: ArrayLike,
    depth: ArrayLike,
    *,
    steps: int = 40,
) -> NDArray[np.float64]:
    """Semi-discretised monodromy matrix at each (spindle speed, depth) point.

    Parameters
    ----------
    system : ModalSystem
        Tool-tip modal model, inputs (F_x, F_y), displacement outputs (x, y).
    process : MillingProcess
    rpm : float or array_like, shape (n_points,)
        Spindle speeds [rev/min].
    depth : float or array_like, shape (n_points,)
        Axial depths of cut [m] (broadcast against ``rpm``).
    steps : int
        Discretisation number ``m`` (steps per tooth pass in the cut).

    Returns
    -------
    ndarray, shape (n_points, 2 n_modes + p (steps + 1), 2 n_modes + p (steps + 1))
        Acting on ``[q(t_0); r(t_0 - tau), ..., r(t_m - tau)]``.

    References
    ----------
    Insperger and Stépán (2004) (the discrete map of the updated first-order method).
    """
    plant = _Plant(system)
    n, a = _check_points(rpm, depth)
    m = check_int("steps", steps, lo=1, hi=MAX_STEPS)
    return readonly(_monodromy(plant, process, n, a, m))


def dominant_multiplier(
    system: ModalSystem,
    process: MillingProcess,
    rpm: ArrayLike,
    depth: ArrayLike,
    *,
    steps: int | None = None,
    steps_per_cycle: float = DEFAULT_STEPS_PER_CYCLE,
) -> NDArray[np.complex128]:
    """Floquet multiplier of largest modulus at each (spindle speed, depth) point.

    The process is stable at a point when its modulus is below 1.  Parameters as
    :func:`monodromy_matrix`, except that ``steps=None`` (default) chooses the
    discretisation per speed (:func:`discretisation_steps` with ``steps_per_cycle``).

    Returns
    -------
    ndarray, shape (n_points,), complex
        Of a complex pair, the member with ``Im >= 0``.

    References
    ----------
    Insperger and Stépán (2004) (stability from the Floquet multipliers).
    """
    plant = _Plant(system)
    n, a = _check_points(rpm, depth)
    m = _steps_of(system, process, n, steps, steps_per_cycle)
    return readonly(_dominant_grouped(plant, process, n, a, m))


def _kind(mu: NDArray[np.complex128]) -> list[str]:
    out = []
    for v in mu:
        if abs(v.imag) > _REAL * abs(v):
            out.append("hopf")
        else:
            out.append("flip" if v.real < 0 else "fold")
    return out


def sdm_lobes(
    system: ModalSystem,
    process: MillingProcess,
    rpm: ArrayLike,
    *,
    steps: int | None = None,
    steps_per_cycle: float = DEFAULT_STEPS_PER_CYCLE,
    depth_max: float | None = None,
    depth_start: float | None = None,
    scan_ratio: float = 1.25,
    rtol: float = 1e-6,
    max_iter: int = 100,
) -> StabilityLobes:
    """Critical axial depth at each spindle speed by the first-order semi-discretisation.

    At each speed the depth grows from ``depth_start`` by the factor ``scan_ratio`` until
    the largest multiplier leaves the unit circle (if the start is already unstable it
    shrinks by that factor until stable); the bracket is then shrunk to ``rtol`` by the
    Illinois method.  An unstable window narrower than ``scan_ratio`` that lies below a
    stable depth of the scan can be missed; lower ``scan_ratio`` to resolve it.

    Parameters
    ----------
    system : ModalSystem
        Tool-tip modal model, inputs (F_x, F_y), displacement outputs (x, y); every mode
        damped.
    process : MillingProcess
    rpm : array_like, shape (n_speed,)
        Spindle speeds [rev/min], strictly increasing.
    steps : int, optional
        Discretisation number ``m`` (steps per tooth pass in the cut) for every speed;
        default: per speed, ``steps_per_cycle`` steps per vibration cycle of the highest
        mode (:func:`discretisation_steps`).
    steps_per_cycle : float
        Density of the automatic discretisation.
    depth_max : float, optional
        Largest depth scanned [m]; default 40 times the zero-order absolute limit.
    depth_start : float, optional
        First depth of the scan [m]; default a quarter of the zero-order absolute limit.
    scan_ratio : float
        Ratio of consecutive depths of the scan, > 1.
    rtol : float
        Relative tolerance on the critical depth.
    max_iter : int
        Most Illinois iterations.

    Returns
    -------
    StabilityLobes
        ``method = "sdm"``; ``kind`` from the critical multiplier (complex: Hopf, -1:
        flip, +1: fold); ``critical_depth`` is ``inf`` where the process is stable up to
        ``depth_max``.

    Raises
    ------
    ConvergenceError
        If no stable depth is found below ``depth_start`` (cannot happen for a damped
        structure, whose multipliers tend to ``exp(-zeta omega tau) < 1`` as the depth
        vanishes).

    References
    ----------
    Insperger and Stépán (2004); Insperger and Stépán (2011).
    """
    plant = _Plant(system)
    n = check_rpm(rpm)
    m = _steps_of(system, process, n, steps, steps_per_cycle)
    q = check_real("scan_ratio", scan_ratio, lo=1.0, lo_open=True, hi=10.0)
    tol = check_real("rtol", rtol, lo=1e-14, hi=0.1)
    iters = check_int("max_iter", max_iter, lo=1, hi=10_000)
    if depth_start is None or depth_max is None:
        a_abs = zoa_absolute_limit(system, process).depth
    start = 0.25 * a_abs if depth_start is None else check_positive("depth_start", depth_start)
    top = 40.0 * a_abs if depth_max is None else check_positive("depth_max", depth_max)
    if top <= start:
        raise InputError(f"depth_max must be > depth_start = {start:g} m, got {top:g} m")

    def excess(a: NDArray[np.float64], idx: NDArray[np.intp]) -> tuple[Any, Any]:
        mu = _dominant_grouped(plant, process, n[idx], a, m[idx])
        return np.log(np.abs(mu)), mu

    lo = np.full(n.size, start)
    f_lo, _ = excess(lo, np.arange(n.size))
    hi = lo.copy()
    f_hi = f_lo.copy()
    # unstable at the start: step down until stable
    down = np.flatnonzero(f_lo >= 0)
    for _ in range(200):
        if down.size == 0:
            break
        hi[down], f_hi[down] = lo[down], f_lo[down]
        lo[down] = lo[down] / q
        f_lo[down], _ = excess(lo[down], down)
        down = down[f_lo[down] >= 0]
    if down.size:
        raise ConvergenceError(
            f"no stable depth found below depth_start = {start:g} m at "
            f"{n[down[0]]:g} rpm (is the structure damped?)"
        )
    # stable at the start: step up until unstable or past depth_max
    up = np.flatnonzero(f_hi < 0)
    while up.size:
        nxt = np.minimum(lo[up] * q, top)
        f_nxt, _ = excess(nxt, up)
        unstable = f_nxt >= 0
        hi[up], f_hi[up] = nxt, f_nxt
        lo[up[~unstable]] = nxt[~unstable]
        f_lo[up[~unstable]] = f_nxt[~unstable]
        up = up[~unstable & (nxt < top)]
    found = f_hi >= 0
    crit = np.full(n.size, np.inf)
    mult = np.full(n.size, np.nan + 1j * np.nan)
    kind = ["none"] * n.size
    idx = np.flatnonzero(found)
    if idx.size:

        def sub(x: NDArray[np.float64], k: NDArray[np.intp]) -> tuple[Any, Any]:
            return excess(np.exp(x), idx[k])

        # in log(depth): the spectral radius is close to a power law of the depth there
        a_end, b_end, _, fb = illinois(
            sub,
            np.log(lo[idx]),
            np.log(hi[idx]),
            f_lo[idx],
            f_hi[idx],
            atol=tol,
            max_iter=iters,
        )
        crit[idx] = np.exp(b_end)
        unstable_end = np.exp(np.where(fb >= 0, b_end, a_end))
        _, mu = excess(unstable_end, idx)
        mult[idx] = mu
        for k, kd in zip(idx, _kind(mu), strict=True):
            kind[k] = kd
    return StabilityLobes(
        rpm=n,
        critical_depth=crit,
        kind=tuple(kind),
        chatter_frequency=np.full(n.size, np.nan),
        multiplier=mult,
        method="sdm",
        process=process,
        steps=m,
        depth_max=top,
    )
