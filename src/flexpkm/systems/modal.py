"""Systems in mass-normalised modal coordinates.

References
----------
Thesis eq. (3.2) (modal superposition), eq. (4.16) (modal state-space model of the smart
link), eq. (5.2) (collocated modal plant).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_array, check_int, readonly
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

    def to_state_space(self) -> StateSpace:
        """State-space realisation with states ``[eta, eta']``.

        References
        ----------
        Thesis eq. (4.16).
        """
        n = self.n_modes
        a = np.zeros((2 * n, 2 * n))
        a[:n, n:] = np.eye(n)
        a[n:, :n] = -np.diag(self.omega**2)
        a[n:, n:] = -np.diag(2.0 * self.zeta * self.omega)
        b = np.vstack([np.zeros((n, self.n_in)), self.B_modal])
        c = np.hstack([self.C_modal, self.Cv_modal])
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
