"""The smart link: stepped Euler–Bernoulli beam with PZT pairs, electromechanical model.

:func:`smartlink_beam` turns a smart-link model into a :class:`flexpkm.beams.Beam` with
2N+1 segments (bare beam, PZT pair, bare beam, ...; zero-length gaps dropped), the base
condition of the model at x = 0 and the tip mass and rotary inertia at x = L.
:func:`build_smartlink` solves its modes with :func:`flexpkm.beams.solve_modes` (exact
dynamic-stiffness solver, mass-normalised with the tip inertias, thesis eq. 4.6) and
forms the electromechanical modal model (thesis eqs. 4.14–4.15) as a
:class:`flexpkm.systems.ModalSystem`:

    eta_r'' + 2 zeta_r omega_r eta_r' + omega_r^2 eta_r
        = sum_j C_a,j [phi_r'(x_j2) - phi_r'(x_j1)] V_a,j
    V_s,j = g C_s,j sum_r [phi_r'(s_j2) - phi_r'(s_j1)] eta_r

with ``[x_j1, x_j2]`` the ends of actuator j, ``[s_j1, s_j2]`` its centred sensing electrode
(the embedded model: the pair's second transducer over the same span, so the pair is truly
collocated and ``F_r = g C_a C_s (phi_r'(x_j2) - phi_r'(x_j1))^2 >= 0`` for every mode)
and ``g`` the sensor gain of the model's ``[sensor]`` table; ``C_a`` counts the patches
the actuator drives (``pzt.actuating_patches``).  With ``uniform=True`` the PZT
patches add neither mass nor stiffness (the thesis's "uniform beam model"), the
electromechanics stay the same.  :func:`tip_mass_family` is the one builder of a family of
smart links over tip masses (the plant sets of chapter 5 and the studies of chapter 4);
:func:`collocated_family` turns one pair's channel of it into a
:class:`flexpkm.systems.ModalFamily`.

References
----------
Thesis sections 4.1.1–4.1.4, eqs. (4.1)–(4.17), Figs. 4.2, 4.4–4.6.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_array, check_int, check_nonnegative, check_real, readonly
from flexpkm.beams import Beam, BeamModes, EndCondition, Segment, solve_modes
from flexpkm.errors import InputError
from flexpkm.models.smartlink import SmartLinkModel
from flexpkm.piezo.coefficients import actuator_coefficient, laminate_section, sensor_coefficient
from flexpkm.systems import ModalFamily, ModalSystem

__all__ = [
    "MAX_TIP_MASS_SCALE",
    "SmartLink",
    "build_smartlink",
    "check_tip_mass_scales",
    "collocated_family",
    "modal_zeta",
    "smartlink_beam",
    "static_gains",
    "static_tip_deflection",
    "tip_mass_family",
    "tip_properties",
]


#: Largest tip-mass scale accepted (a million times the nominal tip mass).  Beyond it the
#: tip-mass-dominated modes (omega ~ 1/sqrt(M)) and their residues lose their accuracy in
#: double precision (with the embedded model the mode-2 residue of pair 2 changes sign
#: between 1e11 and 1e12, the mode-3 residues are off by 0.6 % at 1e16), and no platform
#: weighs that much; the thesis uses 1x-10x (Table 5.1, Fig. 4.8).
MAX_TIP_MASS_SCALE = 1.0e6


def _require(model: Any) -> SmartLinkModel:
    """The smart-link model, or an :class:`InputError` naming what came instead."""
    if not isinstance(model, SmartLinkModel):
        raise InputError(
            "model must be a SmartLinkModel (load one with flexpkm.models.load_model(name, "
            f"kind='smartlink')), got {type(model).__name__}"
        )
    return model


def check_tip_mass_scales(
    tip_mass_scales: ArrayLike, name: str = "tip_mass_scales"
) -> NDArray[np.float64]:
    """Tip-mass scales as a read-only ``(n,)`` array, ``n >= 1``, each in [0, MAX_TIP_MASS_SCALE].

    Parameters
    ----------
    tip_mass_scales : array_like, shape (n,)
        Tip masses as multiples of the model's nominal one [-].
    name : str
        Name used in error messages (the CLI passes ``--tip-mass-scale``).
    """
    scales = check_array(name, tip_mass_scales, ndim=1)
    if scales.size == 0:
        raise InputError(f"{name} must hold at least one value")
    bad = scales[(scales < 0.0) | (scales > MAX_TIP_MASS_SCALE)]
    if bad.size:
        raise InputError(
            f"{name} values must be in [0, {MAX_TIP_MASS_SCALE:g}] (multiples of the nominal "
            f"tip mass), got {float(bad[0]):g}"
        )
    return scales


def tip_properties(model: SmartLinkModel, tip_mass_scale: float = 1.0) -> tuple[float, float]:
    """Tip mass [kg] and rotary inertia [kg m^2] for a tip mass scaled by ``tip_mass_scale``.

    The rotary inertia follows the model's ``tip.inertia_rule`` (the embedded model uses
    ``J(M) = 6.087e-5 M + 2.796e-4 M^2``, fitted to Table 5.1, see ``shared/parameters.md``).

    References
    ----------
    Thesis ch. 4.3 (tip mass 13.2 g), Table 5.1 (1x and 4x).
    """
    mdl = _require(model)
    s = check_real("tip_mass_scale", tip_mass_scale, lo=0.0, hi=MAX_TIP_MASS_SCALE)
    mass = s * mdl.tip.mass
    return mass, float(mdl.tip.inertia_at(mass))


def _base_condition(name: str) -> EndCondition:
    return {
        "fixed": EndCondition.fixed,
        "pinned": EndCondition.pinned,
        "sliding": EndCondition.sliding,
        "free": EndCondition.free,
    }[name]()


def smartlink_beam(
    model: SmartLinkModel,
    *,
    tip_mass_scale: float = 1.0,
    uniform: bool = False,
    pzt_thickness_scale: float = 1.0,
    merge: bool = True,
) -> Beam:
    """Stepped beam of the smart link (2N+1 segments for N PZT pairs).

    Parameters
    ----------
    model : SmartLinkModel
        Smart-link model.
    tip_mass_scale : float
        Tip mass as a multiple of the model's, in [0, :data:`MAX_TIP_MASS_SCALE`]; the rotary
        inertia follows the model's ``tip.inertia_rule``.
    uniform : bool
        Neglect the PZT patches' mass and stiffness (uniform-beam model, Fig. 4.4).
    pzt_thickness_scale : float
        Scale of the patch thickness in the *mechanical* model only (0 gives a stepped beam
        whose PZT segments equal the bare beam; used to check the stepped solver).
    merge : bool
        Merge neighbouring segments with identical EI and mass per length (exact; the
        uniform model becomes one segment).  ``False`` keeps all 2N+1 segments.

    Returns
    -------
    Beam
        Segments ordered from the base; base condition ``base.condition`` at x = 0, the tip
        mass and inertia at x = L.

    References
    ----------
    Thesis section 4.1.1, Figs. 4.1–4.2.
    """
    mdl = _require(model)
    ts = check_nonnegative("pzt_thickness_scale", pzt_thickness_scale)
    bm = mdl.beam
    ei0, m0 = laminate_section(
        beam_youngs_modulus=bm.youngs_modulus,
        beam_density=bm.density,
        beam_width=bm.width,
        beam_thickness=bm.thickness,
        pzt_youngs_modulus=1.0,
        pzt_density=1.0,
        pzt_width=bm.width,
        pzt_thickness=0.0,
    )
    pairs = sorted(mdl.pzt, key=lambda p: p.center)
    segments: list[Segment] = []
    x = 0.0
    tol = 1e-12 * bm.length
    for p in pairs:
        lo, hi = max(p.center - p.length / 2, 0.0), min(p.center + p.length / 2, bm.length)
        if lo - x > tol:
            segments.append(Segment(lo - x, ei0, m0))
        if uniform:
            ei, m = ei0, m0
        else:
            ei, m = laminate_section(
                beam_youngs_modulus=bm.youngs_modulus,
                beam_density=bm.density,
                beam_width=bm.width,
                beam_thickness=bm.thickness,
                pzt_youngs_modulus=p.youngs_modulus,
                pzt_density=p.density,
                pzt_width=bm.width if p.width is None else p.width,
                pzt_thickness=p.thickness * ts,
            )
        segments.append(Segment(hi - max(lo, x), ei, m))
        x = hi
    if bm.length - x > tol:
        segments.append(Segment(bm.length - x, ei0, m0))
    if merge:
        merged: list[Segment] = []
        for seg in segments:
            last = merged[-1] if merged else None
            if last and last.EI == seg.EI and last.mass_per_length == seg.mass_per_length:
                merged[-1] = Segment(last.length + seg.length, seg.EI, seg.mass_per_length)
            else:
                merged.append(seg)
        segments = merged
    mass, inertia = tip_properties(mdl, tip_mass_scale)
    return Beam(
        tuple(segments),
        _base_condition(mdl.base.condition),
        EndCondition.with_mass(mass, inertia),
    )


def modal_zeta(model: SmartLinkModel, n_modes: int) -> NDArray[np.float64]:
    """Modal damping ratios ``(n_modes,)`` from ``damping.zeta`` (a list's last value repeats)."""
    mdl = _require(model)
    n = check_int("n_modes", n_modes, lo=1)
    z = mdl.damping.zeta
    vals = [float(z)] if not isinstance(z, list) else [float(v) for v in z]
    out = np.array([vals[min(i, len(vals) - 1)] for i in range(n)])
    return readonly(out)


@dataclass(frozen=True)
class SmartLink:
    """Electromechanical modal model of a smart link for one tip mass.

    The voltage-to-voltage dynamics are :attr:`system`, a :class:`flexpkm.systems.ModalSystem`
    with one input per actuator and one output per sensor (pairs in model order): its
    ``frf`` is eq. (4.17), its ``to_state_space()`` eq. (4.16) with states ``[eta, eta']``
    and its ``residues[j, j]`` the collocated residues of pair j (Table 5.1's F_r).

    Attributes
    ----------
    model_name : str
        Name of the model.
    tip_mass_scale : float
        Tip mass as a multiple of the model's [-].
    tip_mass, tip_inertia : float
        Tip mass [kg] and rotary inertia [kg m^2] used.
    uniform : bool
        True for the uniform-beam model (PZT mechanics neglected).
    modes : BeamModes
        The beam's mass-normalised modes (thesis eq. 4.6).
    system : ModalSystem
        ``eta'' + 2 zeta omega eta' + omega^2 eta = B_modal V_a``, ``V_s = C_modal eta``:
        ``B_modal[r, j] = C_a,j [phi_r'(x_j2) - phi_r'(x_j1)]`` [(1/s^2)/V per unit modal
        coordinate] and ``C_modal[j, r] = g C_s,j [phi_r'(s_j2) - phi_r'(s_j1)]`` [V per
        unit modal coordinate] (eqs. 4.14-4.16).
    actuator_coefficients : ndarray, shape (n_pairs,)
        C_a of each pair [N m/V] (eq. 4.11).
    sensor_coefficients : ndarray, shape (n_pairs,)
        C_s of each pair [V/rad] (eq. 4.13), without the sensor gain.
    sensor_gain : float
        Gain of the sensor conditioning [V/V].
    actuator_spans, sensor_spans : ndarray, shape (n_pairs, 2)
        Ends [m] of each actuator and sensing electrode, pairs in model order.
    beam_length : float
        L [m].
    horizon : float
        Gramian horizon of the model's ``[controllability]`` table [s] (inf: infinite).
    output_position : float
        Point of interest of eq. (4.20) [m] (the model's, default the tip).
    static_gain : ndarray, shape (n_pairs sensors, n_pairs actuators) or None
        Exact static voltage gains of the beam with ALL its modes (:func:`static_gains`;
        None unless the base is clamped).
    static_correction : bool
        True if :attr:`system` carries the static correction ``D = static_gain -
        sum_r residues_r / omega_r^2`` (the quasi-static contribution of the modes above
        ``n_modes``).

    References
    ----------
    Thesis eqs. (4.14)–(4.17).
    """

    model_name: str
    tip_mass_scale: float
    tip_mass: float
    tip_inertia: float
    uniform: bool
    modes: BeamModes
    system: ModalSystem
    actuator_coefficients: NDArray[np.float64]
    sensor_coefficients: NDArray[np.float64]
    sensor_gain: float
    actuator_spans: NDArray[np.float64]
    sensor_spans: NDArray[np.float64]
    beam_length: float
    horizon: float = float("inf")
    output_position: float = float("nan")
    static_gain: NDArray[np.float64] | None = None
    static_correction: bool = False

    @property
    def omega(self) -> NDArray[np.float64]:
        """Natural frequencies [rad/s], shape ``(n_modes,)``."""
        return self.system.omega

    @property
    def zeta(self) -> NDArray[np.float64]:
        """Modal damping ratios [-], shape ``(n_modes,)``."""
        return self.system.zeta

    @property
    def n_modes(self) -> int:
        """Number of modes kept."""
        return self.system.n_modes

    @property
    def n_pairs(self) -> int:
        """Number of PZT pairs."""
        return self.system.n_in

    @property
    def residues(self) -> NDArray[np.float64]:
        """Modal residues ``F_r``, shape ``(n_pairs sensors, n_pairs actuators, n_modes)``.

        ``G(s) = sum_r F_r / (s^2 + 2 zeta_r omega_r s + omega_r^2)`` [V/V rad^2/s^2]; the
        diagonal ``[j, j, :]`` is the collocated pair j (Table 5.1's F_r for pair 1).

        References
        ----------
        Thesis eqs. (4.17), (5.2)–(5.3), Table 5.1.
        """
        return self.system.residues

    def mode_shapes(self, x: ArrayLike) -> NDArray[np.float64]:
        """Mass-normalised mode shapes phi_r(x), ``(n_points, n_modes)`` [1/sqrt(kg)] (Fig. 4.5)."""
        return self._eval(x, 0)

    def slopes(self, x: ArrayLike) -> NDArray[np.float64]:
        """Mode-shape slopes phi_r'(x), shape ``(n_points, n_modes)`` [1/(m sqrt(kg))]."""
        return self._eval(x, 1)

    def modal_strains(self, x: ArrayLike) -> NDArray[np.float64]:
        """Modal strains (curvatures) phi_r''(x), shape ``(n_points, n_modes)`` [1/(m^2 sqrt(kg))].

        The axial strain at distance z from the neutral axis is ``-z phi_r''``; the thesis
        plots phi'' ("twice differentiating the mode shapes", Fig. 4.6).  It jumps at the
        PZT ends where EI jumps (the bending moment EI phi'' is continuous).
        """
        return self._eval(x, 2)

    def _eval(self, x: ArrayLike, derivative: int) -> NDArray[np.float64]:
        xs = np.asarray(check_array("x", x, ndim=1, lo=0.0))
        if xs.size and xs.max() > self.beam_length * (1 + 1e-12):
            raise InputError(f"x must lie in [0, {self.beam_length:g}] m, got {xs.max():g}")
        return readonly(np.array(self.modes.evaluate(xs, derivative=derivative), dtype=float))

    def plot(self, ax: Any = None, *, derivative: int = 0) -> Any:
        """Plot mode shapes (``derivative=0``) or modal strains (``2``) versus x/L.

        Returns the axes (Figs. 4.5–4.6); drawn by :mod:`flexpkm.plotting.smartlink`.
        """
        from flexpkm.plotting.smartlink import plot_shapes

        return plot_shapes(self, ax, derivative=derivative)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data (frequencies, residues of every pair, coefficients)."""
        diag = np.array([self.residues[j, j] for j in range(self.n_pairs)])
        return {
            "model": self.model_name,
            "tip_mass_scale": self.tip_mass_scale,
            "tip_mass_kg": self.tip_mass,
            "tip_rotary_inertia_kg_m2": self.tip_inertia,
            "uniform": self.uniform,
            "omega_rad_s": self.omega.tolist(),
            "freq_hz": (self.omega / (2 * np.pi)).tolist(),
            "zeta": self.zeta.tolist(),
            "residues": diag.tolist(),
            "actuator_coefficients": self.actuator_coefficients.tolist(),
            "sensor_coefficients": self.sensor_coefficients.tolist(),
            "sensor_gain": self.sensor_gain,
            "b_modal": self.system.B_modal.tolist(),
            "c_modal": self.system.C_modal.tolist(),
        }


def build_smartlink(
    model: SmartLinkModel,
    *,
    tip_mass_scale: float = 1.0,
    n_modes: int = 3,
    uniform: bool = False,
    pzt_thickness_scale: float = 1.0,
    merge: bool = True,
    static_correction: bool = False,
) -> SmartLink:
    """Build the electromechanical model of a smart link.

    Parameters
    ----------
    model : SmartLinkModel
        Smart-link model (``load_model("smartlink", kind="smartlink")`` for the embedded
        default).
    tip_mass_scale : float
        Tip mass as a multiple of the model's, in [0, :data:`MAX_TIP_MASS_SCALE`].
    n_modes : int
        Number of flexible modes kept (>= 1).
    uniform : bool
        Uniform-beam model (PZT mass and stiffness neglected; same electromechanics).
    pzt_thickness_scale : float
        Scale of the PZT thickness in the mechanical model only (see :func:`smartlink_beam`).
    merge : bool
        Merge identical neighbouring segments (see :func:`smartlink_beam`).
    static_correction : bool
        Add the quasi-static contribution of the modes above ``n_modes`` as the
        feed-through ``D = G_static - sum_r F_r / omega_r^2`` of :attr:`SmartLink.system`
        (clamped base only; see :func:`static_gains`), so the model's static gain is exact.

    Returns
    -------
    SmartLink

    Raises
    ------
    RootCountError
        From :func:`flexpkm.beams.solve_modes` if a root disagrees with the count.

    References
    ----------
    Thesis sections 4.1.1–4.1.4, eqs. (4.6), (4.11), (4.13)–(4.17).
    """
    mdl = _require(model)
    n = check_int("n_modes", n_modes, lo=1)
    beam = smartlink_beam(
        mdl,
        tip_mass_scale=tip_mass_scale,
        uniform=uniform,
        pzt_thickness_scale=pzt_thickness_scale,
        merge=merge,
    )
    modes = solve_modes(beam, n)
    bm = mdl.beam
    ca, cs, act, sen = [], [], [], []
    for p in mdl.pzt:
        width = bm.width if p.width is None else p.width
        kw = {
            "youngs_modulus": p.youngs_modulus,
            "d31": p.d31,
            "width": width,
            "beam_thickness": bm.thickness,
            "thickness": p.thickness,
        }
        ca.append(actuator_coefficient(**kw, patches=p.actuating_patches))
        cs.append(sensor_coefficient(**kw, capacitance=p.capacitance))
        act.append((max(p.center - p.length / 2, 0.0), min(p.center + p.length / 2, bm.length)))
        sen.append((p.center - p.sensor_length / 2, p.center + p.sensor_length / 2))
    act_a, sen_a = np.array(act), np.array(sen)
    slope_act = modes.evaluate(act_a.reshape(-1), derivative=1).reshape(len(act), 2, n)
    slope_sen = modes.evaluate(sen_a.reshape(-1), derivative=1).reshape(len(sen), 2, n)
    d_act = slope_act[:, 1, :] - slope_act[:, 0, :]  # (p, n)
    d_sen = slope_sen[:, 1, :] - slope_sen[:, 0, :]
    gain = float(mdl.sensor.gain)
    b_modal = (np.array(ca)[:, None] * d_act).T
    c_modal = gain * np.array(cs)[:, None] * d_sen
    mass, inertia = tip_properties(mdl, tip_mass_scale)
    omega = np.array(modes.omega[:n], dtype=float)
    g_static = (
        static_gains(beam, act_a, sen_a, gain * np.array(cs), np.array(ca))
        if mdl.base.condition == "fixed"
        else None
    )
    d = None
    if static_correction:
        if g_static is None:
            raise InputError(
                "static_correction needs a clamped base (base.condition = 'fixed'), got "
                f"{mdl.base.condition!r}"
            )
        d = g_static - np.einsum("ir,rj->ij", c_modal, b_modal / omega[:, None] ** 2)
    system = ModalSystem(
        omega,
        modal_zeta(mdl, n),
        b_modal,
        c_modal,
        D=d,
        name=f"smartlink x{float(tip_mass_scale):g}" + (" uniform" if uniform else ""),
    )
    return SmartLink(
        model_name=mdl.name,
        tip_mass_scale=float(tip_mass_scale),
        tip_mass=mass,
        tip_inertia=inertia,
        uniform=bool(uniform),
        modes=modes,
        system=system,
        actuator_coefficients=readonly(np.array(ca)),
        sensor_coefficients=readonly(np.array(cs)),
        sensor_gain=gain,
        actuator_spans=readonly(act_a),
        sensor_spans=readonly(sen_a),
        beam_length=float(bm.length),
        horizon=float(mdl.controllability.horizon),
        output_position=float(
            bm.length
            if mdl.controllability.output_position is None
            else mdl.controllability.output_position
        ),
        static_gain=None if g_static is None else readonly(g_static),
        static_correction=bool(static_correction),
    )


def static_gains(
    beam: Beam,
    actuator_spans: NDArray[Any],
    sensor_spans: NDArray[Any],
    sensor_coefficients: NDArray[Any],
    actuator_coefficients: NDArray[Any],
) -> NDArray[np.float64]:
    """Exact static voltage gains of a clamped smart link, ``(n_sensors, n_actuators)``.

    A pair's actuator moment ``M = C_a V`` acts as two opposite couples at its ends; the
    clamped (cantilever) beam is statically determinate, so the internal bending moment is
    ``M`` between the actuator's ends and zero elsewhere, whatever the masses (the tip mass
    and inertia do not enter statics).  The curvature is ``M / EI(x)`` and sensor i reads
    ``V_s = g C_s,i [w'(s2) - w'(s1)] = g C_s,i C_a,j V int_{S_i cap A_j} dx / EI(x)``.
    Mode superposition over ALL modes converges to these gains (``sum_r
    F_r / omega_r^2``); a truncated modal model misses the remainder.

    Parameters
    ----------
    beam : Beam
        The stepped beam (for ``EI(x)``); its base must be clamped.
    actuator_spans, sensor_spans : ndarray, shape (n_pairs, 2)
        Ends [m].
    sensor_coefficients : ndarray, shape (n_pairs,)
        ``g C_s`` of each sensor [V/rad].
    actuator_coefficients : ndarray, shape (n_pairs,)
        ``C_a`` [N m/V].

    References
    ----------
    Thesis eqs. (4.11)-(4.13); R. L. Clark, Smart Mater. Struct. 6 (1997) 348-356
    (the out-of-bandwidth modes' static contribution of a collocated pair).
    """
    edges = np.concatenate([[0.0], np.cumsum([sg.length for sg in beam.segments])])
    inv_ei = np.array([1.0 / sg.EI for sg in beam.segments])
    n_s, n_a = sensor_spans.shape[0], actuator_spans.shape[0]
    out = np.zeros((n_s, n_a))
    for i in range(n_s):
        for j in range(n_a):
            lo = max(sensor_spans[i, 0], actuator_spans[j, 0])
            hi = min(sensor_spans[i, 1], actuator_spans[j, 1])
            if hi <= lo:
                continue
            seg_lo = np.clip(edges[:-1], lo, hi)
            seg_hi = np.clip(edges[1:], lo, hi)
            integral = float(np.sum((seg_hi - seg_lo) * inv_ei))
            out[i, j] = sensor_coefficients[i] * actuator_coefficients[j] * integral
    return out


def static_tip_deflection(
    beam: Beam, actuator_spans: NDArray[Any], actuator_coefficients: NDArray[Any]
) -> NDArray[np.float64]:
    """Exact static tip deflection of a clamped smart link per actuator volt, ``(n_pairs,)``
    [m/V]: ``w(L) = C_a int_{x1}^{x2} (L - x) / EI(x) dx`` (internal moment ``C_a V`` on the
    actuator's span only, as in :func:`static_gains`).

    References
    ----------
    Thesis eq. (4.11); any strength-of-materials text (unit-load method).
    """
    edges = np.concatenate([[0.0], np.cumsum([sg.length for sg in beam.segments])])
    length = float(edges[-1])
    out = np.zeros(actuator_spans.shape[0])
    for j, (lo, hi) in enumerate(actuator_spans):
        a = np.clip(edges[:-1], lo, hi)
        b = np.clip(edges[1:], lo, hi)
        # int_a^b (L - x) dx = L (b - a) - (b^2 - a^2)/2, per segment of constant EI
        ei = np.array([sg.EI for sg in beam.segments])
        part = (length * (b - a) - 0.5 * (b * b - a * a)) / ei
        out[j] = actuator_coefficients[j] * float(np.sum(part))
    return readonly(out)


def tip_mass_family(
    model: SmartLinkModel,
    tip_mass_scales: ArrayLike,
    *,
    n_modes: int = 3,
    uniform: bool = False,
    static_correction: bool = False,
) -> tuple[SmartLink, ...]:
    """The smart link at each of a set of tip masses (one :func:`build_smartlink` each).

    The one builder of tip-mass families: the plant sets of chapter 5 and the studies of
    chapter 4 all come from it.

    Parameters
    ----------
    model : SmartLinkModel
        Smart-link model.
    tip_mass_scales : array_like, shape (n_scales,)
        Tip masses as multiples of the model's nominal one, each in
        [0, :data:`MAX_TIP_MASS_SCALE`] (e.g. ``[1, 4]`` for Table 5.1).
    n_modes : int
        Modes kept (>= 1).
    uniform : bool
        Uniform-beam model (PZT mass and stiffness neglected).
    static_correction : bool
        Static correction of the truncated modes (:func:`build_smartlink`).

    Returns
    -------
    tuple of SmartLink, length n_scales

    References
    ----------
    Thesis section 4.3 (tip mass 0x-10x, Fig. 4.8), Table 5.1 (1x, 4x).
    """
    mdl = _require(model)
    scales = check_tip_mass_scales(tip_mass_scales)
    n = check_int("n_modes", n_modes, lo=1)
    return tuple(
        build_smartlink(
            mdl,
            tip_mass_scale=float(s),
            n_modes=n,
            uniform=uniform,
            static_correction=static_correction,
        )
        for s in scales
    )


def collocated_family(
    model: SmartLinkModel,
    tip_mass_scales: ArrayLike,
    *,
    pair: int = 1,
    n_modes: int = 3,
    nominal_scale: float = 1.0,
    static_correction: bool = False,
) -> ModalFamily:
    """Collocated plant family of one PZT pair over a set of tip masses.

    ``G_k(s) = sum_r residues[k, r] / (s^2 + 2 zeta_r omega[k, r] s + omega[k, r]^2)`` is the
    actuator-j -> sensor-j voltage transfer function at tip mass ``tip_mass_scales[k]``.

    Parameters
    ----------
    model : SmartLinkModel
        Smart-link model.
    tip_mass_scales : array_like, shape (n_plants,)
        Tip masses as multiples of the model's (>= 0), e.g. ``[1, 4]`` for Table 5.1.
    pair : int
        PZT pair, 1-based (the thesis controls with pair 1).
    n_modes : int
        Number of modes.
    nominal_scale : float
        The plant whose tip-mass scale is closest to this one is the nominal plant.
    static_correction : bool
        Give each plant the feed-through ``D = G_static - sum_r F_r / omega_r^2`` of the
        modes above ``n_modes`` (:func:`build_smartlink`): its static gain is then the
        exact one, the same for every tip mass.

    Returns
    -------
    ModalFamily
        ``omega`` and ``residues`` of shape ``(n_plants, n_modes)``, ``parameter`` the
        tip-mass scales (``parameter_name = "tip_mass_scale"``).

    References
    ----------
    Thesis eqs. (5.2)–(5.3), Table 5.1, section 5.4.1 (nominal plant = 1x tip mass).
    """
    mdl = _require(model)
    j = check_int("pair", pair, lo=1, hi=len(mdl.pzt)) - 1
    links = tip_mass_family(
        mdl, tip_mass_scales, n_modes=n_modes, static_correction=static_correction
    )
    scales = np.array([lk.tip_mass_scale for lk in links])
    nom = check_real("nominal_scale", nominal_scale, lo=0.0)
    return ModalFamily.from_systems(
        [lk.system for lk in links],
        out_index=j,
        in_index=j,
        nominal=int(np.argmin(np.abs(scales - nom))),
        parameter=scales,
        parameter_name="tip_mass_scale",
        name=f"smart link pair {j + 1}",
    )
