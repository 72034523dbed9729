"""flexpkm.sweep: configuration sweeps at scale — local pool or Dask, Zarr results.

A sweep is a model × a set of configurations (:class:`JointGrid`, :class:`PoseGrid`,
:class:`PoseList`) × optional parameter axes (:class:`Axis` of dotted model-file keys),
with a per-configuration analysis (:class:`TCPResponse`: modes and tool-tip FRF peaks, as
``flexpkm frf``).  :func:`run_sweep` writes the results block by block into a Zarr store
(labelled dimensions, units, the resolved model and the flexpkm version recorded) with an
engine (:class:`Serial`, :class:`ProcessPool` — the default — or :class:`Dask`); a killed
run resumes with ``resume=True`` and recomputes nothing that finished.  Infeasible points
get a status code (:data:`STATUS`) and never abort the sweep.  :func:`open_sweep` reads the
results as an :class:`xarray.Dataset`; :func:`workspace_map` cuts 2-D maps of them;
:func:`training_set_from_sweep` makes them the stiffness emulator's training data.

Example
-------
>>> import numpy as np
>>> from flexpkm.models import load_model
>>> from flexpkm.sweep import Axis, JointGrid, Serial, SweepSpec, TCPResponse, run_sweep
>>> spec = SweepSpec(load_model("prototype3"),
...                  JointGrid((Axis("q1", np.linspace(-0.02, 0.02, 3), "m"),)),
...                  analysis=TCPResponse(n_modes=10, n_freq=200))
>>> # run_sweep(spec, "q1.zarr", engine=Serial())

References
----------
Thesis ch. 3.1–3.3 (configuration-dependent dynamic stiffness), section 6.2.
"""

from flexpkm.sweep.analyses import (
    DIRECTIONS,
    ChatterStability,
    PointAnalysis,
    TCPResponse,
    Variable,
)
from flexpkm.sweep.engines import Dask, Engine, ProcessPool, Serial
from flexpkm.sweep.evaluate import (
    PENDING,
    STATUS,
    Block,
    PointResult,
    compute_block,
    evaluate_point,
    infeasibility_reason,
)
from flexpkm.sweep.maps import (
    MAP_VARIABLES,
    SCALAR_MAP_VARIABLES,
    point_dims,
    sweep_statistics,
    workspace_map,
)
from flexpkm.sweep.run import SweepSummary, run_sweep, summarize_status
from flexpkm.sweep.spec import (
    MAX_POINTS,
    Axis,
    JointGrid,
    Point,
    PoseGrid,
    PoseList,
    SweepSpec,
)
from flexpkm.sweep.store import SweepStore, chunk_shape, create_store, open_store, open_sweep
from flexpkm.sweep.training import training_set_from_sweep

__all__ = [
    "DIRECTIONS",
    "MAP_VARIABLES",
    "MAX_POINTS",
    "PENDING",
    "SCALAR_MAP_VARIABLES",
    "STATUS",
    "Axis",
    "Block",
    "ChatterStability",
    "Dask",
    "Engine",
    "JointGrid",
    "Point",
    "PointAnalysis",
    "PointResult",
    "PoseGrid",
    "PoseList",
    "ProcessPool",
    "Serial",
    "SweepSpec",
    "SweepStore",
    "SweepSummary",
    "TCPResponse",
    "Variable",
    "chunk_shape",
    "compute_block",
    "create_store",
    "evaluate_point",
    "infeasibility_reason",
    "open_store",
    "open_sweep",
    "point_dims",
    "run_sweep",
    "summarize_status",
    "sweep_statistics",
    "training_set_from_sweep",
    "workspace_map",
]
