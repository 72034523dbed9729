"""The smart link inside the machine: the configuration-dependent PKM-link plant.

One link of a PKM is a smart link (thesis section 5.4.2, Fig. 5.11).  Here it is meshed
*inside the whole-machine frame model* of a configuration, so that the machine's
compliance and inertia at the link's ends set its plant:

1. :func:`insert_smart_link` replaces a frame member by the stepped beam of the smart link
   (bare beam and laminate segments between the ends of every actuator and sensing
   electrode; section properties of :func:`flexpkm.piezo.laminate_section`) and records its
   PZT ports: actuator j applies the equal and opposite moments ``+-C_a,j V_a,j`` about the
   bending axis at its two ends, sensor j reads ``V_s,j = g C_s,j (theta(s_j2) -
   theta(s_j1))``, the difference of the section rotations about that axis at the ends of
   its electrode (thesis eqs. 4.9-4.13, the conventions of
   :func:`flexpkm.piezo.build_smartlink`).
2. :func:`pkm_link_frame` does this for the smart link of a
   :class:`~flexpkm.models.pkm_link.PKMLinkModel` in the frame of one configuration
   (:func:`flexpkm.fem.pkm.machine_frame`), with the revolute joints' rotational stiffness.
3. :func:`plant_from_frame` assembles it, solves the modes below ``fmax_hz`` (dense,
   every eigenvalue), projects the ports on the mass-normalised modes and gives the
   collocated plant as a :class:`flexpkm.systems.ModalSystem` (actuator volts -> sensor
   volts, one input and one output per pair), with modal damping by the modal
   strain-energy rule and the exact static gain ``C K^-1 B``.
4. :func:`build_pkm_link` is 2 + 3 for a named configuration, joint values or a pose;
   :func:`pkm_link_family` turns a set of configurations into a
   :class:`flexpkm.systems.ModalFamily` of one pair's plant: the mode of each of the
   model's mode sets (Fig. 5.13) plus a static-correction term for every mode left out.

References
----------
Thesis sections 4.1.1-4.1.4 (eqs. 4.1-4.17), 5.4.2 (Figs 5.11-5.13, Table 5.2).
C. D. Johnson, D. A. Kienholz, "Finite element prediction of damping in structures with
constrained viscoelastic layers", AIAA J. 20 (1982) 1284-1290 (modal strain energy).
R. R. Craig, A. J. Kurdila, *Fundamentals of Structural Dynamics*, 2nd ed., Wiley 2006,
section 14.4 (mode-acceleration / residual-flexibility correction of a truncated modal sum).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import scipy.linalg as sla
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_choice, check_int, check_positive, check_real, readonly
from flexpkm.errors import ConfigurationError, InputError
from flexpkm.fem import Frame, Material, assemble, generic_section
from flexpkm.fem.assembly import FEModel
from flexpkm.fem.elements import default_reference, rotation_matrices
from flexpkm.fem.members import member_index, member_length, split_member, with_joint_stiffness
from flexpkm.fem.pkm import machine_frame
from flexpkm.kinematics.pprs import ResolvedConfiguration
from flexpkm.models.pkm_link import ModeSet, PKMLinkModel
from flexpkm.models.smartlink import SmartLinkModel
from flexpkm.piezo.coefficients import actuator_coefficient, laminate_section, sensor_coefficient
from flexpkm.systems import ModalFamily, ModalSystem

__all__ = [
    "BENDING_PLANES",
    "PKMLinkFamily",
    "PKMLinkPlant",
    "SmartLinkFrame",
    "build_pkm_link",
    "check_link",
    "insert_smart_link",
    "pkm_link_family",
    "pkm_link_frame",
    "plant_from_frame",
]

Array = NDArray[np.float64]

#: Bending planes of a PKM link and the local element axis each bends about (the link's
#: local y is the revolute axis in :func:`flexpkm.fem.pkm.machine_frame`).
BENDING_PLANES: dict[str, Literal["y", "z"]] = {"in-plane": "y", "out-of-plane": "z"}


@dataclass(frozen=True, eq=False)
class SmartLinkFrame:
    """A frame with a smart link meshed in, and the link's PZT ports.

    Attributes
    ----------
    frame : Frame
        The frame.
    group : str
        Element group of the smart link (its strain-energy share sets the damping).
    bending_axis : ndarray, shape (3,)
        Unit vector (global) of the axis the PZT bending acts about.
    actuator_nodes, sensor_nodes : tuple of (node, node)
        Per pair, the nodes at the ends of the actuator and of the sensing electrode.
    actuator_coefficients : ndarray, shape (n_pairs,)
        C_a,j [N m/V] (thesis eq. 4.11).
    sensor_coefficients : ndarray, shape (n_pairs,)
        g C_s,j [V/rad], the sensor gain included (eq. 4.13).
    link_name : str
        Name of the smart-link model.
    configuration : ResolvedConfiguration or None
        The machine configuration (None for a frame that is not a machine).
    chain : int
        Chain of the smart link (1-based; 0 when not a machine).
    """

    frame: Frame
    group: str
    bending_axis: Array
    actuator_nodes: tuple[tuple[str | int, str | int], ...]
    sensor_nodes: tuple[tuple[str | int, str | int], ...]
    actuator_coefficients: Array
    sensor_coefficients: Array
    link_name: str = ""
    configuration: ResolvedConfiguration | None = None
    chain: int = 0

    @property
    def n_pairs(self) -> int:
        """Number of PZT pairs."""
        return len(self.actuator_nodes)

    def ports(self, fe: FEModel) -> tuple[Array, Array]:
        """Input ``B (n_dof, n_pairs)`` [N m/V] and output ``C (n_pairs, n_dof)`` [V/rad].

        ``B[:, j]`` is the generalised force of the moment pair of actuator j per volt,
        ``C[j]`` the sensor voltage per unit generalised displacement (thesis eqs. 4.9,
        4.12).
        """
        if fe.frame is not self.frame:
            raise InputError("fe must be assemble(smart_link_frame.frame)")
        axis = self.bending_axis

        def rotation(node: str | int) -> Array:
            row = axis[None, :] @ fe.node_matrix(node, ("rx", "ry", "rz")).toarray()
            return np.asarray(row[0], dtype=float)

        b = np.column_stack(
            [
                ca * (rotation(n2) - rotation(n1))
                for ca, (n1, n2) in zip(
                    self.actuator_coefficients, self.actuator_nodes, strict=True
                )
            ]
        )
        c = np.vstack(
            [
                cs * (rotation(n2) - rotation(n1))
                for cs, (n1, n2) in zip(self.sensor_coefficients, self.sensor_nodes, strict=True)
            ]
        )
        return b, c


def _require_link(link: Any) -> SmartLinkModel:
    if not isinstance(link, SmartLinkModel):
        raise InputError(f"link must be a SmartLinkModel, got {type(link).__name__}")
    return link


def _rectangle_torsion(b: float, t: float) -> float:
    """Saint-Venant torsion constant of a b x t rectangle (Roark, Table 10.7 case 4)."""
    a, c = max(b, t), min(b, t)
    return a * c**3 * (1.0 / 3.0 - 0.21 * (c / a) * (1.0 - c**4 / (12.0 * a**4)))


def insert_smart_link(
    frame: Frame,
    element: int | str,
    link: SmartLinkModel,
    *,
    bending_axis: Literal["y", "z"] = "y",
    element_length: float = 0.005,
    poisson_ratio: float = 0.33,
    node_prefix: str = "SL",
) -> SmartLinkFrame:
    """Replace a frame member by the stepped smart link and record its PZT ports.

    The member runs from the smart link's base (x = 0, the member's first node) to its tip
    (x = L); its length must be the link's ``beam.length``.  The beam's ``thickness`` is
    its depth in the bending plane, its ``width`` (the PZT width) the other depth.

    Parameters
    ----------
    frame : Frame
        Frame with named nodes.
    element : int or str
        The member (index in ``frame.elements`` or name).
    link : SmartLinkModel
        The smart link (its ``base`` and ``tip`` are not used: the frame is its ends).
    bending_axis : {"y", "z"}
        Local axis of the member (``y`` = the component of its reference vector normal to
        it) the PZT bending acts about.
    element_length : float
        Largest sub-element length [m].
    poisson_ratio : float
        Poisson's ratio of the beam material [-] (shear and torsion; the smart-link schema
        has none).
    node_prefix : str
        Prefix of the names of the station nodes.

    Returns
    -------
    SmartLinkFrame

    Notes
    -----
    Segment sections (perfect bonding, patches top and bottom in the bending direction):
    bending ``EI`` and mass per length from :func:`flexpkm.piezo.laminate_section`; the
    other bending ``E_b t b^3/12 + 2 E_p t_p b_p^3/12``; axial ``E_b b t + 2 E_p b_p t_p``;
    torsion and shear of the bare beam (the patches' share neglected).  They enter the
    element as a generic section in the beam material with the density that gives the
    laminate's mass per length.

    References
    ----------
    Thesis sections 4.1.1-4.1.3, eqs. (4.9)-(4.13), Figs 4.1-4.2.
    """
    lk = _require_link(link)
    axis_name = check_choice("bending_axis", bending_axis, ("y", "z"))
    h = check_positive("element_length", element_length)
    nu = check_real("poisson_ratio", poisson_ratio, lo=-1.0, hi=0.5, lo_open=True, hi_open=True)
    bm = lk.beam
    length = bm.length
    if not isinstance(frame, Frame):
        raise InputError(f"frame must be a Frame, got {type(frame).__name__}")
    el = frame.elements[member_index(frame, element)]
    mlen = member_length(frame, element)
    if not math.isclose(mlen, length, rel_tol=1e-9):
        raise InputError(
            f"the member is {mlen:.9g} m long, the smart link {lk.name!r} "
            f"{length:.9g} m (beam.length)"
        )
    # stations: every actuator and electrode end
    pts = {0.0, length}
    for p in lk.pzt:
        for x in (
            p.center - p.length / 2,
            p.center + p.length / 2,
            p.center - p.sensor_length / 2,
            p.center + p.sensor_length / 2,
        ):
            pts.add(min(max(x, 0.0), length))
    stations = np.array(sorted(pts))
    keep = np.concatenate([[True], np.diff(stations) > 1e-12 * length])
    stations = stations[keep]
    stations[-1] = length
    eb, rb, b, t = bm.youngs_modulus, bm.density, bm.width, bm.thickness
    gb = eb / (2.0 * (1.0 + nu))
    kappa = 10.0 * (1.0 + nu) / (12.0 + 11.0 * nu)  # Cowper (1966), rectangle
    jt = _rectangle_torsion(b, t)
    parts = []
    for lo, hi in itertools.pairwise(stations):
        mid = 0.5 * (lo + hi)
        covering = [p for p in lk.pzt if abs(mid - p.center) < p.length / 2]
        if covering:
            p = covering[0]
            bp, tp, ep = (b if p.width is None else p.width), p.thickness, p.youngs_modulus
            ei, m = laminate_section(
                beam_youngs_modulus=eb,
                beam_density=rb,
                beam_width=b,
                beam_thickness=t,
                pzt_youngs_modulus=ep,
                pzt_density=p.density,
                pzt_width=bp,
                pzt_thickness=tp,
            )
            ea = eb * b * t + 2.0 * ep * bp * tp
            ei_other = eb * t * b**3 / 12.0 + 2.0 * ep * tp * bp**3 / 12.0
        else:
            ei, m = eb * b * t**3 / 12.0, rb * b * t
            ea, ei_other = eb * b * t, eb * t * b**3 / 12.0
        area = ea / eb
        i_bend, i_other = ei / eb, ei_other / eb
        iy, iz = (i_bend, i_other) if axis_name == "y" else (i_other, i_bend)
        sec = generic_section(
            area, iy, iz, jt, shear_area_y=kappa * b * t, shear_area_z=kappa * b * t
        )
        parts.append((sec, Material(eb, m / area, shear_modulus=gb, name=f"{lk.name} laminate")))
    split = split_member(
        frame, element, stations, parts, element_length=h, node_prefix=f"{node_prefix}:"
    )
    nodes = split.nodes

    def at(x: float) -> str | int:
        k = int(np.argmin(np.abs(stations - min(max(x, 0.0), length))))
        return nodes[k]

    xa = frame.nodes[:, frame.node_index(el.nodes[0])]
    xb = frame.nodes[:, frame.node_index(el.nodes[1])]
    ex = (xb - xa) / np.linalg.norm(xb - xa)
    ref = default_reference(ex[None, :])[0] if el.reference is None else np.asarray(el.reference)
    R = rotation_matrices(ex[None, :], ref[None, :])[0]
    axis = R[1] if axis_name == "y" else R[2]
    ca, cs, act, sen = [], [], [], []
    gain = float(lk.sensor.gain)
    for p in lk.pzt:
        kw = {
            "youngs_modulus": p.youngs_modulus,
            "d31": p.d31,
            "width": b if p.width is None else p.width,
            "beam_thickness": t,
            "thickness": p.thickness,
        }
        ca.append(actuator_coefficient(**kw, patches=p.actuating_patches))
        cs.append(gain * sensor_coefficient(**kw, capacitance=p.capacitance))
        act.append((at(p.center - p.length / 2), at(p.center + p.length / 2)))
        sen.append((at(p.center - p.sensor_length / 2), at(p.center + p.sensor_length / 2)))
    return SmartLinkFrame(
        frame=split.frame,
        group=el.group,
        bending_axis=readonly(np.array(axis, dtype=float)),
        actuator_nodes=tuple(act),
        sensor_nodes=tuple(sen),
        actuator_coefficients=readonly(np.array(ca)),
        sensor_coefficients=readonly(np.array(cs)),
        link_name=lk.name,
    )


@dataclass(frozen=True, eq=False)
class PKMLinkPlant:
    """The smart link's plant in one machine configuration (or any frame).

    Attributes
    ----------
    name : str
        Label (model and configuration).
    system : ModalSystem
        ``eta'' + 2 zeta omega eta' + omega^2 eta = B_modal V_a``, ``V_s = C_modal eta``:
        every mode below ``fmax_hz``, one input per actuator, one output per sensor [V/V];
        ``system.residues[j, j]`` is pair j's collocated plant (the conventions of
        :class:`flexpkm.piezo.SmartLink`).
    static_gain : ndarray, shape (n_pairs, n_pairs)
        Exact static gain ``C K^-1 B`` [V/V] of the FE model (all its modes).
    link_strain_fraction : ndarray, shape (n_modes,)
        Share of each mode's strain energy in the smart link [-].
    fmax_hz : float
        Upper end of the modes kept [Hz].
    configuration : ResolvedConfiguration or None
        Machine configuration (None for a frame that is not a machine).
    chain : int
        Chain of the smart link (1-based; 0 when not a machine).
    zeta_link, zeta_other : float
        Damping ratios of the smart link and of the rest [-] (modal strain-energy rule).

    References
    ----------
    Thesis eqs. (4.14)-(4.17), section 5.4.2, Fig. 5.13.
    """

    name: str
    system: ModalSystem
    static_gain: Array
    link_strain_fraction: Array
    fmax_hz: float
    configuration: ResolvedConfiguration | None = None
    chain: int = 0
    zeta_link: float = 0.01
    zeta_other: float = 0.01

    @property
    def omega(self) -> Array:
        """Natural frequencies [rad/s], shape ``(n_modes,)``."""
        return self.system.omega

    @property
    def freq_hz(self) -> Array:
        """Natural frequencies [Hz], shape ``(n_modes,)``."""
        return readonly(self.system.omega / (2.0 * np.pi))

    @property
    def zeta(self) -> Array:
        """Modal damping ratios [-], shape ``(n_modes,)``."""
        return self.system.zeta

    @property
    def n_pairs(self) -> int:
        """Number of PZT pairs."""
        return self.system.n_in

    def _pair(self, pair: int) -> int:
        return check_int("pair", pair, lo=1, hi=self.n_pairs) - 1

    def residues(self, pair: int = 1) -> Array:
        """Collocated residues F_r of pair ``pair`` (1-based) [V/V (rad/s)^2], ``(n_modes,)``."""
        j = self._pair(pair)
        return readonly(np.array(self.system.residues[j, j]))

    def peak_gains(self, pair: int = 1) -> Array:
        """Resonance peak of each mode alone, ``F_r / (2 zeta_r omega_r^2)`` [V/V], (n_modes,)."""
        return readonly(self.residues(pair) / (2.0 * self.zeta * self.omega**2))

    def static_residual(self, pair: int = 1) -> float:
        """Static gain of the modes above ``fmax_hz``: ``G(0) - sum_r F_r / omega_r^2`` [V/V].

        References
        ----------
        Craig & Kurdila (2006) section 14.4 (residual flexibility).
        """
        j = self._pair(pair)
        return float(self.static_gain[j, j] - np.sum(self.residues(pair) / self.omega**2))

    def mode_sets(self, sets: Sequence[ModeSet], pair: int = 1) -> NDArray[np.int64]:
        """Index of each set's mode: the largest :meth:`peak_gains` in its ``search_hz``.

        Returns ``-1`` for a set with no mode in its band, shape ``(n_sets,)``.

        References
        ----------
        Thesis section 5.4.2, Fig. 5.13 (three sets of modes).
        """
        peak = self.peak_gains(pair)
        f = self.freq_hz
        out = np.full(len(sets), -1, dtype=np.int64)
        for k, s in enumerate(sets):
            idx = np.flatnonzero((f >= s.search_hz[0]) & (f < s.search_hz[1]))
            if idx.size:
                out[k] = int(idx[np.argmax(peak[idx])])
        return out

    def collocated_system(self, pair: int = 1, *, static_correction: bool = True) -> ModalSystem:
        """Pair ``pair``'s SISO plant; with the static residual as feed-through ``D``."""
        j = self._pair(pair)
        d = self.static_residual(pair) if static_correction else 0.0
        return ModalSystem(
            self.omega,
            self.zeta,
            self.system.B_modal[:, [j]],
            self.system.C_modal[[j], :],
            D=[[d]],
            name=f"{self.name} pair {pair}",
        )

    def to_dict(self, pair: int = 1) -> dict[str, Any]:
        """JSON-ready data of pair ``pair``'s plant (every mode kept)."""
        return {
            "name": self.name,
            "configuration": None if self.configuration is None else self.configuration.to_dict(),
            "chain": self.chain,
            "pair": pair,
            "fmax_hz": self.fmax_hz,
            "freq_hz": self.freq_hz.tolist(),
            "zeta": self.zeta.tolist(),
            "residues": self.residues(pair).tolist(),
            "peak_gain": self.peak_gains(pair).tolist(),
            "link_strain_fraction": self.link_strain_fraction.tolist(),
            "static_gain": float(self.static_gain[pair - 1, pair - 1]),
            "static_residual": self.static_residual(pair),
        }

    def plot(self, ax: Any = None, *, pair: int = 1) -> Any:
        """|G(i w)| of pair ``pair`` with its modes marked (drawn by flexpkm.plotting)."""
        from flexpkm.plotting.pkm_link import plot_plant

        return plot_plant(self, ax, pair=pair)


def plant_from_frame(
    smart_frame: SmartLinkFrame,
    *,
    fmax_hz: float = 5000.0,
    zeta_link: float = 0.01,
    zeta_other: float = 0.01,
    theory: str | None = None,
    name: str = "",
) -> PKMLinkPlant:
    """Assemble a frame with a smart link and form its collocated modal plant.

    Parameters
    ----------
    smart_frame : SmartLinkFrame
        From :func:`insert_smart_link` or :func:`pkm_link_frame`.
    fmax_hz : float
        Modes up to this frequency are kept [Hz] (every one: dense eigensolution).
    zeta_link, zeta_other : float
        Damping ratios of the smart link and of every other part [-]: mode r gets
        ``zeta_r = s_r zeta_link + (1 - s_r) zeta_other`` with ``s_r`` its strain-energy
        share in the smart link (modal strain-energy rule, Johnson & Kienholz 1982), plus
        the modal share of any joint/support dashpots.
    theory : {"timoshenko", "euler-bernoulli"}, optional
        Beam theory of every element (default: each element's own).
    name : str

    Returns
    -------
    PKMLinkPlant

    Raises
    ------
    InputError
        No flexible mode below ``fmax_hz``; a singular stiffness (unsupported frame).

    References
    ----------
    Thesis eqs. (4.14)-(4.17); Johnson & Kienholz (1982).
    """
    if not isinstance(smart_frame, SmartLinkFrame):
        raise InputError(f"smart_frame must be a SmartLinkFrame, got {type(smart_frame).__name__}")
    fmax = check_positive("fmax_hz", fmax_hz)
    zl = check_real("zeta_link", zeta_link, lo=0.0, hi=1.0, hi_open=True)
    zo = check_real("zeta_other", zeta_other, lo=0.0, hi=1.0, hi_open=True)
    fe = assemble(smart_frame.frame, theory=theory)
    K, M = fe.K.toarray(), fe.M.toarray()
    lam_max = (2.0 * np.pi * fmax) ** 2
    # M v = mu K v with mu = 1/omega^2: K is positive definite for a supported frame and M
    # may be singular (Euler-Bernoulli rotations carry no inertia), so K is the metric
    try:
        mu, vec = sla.eigh(M, K, subset_by_value=(1.0 / lam_max, np.inf))
    except np.linalg.LinAlgError:
        raise InputError(
            f"frame {smart_frame.frame.name!r}: the stiffness is singular (the frame is not "
            "supported against every rigid-body or mechanism motion)"
        ) from None
    if mu.size == 0:
        raise InputError(f"fmax_hz = {fmax:g} Hz: the frame has no flexible mode below it")
    order = np.argsort(-mu)
    mu, vec = mu[order], vec[:, order]
    lam = 1.0 / mu
    vec = vec / np.sqrt(mu)[None, :]  # K-normalised (v' K v = 1) -> mass-normalised
    omega = np.sqrt(lam)
    strain, _, _ = fe.energies(vec)
    total = np.sum(strain, axis=0)
    g = fe.groups.index(smart_frame.group)
    share = np.clip(strain[g] / total, 0.0, 1.0)
    zeta = share * zl + (1.0 - share) * zo
    if fe.has_damping:
        zeta = zeta + np.einsum("ir,ij,jr->r", vec, fe.E.toarray(), vec) / (2.0 * omega)
    if np.any(zeta >= 1.0):
        raise InputError("the dashpots of the frame make a mode over-damped (zeta >= 1)")
    b, c = smart_frame.ports(fe)
    system = ModalSystem.from_modes(omega, zeta, vec, b, c, name=name)
    try:  # K is symmetric positive definite for a supported frame (Cholesky)
        static = c @ sla.cho_solve(sla.cho_factor(K), b)
    except np.linalg.LinAlgError:
        raise InputError(
            f"frame {smart_frame.frame.name!r}: the stiffness is singular (the frame is not "
            "supported against every rigid-body or mechanism motion)"
        ) from None
    return PKMLinkPlant(
        name=name,
        system=system,
        static_gain=readonly(np.asarray(static, dtype=float)),
        link_strain_fraction=readonly(share),
        fmax_hz=fmax,
        configuration=smart_frame.configuration,
        chain=smart_frame.chain,
        zeta_link=zl,
        zeta_other=zo,
    )


def _require_model(model: Any) -> PKMLinkModel:
    if not isinstance(model, PKMLinkModel):
        raise InputError(
            "model must be a PKMLinkModel (load one with flexpkm.models.load_model(name, "
            f"kind='pkmlink')), got {type(model).__name__}"
        )
    return model


def check_link(model: PKMLinkModel, link: int | None) -> int:
    """The smart link's chain, or an :class:`InputError` if ``link`` is not it.

    Parameters
    ----------
    model : PKMLinkModel
    link : int or None
        A link (= chain) number, 1-based; None for the model's smart link.
    """
    mdl = _require_model(model)
    if link is None:
        return mdl.chain
    k = check_int("link", link, lo=1, hi=mdl.machine.n_chains)
    if k != mdl.chain:
        raise InputError(
            f"link {k} of {mdl.name!r} is not a smart link (its smart link is link {mdl.chain}; "
            f"links are numbered 1..{mdl.machine.n_chains})"
        )
    return k


def pkm_link_frame(
    model: PKMLinkModel,
    config: str | ResolvedConfiguration | None = None,
    *,
    joints: ArrayLike | None = None,
    pose: ArrayLike | None = None,
    link: int | None = None,
    theory: str = "timoshenko",
    rigid_columns: bool = False,
) -> SmartLinkFrame:
    """The whole-machine frame of a configuration with the smart link meshed in.

    Parameters
    ----------
    model : PKMLinkModel
        The machine with its smart link.
    config : str or ResolvedConfiguration, optional
        A named configuration of ``model.machine`` (e.g. ``"T52-AA"``) or a solved one;
        with none of ``config``, ``joints``, ``pose`` the machine's first configuration.
    joints : (2 n_chains,) array_like, optional
        Actuated joints ``(theta_1 [rad], q_1 [m], ...)``.
    pose : array_like, optional
        Tool-tip pose ``(x, y, z [m], a, b, c [rad])``.
    link : int, optional
        The smart link's number (1-based); an error unless it is the model's ``chain``.
    theory : {"timoshenko", "euler-bernoulli"}
        Beam theory of the members.
    rigid_columns : bool
        Clamp every revolute housing to the ground (see
        :func:`flexpkm.fem.pkm.machine_frame`).

    Raises
    ------
    InputError
        ``link`` is not the smart link.
    ConfigurationError
        Unknown configuration name, unreachable pose or joints.

    References
    ----------
    Thesis section 5.4.2, Fig. 5.11; ch. 3.2.2 (whole-machine FE models).
    """
    mdl = _require_model(model)
    chain = check_link(mdl, link)
    mf = machine_frame(
        mdl.machine, config, joints=joints, pose=pose, theory=theory, rigid_columns=rigid_columns
    )
    frame = mf.frame
    if mdl.revolute_rotational_stiffness > 0:
        names = [jt.name for jt in frame.joints if jt.kind == "revolute"]
        frame = with_joint_stiffness(frame, names, "rx", mdl.revolute_rotational_stiffness)
    slf = insert_smart_link(
        frame,
        f"link {chain}",
        mdl.link,
        bending_axis=BENDING_PLANES[mdl.bending_plane],
        element_length=mdl.element_length,
        poisson_ratio=mdl.link_poisson_ratio,
        node_prefix=f"SL{chain}",
    )
    return SmartLinkFrame(
        frame=slf.frame,
        group=slf.group,
        bending_axis=slf.bending_axis,
        actuator_nodes=slf.actuator_nodes,
        sensor_nodes=slf.sensor_nodes,
        actuator_coefficients=slf.actuator_coefficients,
        sensor_coefficients=slf.sensor_coefficients,
        link_name=slf.link_name,
        configuration=mf.configuration,
        chain=chain,
    )


def build_pkm_link(
    model: PKMLinkModel,
    config: str | ResolvedConfiguration | None = None,
    *,
    joints: ArrayLike | None = None,
    pose: ArrayLike | None = None,
    link: int | None = None,
    fmax_hz: float = 5000.0,
    theory: str = "timoshenko",
) -> PKMLinkPlant:
    """The smart link's collocated plant in one machine configuration.

    Parameters
    ----------
    model : PKMLinkModel
        E.g. ``load_model("prototype3_smartlink", kind="pkmlink")``.
    config, joints, pose, link, theory
        See :func:`pkm_link_frame`.
    fmax_hz : float
        Modes up to this frequency are kept [Hz].

    Returns
    -------
    PKMLinkPlant

    References
    ----------
    Thesis section 5.4.2, Fig. 5.13, Table 5.2.
    """
    mdl = _require_model(model)
    slf = pkm_link_frame(mdl, config, joints=joints, pose=pose, link=link, theory=theory)
    cfg = slf.configuration
    label = f"{mdl.name} {cfg.name if cfg is not None else ''}".strip()
    return plant_from_frame(
        slf,
        fmax_hz=fmax_hz,
        zeta_link=mdl.zeta_link,
        zeta_other=mdl.zeta_machine,
        name=label,
    )


@dataclass(frozen=True, eq=False)
class PKMLinkFamily:
    """One pair's PKM-link plant over a set of configurations, as a :class:`ModalFamily`.

    Attributes
    ----------
    model_name : str
    pair : int
        PZT pair (1-based).
    configurations : tuple of str
        Configuration names, one per plant.
    plants : tuple of PKMLinkPlant
        The full plants (every mode below their ``fmax_hz``).
    family : ModalFamily
        Mode k < n_sets of plant i is the mode of set k in configuration i (largest peak
        in the set's band); with ``static_correction`` the feed-through ``D`` carries the
        static gain of every mode left out (residual flexibility), so that the family's
        ``G(0)`` is the FE model's.  Each
        set's damping is the lowest of its modes over the configurations (the family
        shares one ``zeta`` per mode).
    set_names : tuple of str
    set_index : ndarray, shape (n_plants, n_sets)
        Index of each set's mode in ``plants[i].system``.
    thesis_hz : tuple of (float, float) or None
        Each set's measured range (Fig. 5.13), if the model gives it.
    static_correction : bool

    References
    ----------
    Thesis section 5.4.2, Figs 5.13-5.14; Craig & Kurdila (2006) section 14.4.
    """

    model_name: str
    pair: int
    configurations: tuple[str, ...]
    plants: tuple[PKMLinkPlant, ...]
    family: ModalFamily
    set_names: tuple[str, ...]
    set_index: NDArray[np.int64]
    thesis_hz: tuple[tuple[float, float] | None, ...]
    static_correction: bool

    @property
    def set_freq_hz(self) -> Array:
        """Frequency of each set's mode [Hz], shape ``(n_plants, n_sets)``."""
        n = len(self.set_names)
        return readonly(self.family.omega[:, :n] / (2.0 * np.pi))

    def spread(self) -> Array:
        """Relative spread ``(max - min) / mean`` of each set over the configurations [-]."""
        f = self.set_freq_hz
        return readonly((f.max(axis=0) - f.min(axis=0)) / f.mean(axis=0))

    def inside_thesis_ranges(self) -> NDArray[np.bool_]:
        """Whether each set's mode lies in its measured range, shape ``(n_plants, n_sets)``."""
        f = self.set_freq_hz
        out = np.ones(f.shape, dtype=bool)
        for k, rng in enumerate(self.thesis_hz):
            if rng is not None:
                out[:, k] = (f[:, k] >= rng[0]) & (f[:, k] <= rng[1])
        return readonly(out)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary: the mode sets per configuration and the family."""
        f = self.set_freq_hz
        n = len(self.set_names)
        inside = self.inside_thesis_ranges()
        return {
            "model": self.model_name,
            "pair": self.pair,
            "configurations": list(self.configurations),
            "mode_sets": [
                {
                    "name": self.set_names[k],
                    "freq_hz": f[:, k].tolist(),
                    "residues": self.family.residues[:, k].tolist(),
                    "zeta": float(self.family.zeta[k]),
                    "thesis_hz": _range(self.thesis_hz[k]),
                    "inside_thesis_range": inside[:, k].tolist(),
                    "spread": float(self.spread()[k]),
                }
                for k in range(n)
            ],
            "static_correction": self.static_correction,
            "static_residual": (self.family.residues[:, n] / self.family.omega[:, n] ** 2).tolist()
            if self.static_correction
            else None,
            "static_gain": [
                float(p.static_gain[self.pair - 1, self.pair - 1]) for p in self.plants
            ],
            "family": self.family.to_dict(),
        }

    def plot(self, ax: Any = None) -> Any:
        """Collocated |G| of every configuration with the thesis's set ranges (Fig. 5.13)."""
        from flexpkm.plotting.pkm_link import plot_family

        return plot_family(self, ax)


def _range(rng: tuple[float, float] | None) -> list[float] | None:
    return None if rng is None else [float(rng[0]), float(rng[1])]


def pkm_link_family(
    model: PKMLinkModel,
    configurations: Sequence[str | ResolvedConfiguration],
    *,
    pair: int = 1,
    link: int | None = None,
    fmax_hz: float = 5000.0,
    theory: str = "timoshenko",
    nominal: int = 0,
    static_correction: bool = True,
) -> PKMLinkFamily:
    """The plant family of one PZT pair over machine configurations.

    Parameters
    ----------
    model : PKMLinkModel
        Needs ``mode_sets``.
    configurations : sequence of str or ResolvedConfiguration
        E.g. ``["T52-Home", "T52-AA", "T52-BB", "T52-CC"]`` (thesis Table 5.2).
    pair : int
        PZT pair, 1-based (the thesis controls with pair 1).
    link, fmax_hz, theory
        See :func:`build_pkm_link`.
    nominal : int
        Index of the nominal configuration.
    static_correction : bool
        Carry the static gain of the left-out modes in the feed-through ``D`` (see
        :class:`PKMLinkFamily`).

    Returns
    -------
    PKMLinkFamily

    Raises
    ------
    InputError
        No configurations, no mode sets, a set with no mode in its band.

    References
    ----------
    Thesis section 5.4.2, Table 5.2, Fig. 5.13.
    """
    mdl = _require_model(model)
    if not mdl.mode_sets:
        raise InputError(f"model {mdl.name!r} defines no mode_sets")
    cfgs = list(configurations)
    if not cfgs:
        raise InputError("configurations must name at least one configuration")
    j = check_int("pair", pair, lo=1, hi=len(mdl.link.pzt))
    nom = check_int("nominal", nominal, lo=0, hi=len(cfgs) - 1)
    plants = tuple(build_pkm_link(mdl, c, link=link, fmax_hz=fmax_hz, theory=theory) for c in cfgs)
    sets = mdl.mode_sets
    idx = np.array([p.mode_sets(sets, j) for p in plants], dtype=np.int64)
    names = tuple(p.configuration.name if p.configuration else str(i) for i, p in enumerate(plants))
    bad = np.argwhere(idx < 0)
    if bad.size:
        i, k = (int(v) for v in bad[0])
        lo, hi = sets[k].search_hz
        raise ConfigurationError(
            f"configuration {names[i]!r}: no mode of set {sets[k].name!r} in {lo:g}-{hi:g} Hz "
            f"(pair {j} plant up to {plants[i].fmax_hz:g} Hz)"
        )
    w = np.array([p.omega[i] for p, i in zip(plants, idx, strict=True)])
    f = np.array([p.residues(j)[i] for p, i in zip(plants, idx, strict=True)])
    z = np.array([p.zeta[i] for p, i in zip(plants, idx, strict=True)]).min(axis=0)
    d = np.zeros(len(plants))
    if static_correction:
        d = np.array([float(p.static_gain[j - 1, j - 1]) for p in plants])
        d = d - np.sum(f / w**2, axis=1)
    family = ModalFamily(
        w,
        f,
        z,
        feedthrough=d,
        nominal=nom,
        parameter=np.arange(len(plants), dtype=float),
        parameter_name="configuration index",
        name=f"{mdl.name} pair {j}",
    )
    return PKMLinkFamily(
        model_name=mdl.name,
        pair=j,
        configurations=names,
        plants=plants,
        family=family,
        set_names=tuple(s.name for s in sets),
        set_index=readonly(idx),
        thesis_hz=tuple(
            None if s.thesis_hz is None else (float(s.thesis_hz[0]), float(s.thesis_hz[1]))
            for s in sets
        ),
        static_correction=bool(static_correction),
    )
