"""Independent reference for the machine-model milling tests: a coupled x-y tool tip.

Regenerates ``chatter_machine_reference.json`` (``python
tests/reference/chatter_machine_reference.py``; a few minutes on one core).  The stability
method shares no code with ``flexpkm``: plain numpy and scipy, the Altintas form of the
cutting forces and a different discretisation from the library's semi-discretisation (the
same brute-force Floquet construction as ``chatter_reference.py``, generalised to several
modes and two directions).

The structure is input data: prototype III in configuration CC (thesis Table 3.2), its
three lowest FE modes (56, 105, 167 Hz) at the tool tip in the plane normal to the tilted
tool axis, as ``flexpkm`` computes them at generation time (``machine_data``; the only use
of ``flexpkm`` here).  The modes are coupled in x and y, the cut (``milling_pkm``: 2 teeth,
K_t = 6e8, K_n = 2e8 N/m^2, a/D = 0.5, down-milling) is intermittent, and the lowest
critical depths are period-doubling (flip) lobes — what a multi-mode machine test of the
time-domain method needs.

Model (Altintas 2012, section 3.3)::

    eta'' + 2 zeta w eta' + w^2 eta = B^T F,   r = (x, y) = C eta,
    h_j = dx sin(phi_j) + dy cos(phi_j),   (dx, dy) = r(t) - r(t - tau),
    F_t = K_t a h_j,   F_r = K_n a h_j,
    F_x = sum_j g_j (-F_t cos(phi_j) - F_r sin(phi_j)),
    F_y = sum_j g_j ( F_t sin(phi_j) - F_r cos(phi_j)).

Method: one tooth period starts when a tooth enters the cut (one tooth at a time: the cut
spans 90 of the 180 degrees between teeth); the cut is integrated by classical RK4 with M
steps, the delayed displacements at the stage times from the previous period's nodes
(cubic Hermite in the node displacements and velocities at the half steps); the free
vibration after the tooth leaves is the exact exponential; the monodromy matrix acts on
``[eta, eta'](t_0)`` and the previous period's node values ``(r_i, r'_i), i = 0..M``.
Critical depth: a scan from 1e-4 m by the ratio 1.02 (M = 60) to the first unstable depth,
then ``scipy.optimize.brentq`` on ``rho - 1`` at M = 150 and M = 300 (the root finding of
``chatter_reference.py``, :func:`critical_depth`).  M = 300 is the
reference; M = 150 estimates its error (fourth order: ~|a_300 - a_150| / 15).
"""

from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path

import numpy as np
import scipy.linalg

sys.path.insert(0, str(Path(__file__).parent))
from chatter_reference import critical_depth  # the same root finding

N_TEETH = 2
KT, KN = 6.0e8, 2.0e8  # N/m^2
IMMERSION = 0.5
RPM = [3000.0, 6084.0, 9000.0, 15000.0]
SCAN_START, SCAN_RATIO, SCAN_MAX = 1.0e-4, 1.02, 5.0e-2
M_SCAN, M_FINE, M_REF = 60, 150, 300
N_MODES = 3
OUT = Path(__file__).with_suffix(".json")


def machine_data() -> dict:
    """The tool-tip modal model of prototype III CC (input data, from flexpkm's FE)."""
    from flexpkm.analysis.chatter import cutting_axes, tool_tip_system_from_fe
    from flexpkm.analysis.modal import modal_analysis
    from flexpkm.fem import assemble
    from flexpkm.fem.pkm import machine_frame
    from flexpkm.models import load_model

    mf = machine_frame(load_model("prototype3", kind="pkm"), "CC")
    modal = modal_analysis(assemble(mf.frame), N_MODES)
    s = tool_tip_system_from_fe(
        modal, n_modes=N_MODES, axes=cutting_axes(mf.configuration.state.pose)
    )
    return {
        "omega_rad_s": s.omega.tolist(),
        "zeta": s.zeta.tolist(),
        "B_modal": s.B_modal.tolist(),
        "C_modal": s.C_modal.tolist(),
    }


def directional(phi: float) -> np.ndarray:
    """Matrix D with F = -a D (r - r_delayed) at tool angle ``phi`` (Altintas's forces)."""
    phi_st, phi_ex = math.acos(2.0 * IMMERSION - 1.0), math.pi
    out = np.zeros((2, 2))
    for j in range(N_TEETH):
        p = (phi + 2.0 * math.pi * j / N_TEETH) % (2.0 * math.pi)
        if not phi_st <= p <= phi_ex:
            continue
        s, c = math.sin(p), math.cos(p)
        chip = np.array([s, c])  # h = chip . (r - r_delayed)
        # F = a h (-K_t c - K_n s, K_t s - K_n c)  =  -a [(K_t c + K_n s), (-K_t s + K_n c)] h
        out += np.outer([KT * c + KN * s, -KT * s + KN * c], chip)
    return out


def monodromy(data: dict, rpm: float, depth: float, n_steps: int) -> np.ndarray:
    w = np.array(data["omega_rad_s"])
    z = np.array(data["zeta"])
    B = np.array(data["B_modal"])  # (n, 2)
    C = np.array(data["C_modal"])  # (2, n)
    n = w.size
    omega = rpm * 2.0 * math.pi / 60.0
    tau = 60.0 / (N_TEETH * rpm)
    phi_st, phi_ex = math.acos(2.0 * IMMERSION - 1.0), math.pi
    t_cut = min(phi_ex - phi_st, 2.0 * math.pi / N_TEETH) / omega
    t_free = tau - t_cut
    h = t_cut / n_steps
    dim = 2 * n + 4 * (n_steps + 1)

    def hist(i: int, which: int) -> np.ndarray:
        """Rows (2, dim) selecting the previous period's r (which=0) or r' (1) at node i."""
        sel = np.zeros((2, dim))
        base = 2 * n + 4 * i + 2 * which
        sel[0, base] = sel[1, base + 1] = 1.0
        return sel

    def rhs(t: float, q: np.ndarray, v: np.ndarray, rd: np.ndarray) -> tuple:
        force = -depth * directional(phi_st + omega * t) @ (C @ q - rd)  # (2, dim)
        acc = -(2.0 * z * w)[:, None] * v - (w**2)[:, None] * q + B @ force
        return v, acc

    q = np.zeros((n, dim))
    v = np.zeros((n, dim))
    q[:, :n] = np.eye(n)
    v[:, n : 2 * n] = np.eye(n)
    rows = [C @ q, C @ v]
    for i in range(n_steps):
        t0 = i * h
        d0, d1 = hist(i, 0), hist(i + 1, 0)
        dm = 0.5 * (d0 + d1) + h / 8.0 * (hist(i, 1) - hist(i + 1, 1))
        k1q, k1v = rhs(t0, q, v, d0)
        k2q, k2v = rhs(t0 + h / 2, q + h / 2 * k1q, v + h / 2 * k1v, dm)
        k3q, k3v = rhs(t0 + h / 2, q + h / 2 * k2q, v + h / 2 * k2v, dm)
        k4q, k4v = rhs(t0 + h, q + h * k3q, v + h * k3v, d1)
        q = q + h / 6.0 * (k1q + 2 * k2q + 2 * k3q + k4q)
        v = v + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v)
        rows += [C @ q, C @ v]
    a0 = np.block([[np.zeros((n, n)), np.eye(n)], [-np.diag(w**2), -np.diag(2.0 * z * w)]])
    end = scipy.linalg.expm(a0 * t_free) @ np.vstack([q, v])
    return np.vstack([end, *rows])


def dominant(data: dict, rpm: float, depth: float, m: int) -> complex:
    mu = np.linalg.eigvals(monodromy(data, rpm, depth, m))
    return complex(mu[int(np.argmax(np.abs(mu)))])


def excess(data: dict, rpm: float, depth: float, m: int) -> float:
    return abs(dominant(data, rpm, depth, m)) - 1.0


def critical(data: dict, rpm: float) -> dict:
    return critical_depth(
        lambda d, m: excess(data, rpm, d, m),
        lambda d, m: dominant(data, rpm, d, m),
        start=SCAN_START,
        ratio=SCAN_RATIO,
        top=SCAN_MAX,
        m_scan=M_SCAN,
        m_fine=M_FINE,
        m_ref=M_REF,
    )


def main() -> int:
    t0 = time.perf_counter()
    data = machine_data()
    depth, fine, kinds = [], [], []
    for rpm in RPM:
        r = critical(data, rpm)
        depth.append(r["depth"])
        fine.append(r["depth_fine"])
        kinds.append(r["kind"])
        print(f"{rpm:.0f} rpm: {r}", flush=True)
    doc = {
        "description": (
            "Critical axial depth of a coupled x-y tool tip (prototype III CC, 3 FE modes, "
            "cutting frame of its tilted tool axis), 2 teeth, a/D = 0.5, down-milling, by "
            "brute-force Floquet integration (RK4 method of steps with Hermite delayed "
            "values); generated by tests/reference/chatter_machine_reference.py"
        ),
        "system": data,
        "process": {
            "teeth": N_TEETH,
            "tangential_coefficient": KT,
            "normal_coefficient": KN,
            "radial_immersion": IMMERSION,
            "direction": "down",
        },
        "method": {"steps_reference": M_REF, "steps_error_estimate": M_FINE},
        "rpm": RPM,
        "critical_depth_m": depth,
        "critical_depth_m_M150": fine,
        "kind": kinds,
        "seconds": time.perf_counter() - t0,
    }
    OUT.write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
    print(f"wrote {OUT} in {doc['seconds']:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
