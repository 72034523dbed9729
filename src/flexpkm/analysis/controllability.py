"""Controllability Gramians and the controllability indices of thesis section 4.2.

The state controllability Gramian of ``x' = A x + B u`` over the horizon ``t``

    W_c(t) = int_0^t exp(A tau) B B^T exp(A^T tau) d tau          (thesis eq. 4.18)

solves ``A W + W A^T + B B^T - exp(A t) B B^T exp(A^T t) = 0``; for ``t -> inf`` and a
stable ``A`` the last term vanishes (the Lyapunov equation).  The output controllability
Gramian for an output ``z = C_z x`` is ``W_o = C_z W_c C_z^T`` (eq. 4.21).  The index of
eq. 4.19/4.22 is the sum of the Gramian's eigenvalues times their geometric mean
(Hac & Liu's measure).

Two methods, both from numpy/scipy (no slycot):

* ``"eig"`` (default, vectorised over any leading batch dimensions): diagonalise
  ``A = V diag(lam) V^-1``; then ``W = V [Qt_ij (exp((lam_i + conj lam_j) t) - 1) /
  (lam_i + conj lam_j)] V^H`` with ``Qt = V^-1 B B^T V^-H`` — exact for any horizon,
  including ``t = inf`` for stable systems.  Used when ``V`` is well conditioned
  (``cond(V) <= options["max_cond"]``), otherwise each system falls back to
* ``"scipy"``: :func:`scipy.linalg.solve_continuous_lyapunov` (infinite horizon) or the
  Van Loan block exponential (finite horizon), one system at a time.

References
----------
Thesis section 4.2, eqs. (4.18)–(4.23), Fig. 4.8.
P. C. Hughes and R. E. Skelton (1980); A. Hac and L. Liu, "Sensor and actuator location in
motion control of flexible structures", J. Sound Vib. 167(2), 1993 (the index).
C. F. Van Loan, "Computing integrals involving the matrix exponential", IEEE TAC 23(3),
1978 (finite-horizon Gramian).
W. Gawronski, *Dynamics and Control of Structures*, Springer 1998, sec. 4.2 (modal
Gramians ``b^2 / (4 zeta omega)``).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_array, check_options, check_real, readonly
from flexpkm.errors import InputError, StabilityError

if TYPE_CHECKING:
    from flexpkm.piezo import SmartLink
    from flexpkm.systems import ModalSystem

__all__ = [
    "ControllabilitySweep",
    "SmartLinkStudy",
    "controllability_gramian",
    "controllability_index",
    "controllability_sweep",
    "lyapunov_residual",
    "output_controllability_gramian",
    "smartlink_gramians",
    "smartlink_modal_system",
    "smartlink_output_matrix",
    "smartlink_study",
]

_DEFAULTS: dict[str, Any] = {"method": "eig", "max_cond": 1e8, "balance": True}


def _as_ab(sys_or_a: Any, b: ArrayLike | None) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    if b is None:
        if not (hasattr(sys_or_a, "A") and hasattr(sys_or_a, "B")):
            raise InputError(
                "controllability_gramian expects a StateSpace (with .A, .B) or the arrays "
                f"A and B, got {type(sys_or_a).__name__}"
            )
        a_in, b_in = sys_or_a.A, sys_or_a.B
    else:
        a_in, b_in = sys_or_a, b
    a = np.asarray(check_array("A", a_in), dtype=float)
    bb = np.asarray(check_array("B", b_in), dtype=float)
    if a.ndim < 2 or a.shape[-1] != a.shape[-2]:
        raise InputError(f"A must be square (..., n, n), got shape {a.shape}")
    if bb.ndim < 2 or bb.shape[-2] != a.shape[-1]:
        raise InputError(f"B must have shape (..., {a.shape[-1]}, n_in), got {bb.shape}")
    try:
        batch = np.broadcast_shapes(a.shape[:-2], bb.shape[:-2])
    except ValueError:
        raise InputError(
            f"A and B batch dimensions do not broadcast: {a.shape} and {bb.shape}"
        ) from None
    n = a.shape[-1]
    return (
        np.broadcast_to(a, (*batch, n, n)),
        np.broadcast_to(bb, (*batch, n, bb.shape[-1])),
    )


def _balance(a: NDArray[np.float64], iterations: int = 30) -> NDArray[np.float64]:
    """Diagonal scaling ``s`` (powers of 2) making row and column norms of
    ``diag(s)^-1 A diag(s)`` comparable; vectorised over the batch (Osborne's iteration,
    all rows at once with half steps, which keeps the simultaneous update from
    oscillating).  Powers of 2 make the similarity exact in floating point.

    References
    ----------
    E. E. Osborne, "On pre-conditioning of matrices", J. ACM 7(4), 1960.
    """
    n = a.shape[-1]
    s = np.ones((*a.shape[:-2], n))
    off = ~np.eye(n, dtype=bool)
    absa = np.abs(a) * off
    for _ in range(iterations):
        scaled = absa / s[..., :, None] * s[..., None, :]
        c = scaled.sum(axis=-2)
        r = scaled.sum(axis=-1)
        good = (c > 0) & (r > 0)
        with np.errstate(divide="ignore", invalid="ignore"):
            e = np.where(good, np.round(0.25 * np.log2(np.where(good, r / c, 1.0))), 0.0)
        if not np.any(e):
            break
        s = s * np.exp2(e)
    return s


def _gram_eig(
    a: NDArray[np.float64], q: NDArray[np.float64], horizon: float, max_cond: float
) -> tuple[NDArray[np.float64], NDArray[np.bool_], NDArray[np.complex128]]:
    """Batched Gramian by diagonalisation; returns (W, ok, eigenvalues), ok per item."""
    lam, v = np.linalg.eig(a)
    # Condition estimate ||V||_F ||V^-1||_F (>= cond_2(V)); a singular V (defective A)
    # is replaced by the identity so that the batched inverse never fails.
    try:
        vinv = np.linalg.inv(v)
        v_safe = v
        regular = np.ones(a.shape[:-2], dtype=bool)
    except np.linalg.LinAlgError:
        regular = np.linalg.matrix_rank(v) == a.shape[-1]
        v_safe = np.where(regular[..., None, None], v, np.eye(a.shape[-1]))
        vinv = np.linalg.inv(v_safe)
    with np.errstate(all="ignore"):
        cond = np.linalg.norm(v_safe, axis=(-2, -1)) * np.linalg.norm(vinv, axis=(-2, -1))
    ok = regular & np.isfinite(cond) & (cond <= max_cond)
    with np.errstate(all="ignore"):
        qt = vinv @ q @ np.conj(np.swapaxes(vinv, -1, -2))
        s = lam[..., :, None] + np.conj(lam[..., None, :])
        if math.isinf(horizon):
            factor = -1.0 / s
        else:
            st = s * horizon
            small = np.abs(st) < 1e-8
            factor = np.where(small, horizon * (1 + st / 2), np.expm1(st) / s)
        w = v_safe @ (qt * factor) @ np.conj(np.swapaxes(v_safe, -1, -2))
        w_real = np.real(w)
        w_real = 0.5 * (w_real + np.swapaxes(w_real, -1, -2))
    ok &= np.all(np.isfinite(w_real), axis=(-1, -2))
    return w_real, ok, lam


def _gram_scipy(a: NDArray[np.float64], q: NDArray[np.float64], horizon: float) -> NDArray[Any]:
    """One Gramian by scipy: Lyapunov solver (t = inf) or Van Loan's block exponential."""
    n = a.shape[0]
    if math.isinf(horizon):
        w = scipy.linalg.solve_continuous_lyapunov(a, -q)
    else:
        # Van Loan's block exponential on a short step t0 = t / 2^k (||A|| t0 <= 1/2, so
        # exp(-A t0) does not blow up), then doubling W(2s) = W(s) + e^{As} W(s) e^{A^T s}.
        norm = float(np.linalg.norm(a, 1))
        k = max(0, math.ceil(math.log2(max(norm * horizon, 1e-300) / 0.5))) if norm > 0 else 0
        t0 = horizon / 2**k
        blk = np.zeros((2 * n, 2 * n))
        blk[:n, :n] = -a
        blk[:n, n:] = q
        blk[n:, n:] = a.T
        e = scipy.linalg.expm(blk * t0)
        phi = e[n:, n:].T  # exp(A t0)
        w = phi @ e[:n, n:]
        for _ in range(k):
            w = w + phi @ w @ phi.T
            phi = phi @ phi
    out: NDArray[Any] = 0.5 * (w + w.T)
    return out


def controllability_gramian(
    sys: Any,
    b: ArrayLike | None = None,
    *,
    horizon: float = math.inf,
    options: Mapping[str, Any] | None = None,
) -> NDArray[np.float64]:
    """State controllability Gramian W_c(t) of ``x' = A x + B u``.

    Parameters
    ----------
    sys : StateSpace or array_like
        A :class:`flexpkm.systems.StateSpace` (any object with ``.A`` and ``.B``), or the
        state matrix ``A`` of shape ``(..., n, n)`` when ``b`` is given.  Leading batch
        dimensions are swept in one vectorised call.
    b : array_like, optional
        Input matrix ``(..., n, n_in)`` when ``sys`` is an array.
    horizon : float
        Integration horizon t [s]; ``math.inf`` (default) for the infinite-horizon Gramian,
        which needs an asymptotically stable ``A``.
    options : mapping, optional
        ``method``: ``"eig"`` (vectorised diagonalisation, default; falls back per system to
        scipy when the eigenvector matrix is ill conditioned) or ``"scipy"``;
        ``max_cond`` (1e8): the conditioning limit of the eigenvector matrix;
        ``balance`` (True): exact power-of-2 diagonal balancing of ``A`` first
        (Osborne's iteration, vectorised).

    Returns
    -------
    ndarray, shape (..., n, n)
        Symmetric positive semi-definite Gramian (read-only).

    Raises
    ------
    StabilityError
        Infinite horizon requested for a system that is not asymptotically stable.

    References
    ----------
    Thesis eq. (4.18); Van Loan (1978); Gawronski (1998), sec. 4.2.
    """
    opts = check_options("options", dict(options) if options is not None else None, _DEFAULTS)
    if opts["method"] not in ("eig", "scipy"):
        raise InputError(f"options['method'] must be 'eig' or 'scipy', got {opts['method']!r}")
    t = check_real("horizon", horizon, lo=0.0, lo_open=True, allow_inf=True)
    a, bb = _as_ab(sys, b)
    batch = a.shape[:-2]
    n = a.shape[-1]
    # Exact diagonal balancing by powers of 2 (as LAPACK gebal): modal realisations have
    # entries from 1 to omega^2 and their small Gramian eigenvalues b^2/(4 zeta omega^3)
    # are lost without it (scipy's Bartels-Stewart even returns negative ones).
    scl = _balance(a) if opts["balance"] else np.ones((*batch, n))
    a_b = a / scl[..., :, None] * scl[..., None, :]
    b_b = bb / scl[..., :, None]
    q = b_b @ np.swapaxes(b_b, -1, -2)
    lam: NDArray[Any]
    if opts["method"] == "eig":
        w, ok, lam = _gram_eig(a_b, q, t, float(opts["max_cond"]))
    else:
        w, ok, lam = np.zeros(a.shape), np.zeros(batch, dtype=bool), np.linalg.eigvals(a_b)
    if math.isinf(t):
        re = np.max(np.real(lam), axis=-1)
        if np.any(re >= 0):
            raise StabilityError(
                "the infinite-horizon Gramian needs an asymptotically stable A "
                f"(largest real part of a pole {float(np.max(re)):g} >= 0); "
                "give a finite horizon"
            )
    if not np.all(ok):
        flat_a = a_b.reshape(-1, n, n)
        flat_q = q.reshape(-1, n, n)
        flat_w = w.reshape(-1, n, n).copy()
        for i in np.flatnonzero(~ok.reshape(-1)):
            flat_w[i] = _gram_scipy(flat_a[i], flat_q[i], t)
        w = flat_w.reshape(w.shape)
    w = w * scl[..., :, None] * scl[..., None, :]
    return readonly(np.array(w, dtype=float))


def output_controllability_gramian(
    sys: Any,
    c_out: ArrayLike,
    b: ArrayLike | None = None,
    *,
    horizon: float = math.inf,
    options: Mapping[str, Any] | None = None,
) -> NDArray[np.float64]:
    """Output controllability Gramian ``W_o = C_z W_c C_z^T`` for the output ``z = C_z x``.

    Parameters
    ----------
    sys, b, horizon, options
        As for :func:`controllability_gramian`.
    c_out : array_like, shape (..., n_z, n)
        Output matrix of the physical output of interest (thesis eq. 4.20).

    Returns
    -------
    ndarray, shape (..., n_z, n_z)

    References
    ----------
    Thesis eqs. (4.20)–(4.21).
    """
    w = controllability_gramian(sys, b, horizon=horizon, options=options)
    c = np.asarray(check_array("c_out", c_out), dtype=float)
    if c.ndim < 2 or c.shape[-1] != w.shape[-1]:
        raise InputError(f"c_out must have shape (..., n_z, {w.shape[-1]}), got {c.shape}")
    wo = c @ w @ np.swapaxes(c, -1, -2)
    return readonly(np.array(0.5 * (wo + np.swapaxes(wo, -1, -2))))


def lyapunov_residual(
    a: ArrayLike, b: ArrayLike, w: ArrayLike, *, horizon: float = math.inf
) -> NDArray[np.float64]:
    """Relative residual of the Gramian equation, per batch item.

    ``||A W + W A^T + B B^T - E B B^T E^T||_F / (2 ||A||_F ||W||_F + ||B B^T||_F)`` with
    ``E = exp(A t)`` (zero for ``t = inf``).

    References
    ----------
    Thesis eq. (4.18); Van Loan (1978).
    """
    aa, bb = _as_ab(a, b)
    ww = np.asarray(w, dtype=float)
    q = bb @ np.swapaxes(bb, -1, -2)
    r = aa @ ww + ww @ np.swapaxes(aa, -1, -2) + q
    if not math.isinf(horizon):
        flat = aa.reshape(-1, *aa.shape[-2:])
        e = np.stack([scipy.linalg.expm(x * horizon) for x in flat]).reshape(aa.shape)
        r = r - e @ q @ np.swapaxes(e, -1, -2)

    def fro(x: NDArray[Any]) -> NDArray[Any]:
        return np.asarray(np.sqrt(np.sum(x * x, axis=(-1, -2))))

    return readonly(np.array(fro(r) / (2 * fro(aa) * fro(ww) + fro(q))))


def controllability_index(gramian: ArrayLike) -> NDArray[np.float64]:
    """Index of thesis eq. (4.19)/(4.22): ``(sum lambda_i) * (prod lambda_i)^(1/n)``.

    Parameters
    ----------
    gramian : array_like, shape (..., n, n)
        Symmetric Gramian(s).

    Returns
    -------
    ndarray, shape (...)
        The index, as ``trace(W) * det(W)^(1/n)`` (the same quantity); the determinant
        through the log-determinant of the diagonally scaled matrix (no underflow, accurate
        for graded Gramians); 0 when W is not positive definite (an uncontrollable
        direction).

    References
    ----------
    Thesis eqs. (4.19), (4.22); Hac & Liu (1993).
    """
    w = np.asarray(check_array("gramian", gramian), dtype=float)
    if w.ndim < 2 or w.shape[-1] != w.shape[-2]:
        raise InputError(f"gramian must be square (..., n, n), got shape {w.shape}")
    # sum(lambda) = trace W and prod(lambda) = det W.  The determinant is taken on the
    # diagonally scaled ("correlation") matrix C = S^-1 W S^-1, S = sqrt(diag W): modal
    # Gramians are strongly graded (eigenvalues over 10+ decades) and an eigensolver's
    # absolute error eps*||W|| would swamp the small eigenvalues, while C is well
    # conditioned.
    ws = 0.5 * (w + np.swapaxes(w, -1, -2))
    d = np.diagonal(ws, axis1=-2, axis2=-1)
    total = d.sum(axis=-1)
    n = w.shape[-1]
    pos = np.all(d > 0, axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        sd = np.sqrt(np.where(d > 0, d, 1.0))
        c = ws / sd[..., :, None] / sd[..., None, :]
        sign, logdet_c = np.linalg.slogdet(c)
        logdet = np.sum(np.log(sd), axis=-1) * 2 + logdet_c
        geo = np.where(pos & (sign > 0), np.exp(logdet / n), 0.0)
    return readonly(np.array(total * geo, dtype=float))


# --------------------------------------------------------------------------- smart link


def smartlink_modal_system(link: SmartLink) -> ModalSystem:
    """The smart link as a :class:`flexpkm.systems.ModalSystem` (actuator -> sensor volts).

    ``to_state_space()`` of the result is thesis eq. (4.16) with states ``[eta, eta']``,
    ``to_state_space().to_control()`` the python-control object, and ``frf`` eq. (4.17).

    References
    ----------
    Thesis eqs. (4.14)–(4.17).
    """
    from flexpkm.systems import ModalSystem

    return ModalSystem(
        link.omega,
        link.zeta,
        link.b_modal,
        link.c_modal,
        name=f"smartlink x{link.tip_mass_scale:g}" + (" uniform" if link.uniform else ""),
    )


def smartlink_output_matrix(link: SmartLink, position: float | None = None) -> NDArray[Any]:
    """Output matrix of eq. (4.20): per-mode displacement contributions at ``position``.

    Parameters
    ----------
    link : SmartLink
    position : float, optional
        Point of interest x [m] from the base (default: ``link.output_position``, the
        model's ``controllability.output_position`` or the tip).

    Returns
    -------
    ndarray, shape (n_modes, 2 n_modes)
        ``[diag(phi_r(x)), 0]`` acting on the state ``[eta, eta']``.

    References
    ----------
    Thesis eq. (4.20).
    """
    length = link.beam_length
    x = link.output_position if position is None else position
    x = length if x != x else check_real("position", x, lo=0.0, hi=length)
    phi = link.mode_shapes(np.array([x]))[0]
    n = phi.size
    c = np.zeros((n, 2 * n))
    c[:, :n] = np.diag(phi)
    return readonly(c)


def smartlink_gramians(
    link: SmartLink,
    *,
    horizon: float | None = None,
    position: float | None = None,
    options: Mapping[str, Any] | None = None,
) -> tuple[NDArray[Any], NDArray[Any]]:
    """State and output Gramians of each PZT pair alone, shapes ``(p, 2n, 2n)``, ``(p, n, n)``.

    Superposition (eq. 4.23): the Gramian of all pairs driven together is the sum over the
    first axis (``B B^T = sum_j b_j b_j^T``).  ``horizon`` [s] and ``position`` [m]
    default to the model's ``[controllability]`` values carried by ``link``.

    References
    ----------
    Thesis eqs. (4.18)–(4.23).
    """
    ss = smartlink_modal_system(link).to_state_space()
    p = ss.B.shape[1]
    b_each = np.stack([ss.B[:, [j]] for j in range(p)])
    a = np.broadcast_to(ss.A, (p, *ss.A.shape))
    t = link.horizon if horizon is None else horizon
    w = controllability_gramian(a, b_each, horizon=t, options=options)
    c = smartlink_output_matrix(link, position)
    wo = c @ w @ c.T
    return readonly(np.array(w)), readonly(np.array(wo))


def _link_indices(
    links: Sequence[SmartLink],
    horizon: float | None,
    position: float | None,
    options: Mapping[str, Any] | None,
) -> tuple[NDArray[Any], NDArray[Any], NDArray[Any], NDArray[Any]]:
    """Indices (n_links, n_pairs) and superposed (n_links,), one batched Gramian call."""
    n_pairs = links[0].n_pairs
    sss = [smartlink_modal_system(lk).to_state_space() for lk in links]
    a = np.stack([np.broadcast_to(ss.A, (n_pairs, *ss.A.shape)) for ss in sss])
    b = np.stack([np.stack([ss.B[:, [j]] for j in range(n_pairs)]) for ss in sss])
    t = links[0].horizon if horizon is None else horizon
    w = controllability_gramian(a, b, horizon=t, options=options)
    cs = np.stack([smartlink_output_matrix(lk, position) for lk in links])
    wo = cs[:, None] @ w @ np.swapaxes(cs, -1, -2)[:, None]
    return (
        controllability_index(w),
        controllability_index(wo),
        controllability_index(w.sum(axis=1)),
        controllability_index(wo.sum(axis=1)),
    )


@dataclass(frozen=True)
class ControllabilitySweep:
    """State and output controllability indices of each PZT pair versus a parameter.

    Attributes
    ----------
    tip_mass_scale : ndarray, shape (n_scales,)
        Tip mass as a multiple of the model's nominal tip mass [-].
    parameter : str or None
        The swept ``--set`` key (None: tip mass only).
    values : ndarray, shape (n_values,)
        Values of ``parameter`` (``[nan]`` when none is swept).
    state_index, output_index : ndarray, shape (n_values, n_scales, n_pairs)
        Indices of eq. (4.19) / (4.22) for each pair driven alone.
    state_index_all, output_index_all : ndarray, shape (n_values, n_scales)
        Indices of the superposed Gramian of all pairs (eq. 4.23).
    omega : ndarray, shape (n_values, n_scales, n_modes)
        Natural frequencies [rad/s].
    horizon : float
        Gramian horizon [s] (inf: infinite horizon).
    position : float
        Output point of eq. (4.20) [m].

    References
    ----------
    Thesis section 4.3.2, Fig. 4.8.
    """

    tip_mass_scale: NDArray[np.float64]
    parameter: str | None
    values: NDArray[np.float64]
    state_index: NDArray[np.float64]
    output_index: NDArray[np.float64]
    state_index_all: NDArray[np.float64]
    output_index_all: NDArray[np.float64]
    omega: NDArray[np.float64]
    horizon: float
    position: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data."""
        return {
            "tip_mass_scale": self.tip_mass_scale.tolist(),
            "parameter": self.parameter,
            "values": self.values.tolist(),
            "state_controllability_index": self.state_index.tolist(),
            "output_controllability_index": self.output_index.tolist(),
            "state_controllability_index_all": self.state_index_all.tolist(),
            "output_controllability_index_all": self.output_index_all.tolist(),
            "omega_rad_s": self.omega.tolist(),
            "horizon_s": self.horizon,
            "position_m": self.position,
        }

    def plot(self, ax: Any = None, *, kind: str = "state") -> Any:
        """Plot the indices of each pair versus tip mass (Fig. 4.8 style); returns the axes.

        For a parameter map (``parameter`` swept over several ``values``) the indices are
        drawn versus the parameter instead, one curve per pair and tip mass.
        """
        from flexpkm.plotting import new_figure

        if ax is None:
            _, ax = new_figure()
        idx = self.state_index if kind == "state" else self.output_index
        if self.parameter is not None and self.values.size > 1:
            # A map: index versus the swept parameter, one curve per pair and tip mass.
            for k, scale in enumerate(self.tip_mass_scale):
                for j in range(idx.shape[-1]):
                    ax.semilogy(
                        self.values,
                        idx[:, k, j],
                        marker="o",
                        ms=3,
                        label=f"pair {j + 1}, tip x{scale:g}",
                    )
            ax.set_xlabel(f"{self.parameter} [SI]")
        else:
            for j in range(idx.shape[-1]):
                ax.semilogy(
                    self.tip_mass_scale, idx[0, :, j], marker="o", ms=3, label=f"pair {j + 1}"
                )
            ax.set_xlabel("tip mass / nominal [-]")
        ax.set_ylabel(f"{kind} controllability index")
        ax.legend()
        ax.grid(True, which="both", alpha=0.3)
        return ax


def controllability_sweep(
    model: Any,
    tip_mass_scales: ArrayLike,
    *,
    n_modes: int = 3,
    parameter: str | None = None,
    values: Iterable[Any] | None = None,
    horizon: float | None = None,
    position: float | None = None,
    uniform: bool = False,
    options: Mapping[str, Any] | None = None,
) -> ControllabilitySweep:
    """Controllability indices of every PZT pair over tip masses (and a model parameter).

    Parameters
    ----------
    model : str, Path or SmartLinkModel
        Smart-link model (embedded name, file or loaded model).
    tip_mass_scales : array_like, shape (n_scales,)
        Tip masses as multiples of the nominal one (>= 0), e.g. ``np.linspace(0, 10, 41)``.
    n_modes : int
        Number of modes kept (the thesis controls the first three).
    parameter : str, optional
        A ``--set`` key (``"pzt.3.center"``, ``"beam.thickness"``) swept over ``values``;
        the result is a map ``(n_values, n_scales, n_pairs)``.
    values : iterable of float, optional
        Values of ``parameter`` (finite reals; numpy arrays allowed).
    horizon : float, optional
        Gramian horizon [s] (``math.inf``: infinite); default the model's
        ``controllability.horizon``.
    position : float, optional
        Output point of eq. (4.20) [m]; default the model's
        ``controllability.output_position`` (or the tip).
    uniform : bool
        Use the uniform-beam model (PZT mechanical effect neglected).
    options : mapping, optional
        Passed to :func:`controllability_gramian`.

    Returns
    -------
    ControllabilitySweep

    References
    ----------
    Thesis section 4.3.2, eqs. (4.18)–(4.23), Fig. 4.8.
    """
    from flexpkm.models import load_model
    from flexpkm.piezo import smartlink

    scales = np.asarray(check_array("tip_mass_scales", tip_mass_scales, ndim=1, lo=0.0))
    if scales.size == 0:
        raise InputError("tip_mass_scales must hold at least one value")
    if (parameter is None) != (values is None):
        raise InputError("parameter and values must be given together")
    # plain Python floats: ``repr`` of a numpy scalar ("np.float64(0.1)") is no TOML value
    vals: list[float] = (
        [math.nan]
        if values is None
        else [float(v) for v in check_array("values", list(values), ndim=1)]
    )
    if not vals:
        raise InputError("values must hold at least one value")
    base = load_model(model, kind="smartlink")
    n_pairs = len(base.pzt)
    st = np.zeros((len(vals), scales.size, n_pairs))
    ou = np.zeros_like(st)
    st_all = np.zeros((len(vals), scales.size))
    ou_all = np.zeros_like(st_all)
    om = np.zeros((len(vals), scales.size, n_modes))
    pos_used = t_used = math.nan
    for iv, val in enumerate(vals):
        mdl = base if parameter is None else load_model(base, [f"{parameter}={val!r}"])
        links = [
            smartlink(mdl, tip_mass_scale=float(s), n_modes=n_modes, uniform=uniform)
            for s in scales
        ]
        st[iv], ou[iv], st_all[iv], ou_all[iv] = _link_indices(links, horizon, position, options)
        om[iv] = np.stack([lk.omega for lk in links])
        pos_used = links[0].output_position if position is None else float(position)
        t_used = links[0].horizon if horizon is None else float(horizon)
    return ControllabilitySweep(
        tip_mass_scale=readonly(np.array(scales)),
        parameter=parameter,
        values=readonly(np.array(vals, dtype=float)),
        state_index=readonly(st),
        output_index=readonly(ou),
        state_index_all=readonly(st_all),
        output_index_all=readonly(ou_all),
        omega=readonly(om),
        horizon=t_used,
        position=pos_used,
    )


@dataclass(frozen=True)
class SmartLinkStudy:
    """Frequencies, collocated residues and controllability of selected pairs per tip mass.

    What ``flexpkm smartlink --json`` prints (one record per tip-mass value).

    Attributes
    ----------
    tip_mass_scale : ndarray, shape (n_scales,)
        Tip masses as multiples of the nominal one [-].
    pairs : tuple of int
        The reported PZT pairs (1-based).
    uniform : bool
        Uniform-beam model used.
    omega : ndarray, shape (n_scales, n_modes)
        Natural frequencies [rad/s].
    residues : ndarray, shape (n_scales, n_sel, n_modes)
        Collocated residues F_r of each selected pair [V/V rad^2/s^2].
    state_index, output_index : ndarray, shape (n_scales, n_sel)
        Indices of eqs. (4.19) and (4.22) of each selected pair.
    links : tuple of SmartLink
        The underlying models (for plots).

    References
    ----------
    Thesis sections 4.1.4, 4.2, 4.3; Table 5.1.
    """

    tip_mass_scale: NDArray[np.float64]
    pairs: tuple[int, ...]
    uniform: bool
    omega: NDArray[np.float64]
    residues: NDArray[np.float64]
    state_index: NDArray[np.float64]
    output_index: NDArray[np.float64]
    links: tuple[Any, ...]

    def records(self) -> list[dict[str, Any]]:
        """One JSON-ready record per tip mass."""
        return [
            {
                "tip_mass_scale": float(s),
                "pairs": list(self.pairs),
                "uniform": self.uniform,
                "omega_rad_s": self.omega[k].tolist(),
                "freq_hz": (self.omega[k] / (2 * np.pi)).tolist(),
                "residues": self.residues[k].tolist(),
                "state_controllability_index": self.state_index[k].tolist(),
                "output_controllability_index": self.output_index[k].tolist(),
            }
            for k, s in enumerate(self.tip_mass_scale)
        ]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data: ``{"pairs", "uniform", "results": records()}``."""
        return {"pairs": list(self.pairs), "uniform": self.uniform, "results": self.records()}


def smartlink_study(
    model: Any,
    tip_mass_scales: ArrayLike,
    *,
    pairs: Sequence[int] | None = None,
    n_modes: int = 3,
    uniform: bool = False,
    horizon: float | None = None,
    position: float | None = None,
) -> SmartLinkStudy:
    """Smart-link summary per tip mass: frequencies, residues, controllability indices.

    Parameters
    ----------
    model : str, Path or SmartLinkModel
        Smart-link model.
    tip_mass_scales : array_like, shape (n_scales,)
        Tip masses as multiples of the nominal one (>= 0).
    pairs : sequence of int, optional
        PZT pairs to report (1-based; default all).
    n_modes : int
        Modes kept.
    uniform : bool
        Uniform-beam model.
    horizon, position
        As for :func:`controllability_sweep`.

    Returns
    -------
    SmartLinkStudy

    References
    ----------
    Thesis sections 4.1.4–4.3, eqs. (4.17)–(4.23), Table 5.1.
    """
    from flexpkm.models import load_model
    from flexpkm.piezo import smartlink

    mdl = load_model(model, kind="smartlink")
    scales = np.asarray(check_array("tip_mass_scales", tip_mass_scales, ndim=1, lo=0.0))
    if scales.size == 0:
        raise InputError("tip_mass_scales must hold at least one value")
    n_pairs = len(mdl.pzt)
    sel = tuple(range(1, n_pairs + 1)) if pairs is None else tuple(pairs)
    for p in sel:
        if isinstance(p, bool) or not isinstance(p, (int, np.integer)) or not 1 <= p <= n_pairs:
            raise InputError(f"pair must be an integer in 1..{n_pairs}, got {p!r}")
    links = tuple(
        smartlink(mdl, tip_mass_scale=float(s), n_modes=n_modes, uniform=uniform) for s in scales
    )
    st, ou, _, _ = _link_indices(links, horizon, position, None)
    idx = [p - 1 for p in sel]
    res = np.stack([np.stack([lk.residues[j, j] for j in idx]) for lk in links])
    return SmartLinkStudy(
        tip_mass_scale=readonly(np.array(scales)),
        pairs=sel,
        uniform=bool(uniform),
        omega=readonly(np.stack([lk.omega for lk in links])),
        residues=readonly(res),
        state_index=readonly(np.array(st[:, idx])),
        output_index=readonly(np.array(ou[:, idx])),
        links=links,
    )
