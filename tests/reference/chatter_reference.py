"""Independent reference for the milling-stability tests: the 1-DOF benchmark by brute force.

Regenerates ``chatter_reference.json`` (run ``python tests/reference/chatter_reference.py``;
it takes tens of minutes on one core).  It shares no code with ``flexpkm``: plain numpy and
scipy, the physical (not modal) form of the published model, and a different
discretisation from the library's semi-discretisation, so that agreement means something.

Model (Insperger and Stépán 2004, milling example; Ding et al. 2010)::

    m x'' + c x' + k x = -a h(t) (x(t) - x(t - tau)),
    h(t) = sum_j g_j sin(phi_j) (K_t cos(phi_j) + K_n sin(phi_j)),   phi_j = Omega t + 2 pi j/N

with N = 2, K_t = 6e8 N/m^2, K_n = 2e8 N/m^2, f_n = 922 Hz, zeta = 0.011, m = 0.03993 kg,
down-milling (phi_st = arccos(2 a_e/D - 1), phi_ex = pi), 5000–25000 rpm, a_e/D = 1, 0.1
and 0.05.

Method (brute-force Floquet matrix, "method of steps"):

* one tooth period starts when a tooth enters the cut; during the cut (one tooth at a time
  for N = 2 and down-milling) the equation is integrated by the classical fourth-order
  Runge-Kutta scheme with M equal steps, ``h(t)`` evaluated at the true stage times (it is
  smooth inside the cut);
* the delayed displacement at the RK4 stage times comes from the previous period: the node
  values, and at the half steps the cubic Hermite interpolant of the previous period's node
  displacements and velocities (fourth-order accurate);
* the free vibration after the tooth leaves is the exact matrix exponential;
* the monodromy matrix acting on ``[x, v](t_0)`` and the previous period's node values
  ``(x_i, v_i), i = 0..M`` is built by integrating all unit initial conditions at once;
  its spectral radius is ``numpy.linalg.eigvals``;
* critical depth: scan of the depth from 5e-5 m by the ratio 1.01 (with M = 60) up to the
  first unstable depth, then ``scipy.optimize.brentq`` on ``rho - 1`` at M = 200 and
  M = 400 inside that bracket (widened by the scan ratio if the finer M moved the root out
  of it).  M = 400 is the reference; the M = 200 value estimates its error (fourth order:
  error(400) ~ |a_400 - a_200| / 15).
"""

from __future__ import annotations

import json
import math
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import scipy.linalg
import scipy.optimize

N_TEETH = 2
KT = 6.0e8  # N/m^2
KN = 2.0e8  # N/m^2
FN_HZ = 922.0
ZETA = 0.011
MASS = 0.03993  # kg
WN = 2.0 * math.pi * FN_HZ
STIFF = MASS * WN**2
DAMP = 2.0 * MASS * ZETA * WN
RPM = [float(v) for v in np.arange(5000.0, 25000.0 + 1.0, 500.0)]
IMMERSIONS = (1.0, 0.1, 0.05)
SCAN_START, SCAN_RATIO, SCAN_MAX = 5.0e-5, 1.01, 3.0e-2
M_SCAN, M_FINE, M_REF = 60, 200, 400
OUT = Path(__file__).with_suffix(".json")


def h_of(phi: np.ndarray, phi_st: float, phi_ex: float) -> np.ndarray:
    """Specific cutting-force variation h(phi) [N/m^2] summed over the teeth."""
    total = np.zeros_like(phi)
    for j in range(N_TEETH):
        pj = np.mod(phi + 2.0 * math.pi * j / N_TEETH, 2.0 * math.pi)
        g = (pj >= phi_st) & (pj <= phi_ex)
        total += g * np.sin(pj) * (KT * np.cos(pj) + KN * np.sin(pj))
    return total


def monodromy(rpm: float, depth: float, immersion: float, n_steps: int) -> np.ndarray:
    omega = rpm * 2.0 * math.pi / 60.0
    tau = 60.0 / (N_TEETH * rpm)
    phi_st, phi_ex = math.acos(2.0 * immersion - 1.0), math.pi
    t_cut = min(phi_ex - phi_st, 2.0 * math.pi / N_TEETH) / omega
    t_free = tau - t_cut
    step = t_cut / n_steps
    dim = 2 + 2 * (n_steps + 1)

    def unit(col: int) -> np.ndarray:
        e = np.zeros(dim)
        e[col] = 1.0
        return e

    def xd(i: int) -> np.ndarray:  # previous period's displacement at node i
        return unit(2 + 2 * i)

    def vd(i: int) -> np.ndarray:
        return unit(3 + 2 * i)

    def rhs(t: float, x: np.ndarray, v: np.ndarray, xdel: np.ndarray) -> tuple:
        hh = float(h_of(np.array([phi_st + omega * t]), phi_st, phi_ex)[0])
        acc = (-DAMP * v - STIFF * x - depth * hh * (x - xdel)) / MASS
        return v, acc

    x = unit(0)
    v = unit(1)
    rows = [x, v]
    for i in range(n_steps):
        t0 = i * step
        d0 = xd(i)
        d1 = xd(i + 1)
        dm = 0.5 * (d0 + d1) + step / 8.0 * (vd(i) - vd(i + 1))
        k1x, k1v = rhs(t0, x, v, d0)
        k2x, k2v = rhs(t0 + step / 2, x + step / 2 * k1x, v + step / 2 * k1v, dm)
        k3x, k3v = rhs(t0 + step / 2, x + step / 2 * k2x, v + step / 2 * k2v, dm)
        k4x, k4v = rhs(t0 + step, x + step * k3x, v + step * k3v, d1)
        x = x + step / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x)
        v = v + step / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v)
        rows += [x, v]
    a0 = np.array([[0.0, 1.0], [-STIFF / MASS, -DAMP / MASS]])
    e_free = scipy.linalg.expm(a0 * t_free)
    end = e_free @ np.vstack([x, v])
    return np.vstack([end, *rows])


def dominant(rpm: float, depth: float, immersion: float, n_steps: int) -> complex:
    mu = np.linalg.eigvals(monodromy(rpm, depth, immersion, n_steps))
    return complex(mu[int(np.argmax(np.abs(mu)))])


def excess(rpm: float, depth: float, immersion: float, n_steps: int) -> float:
    return abs(dominant(rpm, depth, immersion, n_steps)) - 1.0


def critical_depth(
    excess_at: Callable[[float, int], float],
    dominant_at: Callable[[float, int], complex],
    *,
    start: float,
    ratio: float,
    top: float,
    m_scan: int,
    m_fine: int,
    m_ref: int,
) -> dict:
    """Lowest depth with ``excess_at(depth, m) = 0``: a scan at ``m_scan``, then brentq.

    The scan grows the depth by ``ratio`` from ``start`` up to ``top``; the bracket of the
    first unstable depth is refined by ``scipy.optimize.brentq`` at ``m_fine`` and
    ``m_ref`` steps (widened by ``ratio`` if the finer discretisation moved the root out
    of it).  Returns ``{"depth", "depth_fine", "kind"}`` (``None``/``"none"`` if stable up
    to ``top``); the kind from the dominant multiplier just above the ``m_ref`` root.
    """
    a = start
    if excess_at(a, m_scan) >= 0:
        raise RuntimeError(f"unstable at the scan start {a} m")
    while a < top:
        nxt = a * ratio
        if excess_at(nxt, m_scan) >= 0:
            break
        a = nxt
    else:
        return {"depth": None, "depth_fine": None, "kind": "none"}
    lo, hi = a, a * ratio
    out = {}
    for m in (m_fine, m_ref):
        b_lo, b_hi = lo, hi
        for _ in range(20):
            f_lo = excess_at(b_lo, m)
            f_hi = excess_at(b_hi, m)
            if f_lo < 0 <= f_hi:
                break
            if f_lo >= 0:
                b_lo /= ratio
            if f_hi < 0:
                b_hi *= ratio
        out[m] = scipy.optimize.brentq(
            lambda d, m=m: excess_at(d, m), b_lo, b_hi, xtol=1e-13, rtol=1e-12
        )
    mu = dominant_at(out[m_ref] * (1 + 1e-7), m_ref)
    return {"depth": out[m_ref], "depth_fine": out[m_fine], "kind": kind_of(mu)}


def critical(rpm: float, immersion: float) -> dict:
    return critical_depth(
        lambda d, m: excess(rpm, d, immersion, m),
        lambda d, m: dominant(rpm, d, immersion, m),
        start=SCAN_START,
        ratio=SCAN_RATIO,
        top=SCAN_MAX,
        m_scan=M_SCAN,
        m_fine=M_FINE,
        m_ref=M_REF,
    )


def kind_of(mu: complex) -> str:
    """Complex pair: Hopf (quasi-periodic chatter); -1: flip; +1: fold."""
    if abs(mu.imag) > 1e-9 * abs(mu):
        return "hopf"
    return "flip" if mu.real < 0 else "fold"


def main() -> int:
    t0 = time.perf_counter()
    cases = []
    for immersion in IMMERSIONS:
        depth, fine, kinds = [], [], []
        for rpm in RPM:
            r = critical(rpm, immersion)
            depth.append(r["depth"])
            fine.append(r["depth_fine"])
            kinds.append(r["kind"])
            print(f"a/D={immersion} {rpm:.0f} rpm: {r}", flush=True)
        cases.append(
            {
                "radial_immersion": immersion,
                "rpm": RPM,
                "critical_depth_m": depth,
                "critical_depth_m_M200": fine,
                "kind": kinds,
            }
        )
    doc = {
        "description": (
            "Critical axial depth of the 1-DOF milling benchmark (Insperger and Stepan "
            "2004; Ding et al. 2010), down-milling, by brute-force Floquet integration "
            "(RK4 method of steps with Hermite delayed values); generated by "
            "tests/reference/chatter_reference.py"
        ),
        "parameters": {
            "teeth": N_TEETH,
            "tangential_coefficient": KT,
            "normal_coefficient": KN,
            "freq_hz": FN_HZ,
            "zeta": ZETA,
            "modal_mass": MASS,
            "direction": "down",
        },
        "method": {
            "steps_reference": M_REF,
            "steps_error_estimate": M_FINE,
            "steps_scan": M_SCAN,
            "scan_start_m": SCAN_START,
            "scan_ratio": SCAN_RATIO,
        },
        "cases": cases,
        "seconds": time.perf_counter() - t0,
    }
    OUT.write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
    print(f"wrote {OUT} in {doc['seconds']:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
