"""The Zarr store of a sweep: labelled, chunked, written block by block, resumable.

Layout (Zarr format 2 with xarray's ``_ARRAY_DIMENSIONS``, consolidated metadata):

* one dimension per sweep dimension (:attr:`SweepSpec.dims`) with its coordinate values
  (SI; ``units`` attribute), plus ``direction`` (x, y, z), ``mode``, ``pose_coordinate``
  (x, y, z, a, b, c) and ``joint`` (the actuated joints);
* ``status`` (int8, fill -1 = pending; CF ``flag_values``/``flag_meanings``);
* ``pose`` [m, rad] and ``joints`` [rad, m] of each solved configuration;
* the analysis variables (``min_dynamic_stiffness`` ...), NaN where not computed;
* attributes: ``flexpkm_sweep_format``, ``flexpkm_version``, ``fingerprint`` (SHA-256 of
  the specification), ``spec`` (model resolved dict, configurations, parameters,
  analysis), ``chunk_shape``, ``status_codes``.

Every variable is chunked by the same blocks of points (its extra dimensions whole): a
block is one task of an engine and one write of the driver.  The driver writes a block's
variables first and its ``status`` last, and Zarr writes each chunk file atomically, so a
block whose status is set is complete; after a kill, the blocks still pending are all
that is recomputed.  The store itself is created in a temporary directory and renamed
into place, so a half-created store never appears.

References
----------
Zarr storage specification v2 (zarr.readthedocs.io, "Zarr storage specification version
2"); xarray's Zarr encoding (``_ARRAY_DIMENSIONS``); CF conventions 1.10 section 3.5
(flags).
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import shutil
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from flexpkm.errors import InputError
from flexpkm.kinematics import POSE_NAMES
from flexpkm.sweep.evaluate import PENDING, STATUS, Block
from flexpkm.sweep.spec import FORMAT_VERSION, PoseList, SweepSpec, pose_units

__all__ = ["SweepStore", "chunk_shape", "create_store", "open_store", "open_sweep"]

#: Marker attribute of a flexpkm sweep store.
MARKER = "flexpkm_sweep_format"


def chunk_shape(shape: tuple[int, ...], target: int) -> tuple[int, ...]:
    """Block shape of about ``target`` points: trailing dimensions whole first.

    Parameters
    ----------
    shape : tuple of int
        Sweep shape.
    target : int
        Points per block wanted (>= 1).
    """
    left = max(1, int(target))
    out = [1] * len(shape)
    for k in range(len(shape) - 1, -1, -1):
        c = min(shape[k], left)
        out[k] = c
        left = max(1, left // c)
    return tuple(out)


def _blocks(shape: tuple[int, ...], chunks: tuple[int, ...]) -> list[Block]:
    grid = [range(0, n, c) for n, c in zip(shape, chunks, strict=True)]
    out = []
    for start in np.ndindex(*(len(g) for g in grid)):
        s = tuple(g[i] for g, i in zip(grid, start, strict=True))
        e = tuple(min(a + c, n) for a, c, n in zip(s, chunks, shape, strict=True))
        out.append(Block(s, e))
    return out


def _variables(spec: SweepSpec) -> list[tuple[str, tuple[str, ...], str, str]]:
    """(name, extra dims, units, long name) of every stored variable but status."""
    out: list[tuple[str, tuple[str, ...], str, str]] = [
        ("pose", ("pose_coordinate",), "m (x, y, z), rad (a, b, c)", "tool pose"),
        ("joints", ("joint",), "rad (theta), m (q)", "actuated joint values"),
    ]
    out += [(v.name, v.dims, v.units, v.long_name) for v in spec.analysis.variables()]
    return out


def _extra_coordinates(spec: SweepSpec) -> dict[str, tuple[NDArray[Any], str]]:
    units = pose_units()
    out: dict[str, tuple[NDArray[Any], str]] = {
        "pose_coordinate": (np.array(POSE_NAMES), ", ".join(units[k] for k in POSE_NAMES)),
        "joint": (np.array(spec.actuated_names), ""),
    }
    out.update(spec.analysis.extra_coordinates())
    return out


def _jsonable(x: Any) -> Any:
    if isinstance(x, float) and not math.isfinite(x):
        return str(x)
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_jsonable(v) for v in x]
    return x


@dataclass
class SweepStore:
    """An open sweep store (the driver's handle for writing blocks).

    Attributes
    ----------
    path : Path
        The ``.zarr`` directory.
    shape, chunks : tuple of int
        Sweep shape and block shape.
    fingerprint : str
        Identity of the specification it holds.
    """

    path: Path
    shape: tuple[int, ...]
    chunks: tuple[int, ...]
    fingerprint: str
    _arrays: dict[str, Any] = field(default_factory=dict, repr=False)

    @property
    def blocks(self) -> list[Block]:
        """All blocks, in C order."""
        return _blocks(self.shape, self.chunks)

    def _array(self, name: str) -> Any:
        arr = self._arrays.get(name)
        if arr is None:
            import zarr

            arr = zarr.open_array(str(self.path / name), mode="r+", zarr_format=2)
            self._arrays[name] = arr
        return arr

    def status(self) -> NDArray[np.int8]:
        """The status of every point (:data:`~flexpkm.sweep.evaluate.STATUS` codes).

        A block whose stored status cannot be read (a chunk file damaged by a crash of the
        machine) counts as pending.
        """
        arr = self._array("status")
        try:
            out: NDArray[np.int8] = np.asarray(arr[...], dtype=np.int8)
            return out
        except Exception:  # a damaged chunk: read block by block
            res = np.full(self.shape, PENDING, dtype=np.int8)
            for b in self.blocks:
                with contextlib.suppress(Exception):
                    res[b.slices] = arr[b.slices]
            return res

    def pending_blocks(self) -> list[Block]:
        """Blocks with at least one pending point."""
        st = self.status()
        return [b for b in self.blocks if bool(np.any(st[b.slices] == PENDING))]

    def write_block(self, block: Block, arrays: dict[str, NDArray[Any]]) -> None:
        """Write one block's results; ``status`` last (it marks the block complete)."""
        for name, data in arrays.items():
            if name != "status":
                self._array(name)[block.slices] = data
        self._array("status")[block.slices] = arrays["status"]


def _write_store(spec: SweepSpec, path: Path, chunks: tuple[int, ...]) -> None:
    import zarr

    from flexpkm import __version__

    g = zarr.open_group(str(path), mode="w", zarr_format=2)
    g.attrs.update(
        {
            MARKER: FORMAT_VERSION,
            "flexpkm_version": __version__,
            "fingerprint": spec.fingerprint,
            "spec": _jsonable(spec.to_dict()),
            "chunk_shape": list(chunks),
            "status_codes": {str(k): v for k, v in STATUS.items()},
            "created_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
            "title": f"flexpkm sweep of {spec.model.name}",
            "Conventions": "CF-1.10",
        }
    )

    def array(
        name: str, data: NDArray[Any] | None, dims: tuple[str, ...], shape: Any, ch: Any, **kw: Any
    ) -> Any:
        a = g.create_array(name, shape=tuple(shape), chunks=tuple(ch), **kw)
        a.attrs["_ARRAY_DIMENSIONS"] = list(dims)
        if data is not None:
            a[...] = data
        return a

    dims = spec.dims
    for name, (values, units) in {**spec.coordinates(), **_extra_coordinates(spec)}.items():
        v = np.asarray(values)
        # no fill value: Zarr's default (0) would be read back by xarray as a _FillValue,
        # so a roll of 0 deg or mode 0 would open as NaN with plain ``xr.open_zarr``
        kw: dict[str, Any] = {"dtype": v.dtype, "fill_value": "" if v.dtype.kind == "U" else None}
        a = array(name, v, (name,), v.shape, v.shape, **kw)
        if units:
            a.attrs["units"] = units
    st = array(
        "status", None, dims, spec.shape, chunks, dtype="int8", fill_value=PENDING
    )  # written last per block
    st.attrs.update(
        {
            "long_name": "status of the point",
            "flag_values": list(STATUS),
            "flag_meanings": " ".join(STATUS.values()),
        }
    )
    extra = _extra_coordinates(spec)
    for name, edims, units, long_name in _variables(spec):
        esh = tuple(extra[d][0].size for d in edims)
        a = array(
            name,
            None,
            (*dims, *edims),
            (*spec.shape, *esh),
            (*chunks, *esh),
            dtype="float64",
            fill_value=np.nan,
        )
        a.attrs.update({"units": units, "long_name": long_name})
    if isinstance(spec.configurations, PoseList):
        a = array(
            "requested_pose",
            np.asarray(spec.configurations.poses),
            ("point", "pose_coordinate"),
            spec.configurations.poses.shape,
            spec.configurations.poses.shape,
            dtype="float64",
        )
        a.attrs.update({"units": "m (x, y, z), rad (a, b, c)", "long_name": "requested pose"})
    zarr.consolidate_metadata(str(path))


def _read_attrs(path: Path) -> dict[str, Any] | None:
    """The group attributes of a flexpkm sweep store at ``path`` (None if it is not one)."""
    f = path / ".zattrs"
    if not f.is_file():
        return None
    try:
        attrs = json.loads(f.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return attrs if isinstance(attrs, dict) and MARKER in attrs else None


@contextlib.contextmanager
def _staging(path: Path) -> Iterator[Path]:
    tmp = path.parent / f".{path.name}.creating-{os.getpid()}"
    if tmp.exists():
        shutil.rmtree(tmp)
    try:
        yield tmp
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)


def create_store(
    spec: SweepSpec,
    path: str | os.PathLike[str],
    *,
    block_points: int = 32,
    overwrite: bool = False,
) -> SweepStore:
    """Create the (empty) store of ``spec`` at ``path``.

    Parameters
    ----------
    spec : SweepSpec
    path : path-like
        The ``.zarr`` directory to create.
    block_points : int
        Points per block (chunk and task), about.
    overwrite : bool
        Replace an existing sweep store at ``path`` (never any other directory or file).

    Raises
    ------
    InputError
        ``path`` exists and ``overwrite`` is false, or it is not a sweep store.
    """
    target = Path(path)
    attrs = _read_attrs(target) if target.is_dir() else None
    if target.exists() or target.is_symlink():
        if attrs is None:
            raise InputError(
                f"--out {str(target)!r} exists and is not a flexpkm sweep; choose another path"
            )
        if not overwrite:
            raise InputError(
                f"--out {str(target)!r} already holds a sweep; give --resume to continue it "
                "or --overwrite to replace it"
            )
    chunks = chunk_shape(spec.shape, block_points)
    target.parent.mkdir(parents=True, exist_ok=True)
    with _staging(target) as tmp:
        _write_store(spec, tmp, chunks)
        if attrs is not None:  # replace the old sweep: move it aside, then delete it
            old = target.parent / f".{target.name}.replaced-{os.getpid()}"
            os.replace(target, old)
            os.replace(tmp, target)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(tmp, target)
    return SweepStore(target, spec.shape, chunks, spec.fingerprint)


def open_store(path: str | os.PathLike[str], spec: SweepSpec | None = None) -> SweepStore:
    """Open an existing store for writing (resume), checking that it holds ``spec``.

    Raises
    ------
    InputError
        ``path`` is not a flexpkm sweep, or holds a different sweep than ``spec``.
    """
    target = Path(path)
    attrs = _read_attrs(target) if target.is_dir() else None
    if attrs is None:
        raise InputError(f"{str(target)!r} is not a flexpkm sweep store (nothing to resume)")
    if attrs.get(MARKER) != FORMAT_VERSION:
        raise InputError(
            f"{str(target)!r} has sweep format {attrs.get(MARKER)!r}; this flexpkm writes "
            f"{FORMAT_VERSION}"
        )
    if spec is not None and attrs.get("fingerprint") != spec.fingerprint:
        raise InputError(
            f"{str(target)!r} holds a different sweep (another model, grid, parameters, "
            "analysis or flexpkm version); give --overwrite to replace it or choose another --out"
        )
    shape = tuple(int(v) for v in _shape_from_attrs(target))
    chunks = tuple(int(v) for v in attrs["chunk_shape"])
    if spec is not None and shape != spec.shape:  # pragma: no cover - part of the fingerprint
        raise InputError(f"{str(target)!r}: stored shape {shape} != {spec.shape}")
    return SweepStore(target, shape, chunks, str(attrs["fingerprint"]))


def _shape_from_attrs(path: Path) -> tuple[int, ...]:
    meta = json.loads((path / "status" / ".zarray").read_text(encoding="utf-8"))
    return tuple(meta["shape"])


def open_sweep(path: str | os.PathLike[str]) -> Any:
    """The results of a sweep as an :class:`xarray.Dataset` (lazy, Dask-backed).

    ``status`` keeps its integer codes (-1 pending); the float variables are NaN where not
    computed.  The attributes hold the specification (``spec``), the flexpkm version and
    the status codes.

    Raises
    ------
    InputError
        ``path`` is not a flexpkm sweep store.
    """
    import xarray as xr

    target = Path(path)
    if (_read_attrs(target) if target.is_dir() else None) is None:
        raise InputError(f"{str(target)!r} is not a flexpkm sweep store")
    ds = xr.open_zarr(str(target), consolidated=True, mask_and_scale=False)
    return ds
