"""flexpkm.dynamics: coupled rigid–flexible dynamics of PKMs by the assumed-mode method.

* :func:`pkm_dynamics` -> :class:`PKMDynamics` — the model of thesis section 2.1 (links as
  assumed-mode Euler–Bernoulli beams, rigid actuators and platform, loop closures);
* :func:`simulate` -> :class:`PKMResponse` — independent coordinates with forward
  kinematics at every evaluation (eq. 2.33), or the Baumgarte-stabilised DAE; inputs
  :class:`ToolImpulse`, :class:`ToolForce`, :class:`ActuatorForces`,
  :class:`ActuatorTrajectory` (:func:`read_trajectory_csv`);
* :func:`linearize` -> :class:`LinearizedPKM` (``SecondOrderSystem``, ``ModalSystem``,
  3×3 tool-tip FRF) and :func:`linear_response` (the exact small-motion fast path);
* :func:`fe_convergence` — against the idealised FE machine model;
* :func:`thesis_set` — section 2.2.3 (Tables 2.4–2.5, Figs 2.11–2.16);
* :class:`SpinupBeam`, :func:`simulate_spinup` — the spin-up beam of Kane et al. (1987).

References
----------
Thesis chapter 2 (sections 2.1–2.2, eq. 2.1–2.36, Tables 2.4–2.5, Figs 2.11–2.16).
"""

from flexpkm.dynamics.basis import MAX_MODE_NUMBER, LinkBasis, ShapeChoice, link_basis
from flexpkm.dynamics.fe_check import FEConvergence, fe_convergence
from flexpkm.dynamics.inputs import (
    ActuatorForces,
    ActuatorTrajectory,
    ToolForce,
    ToolImpulse,
    read_trajectory_csv,
)
from flexpkm.dynamics.linear import LinearizedPKM, linear_response, linearize
from flexpkm.dynamics.pkm import PKMDynamics, Terms, pkm_dynamics
from flexpkm.dynamics.response import PKMResponse
from flexpkm.dynamics.simulate import IntegrationOptions, simulate
from flexpkm.dynamics.spinup import SpinupBeam, SpinupResponse, hub_angle, simulate_spinup
from flexpkm.dynamics.thesis import (
    THESIS_IMPULSE,
    THESIS_SETS,
    ThesisSet,
    ThesisSetResult,
    thesis_set,
)

__all__ = [
    "MAX_MODE_NUMBER",
    "THESIS_IMPULSE",
    "THESIS_SETS",
    "ActuatorForces",
    "ActuatorTrajectory",
    "FEConvergence",
    "IntegrationOptions",
    "LinearizedPKM",
    "LinkBasis",
    "PKMDynamics",
    "PKMResponse",
    "ShapeChoice",
    "SpinupBeam",
    "SpinupResponse",
    "Terms",
    "ThesisSet",
    "ThesisSetResult",
    "ToolForce",
    "ToolImpulse",
    "fe_convergence",
    "hub_angle",
    "linear_response",
    "linearize",
    "link_basis",
    "pkm_dynamics",
    "read_trajectory_csv",
    "simulate",
    "simulate_spinup",
    "thesis_set",
]
