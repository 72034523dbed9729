"""Systems in mass-normalised modal coordinates.

:class:`ModalSystem` is the one modal model every layer uses (the FE model's modes, the
smart link, a control plant); :class:`ModalFamily` is a set of SISO modal plants of the
same size, shape ``(n_plants, n_modes)`` (QFT templates, tip-mass sweeps, uncertainty
sets), whose members are :class:`ModalSystem` objects.

References
----------
Thesis eq. (3.2) (modal superposition), eq. (4.16) (modal state-space model of the smart
link), eqs. (5.2)-(5.3) (collocated modal plant and its families, Table 5.1).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_array, check_choice, check_int, readonly
from flexpkm.errors import InputError
from flexpkm.systems.frf import modal_frf
from flexpkm.systems.state_space import StateSpace


def broadcast_zeta(zeta: ArrayLike, n_modes: int) -> NDArray[np.float64]:
    """Modal damping ratios as a read-only ``(n_modes,)`` array.

    ``zeta`` may be a scalar (all modes) or a sequence; a sequence shorter than
    ``n_modes`` is an error (construction never silently invents damping).
    """
    z = np.asarray(zeta, dtype=float)
    if z.ndim == 0:
        z = np.full(n_modes, float(z))
    elif z.ndim != 1 or z.size < n_modes:
        raise InputError(
            f"zeta must be a scalar or have at least {n_modes} entries, got shape {z.shape}"
        )
    z = z[:n_modes]
    if np.any(~np.isfinite(z)) or np.any(z < 0) or np.any(z >= 1):
        raise InputError(f"zeta must lie in [0, 1), got {z.tolist()}")
    return readonly(z.copy())


@dataclass(frozen=True, init=False)
class ModalSystem:
    """Modal model ``eta_r'' + 2 zeta_r w_r eta_r' + w_r^2 eta_r = B_modal[r] u``.

    Outputs ``y = C_modal eta + Cv_modal eta' + D u``.

    Attributes
    ----------
    omega : ndarray, shape (n_modes,)
        Natural frequencies [rad/s].
    zeta : ndarray, shape (n_modes,)
        Modal damping ratios [-].
    B_modal : ndarray, shape (n_modes, n_in)
        Modal input matrix ``Phi^T B``.
    C_modal : ndarray, shape (n_out, n_modes)
        Modal displacement-output matrix ``Cp Phi``.
    Cv_modal : ndarray, shape (n_out, n_modes)
        Modal velocity-output matrix ``Cv Phi`` (zeros if none).
    D : ndarray, shape (n_out, n_in)
        Feed-through.
    """

    omega: NDArray[np.float64]
    zeta: NDArray[np.float64]
    B_modal: NDArray[np.float64]
    C_modal: NDArray[np.float64]
    Cv_modal: NDArray[np.float64]
    D: NDArray[np.float64]
    name: str = field(default="")

    def __init__(
        self,
        omega: ArrayLike,
        zeta: ArrayLike,
        B_modal: ArrayLike,
        C_modal: ArrayLike,
        *,
        Cv_modal: ArrayLike | None = None,
        D: ArrayLike | None = None,
        name: str = "",
    ) -> None:
        w = check_array("omega", omega, ndim=1, lo=0.0)
        n = w.size
        b = check_array("B_modal", B_modal, ndim=2, shape=(n, None))
        c = check_array("C_modal", C_modal, ndim=2, shape=(None, n))
        cv = (
            readonly(np.zeros_like(c))
            if Cv_modal is None
            else check_array("Cv_modal", Cv_modal, ndim=2, shape=c.shape)
        )
        d = (
            readonly(np.zeros((c.shape[0], b.shape[1])))
            if D is None
            else check_array("D", D, ndim=2, shape=(c.shape[0], b.shape[1]))
        )
        object.__setattr__(self, "omega", w)
        object.__setattr__(self, "zeta", broadcast_zeta(zeta, n))
        object.__setattr__(self, "B_modal", b)
        object.__setattr__(self, "C_modal", c)
        object.__setattr__(self, "Cv_modal", cv)
        object.__setattr__(self, "D", d)
        object.__setattr__(self, "name", str(name))

    @classmethod
    def from_modes(
        cls,
        omega: ArrayLike,
        zeta: ArrayLike,
        Phi: ArrayLike,
        B: ArrayLike,
        Cp: ArrayLike,
        Cv: ArrayLike | None = None,
        *,
        name: str = "",
    ) -> ModalSystem:
        """Project physical input/output matrices on mass-normalised mode shapes.

        Parameters
        ----------
        omega : array_like, shape (n_modes,)
            Natural frequencies [rad/s].
        zeta : float or array_like
            Modal damping ratios [-].
        Phi : array_like, shape (n_dof, n_modes)
            Mass-normalised mode shapes.
        B : array_like, shape (n_dof, n_in)
            Physical input matrix.
        Cp, Cv : array_like, shape (n_out, n_dof)
            Displacement and velocity output matrices.
        """
        phi = check_array("Phi", Phi, ndim=2)
        b = check_array("B", B, ndim=2, shape=(phi.shape[0], None))
        cp = check_array("Cp", Cp, ndim=2, shape=(None, phi.shape[0]))
        cv = None if Cv is None else check_array("Cv", Cv, ndim=2, shape=cp.shape) @ phi
        return cls(omega, zeta, phi.T @ b, cp @ phi, Cv_modal=cv, name=name)

    @property
    def n_modes(self) -> int:
        """Number of modes."""
        return int(self.omega.size)

    @property
    def n_in(self) -> int:
        """Number of inputs."""
        return int(self.B_modal.shape[1])

    @property
    def n_out(self) -> int:
        """Number of outputs."""
        return int(self.C_modal.shape[0])

    @property
    def residues(self) -> NDArray[np.float64]:
        """Displacement residues ``C[:, r] B[r, :]``, shape (n_out, n_in, n_modes)."""
        return readonly(np.einsum("or,ri->oir", self.C_modal, self.B_modal))

    def frf(self, omega: ArrayLike) -> NDArray[np.complex128]:
        """Frequency response by modal superposition.

        Parameters
        ----------
        omega : array_like, shape (n_freq,)
            Angular frequencies [rad/s].

        Returns
        -------
        ndarray, shape (n_out, n_in, n_freq), complex

        References
        ----------
        Thesis eq. (3.2).
        """
        w = check_array("omega", omega, ndim=1)
        disp = np.einsum("or,ri->oir", self.C_modal, self.B_modal)
        h = modal_frf(self.omega, self.zeta, disp, w)
        if np.any(self.Cv_modal):
            vel = np.einsum("or,ri->oir", self.Cv_modal, self.B_modal)
            h = h + modal_frf(self.omega, self.zeta, vel, w) * (1j * w)
        return h + self.D[:, :, None]

    def truncate(self, n_modes: int) -> ModalSystem:
        """The first ``n_modes`` modes."""
        n = check_int("n_modes", n_modes, lo=1, hi=self.n_modes)
        return ModalSystem(
            self.omega[:n],
            self.zeta[:n],
            self.B_modal[:n],
            self.C_modal[:, :n],
            Cv_modal=self.Cv_modal[:, :n],
            D=self.D,
            name=self.name,
        )

    def to_state_space(self, states: str = "stacked") -> StateSpace:
        """State-space realisation of the modal model.

        Parameters
        ----------
        states : {"stacked", "blocks"}
            ``"stacked"``: states ``[eta, eta']`` (thesis eq. 4.16); ``"blocks"``: states
            ``[eta_1, eta_1', eta_2, eta_2', ...]``, the block-diagonal modal form (one 2x2
            block per mode, Gawronski 1998 sec. 2.2).  The two are the same system up to a
            permutation of the states.

        References
        ----------
        Thesis eq. (4.16); W. Gawronski, *Dynamics and Control of Structures*, Springer
        1998, sec. 2.2.
        """
        check_choice("states", states, ("stacked", "blocks"))
        n = self.n_modes
        a = np.zeros((2 * n, 2 * n))
        a[:n, n:] = np.eye(n)
        a[n:, :n] = -np.diag(self.omega**2)
        a[n:, n:] = -np.diag(2.0 * self.zeta * self.omega)
        b = np.vstack([np.zeros((n, self.n_in)), self.B_modal])
        c = np.hstack([self.C_modal, self.Cv_modal])
        if states == "blocks":
            perm = np.ravel(np.column_stack([np.arange(n), n + np.arange(n)]))
            a, b, c = a[np.ix_(perm, perm)], b[perm], c[:, perm]
        return StateSpace(a, b, c, self.D, name=self.name)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data."""
        return {
            "omega_rad_s": self.omega.tolist(),
            "freq_hz": (self.omega / (2 * np.pi)).tolist(),
            "zeta": self.zeta.tolist(),
            "B_modal": self.B_modal.tolist(),
            "C_modal": self.C_modal.tolist(),
            "name": self.name,
        }


#: Largest |modal residue| a :class:`ModalFamily` accepts.  Residues enter squared (H2
#: norms, QFT bounds, state-space balancing), so far larger ones overflow.
MAX_RESIDUE = 1.0e100


@dataclass(frozen=True, init=False)
class ModalFamily:
    """A family of SISO modal plants with the same number of modes.

    Plant ``i`` is ``G_i(s) = sum_r residues[i, r] / (s^2 + 2 zeta[i, r] omega[i, r] s +
    omega[i, r]^2) + feedthrough[i]``; :meth:`member` gives it as a :class:`ModalSystem` and
    every evaluation broadcasts over the family (:meth:`frf` returns ``(n_plants, n_freq)``).

    Attributes
    ----------
    omega : ndarray, shape (n_plants, n_modes)
        Natural frequencies [rad/s], strictly ascending along each row.
    residues : ndarray, shape (n_plants, n_modes)
        Modal residues F_r [output unit / input unit (rad/s)^2]; > 0 for a collocated pair.
    zeta : ndarray, shape (n_plants, n_modes)
        Modal damping ratios [-] (a scalar or an ``(n_modes,)`` row given on construction is
        broadcast to every plant).
    feedthrough : ndarray, shape (n_plants,)
        Constant term D of each plant [output unit / input unit], e.g. the quasi-static
        contribution of the modes above the kept ones (static correction); zeros by default.
    nominal : int
        Index of the nominal plant (the one a controller is designed on).
    parameter : ndarray, shape (n_plants,)
        The value of the parameter that generated each plant where known (e.g. the tip
        mass relative to the nominal one), NaN otherwise.
    parameter_name : str
        What ``parameter`` is (``"tip_mass_scale"``; empty when none).
    name : str

    References
    ----------
    Thesis eqs. (5.2)-(5.3), Table 5.1; section 5.4.1 (nominal plant = 1x tip mass).
    R. L. Clark, "Accounting for out-of-bandwidth modes in the assumed modes approach:
    implications on colocated output feedback", Smart Mater. Struct. 6 (1997) 348-356
    (feed-through of the truncated modes).
    """

    omega: NDArray[np.float64]
    residues: NDArray[np.float64]
    zeta: NDArray[np.float64]
    feedthrough: NDArray[np.float64]
    nominal: int
    parameter: NDArray[np.float64]
    parameter_name: str
    name: str

    def __init__(
        self,
        omega: ArrayLike,
        residues: ArrayLike,
        zeta: ArrayLike,
        *,
        feedthrough: ArrayLike | None = None,
        nominal: int = 0,
        parameter: ArrayLike | None = None,
        parameter_name: str = "",
        name: str = "",
    ) -> None:
        w = check_array("omega", omega, ndim=2, lo=0.0, lo_open=True)
        n_plants, n_modes = w.shape
        if n_plants < 1 or n_modes < 1:
            raise InputError(f"omega must have shape (n_plants >= 1, n_modes >= 1), got {w.shape}")
        f = check_array("residues", residues, shape=(n_plants, n_modes))
        if np.any(np.abs(f) > MAX_RESIDUE):
            raise InputError(
                f"residues must be within +-{MAX_RESIDUE:g} (squared in the tuning and the QFT "
                f"bounds; a realistic plant is many orders below), got {float(np.max(np.abs(f))):g}"
            )
        z_in = np.asarray(zeta, dtype=float)
        try:
            z = np.broadcast_to(z_in, (n_plants, n_modes)).copy()
        except ValueError:
            raise InputError(
                f"zeta must be a scalar or have shape ({n_modes},) or ({n_plants}, {n_modes}), "
                f"got shape {z_in.shape}"
            ) from None
        z = check_array("zeta", z, ndim=2, lo=0.0)
        if np.any(z >= 1):
            raise InputError(f"zeta must be < 1, got {float(np.max(z)):g}")
        d = (
            readonly(np.zeros(n_plants))
            if feedthrough is None
            else check_array(
                "feedthrough",
                np.broadcast_to(np.asarray(feedthrough, dtype=float), (n_plants,)).copy(),
                ndim=1,
            )
        )
        if np.any(np.abs(d) > MAX_RESIDUE):
            raise InputError(f"feedthrough must be within +-{MAX_RESIDUE:g}")
        if np.any(np.diff(w, axis=1) <= 0):
            raise InputError("omega must be strictly ascending along each plant (row)")
        nom = check_int("nominal", nominal, lo=0, hi=n_plants - 1)
        if parameter is None:
            par = readonly(np.full(n_plants, np.nan))
        else:
            par = readonly(np.array(parameter, dtype=float).reshape(n_plants).copy())
        object.__setattr__(self, "omega", w)
        object.__setattr__(self, "residues", f)
        object.__setattr__(self, "zeta", z)
        object.__setattr__(self, "feedthrough", d)
        object.__setattr__(self, "nominal", nom)
        object.__setattr__(self, "parameter", par)
        object.__setattr__(self, "parameter_name", str(parameter_name))
        object.__setattr__(self, "name", str(name))

    @classmethod
    def from_systems(
        cls,
        systems: Sequence[ModalSystem],
        *,
        out_index: int = 0,
        in_index: int = 0,
        nominal: int = 0,
        parameter: ArrayLike | None = None,
        parameter_name: str = "",
        name: str = "",
    ) -> ModalFamily:
        """The channel ``in_index -> out_index`` of each of ``systems`` as a family.

        Parameters
        ----------
        systems : sequence of ModalSystem
            Same number of modes (displacement outputs: ``Cv_modal`` must be zero).
        out_index, in_index : int
            0-based output and input of the channel (a collocated pair: the same index).

        References
        ----------
        Thesis eqs. (4.17), (5.2).
        """
        if not systems:
            raise InputError("systems must hold at least one ModalSystem")
        n = systems[0].n_modes
        if any(s.n_modes != n for s in systems):
            raise InputError("systems must all have the same number of modes")
        if any(np.any(s.Cv_modal) for s in systems):
            raise InputError("systems must have displacement outputs only (Cv_modal = 0)")
        o = check_int("out_index", out_index, lo=0, hi=systems[0].n_out - 1)
        i = check_int("in_index", in_index, lo=0, hi=systems[0].n_in - 1)
        return cls(
            np.stack([s.omega for s in systems]),
            np.stack([s.residues[o, i] for s in systems]),
            np.stack([s.zeta for s in systems]),
            feedthrough=np.array([s.D[o, i] for s in systems]),
            nominal=nominal,
            parameter=parameter,
            parameter_name=parameter_name,
            name=name,
        )

    @property
    def n_plants(self) -> int:
        """Number of plants."""
        return int(self.omega.shape[0])

    @property
    def n_modes(self) -> int:
        """Number of modes per plant."""
        return int(self.omega.shape[1])

    def member(self, i: int) -> ModalSystem:
        """Plant ``i`` as a SISO :class:`ModalSystem` (``B_modal = F``, ``C_modal = 1``)."""
        i = check_int("i", i, lo=0, hi=self.n_plants - 1)
        return ModalSystem(
            self.omega[i],
            self.zeta[i],
            self.residues[i][:, None],
            np.ones((1, self.n_modes)),
            D=[[float(self.feedthrough[i])]],
            name=f"{self.name} [{i}]",
        )

    def state_space(self, i: int, states: str = "blocks") -> StateSpace:
        """State-space realisation of plant ``i`` (:meth:`ModalSystem.to_state_space`).

        ``states="blocks"`` (default): ``[eta_1, eta_1', eta_2, eta_2', ...]``, the
        block-diagonal modal form; ``"stacked"``: ``[eta, eta']``.  The same system up to a
        permutation of the states.
        """
        return self.member(i).to_state_space(states=states)

    def frf(self, omega: ArrayLike) -> NDArray[np.complex128]:
        """Frequency responses G_i(i w) of every plant, shape ``(n_plants, n_freq)``.

        Parameters
        ----------
        omega : array_like, shape (n_freq,)
            Frequencies [rad/s].

        References
        ----------
        Thesis eq. (5.2).
        """
        return modal_frf(self.omega, self.zeta, self.residues, omega) + self.feedthrough[:, None]

    def dc_gain(self) -> NDArray[np.float64]:
        """Static gains G_i(0) = sum_r F_r / omega_r^2 + D, shape ``(n_plants,)``."""
        return readonly(np.sum(self.residues / self.omega**2, axis=1) + self.feedthrough)

    def is_collocated(self) -> bool:
        """True when every residue is > 0 (alternating pole-zero pattern, thesis eq. 5.3)."""
        return bool(np.all(self.residues > 0))

    def require_collocated(self, what: str = "this design") -> None:
        """Raise :class:`InputError` unless the family is collocated and damped-stable.

        References
        ----------
        Thesis section 5.1: "for (nearly) collocated PZT actuators and sensors" the
        residues share one sign; IRC relies on it (section 5.2.1).
        """
        bad = np.argwhere(self.residues <= 0)
        if bad.size:
            i, r = (int(v) for v in bad[0])
            raise InputError(
                f"{what} needs a collocated plant (all residues > 0); plant {i} mode {r + 1} "
                f"has residue {self.residues[i, r]:g} (non-collocated sensor/actuator pair?)"
            )
        if np.any(self.zeta <= 0):
            raise InputError(
                f"{what} needs a damped (asymptotically stable) plant; zeta must be > 0, got "
                f"min {float(np.min(self.zeta)):g}"
            )

    def subset(self, index: Sequence[int] | NDArray[np.int_]) -> ModalFamily:
        """A family of the plants ``index``; the nominal is kept (prepended if missing)."""
        idx = [int(i) for i in index]
        if self.nominal not in idx:
            idx = [self.nominal, *idx]
        return ModalFamily(
            self.omega[idx],
            self.residues[idx],
            self.zeta[idx],
            feedthrough=self.feedthrough[idx],
            nominal=idx.index(self.nominal),
            parameter=self.parameter[idx],
            parameter_name=self.parameter_name,
            name=self.name,
        )

    def concatenate(self, other: ModalFamily, *, name: str | None = None) -> ModalFamily:
        """The plants of ``self`` followed by those of ``other`` (same number of modes);
        the nominal stays ``self``'s."""
        if not isinstance(other, ModalFamily) or other.n_modes != self.n_modes:
            raise InputError("other must be a ModalFamily with the same number of modes")
        return ModalFamily(
            np.vstack([self.omega, other.omega]),
            np.vstack([self.residues, other.residues]),
            np.vstack([self.zeta, other.zeta]),
            feedthrough=np.concatenate([self.feedthrough, other.feedthrough]),
            nominal=self.nominal,
            parameter=np.concatenate([self.parameter, other.parameter]),
            parameter_name=self.parameter_name,
            name=self.name if name is None else name,
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary."""
        return {
            "name": self.name,
            "n_plants": self.n_plants,
            "n_modes": self.n_modes,
            "nominal": self.nominal,
            "nominal_omega": self.omega[self.nominal].tolist(),
            "nominal_residues": self.residues[self.nominal].tolist(),
            "nominal_zeta": self.zeta[self.nominal].tolist(),
            "nominal_feedthrough": float(self.feedthrough[self.nominal]),
            "omega_min": self.omega.min(axis=0).tolist(),
            "omega_max": self.omega.max(axis=0).tolist(),
            "residues_min": self.residues.min(axis=0).tolist(),
            "residues_max": self.residues.max(axis=0).tolist(),
            "zeta_min": self.zeta.min(axis=0).tolist(),
            "zeta_max": self.zeta.max(axis=0).tolist(),
        }
