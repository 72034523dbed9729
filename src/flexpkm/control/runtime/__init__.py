"""Real-time runtime: the sampled loop as a C program run on an absolute-deadline schedule.

``flexpkm rt`` (thesis section 5.4.2: the controller at 4 kHz on a LabVIEW RT target):

* :func:`sampled_loop` — the exact ZOH discretisation of a plant of a
  :class:`~flexpkm.systems.ModalFamily` with its Bessel anti-aliasing filter, the discrete
  controller and the delay: a :class:`LoopRealisation`; :func:`simulate` runs it in Python;
* :func:`build_program` / :func:`build_library` — C99 sources (the controller header of
  :func:`flexpkm.control.export.c_header`, the plant in fixed arrays, the loop step and the
  host program) compiled with the system compiler; the controller + plant part has no
  operating-system call and builds as a library for a user's own target;
* :func:`run_program` — one run (deterministic or timed with ``clock_nanosleep`` / busy
  wait, ``SCHED_FIFO`` and ``mlockall`` when permitted), :func:`run_rt` — the whole
  procedure with its :class:`RTReport` (latency, deadline misses, compute time, the
  difference to the Python loop and the measured vs predicted attenuation).
"""

from flexpkm.control.runtime.build import (
    C_FLAGS,
    LIBRARY_SOURCES,
    RTBuild,
    build_library,
    build_program,
    emit_sources,
    find_compiler,
    plant_header,
)
from flexpkm.control.runtime.loop import LoopRealisation, sampled_loop, simulate
from flexpkm.control.runtime.run import (
    MODES,
    RTReport,
    RTRun,
    measured_attenuation,
    periodic_chirp,
    run_program,
    run_rt,
)

__all__ = [
    "C_FLAGS",
    "LIBRARY_SOURCES",
    "MODES",
    "LoopRealisation",
    "RTBuild",
    "RTReport",
    "RTRun",
    "build_library",
    "build_program",
    "emit_sources",
    "find_compiler",
    "measured_attenuation",
    "periodic_chirp",
    "plant_header",
    "run_program",
    "run_rt",
    "sampled_loop",
    "simulate",
]
