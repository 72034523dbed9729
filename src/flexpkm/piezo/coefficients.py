"""PZT bimorph constants: laminate section properties, actuator and sensor coefficients.

Geometry: a beam of thickness ``t_b`` and width ``b`` with two identical patches of
thickness ``t_p`` and width ``b_p`` bonded top and bottom (bimorph, parallel operation:
the same voltage V across each patch, so one extends while the other contracts).

* Section (perfect bonding, Euler–Bernoulli): the neutral axis stays at mid-plane by
  symmetry, so ``EI = E_b b t_b^3 / 12 + 2 E_p b_p [(t_b/2 + t_p)^3 - (t_b/2)^3] / 3`` and
  ``m = rho_b b t_b + 2 rho_p b_p t_p``.
* Actuator: each patch carries the blocked stress ``E_p d31 V / t_p``; its moment about the
  mid-plane, summed over both patches, is ``M = C_a V`` with
  ``C_a = E_p d31 b_p (t_b + t_p)``  (thesis eq. 4.11, derived here; the text lost it).
  When only one patch is driven (the other one senses), the moment is half of it; its
  axial force does not bend the symmetric section.
* Sensor (open circuit): the charge of an electrode of length ``l_s`` is
  ``q = d31 E_p b_p z_p int w'' dx`` with ``z_p = (t_b + t_p)/2`` the patch mid-plane, so
  ``V_s = C_s [w'(x_2) - w'(x_1)]`` with ``C_s = E_p d31 b_p (t_b + t_p) / (2 C_p)``
  (thesis eqs. 4.12–4.13; ``C_p`` the electrode capacitance).

References
----------
Thesis sections 4.1.2–4.1.3, eqs. (4.9)–(4.13).
S. O. R. Moheimani and A. J. Fleming, *Piezoelectric Transducers for Vibration Control
and Damping*, Springer 2006, ch. 2 (laminate beam actuator/sensor equations).
"""

from __future__ import annotations

from flexpkm._validation import check_int, check_nonnegative, check_positive, check_real

__all__ = ["actuator_coefficient", "laminate_section", "sensor_coefficient"]


def laminate_section(
    *,
    beam_youngs_modulus: float,
    beam_density: float,
    beam_width: float,
    beam_thickness: float,
    pzt_youngs_modulus: float,
    pzt_density: float,
    pzt_width: float,
    pzt_thickness: float,
) -> tuple[float, float]:
    """Flexural rigidity [N m^2] and mass per length [kg/m] of the beam with a PZT pair.

    ``pzt_thickness = 0`` gives the bare beam exactly.

    References
    ----------
    Thesis section 4.1.1 (stepped beam, Fig. 4.2).
    """
    eb = check_positive("beam_youngs_modulus", beam_youngs_modulus)
    rb = check_positive("beam_density", beam_density)
    b = check_positive("beam_width", beam_width)
    tb = check_positive("beam_thickness", beam_thickness)
    ep = check_positive("pzt_youngs_modulus", pzt_youngs_modulus)
    rp = check_positive("pzt_density", pzt_density)
    bp = check_positive("pzt_width", pzt_width)
    tp = check_nonnegative("pzt_thickness", pzt_thickness)
    h = tb / 2
    ei = eb * b * tb**3 / 12 + 2 * ep * bp * ((h + tp) ** 3 - h**3) / 3
    m = rb * b * tb + 2 * rp * bp * tp
    return ei, m


def actuator_coefficient(
    *,
    youngs_modulus: float,
    d31: float,
    width: float,
    beam_thickness: float,
    thickness: float,
    patches: int = 2,
) -> float:
    """Actuator coefficient C_a [N m/V]: bending moment per volt of a bimorph pair.

    Parameters
    ----------
    youngs_modulus : float
        E_p of the PZT [Pa].
    d31 : float
        Strain constant [m/V] (negative for PZT).
    width : float
        Patch width b_p [m].
    beam_thickness, thickness : float
        t_b and t_p [m].
    patches : {1, 2}
        Patches driven by the voltage (2: both, in parallel; 1: one of them).

    Returns
    -------
    float
        ``(patches / 2) E_p d31 b_p (t_b + t_p)``.

    References
    ----------
    Thesis eq. (4.11); Moheimani & Fleming (2006), ch. 2.
    """
    ep = check_positive("youngs_modulus", youngs_modulus)
    d = check_real("d31", d31)
    bp = check_positive("width", width)
    tb = check_positive("beam_thickness", beam_thickness)
    tp = check_positive("thickness", thickness)
    n = check_int("patches", patches, lo=1, hi=2)
    return 0.5 * n * ep * d * bp * (tb + tp)


def sensor_coefficient(
    *,
    youngs_modulus: float,
    d31: float,
    width: float,
    beam_thickness: float,
    thickness: float,
    capacitance: float,
) -> float:
    """Sensor coefficient C_s [V/rad]: open-circuit volts per unit slope difference.

    Returns
    -------
    float
        ``E_p d31 b_p (t_b + t_p) / (2 C_p)``.

    References
    ----------
    Thesis eqs. (4.12)–(4.13); Moheimani & Fleming (2006), ch. 2.
    """
    cp = check_positive("capacitance", capacitance)
    ca = actuator_coefficient(
        youngs_modulus=youngs_modulus,
        d31=d31,
        width=width,
        beam_thickness=beam_thickness,
        thickness=thickness,
    )
    return ca / (2 * cp)
