"""Continuous-time state-space systems with vectorised FRF evaluation.

References
----------
Thesis eq. (4.16) (state-space model of the smart link).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.linalg as sla
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_array, readonly
from flexpkm.errors import InputError


@dataclass(frozen=True, init=False)
class StateSpace:
    """Continuous-time LTI system ``x' = A x + B u``, ``y = C x + D u``.

    Attributes
    ----------
    A : ndarray, shape (n_x, n_x)
    B : ndarray, shape (n_x, n_in)
    C : ndarray, shape (n_out, n_x)
    D : ndarray, shape (n_out, n_in)
    name : str
    """

    A: NDArray[np.float64]
    B: NDArray[np.float64]
    C: NDArray[np.float64]
    D: NDArray[np.float64]
    name: str = field(default="")

    def __init__(
        self, A: ArrayLike, B: ArrayLike, C: ArrayLike, D: ArrayLike | None = None, name: str = ""
    ) -> None:
        a = check_array("A", A, ndim=2)
        n = a.shape[0]
        if a.shape != (n, n):
            raise InputError(f"A must be square, got shape {a.shape}")
        b = check_array("B", B, ndim=2, shape=(n, None))
        c = check_array("C", C, ndim=2, shape=(None, n))
        d = (
            readonly(np.zeros((c.shape[0], b.shape[1])))
            if D is None
            else check_array("D", D, ndim=2, shape=(c.shape[0], b.shape[1]))
        )
        object.__setattr__(self, "A", a)
        object.__setattr__(self, "B", b)
        object.__setattr__(self, "C", c)
        object.__setattr__(self, "D", d)
        object.__setattr__(self, "name", str(name))

    @property
    def n_states(self) -> int:
        """Number of states."""
        return int(self.A.shape[0])

    @property
    def n_in(self) -> int:
        """Number of inputs."""
        return int(self.B.shape[1])

    @property
    def n_out(self) -> int:
        """Number of outputs."""
        return int(self.C.shape[0])

    def poles(self) -> NDArray[np.complex128]:
        """Eigenvalues of ``A`` [rad/s], sorted by imaginary part then real part."""
        ev = np.linalg.eigvals(self.A)
        return readonly(ev[np.lexsort((ev.real, ev.imag))])

    def is_stable(self, *, margin: float = 0.0) -> bool:
        """True if every pole has real part ``< -margin``."""
        return bool(np.all(np.linalg.eigvals(self.A).real < -margin))

    def frf(self, omega: ArrayLike) -> NDArray[np.complex128]:
        """Frequency response ``C (i w I - A)^-1 B + D``.

        Parameters
        ----------
        omega : array_like, shape (n_freq,)
            Angular frequencies [rad/s].

        Returns
        -------
        ndarray, shape (n_out, n_in, n_freq), complex
        """
        w = check_array("omega", omega, ndim=1)
        s = 1j * w
        lam, vec = np.linalg.eig(self.A)
        if self.n_states and np.linalg.cond(vec) < 1e8:
            # Diagonal form: H(s) = C V diag(1/(s - lam)) V^-1 B + D, vectorised over s.
            cv = self.C @ vec
            vb = np.linalg.solve(vec, self.B)
            diag: NDArray[np.complex128] = np.einsum(
                "or,ri,rf->oif", cv, vb, 1.0 / (s[None, :] - lam[:, None])
            )
            return diag + self.D[:, :, None]
        # Defective or ill-conditioned A: Hessenberg form, one solve per frequency.
        h, q = sla.hessenberg(self.A, calc_q=True)
        bq = q.T @ self.B
        cq = self.C @ q
        eye = np.eye(self.n_states)
        out = np.empty((self.n_out, self.n_in, w.size), dtype=complex)
        for k, sk in enumerate(s):
            out[:, :, k] = cq @ np.linalg.solve(sk * eye - h, bq) + self.D
        return out

    def to_control(self) -> Any:
        """The same system as a ``control.StateSpace`` (python-control)."""
        import control

        return control.ss(np.array(self.A), np.array(self.B), np.array(self.C), np.array(self.D))

    @classmethod
    def from_control(cls, sys: Any, name: str = "") -> StateSpace:
        """Build from a python-control system (converted with ``control.ss``)."""
        import control

        s = control.ss(sys)
        if not s.isctime():
            raise InputError("sys must be a continuous-time system")
        return cls(s.A, s.B, s.C, s.D, name=name)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready matrices."""
        return {
            "A": self.A.tolist(),
            "B": self.B.tolist(),
            "C": self.C.tolist(),
            "D": self.D.tolist(),
            "name": self.name,
        }
