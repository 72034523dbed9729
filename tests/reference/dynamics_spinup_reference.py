"""Regenerate the geometrically exact spin-up reference (``dynamics_spinup_reference.json``).

An independent computation of the spin-up beam of Kane, Ryan & Banerjee (1987) (data of
Simo & Vu-Quoc 1986: L = 10 m, EA = 2.8e7 N, EI = 1.4e4 N m^2, rho A = 1.2 kg/m,
Omega = 6 rad/s, T = 15 s) with Exudyn's geometrically exact planar ANCF cable elements
(absolute nodal coordinates, nonlinear axial and bending strain, consistent mass), in
the inertial frame: the clamp at the origin with its slope vector prescribed to
``(cos theta(t), sin theta(t))``; generalised-alpha integration.  The transverse tip
deflection is the tip position turned into the hub frame.  The mesh and time step are
refined once (8 elements at 2 ms, 16 elements at 1 ms); the change of the refinement is
stored with the finer run (it is ~1e-4 of the peak).  Requires the ``[mbs]`` extra
(``pip install exudyn``).

Run from the repository root::

    .venv/bin/python -m tests.reference.dynamics_spinup_reference
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).parent
OUT = HERE / "dynamics_spinup_reference.json"

L, EA, EI, RHOA, OMEGA, T_RAMP, T_END, DT_OUT = 10.0, 2.8e7, 1.4e4, 1.2, 6.0, 15.0, 20.0, 0.01


def theta(t: float) -> float:
    """Hub angle of the spin-up manoeuvre [rad] (Kane et al. 1987)."""
    if t < T_RAMP:
        k = 2.0 * math.pi / T_RAMP
        return OMEGA / T_RAMP * (t * t / 2.0 + (math.cos(k * t) - 1.0) / k**2)
    return OMEGA * (t - T_RAMP / 2.0)


def exudyn_spinup(n_elements: int, step: float, *, spectral_radius: float = 0.9) -> np.ndarray:
    """Tip deflection [m] at t = 0, 0.01, ..., 20 s (geometrically exact ANCF cable)."""
    import exudyn as exu
    from exudyn.utilities import (
        CoordinateConstraint,
        MarkerNodeCoordinate,
        NodePoint2DSlope1,
        NodePointGround,
        ObjectANCFCable2D,
        ObjectGround,
        SensorNode,
    )

    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    mbs.AddObject(ObjectGround())
    ng = mbs.AddNode(NodePointGround(referenceCoordinates=[0, 0, 0]))
    mg = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=ng, coordinate=0))
    h = L / n_elements
    nodes = [
        mbs.AddNode(NodePoint2DSlope1(referenceCoordinates=[i * h, 0.0, 1.0, 0.0]))
        for i in range(n_elements + 1)
    ]
    for i in range(n_elements):
        mbs.AddObject(
            ObjectANCFCable2D(
                length=h,
                massPerLength=RHOA,
                bendingStiffness=EI,
                axialStiffness=EA,
                nodeNumbers=[nodes[i], nodes[i + 1]],
            )
        )

    # clamp: x = y = 0, slope = (cos theta, sin theta) (prescribed as displacements from
    # the reference (1, 0))
    def slope_x(mbs_: object, t: float, itemNumber: int, lOffset: float) -> float:
        return math.cos(theta(t)) - 1.0

    def slope_y(mbs_: object, t: float, itemNumber: int, lOffset: float) -> float:
        return math.sin(theta(t))

    for coord, fun in ((0, None), (1, None), (2, slope_x), (3, slope_y)):
        m = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=nodes[0], coordinate=coord))
        if fun is None:
            mbs.AddObject(CoordinateConstraint(markerNumbers=[mg, m]))
        else:
            mbs.AddObject(CoordinateConstraint(markerNumbers=[mg, m], offsetUserFunction=fun))
    sensor = mbs.AddSensor(
        SensorNode(
            nodeNumber=nodes[-1],
            storeInternal=True,
            outputVariableType=exu.OutputVariableType.Position,
        )
    )
    mbs.Assemble()
    s = exu.SimulationSettings()
    s.timeIntegration.numberOfSteps = round(T_END / step)
    s.timeIntegration.endTime = T_END
    s.timeIntegration.generalizedAlpha.spectralRadius = spectral_radius
    s.timeIntegration.newton.useModifiedNewton = True
    s.timeIntegration.verboseMode = 0
    s.solution.file.write = False
    s.solution.sensors.writePeriod = DT_OUT
    s.show.computationTime = False
    s.show.statistics = False
    exu.SolveDynamic(mbs, s)
    data = np.asarray(mbs.GetSensorStoredData(sensor))
    t, x, y = data[:, 0], data[:, 1], data[:, 2]
    th = np.array([theta(v) for v in t])
    v = -np.sin(th) * x + np.cos(th) * y
    grid = np.round(np.arange(0.0, T_END + DT_OUT / 2, DT_OUT), 10)
    return np.interp(grid, t, v)


def main() -> int:
    runs = {}
    for n_el, step in ((8, 2e-3), (16, 1e-3)):
        runs[(n_el, step)] = exudyn_spinup(n_el, step)
        peak = float(np.max(np.abs(runs[(n_el, step)])))
        print(
            f"{n_el:3d} elements, step {step:g} s: peak tip deflection {peak:.5f} m",
            file=sys.stderr,
        )
    keys = list(runs)
    fine = runs[keys[-1]]
    change = float(np.max(np.abs(fine - runs[keys[-2]])) / np.max(np.abs(fine)))
    print(f"change of the last refinement: {change:.2e} of the peak", file=sys.stderr)
    import exudyn

    OUT.write_text(
        json.dumps(
            {
                "source": (
                    "Exudyn " + exudyn.__version__ + " ANCFCable2D (geometrically exact), "
                    f"{keys[-1][0]} elements, generalised-alpha step {keys[-1][1]} s; "
                    "tests/reference/dynamics_spinup_reference.py"
                ),
                "last_refinement_change_rel": change,
                "t_s": np.round(np.arange(0.0, T_END + DT_OUT / 2, DT_OUT), 10).tolist(),
                "tip_deflection_m": fine.tolist(),
            },
            indent=0,
        ),
        encoding="utf-8",
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
