"""Modal analysis of an assembled frame: sparse shift-invert with a Sturm-count check.

``K phi = omega^2 M phi`` is solved for the lowest modes by Lanczos in shift-invert mode
(:func:`scipy.sparse.linalg.eigsh` with ``sigma``).  Every solve is verified with the
Sturm sequence property: the number of eigenvalues below a shift ``s`` equals the number
of negative pivots of an LDLᵀ factorisation of ``K - s M`` (Sylvester's law of inertia), so
no mode is missed.  Rigid-body and mechanism modes (released by joints) are counted the
same way and reported separately.

References
----------
K.-J. Bathe, Finite Element Procedures, Prentice Hall 1996, sections 11.4.3 (Sturm
sequence check) and 11.6 (subspace/Lanczos with shifting).  Thesis ch. 3.1, eq. (3.2)
(modal superposition of the FRF) and ch. 3.2.3 (modal damping identified by EMA).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_array, check_choice, check_int, check_real, describe, readonly
from flexpkm.errors import ConvergenceError, InputError, RootCountError
from flexpkm.fem.assembly import FEModel

if TYPE_CHECKING:  # pragma: no cover
    from flexpkm.systems import ModalSystem

__all__ = ["STURM_METHODS", "ModalResult", "mac", "modal_analysis", "sturm_count"]

Array = NDArray[np.float64]

#: Sturm-count methods of :func:`sturm_count` (and ``modal_analysis(sturm=...)``).
STURM_METHODS = ("auto", "sparse", "dense")

#: Relative gap below which two eigenvalues count as one repeated eigenvalue.
_CLUSTER_RTOL = 1e-6


def _cluster_end(lam: Array, k: int) -> int:
    """Smallest ``k' >= k`` such that ``lam[k'-1]`` and ``lam[k']`` are separated (or the end)."""
    j = k
    while j < lam.size and lam[j] - lam[j - 1] <= _CLUSTER_RTOL * max(abs(lam[j]), 1e-300):
        j += 1
    return j


def _lambda_scale(fe: FEModel) -> float:
    dk = np.abs(fe.K.diagonal())
    dm = np.abs(fe.M.diagonal())
    ok = (dm > 0) & (dk > 0)
    if not np.any(ok):
        return 1.0
    return float(np.median(dk[ok] / dm[ok]))


def sturm_count(
    K: sp.spmatrix | Array,
    M: sp.spmatrix | Array,
    shift: float,
    *,
    method: str = "auto",
    orderings: dict[Any, Any] | None = None,
) -> int:
    """Number of eigenvalues of ``K x = lam M x`` below ``shift`` (``lam`` in [rad^2/s^2]).

    Counts the negative pivots of an LDLᵀ factorisation of ``K - shift M``.  ``sparse``
    uses SuperLU with symmetric (diagonal) pivoting and a symmetric ordering, whose
    ``U`` diagonal then holds the LDLᵀ pivots; ``dense`` uses ``scipy.linalg.ldl``
    (Bunch-Kaufman) and counts negative eigenvalues of the block-diagonal factor.
    ``auto`` tries sparse and falls back to dense when the ordering was not symmetric.

    ``orderings`` (optional, e.g. a frame topology's cache) keeps the minimum-degree
    ordering of the sparsity pattern: a later count of a matrix with the same pattern
    (another configuration, another shift) factorises in that order instead of
    computing it again.  The inertia does not depend on the symmetric ordering
    (Sylvester's law); when that factorisation fails the count is made afresh.

    References
    ----------
    Bathe (1996), section 11.4.3; J. R. Bunch, L. Kaufman, Math. Comp. 31 (1977) 163-179.
    """
    A = (sp.csc_matrix(K) - shift * sp.csc_matrix(M)).tocsc()
    n = A.shape[0]
    if method in ("auto", "sparse"):
        count = _sparse_inertia(A, orderings)
        if count is not None:
            return count
        if method == "sparse":
            raise ConvergenceError(
                "sparse LDL^T inertia failed (zero pivot or row pivoting); use method='dense'"
            )
    if n > 6000:
        raise ConvergenceError(f"dense Sturm count refused for {n} dofs (> 6000)")
    _, D, _ = sla.ldl(A.toarray(), lower=True, hermitian=True)
    return int(np.count_nonzero(np.linalg.eigvalsh(D) < 0))


def _diagonal_pivot_lu(A: Any, permc_spec: str) -> Any:
    """SuperLU of CSC ``A`` with a symmetric ordering and diagonal pivots, or None when it
    pivoted off the diagonal or met a zero pivot: then its ``U`` diagonal holds the LDLᵀ
    pivots (Sylvester's inertia of ``A``)."""
    try:
        lu = spla.splu(
            A, permc_spec=permc_spec, diag_pivot_thresh=0.0, options={"SymmetricMode": True}
        )
    except RuntimeError:
        return None
    if not np.array_equal(lu.perm_r, lu.perm_c):
        return None
    d = lu.U.diagonal()
    if not (np.all(np.isfinite(d)) and np.all(d != 0)):
        return None
    return lu


def _negative_pivots(A: Any, permc_spec: str) -> tuple[int, NDArray[np.intp]] | None:
    """Negative LDLᵀ pivots of SuperLU with diagonal pivoting and the symmetric order it
    factorised in (``A[p][:, p]`` in natural order), or None (row pivoting or a zero
    pivot)."""
    lu = _diagonal_pivot_lu(A, permc_spec)
    if lu is None:
        return None
    return int(np.count_nonzero(lu.U.diagonal() < 0)), np.argsort(lu.perm_c)


def _sparse_inertia(A: Any, orderings: dict[Any, Any] | None) -> int | None:
    """The sparse Sturm count of CSC ``A``, in the kept ordering of its pattern if any."""
    key = "sturm_ordering"
    kept = None if orderings is None else orderings.get(key)
    if (
        kept is not None
        and np.array_equal(kept[0], A.indptr)
        and np.array_equal(kept[1], A.indices)
    ):
        p = kept[2]
        reused = _negative_pivots(sp.csc_matrix(A[p][:, p]), "NATURAL")
        if reused is not None:
            return reused[0]
    fresh = _negative_pivots(A, "MMD_AT_PLUS_A")
    if fresh is None:
        return None
    if orderings is not None:
        orderings[key] = (A.indptr.copy(), A.indices.copy(), fresh[1])
    return fresh[0]


def mac(phi_a: ArrayLike, phi_b: ArrayLike, weight: Any = None) -> Array:
    """Modal assurance criterion ``(n_a, n_b)`` between the columns of two shape sets.

    ``MAC_ij = |a_iᴴ W b_j|^2 / ((a_iᴴ W a_i)(b_jᴴ W b_j))`` with ``W = I`` unless a
    weighting matrix (e.g. the mass matrix) is given.

    References
    ----------
    R. J. Allemang, "The modal assurance criterion - twenty years of use and abuse",
    Sound and Vibration 37(8) (2003) 14-21.
    """
    A = np.asarray(phi_a)
    B = np.asarray(phi_b)
    if A.ndim == 1:
        A = A[:, None]
    if B.ndim == 1:
        B = B[:, None]
    if A.ndim != 2 or B.ndim != 2 or A.shape[0] != B.shape[0]:
        raise InputError(
            "phi_a and phi_b must be (n_dof, n_modes) with the same n_dof, "
            f"got {A.shape}, {B.shape}"
        )
    WB = B if weight is None else weight @ B
    WA = A if weight is None else weight @ A
    cross = np.abs(A.conj().T @ WB) ** 2
    na = np.real(np.einsum("ij,ij->j", A.conj(), WA))
    nb = np.real(np.einsum("ij,ij->j", B.conj(), WB))
    with np.errstate(divide="ignore", invalid="ignore"):
        out: Array = cross / np.outer(na, nb)
    return readonly(np.nan_to_num(out))


# eq=False: identity equality and hashing (fields hold numpy arrays)
#: A mode with less than this share of translational kinetic energy is a rotation mode.
ROTATION_SHARE = 0.5


@dataclass(frozen=True, eq=False)
class ModalResult:
    """Modes of an :class:`~flexpkm.fem.FEModel` (frozen; arrays read-only).

    Attributes
    ----------
    omega : ndarray (n_modes,)
        Flexible natural frequencies [rad/s], ascending.
    shapes : ndarray (n_dof, n_modes)
        Mass-normalised flexible mode shapes in the model's reduced coordinates
        (``shapesᵀ M shapes = I``, ``shapesᵀ K shapes = diag(omega^2)``).
    zeta : ndarray (n_modes,)
        Modal damping ratios [-].
    rigid_modes : int
        Number of zero-frequency (rigid-body/mechanism) modes.
    rigid_shapes : ndarray (n_dof, rigid_modes)
        Their mass-orthonormal shapes.
    groups : tuple of str
        Energy groups of the model.
    strain_energy : ndarray (n_groups, n_modes)
        Fraction of each mode's strain energy in each group (columns sum to 1).
    kinetic_energy : ndarray (n_groups, n_modes)
        Fraction of each mode's kinetic energy in each group (columns sum to 1).
    direction : ndarray (3, n_modes)
        Fraction of translational kinetic energy along global x, y, z.
    sturm_checked : bool
        Whether the Sturm count confirmed that no mode below the highest was missed.
    fe : FEModel
        The model.
    zeta_discrete : ndarray (n_modes,)
        Part of ``zeta`` from the discrete joint/support dashpots,
        ``phi_rᵀ C phi_r / (2 omega_r)`` (the diagonal, proportional-damping approximation;
        off-diagonal modal coupling by non-proportional dashpots is neglected).
    translational_share : ndarray (n_modes,)
        Share of each mode's kinetic energy in the translational dofs (their own mass
        blocks, ``sum(direction energies) / kinetic energy``; the translation-rotation
        coupling terms of consistent element masses are assigned to neither).  A mode
        below :data:`ROTATION_SHARE` is a rotation mode: :attr:`dominant_direction` says
        ``"rotation"`` rather than naming an arbitrary axis.
    """

    omega: Array
    shapes: Array
    zeta: Array
    rigid_modes: int
    rigid_shapes: Array
    groups: tuple[str, ...]
    strain_energy: Array
    kinetic_energy: Array
    direction: Array
    sturm_checked: bool
    fe: FEModel
    zeta_discrete: Array | None = None
    translational_share: Array | None = None

    @property
    def n_modes(self) -> int:
        """Number of flexible modes."""
        return int(self.omega.size)

    @property
    def freq_hz(self) -> Array:
        """Natural frequencies [Hz]."""
        return readonly(self.omega / (2.0 * np.pi))

    @property
    def dominant_group(self) -> tuple[str, ...]:
        """Per mode, the group holding the largest share of strain energy."""
        if not self.groups:
            return tuple("" for _ in range(self.n_modes))
        return tuple(self.groups[i] for i in np.argmax(self.strain_energy, axis=0))

    @property
    def dominant_direction(self) -> tuple[str, ...]:
        """Per mode, the global direction (x, y, z) with most translational kinetic energy,
        or ``"rotation"`` where less than :data:`ROTATION_SHARE` of the kinetic energy is
        translational (a pure rotation has no translational direction)."""
        axes = np.argmax(self.direction, axis=0)
        share = self.translational_share
        return tuple(
            "rotation" if share is not None and share[k] < ROTATION_SHARE else "xyz"[i]
            for k, i in enumerate(axes)
        )

    def full_shapes(self) -> Array:
        """Mode shapes in full coordinates ``(n_full, n_modes)`` (6 per mesh node first)."""
        return readonly(self.fe.expand(self.shapes))

    def with_damping(
        self, zeta: Any = None, *, rayleigh: tuple[float, float] | None = None
    ) -> ModalResult:
        """A copy with other modal damping (ratios or Rayleigh ``(alpha, beta)``)."""
        base = _damping(self.omega, zeta, rayleigh, self.fe.zeta)
        if self.zeta_discrete is not None:
            base = readonly(np.asarray(base) + self.zeta_discrete)
        return replace(self, zeta=base)

    def to_system(
        self, inputs: Sequence[str] | str = "tcp", outputs: Sequence[str] | str | None = None
    ) -> ModalSystem:
        """The flexible modes as a :class:`flexpkm.systems.ModalSystem`.

        The projection on :attr:`shapes` of the FE model's second-order system
        (:meth:`flexpkm.fem.FEModel.system`): forces at the output points ``inputs``,
        displacements at ``outputs`` (default collocated); rigid modes are not included.

        References
        ----------
        Thesis eq. (3.2).
        """
        from flexpkm.systems import ModalSystem

        fe_system = self.fe.system(inputs, outputs)
        return ModalSystem.from_modes(
            self.omega, self.zeta, self.shapes, fe_system.B, fe_system.Cp, name=self.fe.frame.name
        )

    def nodal_displacements(self, mode: int) -> Array:
        """Translations of every mesh node in flexible mode ``mode``, ``(3, n_mesh_nodes)`` [-]."""
        if not 0 <= mode < self.n_modes:
            raise InputError(f"mode must be in 0..{self.n_modes - 1}, got {describe(mode)}")
        u = self.fe.expand(self.shapes[:, [mode]])[: 6 * self.fe.n_mesh_nodes, 0]
        return readonly(u.reshape(-1, 6)[:, :3].T.copy())

    def plot(self, mode: int = 0, ax: Any = None, *, scale: float | None = None) -> Any:
        """3D line plot of the undeformed frame (grey) and flexible mode ``mode``.

        ``scale`` multiplies the mass-normalised shape; by default the largest nodal
        translation is drawn as 10 % of the frame's size.  See
        :func:`flexpkm.plotting.fem.plot_mode`.
        """
        from flexpkm.plotting.fem import plot_mode

        return plot_mode(self, mode, ax, scale=scale)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (what ``flexpkm modes --json`` prints, ``docs/schemas/modes.json``).

        Energy shares are fractions per group (rows in the order of ``groups``) and mode
        (columns); ``direction_fraction`` is the share of the translational kinetic energy
        along global x, y, z.
        """
        return {
            "natural_freq_hz": self.freq_hz.tolist(),
            "zeta": self.zeta.tolist(),
            "rigid_modes": self.rigid_modes,
            "dominant_group": list(self.dominant_group),
            "dominant_direction": list(self.dominant_direction),
            "groups": list(self.groups),
            "strain_energy_fraction": self.strain_energy.tolist(),
            "kinetic_energy_fraction": self.kinetic_energy.tolist(),
            "direction_fraction": self.direction.tolist(),
            "translational_energy_fraction": None
            if self.translational_share is None
            else self.translational_share.tolist(),
            "sturm_checked": self.sturm_checked,
        }


def _damping(omega: Array, zeta: Any, rayleigh: tuple[float, float] | None, default: Any) -> Array:
    n = omega.size
    if zeta is not None and rayleigh is not None:
        raise InputError("give either zeta or rayleigh, not both")
    if rayleigh is not None:
        if len(rayleigh) != 2:
            raise InputError(f"rayleigh must be (alpha, beta), got {describe(rayleigh)}")
        alpha, beta = (float(v) for v in rayleigh)
        if alpha < 0 or beta < 0 or not np.isfinite(alpha + beta):
            raise InputError(
                f"rayleigh (alpha, beta) must be finite and >= 0, got {describe(rayleigh)}"
            )
        with np.errstate(divide="ignore"):
            z = alpha / (2.0 * omega) + beta * omega / 2.0
        return readonly(z)
    value = default if zeta is None else zeta
    z = check_array("zeta", value, lo=0.0)
    if z.ndim == 0:
        out = np.full(n, float(z))
    elif z.ndim == 1:
        if z.size < n:
            # per-mode list shorter than the modes: repeat the last value (model convention)
            out = np.concatenate([z, np.full(n - z.size, z[-1])]) if z.size else np.zeros(n)
        else:
            out = np.array(z[:n], dtype=float)
    else:
        raise InputError(f"zeta must be a scalar or a 1-D list, got shape {z.shape}")
    if np.any(out >= 1.0):
        raise InputError(f"zeta must be < 1, got {describe(out.max())}")
    return readonly(out)


def modal_analysis(
    fe: FEModel,
    n_modes: int = 20,
    *,
    zeta: ArrayLike | None = None,
    rayleigh: tuple[float, float] | None = None,
    check: bool = True,
    rigid_tol: float = 1e-11,
    sturm: str = "auto",
    dense_below: int = 200,
    tol: float = 0.0,
    discrete_damping: bool = True,
    complete_clusters: bool = True,
) -> ModalResult:
    """Lowest ``n_modes`` flexible modes of an assembled frame.

    Parameters
    ----------
    fe : FEModel
        Assembled model (:func:`flexpkm.fem.assemble`).
    n_modes : int
        Number of flexible modes (rigid-body/mechanism modes come in addition); capped
        at the number of available flexible modes, and raised by one or two when the cut
        falls inside a repeated eigenvalue (see ``complete_clusters``).
    zeta : float or array_like, optional
        Modal damping ratio(s) [-]; default the frame's ``zeta``.
    rayleigh : (alpha, beta), optional
        Rayleigh damping ``C = alpha M + beta K`` [1/s, s] expressed as modal ratios
        ``zeta_r = alpha / (2 omega_r) + beta omega_r / 2``.
    check : bool
        Verify by a Sturm count that no mode below the highest one was missed.
    rigid_tol : float
        Eigenvalues below ``rigid_tol`` times the median ``K_ii / M_ii`` are rigid-body or
        mechanism modes [-]; round-off leaves rigid modes near 1e-15 of it, and for steel
        members of a few cm the default 1e-11 is ~0.1 Hz.
    sturm : str
        Sturm-count factorisation of :func:`sturm_count`: ``"auto"``, ``"sparse"`` or
        ``"dense"``.
    dense_below : int
        Models with at most this many dofs are solved by dense shift-invert (every
        eigenvalue, exact and fast for small models); larger ones by Lanczos.  The
        default is the measured crossover on a 2-core machine with one BLAS thread: at
        ~200 dofs both take the same time (prototype III, 198 dofs: ~7 ms for 30 modes),
        at 234-306 dofs Lanczos takes 0.4-0.9 of the dense time (``make bench``,
        bench_fem's crossover line).
    tol : float
        ``eigsh`` convergence tolerance (0: machine precision).
    discrete_damping : bool
        Add the modal share ``phi_rᵀ E phi_r / (2 omega_r)`` of the joint and support
        dashpots to ``zeta``.
    complete_clusters : bool
        When the cut after ``n_modes`` falls inside a repeated eigenvalue (the pairs of
        symmetric machines), return the whole cluster, so that truncated modal sums such
        as the FRF do not depend on an arbitrary basis of it.

    Returns
    -------
    ModalResult
        Frequencies, mass-normalised shapes ``(n_dof, n_modes)``, damping, rigid modes,
        energy fractions per group and direction.

    Raises
    ------
    RootCountError
        When the Sturm count disagrees with the number of modes found (after one retry
        with more Lanczos vectors).

    References
    ----------
    Bathe (1996) sections 11.4.3, 11.6; thesis eq. (3.2) and ch. 3.2.3.
    """
    if not isinstance(fe, FEModel):
        raise InputError(f"fe must be an FEModel (flexpkm.fem.assemble), got {type(fe).__name__}")
    n_req = check_int("n_modes", n_modes, lo=1)
    sturm_method = check_choice("sturm", sturm, STURM_METHODS)
    rigid_tol = check_real("rigid_tol", rigid_tol, lo=0.0)
    dense_below = check_int("dense_below", dense_below, lo=0)
    tol = check_real("tol", tol, lo=0.0)
    K, M = fe.K, fe.M
    n = fe.n_dof
    lam_scale = _lambda_scale(fe)
    lam_rigid = rigid_tol * lam_scale
    # the Sturm counts' orderings are kept with the frame's topology (Frame.with_nodes
    # shares it between configurations: the same pattern, ordered once)
    orderings: dict[Any, Any] = fe.frame._topology

    dense = n <= dense_below
    if dense:
        n_rigid_s = _rigid_count_dense(K, M, lam_rigid, sturm_method)
        hi = min(n, n_rigid_s + n_req + 4)  # extra pairs for the gap check and clusters
        lam_all, vec_all = _dense_shift_invert(K, M, -1e-4 * lam_scale, hi)
        n_rigid = int(np.count_nonzero(lam_all < lam_rigid))
        if n_rigid != n_rigid_s:
            raise RootCountError(f"rigid-mode count: eigh found {n_rigid}, Sturm count {n_rigid_s}")
        n_flex = min(n_req, n - n_rigid)
        k = n_rigid + n_flex
        if complete_clusters:
            k = _cluster_end(lam_all, k)
        lam = lam_all[:k]
        vec = vec_all[:, :k]
        checked = False
        if check:
            if k < lam_all.size and lam_all[k] - lam_all[k - 1] > 1e-6 * abs(lam_all[k]):
                shift = 0.5 * (lam_all[k - 1] + lam_all[k])
                count = sturm_count(K, M, shift, method=sturm_method, orderings=orderings)
                if count != k:
                    raise RootCountError(
                        f"modal_analysis: eigh found {k} eigenvalues below {shift:.6g} "
                        f"rad^2/s^2, the Sturm count is {count}"
                    )
            # k == n (whole spectrum) or a repeated eigenvalue at the cut: LAPACK's dense
            # solution contains every eigenvalue, nothing can be missed
            checked = True
    else:
        # The shift-invert operator is factorised at lam_rigid, below the whole spectrum
        # when there is no rigid mode: then K - lam_rigid M is positive definite and its
        # banded Cholesky (reverse Cuthill-McKee order) both proves that no eigenvalue
        # lies below lam_rigid (Sylvester: the rigid count is 0) and applies the inverse,
        # cheaper than SuperLU for these frames.  Otherwise a symmetric-ordering LU gives
        # the rigid count (its inertia) and, without rigid modes, the operator.  With
        # rigid modes a shift next to them would cost the flexible modes accuracy
        # (ARPACK's tolerance is relative to the largest Ritz value, ~1/lam_rigid): the
        # operator is then factorised at -1e-4 lam_scale, as before.
        sigma = lam_rigid
        shifted: Any = None if sturm_method == "dense" else _banded_cholesky(K, M, lam_rigid)
        if shifted is not None:
            n_rigid = 0
        else:
            shifted = None if sturm_method == "dense" else _symmetric_lu(K, M, lam_rigid)
            if shifted is not None:
                n_rigid = int(np.count_nonzero(shifted.U.diagonal() < 0))
            else:
                n_rigid = sturm_count(K, M, lam_rigid, method=sturm_method)
            if n_rigid or shifted is None:
                sigma = -1e-4 * lam_scale
                shifted = None if sturm_method == "dense" else _symmetric_lu(K, M, sigma)
        n_flex = min(n_req, n - n_rigid)
        if n_flex < 1:
            raise InputError(f"the model has no flexible modes ({n_rigid} rigid of {n} dofs)")
        k = n_rigid + n_flex
        if k >= n - 2:  # (almost) the whole spectrum: dense, every eigenvalue returned
            lam, vec = _dense_shift_invert(K, M, -1e-4 * lam_scale, n)
            end = _cluster_end(lam, k) if complete_clusters else k
            lam, vec = lam[:end], vec[:, :end]
            checked = True
        else:
            lam, vec, checked = _solve_checked(
                K,
                M,
                k,
                sigma,
                tol,
                bool(check),
                sturm_method,
                bool(complete_clusters),
                shifted,
                orderings,
            )
    lam = np.asarray(lam, float)
    vec = np.asarray(vec, float)
    # mass-normalise (eigh/eigsh already do; normalise again for robustness)
    mm = np.einsum("ij,ij->j", vec, np.asarray(M @ vec))
    if np.any(mm <= 0):
        raise ConvergenceError("a computed mode has non-positive modal mass")
    vec = vec / np.sqrt(mm)[None, :]
    rigid_vec = vec[:, :n_rigid]
    flex_vec = vec[:, n_rigid:]
    flex_lam = np.clip(lam[n_rigid:], 0.0, None)
    # sign convention: largest |component| positive
    if flex_vec.size:
        idx = np.argmax(np.abs(flex_vec), axis=0)
        sgn = np.sign(flex_vec[idx, np.arange(flex_vec.shape[1])])
        sgn[sgn == 0] = 1.0
        flex_vec = flex_vec * sgn[None, :]
    omega = np.sqrt(flex_lam)
    z = _damping(omega, zeta, rayleigh, fe.zeta)
    z_disc = np.zeros(omega.size)
    if fe.has_damping and discrete_damping and omega.size:
        cc = np.einsum("ij,ij->j", flex_vec, np.asarray(fe.E @ flex_vec))
        with np.errstate(divide="ignore", invalid="ignore"):
            z_disc = np.where(omega > 0, cc / (2.0 * np.where(omega > 0, omega, 1.0)), 0.0)
        z = readonly(np.asarray(z) + z_disc)
    se, ke, dr, share = _energies(fe, flex_vec, flex_lam)
    return ModalResult(
        omega=readonly(omega.copy()),
        shapes=readonly(flex_vec.copy()),
        zeta=z,
        rigid_modes=int(n_rigid),
        rigid_shapes=readonly(rigid_vec.copy()),
        groups=fe.groups,
        strain_energy=se,
        kinetic_energy=ke,
        direction=dr,
        sturm_checked=bool(checked),
        fe=fe,
        zeta_discrete=readonly(z_disc),
        translational_share=share,
    )


def _rigid_count_dense(K: Any, M: Any, lam_rigid: float, sturm_method: str) -> int:
    """Eigenvalues below ``lam_rigid`` of a small pencil: 0 when the dense Cholesky of
    ``K - lam_rigid M`` exists (positive definite: no eigenvalue at or below it, by
    Sylvester's law of inertia, as the banded Cholesky of the Lanczos path proves), else
    the LDLᵀ count of :func:`sturm_count` (``sturm="dense"`` always counts)."""
    if sturm_method != "dense":
        try:
            sla.cholesky(K.toarray() - lam_rigid * M.toarray(), lower=True, check_finite=False)
        except sla.LinAlgError:
            pass
        else:
            return 0
    return sturm_count(K, M, lam_rigid, method=sturm_method)


def _dense_shift_invert(K: Any, M: Any, sigma: float, k: int) -> tuple[Array, Array]:
    """Lowest ``k`` eigenpairs of a small pencil by dense shift-invert.

    With ``K - sigma M = L Lᵀ`` (``sigma < 0``), the largest eigenvalues ``mu`` of
    ``A = L⁻¹ M L⁻ᵀ`` give ``lambda = sigma + 1/mu``; LAPACK's absolute accuracy in ``mu``
    is then a relative accuracy for the lowest modes (a plain ``eigh(K, M)`` loses about
    ``lambda_max / lambda_1`` in relative accuracy of the first mode).
    """
    n = K.shape[0]
    Kd = K.toarray() - sigma * M.toarray()
    Md = M.toarray()
    try:
        Lc = sla.cholesky(Kd, lower=True)
    except sla.LinAlgError:
        raise ConvergenceError(
            "K - sigma M is not positive definite: the stiffness or mass matrix is indefinite"
        ) from None
    X = sla.solve_triangular(Lc, Md, lower=True)
    A = sla.solve_triangular(Lc, X.T, lower=True)
    A = 0.5 * (A + A.T)
    mu, Y = sla.eigh(A, subset_by_index=(n - k, n - 1))
    mu, Y = mu[::-1], Y[:, ::-1]
    if np.any(mu <= 0):
        raise ConvergenceError("dense shift-invert found a non-positive eigenvalue of M")
    lam = sigma + 1.0 / mu
    vec = sla.solve_triangular(Lc, Y, lower=True, trans="T")
    return np.asarray(lam), np.asarray(vec)


def _solve_checked(
    K: Any,
    M: Any,
    k: int,
    sigma: float,
    tol: float,
    check: bool,
    sturm_method: str,
    complete: bool = True,
    shifted: Any = None,
    orderings: dict[Any, Any] | None = None,
) -> tuple[Array, Array, bool]:
    """``k`` lowest eigenpairs by shift-invert Lanczos, verified by a Sturm count
    (``orderings``: see :func:`sturm_count`).

    A few extra pairs are computed so that the check shift can sit in a gap of the
    spectrum at or above the k-th eigenvalue (repeated eigenvalues of symmetric machines
    straddle any shift placed just above the k-th one).  With ``complete`` the pairs up to
    that gap are returned (a repeated eigenvalue is never cut).
    """
    n = K.shape[0]
    extra = max(3, k // 4)
    for attempt in range(3):
        ks = min(n - 2, k + extra)
        lam, vec = _eigsh(K, M, ks, sigma, tol, shifted)
        end = _cluster_end(lam, k) if complete else k
        if not check and end < ks:
            return lam[:end], vec[:, :end], False
        count = -1
        for j in range(k - 1, ks - 1):
            lo, hi = lam[j], lam[j + 1]
            if hi - lo > _CLUSTER_RTOL * max(abs(hi), 1e-300):
                shift = 0.5 * (lo + hi)
                count = sturm_count(K, M, shift, method=sturm_method, orderings=orderings)
                if count == j + 1:
                    return lam[:end], vec[:, :end], True
                break
        if not check:  # a cluster runs past the computed pairs: ask for more
            extra *= 3
            if ks >= n - 2:
                return lam[:end], vec[:, :end], False
            continue
        if count < 0 and ks < n - 2:  # no gap found among the extra pairs: ask for more
            extra *= 3
            continue
        if count > ks or attempt < 2:
            extra = max(extra * 3, (count - k) + 3 if count > 0 else extra * 3)
            if ks >= n - 2:
                break
            continue
        break
    raise RootCountError(
        f"modal_analysis: the Sturm count disagrees with the {k} eigenvalues found by eigsh "
        f"(count {count}); a mode was missed"
    )


class _BandedCholesky:
    """``A⁻¹ b`` from the banded Cholesky factor of a symmetric matrix in RCM order."""

    def __init__(self, factor: Array, perm: NDArray[np.intp]) -> None:
        self._factor = factor
        self._perm = perm
        self._inv = np.argsort(perm)

    def solve(self, b: Array) -> Array:
        """``A⁻¹ b`` for ``b`` (n,) or (n, k)."""
        x = sla.cho_solve_banded((self._factor, False), b[self._perm], check_finite=False)
        out: Array = x[self._inv]
        return out

    def solve_vector(self, b: Array) -> Array:
        """``A⁻¹ b`` for one vector: LAPACK ``dpbtrs`` called directly.

        The same LAPACK routine as :meth:`solve` (so the same numbers), without
        ``cho_solve_banded``'s argument handling, which costs more than the solve itself
        for the few-hundred-dof bands of a Lanczos step.
        """
        x, info = _DPBTRS(self._factor, np.ravel(b)[self._perm], lower=0)
        if info != 0:  # pragma: no cover - the factor is a valid Cholesky factor
            raise ConvergenceError(f"dpbtrs failed (info {info})")
        out: Array = x[self._inv]
        return out


_DPBTRS = sla.get_lapack_funcs("pbtrs", dtype=np.float64)


class _VectorOperator(spla.LinearOperator):
    """A square operator applied to one vector at a time by ``func``, with nothing else.

    ARPACK's reverse communication calls the operator and the mass matrix a few hundred
    times per solve; ``LinearOperator.matvec``'s and scipy.sparse's argument checks then
    cost more than the products of a few-thousand-dof frame.  ``func`` computes the same
    numbers, so the eigenpairs are identical (the invariant test
    ``test_lean_operators_identical`` compares them bit for bit).
    """

    def __init__(self, n: int, func: Any) -> None:
        self._func = func
        super().__init__(np.float64, (n, n))

    def _matvec(self, x: Array) -> Array:
        out: Array = self._func(x)
        return out

    def matvec(self, x: Array) -> Array:
        out: Array = self._func(x)
        return out


def _csr_vector_product(A: Any) -> Any:
    """``x -> A @ x`` for a CSR matrix and one vector, by scipy's own ``csr_matvec`` kernel
    (the one ``A @ x`` ends in), or by ``A @ x`` when that kernel is not importable."""
    A = sp.csr_matrix(A)
    n_rows, n_cols = A.shape
    try:
        from scipy.sparse._sparsetools import csr_matvec
    except ImportError:  # pragma: no cover - scipy moved its private kernel

        def product(x: Array) -> Array:
            out: Array = np.asarray(A @ np.ravel(x))
            return out

        return product
    indptr, indices, data = A.indptr, A.indices, A.data

    def kernel(x: Array) -> Array:
        y = np.zeros(n_rows)
        csr_matvec(n_rows, n_cols, indptr, indices, data, np.ravel(x), y)
        return y

    return kernel


#: Largest band storage ``(bandwidth + 1) * n`` of :func:`_banded_cholesky` [entries].
_MAX_BAND_ENTRIES = 30_000_000


def _banded_cholesky(K: Any, M: Any, shift: float) -> _BandedCholesky | None:
    """Banded Cholesky (LAPACK ``dpbtrf``) of ``K - shift M`` in reverse Cuthill-McKee
    order; None when the matrix is not positive definite (an eigenvalue at or below
    ``shift``) or its band is too wide to pay off.

    References
    ----------
    E. Cuthill, J. McKee, "Reducing the bandwidth of sparse symmetric matrices", Proc. 24th
    ACM National Conf. (1969) 157-172; Anderson et al., LAPACK Users' Guide (1999) ``xPBTRF``.
    """
    from scipy.sparse.csgraph import reverse_cuthill_mckee

    A = (sp.csr_matrix(K) - shift * sp.csr_matrix(M)).tocsr()
    n = A.shape[0]
    perm = reverse_cuthill_mckee(A, symmetric_mode=True)
    U = sp.triu(A[perm][:, perm]).tocoo()
    bw = int(np.max(U.col - U.row)) if U.nnz else 0
    if (bw + 1) * n > _MAX_BAND_ENTRIES or bw > n // 3:
        return None
    ab = np.zeros((bw + 1, n))
    ab[bw + U.row - U.col, U.col] = U.data
    try:
        factor = sla.cholesky_banded(ab, lower=False, overwrite_ab=True, check_finite=False)
    except sla.LinAlgError:
        return None
    if not np.all(np.isfinite(factor[bw])) or np.any(factor[bw] <= 0):
        return None
    return _BandedCholesky(np.asarray(factor), np.asarray(perm))


def _symmetric_lu(K: Any, M: Any, shift: float) -> Any:
    """SuperLU of ``K - shift M`` with a symmetric ordering and diagonal pivots, or None.

    Its ``U`` diagonal holds the LDLᵀ pivots (the Sturm count of :func:`sturm_count`);
    None when SuperLU pivoted off the diagonal or met a zero pivot.  A symmetric minimum
    degree ordering also fills less than SuperLU's default (COLAMD) for these matrices.
    """
    A = (sp.csc_matrix(K) - shift * sp.csc_matrix(M)).tocsc()
    return _diagonal_pivot_lu(A, "MMD_AT_PLUS_A")


def _eigsh(
    K: Any, M: Any, k: int, sigma: float, tol: float, shifted: Any = None, lean: bool = True
) -> tuple[Array, Array]:
    """``k`` eigenpairs nearest ``sigma`` by shift-invert Lanczos (ARPACK mode 3).

    ``shifted`` is an LU of ``K - sigma M`` to apply the inverse with (default: eigsh's);
    ``lean`` applies it and ``M`` through :class:`_VectorOperator` (same numbers, less
    Python per Lanczos step).
    """
    n = K.shape[0]
    ncv = min(n - 1, max(2 * k + 1, k + 20))
    # A start vector seeded by the problem size: the converged pairs depend on the start
    # at the eigsh tolerance, and ARPACK's own start draws from a process-wide generator,
    # so only a start fixed here makes a model's modes independent of what ran before.
    v0 = np.random.default_rng(n).standard_normal(n)
    try:
        opinv: Any = None
        M_op = M
        if lean:
            if shifted is not None:
                banded = isinstance(shifted, _BandedCholesky)
                opinv = _VectorOperator(n, shifted.solve_vector if banded else shifted.solve)
            M_op = _VectorOperator(n, _csr_vector_product(M))
        elif shifted is not None:
            opinv = spla.LinearOperator((n, n), matvec=shifted.solve, dtype=np.float64)
        lam, vec = spla.eigsh(
            K, k=k, M=M_op, sigma=sigma, which="LM", ncv=ncv, tol=tol, v0=v0, OPinv=opinv
        )
    except spla.ArpackNoConvergence as exc:
        raise ConvergenceError(f"eigsh did not converge for {k} modes: {exc}") from None
    order = np.argsort(lam)
    return np.asarray(lam[order]), np.asarray(vec[:, order])


def _energies(fe: FEModel, phi: Array, lam: Array) -> tuple[Array, Array, Array, Array]:
    se, ke, dr = fe.energies(phi)
    total = ke.sum(axis=0)
    with np.errstate(divide="ignore", invalid="ignore"):
        share = np.where(total > 0, dr.sum(axis=0) / np.where(total > 0, total, 1.0), 0.0)

    def frac(a: Array) -> Array:
        s = a.sum(axis=0, keepdims=True)
        with np.errstate(divide="ignore", invalid="ignore"):
            out = np.where(s > 0, a / np.where(s > 0, s, 1.0), 0.0)
        return readonly(np.clip(out, 0.0, 1.0))

    return frac(se), frac(ke), frac(dr), readonly(np.clip(share, 0.0, 1.0))
