"""Description of a multi-segment Euler–Bernoulli beam: segments and end conditions.

References
----------
Thesis ch. 2.1.4 (link with a platform mass at one end) and ch. 4.1 (stepped smart link).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from flexpkm._validation import check_nonnegative, check_positive, readonly
from flexpkm.errors import InputError


@dataclass(frozen=True)
class Segment:
    """A uniform Euler–Bernoulli segment.

    Parameters
    ----------
    length : float
        Segment length [m], > 0.
    EI : float
        Bending stiffness [N m^2], > 0.
    mass_per_length : float
        Mass per unit length m = rho A [kg/m], > 0.
    """

    length: float
    EI: float
    mass_per_length: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "length", check_positive("length", self.length))
        object.__setattr__(self, "EI", check_positive("EI", self.EI))
        object.__setattr__(
            self, "mass_per_length", check_positive("mass_per_length", self.mass_per_length)
        )

    def to_dict(self) -> dict[str, float]:
        """JSON-ready description."""
        return {"length": self.length, "EI": self.EI, "mass_per_length": self.mass_per_length}


@dataclass(frozen=True)
class EndCondition:
    """Support of one beam end: springs to ground, point mass and rotary inertia.

    Parameters
    ----------
    translational_stiffness : float
        Spring on the transverse displacement [N/m], 0 … ``math.inf`` (inf = locked).
    rotational_stiffness : float
        Spring on the slope [N m/rad], 0 … ``math.inf`` (inf = locked).
    mass : float
        Point mass attached at the end [kg], >= 0 (finite).
    rotary_inertia : float
        Rotary inertia attached at the end [kg m^2], >= 0 (finite).

    Notes
    -----
    A locked degree of freedom makes the mass (or inertia) acting on it irrelevant.  The
    end adds ``k_t - omega**2 M`` and ``k_r - omega**2 J`` to the dynamic stiffness.
    """

    translational_stiffness: float = 0.0
    rotational_stiffness: float = 0.0
    mass: float = 0.0
    rotary_inertia: float = 0.0

    def __post_init__(self) -> None:
        for name, inf in (
            ("translational_stiffness", True),
            ("rotational_stiffness", True),
            ("mass", False),
            ("rotary_inertia", False),
        ):
            object.__setattr__(
                self, name, check_nonnegative(name, getattr(self, name), allow_inf=inf)
            )

    @classmethod
    def free(cls) -> EndCondition:
        """Free end (no support)."""
        return cls()

    @classmethod
    def pinned(cls) -> EndCondition:
        """Pinned (simply supported) end: displacement locked, slope free."""
        return cls(translational_stiffness=math.inf)

    @classmethod
    def fixed(cls) -> EndCondition:
        """Fixed (clamped) end: displacement and slope locked."""
        return cls(translational_stiffness=math.inf, rotational_stiffness=math.inf)

    @classmethod
    def sliding(cls) -> EndCondition:
        """Sliding (guided) end: slope locked, displacement free."""
        return cls(rotational_stiffness=math.inf)

    @classmethod
    def with_mass(cls, mass: float, J: float = 0.0) -> EndCondition:
        """Free end carrying a point mass ``mass`` [kg] and rotary inertia ``J`` [kg m^2]."""
        return cls(mass=mass, rotary_inertia=J)

    @property
    def w_locked(self) -> bool:
        """Whether the displacement is locked (infinite translational spring)."""
        return math.isinf(self.translational_stiffness)

    @property
    def theta_locked(self) -> bool:
        """Whether the slope is locked (infinite rotational spring)."""
        return math.isinf(self.rotational_stiffness)

    def to_dict(self) -> dict[str, float | str]:
        """JSON-ready description (``"inf"`` for a locked DOF)."""

        def f(v: float) -> float | str:
            return "inf" if math.isinf(v) else v

        return {
            "translational_stiffness": f(self.translational_stiffness),
            "rotational_stiffness": f(self.rotational_stiffness),
            "mass": self.mass,
            "rotary_inertia": self.rotary_inertia,
        }


@dataclass(frozen=True)
class Beam:
    """A straight multi-segment Euler–Bernoulli beam with general end conditions.

    Parameters
    ----------
    segments : sequence of Segment
        From the left end (x = 0) to the right end (x = L).
    left, right : EndCondition
        Supports at x = 0 and x = L.

    Attributes
    ----------
    length : float
        Total length L [m].
    x_nodes : ndarray, shape (n_segments + 1,)
        Segment boundaries [m], ``x_nodes[0] = 0``.
    mass : float
        Total mass [kg] including the end masses.
    """

    segments: tuple[Segment, ...]
    left: EndCondition
    right: EndCondition

    def __post_init__(self) -> None:
        segs: Any = self.segments
        if isinstance(segs, Segment):
            segs = (segs,)
        if not isinstance(segs, Sequence) or isinstance(segs, str) or len(segs) == 0:
            raise InputError(f"segments must be a non-empty sequence of Segment, got {segs!r}")
        for i, s in enumerate(segs):
            if not isinstance(s, Segment):
                raise InputError(f"segments[{i}] must be a Segment, got {type(s).__name__}")
        object.__setattr__(self, "segments", tuple(segs))
        for name in ("left", "right"):
            if not isinstance(getattr(self, name), EndCondition):
                raise InputError(
                    f"{name} must be an EndCondition, got {type(getattr(self, name)).__name__}"
                )

    @property
    def n_segments(self) -> int:
        """Number of segments."""
        return len(self.segments)

    @property
    def length(self) -> float:
        """Total length [m]."""
        return float(sum(s.length for s in self.segments))

    @property
    def x_nodes(self) -> NDArray[np.float64]:
        """Segment boundaries [m], shape ``(n_segments + 1,)``."""
        return readonly(np.concatenate(([0.0], np.cumsum([s.length for s in self.segments]))))

    @property
    def mass(self) -> float:
        """Total mass [kg] including end masses."""
        return float(
            sum(s.length * s.mass_per_length for s in self.segments)
            + self.left.mass
            + self.right.mass
        )

    @classmethod
    def uniform(
        cls,
        length: float,
        EI: float,
        mass_per_length: float,
        left: EndCondition,
        right: EndCondition,
    ) -> Beam:
        """A single-segment beam."""
        return cls((Segment(length, EI, mass_per_length),), left, right)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description."""
        return {
            "segments": [s.to_dict() for s in self.segments],
            "left": self.left.to_dict(),
            "right": self.right.to_dict(),
        }
