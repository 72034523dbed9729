"""The only place where :mod:`flexpkm.ema` touches the layers above it.

Everything the experiments layer needs from the rest of flexpkm goes through this module,
so that a redesign of those layers changes one file here: the modal system that a virtual
test simulates (:class:`flexpkm.systems.ModalSystem`, the truth of the identification
tests), the modal assurance criterion (:func:`flexpkm.analysis.modal.mac`, one
implementation for the analysis and the test side), and the models a test is compared
with and updates: a PKM configuration's FE model (:func:`flexpkm.fem.pkm.machine_frame`,
:func:`flexpkm.fem.assemble`, :func:`flexpkm.analysis.modal.modal_analysis`), the smart
link (:func:`flexpkm.piezo.build_smartlink`) and the model files
(:func:`flexpkm.models.with_overrides`).
"""

from __future__ import annotations

from flexpkm.analysis.modal import ModalResult, mac, modal_analysis
from flexpkm.fem import assemble
from flexpkm.fem.frame import OutputPoint
from flexpkm.fem.pkm import machine_frame
from flexpkm.models import with_overrides
from flexpkm.models.pkm import PKMModel
from flexpkm.models.smartlink import SmartLinkModel
from flexpkm.piezo import build_smartlink
from flexpkm.systems import ModalSystem

__all__ = [
    "ModalResult",
    "ModalSystem",
    "OutputPoint",
    "PKMModel",
    "SmartLinkModel",
    "assemble",
    "build_smartlink",
    "mac",
    "machine_frame",
    "modal_analysis",
    "with_overrides",
]
