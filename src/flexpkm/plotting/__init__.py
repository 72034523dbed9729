"""Plotting helpers.  matplotlib is imported lazily, with the non-GUI Agg backend."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any


def pyplot() -> Any:
    """Return ``matplotlib.pyplot`` with a non-interactive backend selected."""
    import matplotlib

    if "MPLBACKEND" not in os.environ:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def new_figure(
    nrows: int = 1, ncols: int = 1, *, size: tuple[float, float] = (7.0, 4.5), **kwargs: Any
) -> tuple[Any, Any]:
    """Create a figure and axes (``plt.subplots`` with flexpkm defaults)."""
    plt = pyplot()
    fig, axes = plt.subplots(nrows, ncols, figsize=size, constrained_layout=True, **kwargs)
    return fig, axes


def save_figure(fig: Any, path: str | os.PathLike[str], *, dpi: int = 120) -> Path:
    """Save ``fig`` atomically to ``path`` (format from the suffix) and close it."""
    from flexpkm._io import atomic_path
    from flexpkm.errors import InputError

    target = Path(path)
    if target.suffix.lower() not in {".png", ".pdf", ".svg", ".jpg", ".jpeg"}:
        raise InputError(f"--plot/path must end in .png, .pdf, .svg or .jpg, got {str(path)!r}")
    with atomic_path(target) as tmp:
        fig.savefig(tmp, dpi=dpi)
    pyplot().close(fig)
    return target
