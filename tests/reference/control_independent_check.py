"""Independent rebuild of a sampled IRC loop from a design's JSON record (scipy only).

Kept separate from :mod:`flexpkm.control`: the plant's state space is written out by hand
from (omega_r, F_r, zeta_r, D), the 4-pole Bessel filter comes from ``scipy.signal.bessel``,
the ZOH from ``scipy.signal.cont2discrete``, the controller is the exported first-order
``b``/``a`` with one sample of delay.  Used by ``tests/control/test_robust.py`` and
runnable by hand::

    .venv/bin/flexpkm control --json > design.json
    .venv/bin/python -m tests.reference.control_independent_check design.json

References
----------
Thesis section 5.4.2; G. F. Franklin, J. D. Powell, M. Workman, *Digital Control of Dynamic
Systems*, 3rd ed., 1998, section 6.2.
"""

from __future__ import annotations

import json
import sys
from typing import Any

import numpy as np
import scipy.signal as sig


def loop_matrices(design: dict[str, Any], omega: Any, residues: Any, zeta: Any, d: float) -> Any:
    """``(Acl, Bcl, Ccl, Dcl, (Ad, Bd, Cy))`` of the sampled loop of one plant."""
    w, f, z = (np.asarray(v, dtype=float) for v in (omega, residues, zeta))
    n = w.size
    A = np.zeros((2 * n, 2 * n))
    B = np.zeros((2 * n, 1))
    C = np.zeros((1, 2 * n))
    for r in range(n):
        A[2 * r, 2 * r + 1] = 1.0
        A[2 * r + 1, 2 * r] = -(w[r] ** 2)
        A[2 * r + 1, 2 * r + 1] = -2 * z[r] * w[r]
        B[2 * r + 1, 0] = f[r]
        C[0, 2 * r] = 1.0
    lp = design["sampled_loop"]
    T = 1.0 / lp["fs_hz"]
    if lp["delay_samples"] != 1:
        raise ValueError("this check rebuilds the thesis's one-sample delay only")
    bf, af = sig.bessel(4, 2 * np.pi * lp["aa_filter"]["cutoff_hz"], analog=True, norm="mag")
    Af, Bf, Cf, _ = sig.tf2ss(bf, af)
    nf = Af.shape[0]
    Ac = np.block([[A, np.zeros((2 * n, nf))], [Bf @ C, Af]])
    Bc = np.vstack([B, Bf * d])
    Ad, Bd, *_ = sig.cont2discrete(
        (Ac, Bc, np.zeros((1, Ac.shape[0])), np.zeros((1, 1))), T, method="zoh"
    )
    Cm = np.hstack([np.zeros((1, 2 * n)), Cf])
    Cy = np.hstack([C, np.zeros((1, nf))])
    b0, b1 = design["discrete"]["b"]
    a1 = design["discrete"]["a"][1]
    N = Ad.shape[0]  # states: plant + filter, controller, delayed control voltage
    Acl = np.zeros((N + 2, N + 2))
    Bcl = np.zeros((N + 2, 1))
    Ccl = np.zeros((1, N + 2))
    Acl[:N, :N] = Ad
    Acl[:N, N + 1] = Bd[:, 0]
    Bcl[:N, 0] = Bd[:, 0]
    Acl[N, :N] = Cm[0]
    Acl[N, N] = -a1
    Acl[N + 1, :N] = b0 * Cm[0]
    Acl[N + 1, N] = b1 - a1 * b0
    Ccl[0, :N] = Cy[0]
    Ccl[0, N + 1] = d
    return Acl, Bcl, Ccl, d, (Ad, Bd, Cy)


def attenuation(
    design: dict[str, Any], omega: Any, residues: Any, zeta: Any, d: float, mode: int
) -> tuple[float, float]:
    """``(attenuation [dB], spectral radius)``: the ratio of the largest open- and
    closed-loop |y/d| on a 20 000-point grid of the mode's band."""
    Acl, Bcl, Ccl, Dcl, (Ad, Bd, Cy) = loop_matrices(design, omega, residues, zeta, d)
    w = np.asarray(omega, dtype=float)
    T = 1.0 / design["sampled_loop"]["fs_hz"]
    wr = w[mode - 1]
    lo = max(wr / np.sqrt(2), np.sqrt(wr * w[mode - 2]) if mode > 1 else 0.0)
    hi = min(wr * np.sqrt(2), np.sqrt(wr * w[mode]) if mode < w.size else np.inf, 0.999 * np.pi / T)
    zz = np.exp(1j * np.linspace(lo, hi, 20_000) * T)

    def frf(A: Any, B: Any, Cc: Any, Dd: float) -> Any:
        lam, V = np.linalg.eig(A)
        left, right = Cc @ V, np.linalg.solve(V, B)
        return (left[0] * right[:, 0] / (zz[:, None] - lam[None, :])).sum(axis=1) + Dd

    ol = np.abs(frf(Ad, Bd, Cy, d)).max()
    cl = np.abs(frf(Acl, Bcl, Ccl, Dcl)).max()
    return float(20 * np.log10(ol / cl)), float(np.max(np.abs(np.linalg.eigvals(Acl))))


def main(path: str) -> None:
    with open(path, encoding="utf-8") as fh:
        data = json.load(fh)
    for d in data["designs"]:
        for m_key, rec in d["attenuation_db"].items():
            pl = rec["sampled_db"]["worst_case_plant"]
            f, dd = pl["residues_rad2_per_s2"], pl["feedthrough_v_per_v"]
            a, rho = attenuation(d, pl["omega_rad_s"], f, pl["zeta"], dd, int(m_key[4:]))
            print(f"{d['scheme']} {m_key}: JSON {rec['sampled_db']['worst_case']:.4f} dB, "
                  f"independent {a:.4f} dB, spectral radius {rho:.6f}")  # fmt: skip


if __name__ == "__main__":
    main(sys.argv[1])
