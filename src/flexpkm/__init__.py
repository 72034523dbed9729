"""flexpkm — structural dynamics and vibration control of PKMs with flexible links.

Importing the package prints nothing, sets no warning filters and imports no plotting
backend.  The layers (``models``, ``kinematics``, ``beams``, ``fem``, ``piezo``,
``systems``, ``analysis``, ``control``, ``dynamics``, ``ema``, ``sweep``, ``plotting``,
``report``) are imported explicitly by the user.
"""

from flexpkm.errors import (
    ConfigurationError,
    ConvergenceError,
    DependencyMissingError,
    FlexpkmError,
    ModelFileError,
    RootCountError,
)

__version__ = "0.1.0"

__all__ = [
    "ConfigurationError",
    "ConvergenceError",
    "DependencyMissingError",
    "FlexpkmError",
    "ModelFileError",
    "RootCountError",
    "__version__",
]
