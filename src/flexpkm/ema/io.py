"""Test files: UFF (58 time records and FRFs, 55 shapes, 15/2411 nodes, 82 lines), CSV,
NI LabVIEW ``.lvm`` and TDMS; writers for UFF 58 (time records, FRFs) and UFF 55 (shapes).

Readers return the types of :mod:`flexpkm.ema.records` in SI units.  Every problem with a
file is one :class:`~flexpkm.errors.DataFileError` naming the file and the record.

Channel names
-------------
Where a file format has no place for the node, direction and quantity (CSV headers,
LabVIEW channel names, TDMS channel names), a channel called ``<Q><node><sign><axis>`` is
understood: ``Q`` is ``F`` (force), ``D`` (displacement), ``V`` (velocity) or ``A``
(acceleration), ``sign`` is ``+`` or ``-``, ``axis`` is ``X``, ``Y``, ``Z`` (translation) or
``rX``, ``rY``, ``rZ`` (rotation) — e.g. ``F1+Z`` or ``A12-Y``.  Otherwise pass ``channels``.

CSV layout (``.csv``)
---------------------
Comment lines ``# key, v1, v2, ...`` before the header give one value per channel column
(keys ``quantity``, ``node``, ``direction``, ``unit``, ``calibration``) or one value for
the file (``dt`` [s]).  The header row names the columns; a column ``time`` [s] gives the
sampling (uniform), a column ``hit`` (integers) splits the rows into hits; every other
column is a channel.  Samples are multiplied by the calibration and by the unit's factor
to SI (``g``, ``mm``, ``mm/s``, ``kN``, ``lbf``, ``in`` … are known)::

    # quantity, force, acceleration
    # node, 1, 2
    # direction, 3, -3
    # unit, N, g
    # calibration, 1.0, 1.0
    time, F1, A2
    0.0000, 0.0, 0.0
    0.0001, 12.5, 0.01

Precision
---------
UFF 58 ASCII stores samples with 12 significant digits (``E20.12``), 58b binary stores
IEEE doubles exactly; the abscissa start and increment are stored with 6 significant
digits (``E13.5``) in both, and UFF 55 stores everything with 6 (``E13.5``).  Writers
refuse data that are not finite (pyuff would silently write NaN as 0).

References
----------
UFF dataset descriptions (datasets 15, 55, 58, 82) as documented in pyuff
(``pyuff.datasets``); National Instruments, "The LabVIEW Measurement (.lvm) file format"
(NI tutorial 4139); NI TDMS file format (npTDMS documentation).
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from flexpkm._io import atomic_path, write_text
from flexpkm._validation import readonly
from flexpkm.ema.records import (
    SI_UNITS,
    Channel,
    FRFData,
    ModalTable,
    TimeRecords,
)
from flexpkm.errors import DataFileError, InputError

__all__ = [
    "UFFContents",
    "channel_from_name",
    "read_csv",
    "read_frf",
    "read_lvm",
    "read_modal_table",
    "read_tdms",
    "read_time_records",
    "read_uff",
    "write_model_toml",
    "write_uff_frf",
    "write_uff_modes",
    "write_uff_time",
]

#: UFF 58 specific data type of each quantity (record 8, field 1).
SPEC_DATA_TYPE = {"displacement": 8, "velocity": 11, "acceleration": 12, "force": 13}
_QUANTITY_OF_SPEC = {v: k for k, v in SPEC_DATA_TYPE.items()}
_FORM_SPEC = {"receptance": 8, "mobility": 11, "accelerance": 12}
_FORM_OF_SPEC = {v: k for k, v in _FORM_SPEC.items()}
_FUNC_NAMES = {
    0: "general",
    1: "time response",
    2: "auto spectrum",
    3: "cross spectrum",
    4: "frequency response function",
    5: "transmissibility",
    6: "coherence",
    9: "power spectral density",
}
#: UFF set types read: 15/2411 nodes, 55 shapes, 58 functions, 82 lines; 151 (header) and
#: 164 (units) carry nothing the data need and are skipped.
_READ_SETS = (15, 55, 58, 82, 151, 164, 2411)
_UFF_SUFFIXES = (".uff", ".unv", ".uf", ".58", ".58b")

#: Known unit labels and their factor to SI, per quantity.
_UNIT_FACTORS: dict[str, dict[str, float]] = {
    "force": {"n": 1.0, "kn": 1e3, "lbf": 4.4482216152605, "lb": 4.4482216152605},
    "displacement": {"m": 1.0, "mm": 1e-3, "um": 1e-6, "µm": 1e-6, "in": 0.0254},
    "velocity": {"m/s": 1.0, "mm/s": 1e-3, "in/s": 0.0254},
    "acceleration": {
        "m/s^2": 1.0,
        "m/s2": 1.0,
        "mm/s^2": 1e-3,
        "mm/s2": 1e-3,
        "g": 9.80665,
        "in/s^2": 0.0254,
        "in/s2": 0.0254,
    },
}
_NAME_RE = re.compile(r"^(?P<q>[FDVA])(?P<node>\d+)(?P<sign>[+-])(?P<rot>r?)(?P<axis>[XYZ])$", re.I)
_Q_LETTER = {"F": "force", "D": "displacement", "V": "velocity", "A": "acceleration"}


def _err(path: str | Path, msg: str) -> DataFileError:
    return DataFileError(f"{path}: {msg}")


def _unit_factor(quantity: str, unit: str) -> tuple[float, str] | None:
    """Factor to SI and the SI label for a unit label; None if the label is not known."""
    key = unit.strip().lower().replace(" ", "").replace("**", "^").replace("sec", "s")
    if key in ("", "none"):
        return 1.0, SI_UNITS[quantity]
    factor = _UNIT_FACTORS[quantity].get(key)
    return None if factor is None else (factor, SI_UNITS[quantity])


def channel_from_name(name: str) -> Channel | None:
    """Channel of a name such as ``F1+Z`` or ``A12-rY`` (see the module notes), else None."""
    m = _NAME_RE.match(name.strip())
    if m is None:
        return None
    d = "XYZ".index(m["axis"].upper()) + 1 + (3 if m["rot"] else 0)
    sign = 1 if m["sign"] == "+" else -1
    return Channel(int(m["node"]), sign * d, _Q_LETTER[m["q"].upper()], name=name.strip())


def _check_file(path: str | Path) -> Path:
    p = Path(path)
    if not p.is_file():
        raise _err(p, "no such file")
    return p


def _check_same_sampling(hits: Sequence[TimeRecords], path: str | Path) -> None:
    first = hits[0]
    for h in hits[1:]:
        if h.n_t != first.n_t:
            raise _err(
                path,
                f"{h.source} has {h.n_t} samples but {first.source} has {first.n_t}: "
                "records of different lengths",
            )
        if not math.isclose(h.dt, first.dt, rel_tol=1e-9):
            raise _err(
                path,
                f"{h.source} is sampled at dt = {h.dt:g} s but {first.source} at "
                f"{first.dt:g} s: records of different sampling",
            )


# --------------------------------------------------------------------------------- UFF


@dataclass(frozen=True, eq=False)
class UFFContents:
    """Everything flexpkm reads from one UFF file.

    Attributes
    ----------
    path : str
        The file.
    time : tuple of TimeRecords
        UFF 58 time records (function type 1), one object per hit.
    frf : FRFData or None
        UFF 58 FRFs (function type 4) with coherence (type 6) where present.
    modes : ModalTable or None
        UFF 55 mode shapes (all three translations of every node).
    node_numbers : ndarray, shape (n_nodes,), int
        Nodes of UFF 15/2411.
    node_coordinates : ndarray, shape (3, n_nodes)
        Their coordinates (in the file's length unit).
    lines : tuple of tuple of int
        UFF 82 trace lines (node sequences; 0 lifts the pen).
    """

    path: str
    time: tuple[TimeRecords, ...]
    frf: FRFData | None
    modes: ModalTable | None
    node_numbers: NDArray[np.int64]
    node_coordinates: NDArray[np.float64]
    lines: tuple[tuple[int, ...], ...]


def _uff_sets(path: Path) -> list[tuple[int, dict[str, Any]]]:
    import pyuff

    try:
        uff = pyuff.UFF(str(path))
        n_sets = uff.get_n_sets()
        types = [int(t) for t in uff.get_set_types()]
    except Exception as exc:  # pyuff raises bare Exception
        raise _err(path, f"cannot parse as UFF ({exc})") from None
    if n_sets == 0:
        raise _err(path, "not a UFF file (no dataset delimited by '    -1' lines)")
    out: list[tuple[int, dict[str, Any]]] = []
    for i, t in enumerate(types):
        if t not in _READ_SETS:
            raise _err(
                path,
                f"record {i + 1} is a UFF {t} dataset, which flexpkm does not read "
                f"(it reads {', '.join(str(s) for s in _READ_SETS)})",
            )
        if t in (151, 164):
            continue
        try:
            dset = uff.read_sets(i)
        except Exception as exc:
            raise _err(path, f"record {i + 1} (UFF {t}) is malformed ({exc})") from None
        out.append((i, dset))
    return out


def _record_label(path: Path, i: int, d: dict[str, Any]) -> str:
    func = _FUNC_NAMES.get(int(d.get("func_type", -1)), f"function type {d.get('func_type')}")
    ch = f"node {d.get('rsp_node')} dir {d.get('rsp_dir')}"
    return f"{path}, record {i + 1} (UFF 58 {func}, {ch})"


def _calibration_of(d: dict[str, Any]) -> float:
    for key in ("id4", "id5", "id2"):
        m = re.search(r"calibration\s*=\s*([-+0-9.eE]+)", str(d.get(key, "")))
        if m:
            try:
                value = float(m.group(1))
            except ValueError:
                continue
            if math.isfinite(value) and value != 0.0:
                return value
    return 1.0


def _tag(d: dict[str, Any], key: str) -> float | None:
    for idk in ("id1", "id2", "id3", "id4", "id5"):
        m = re.search(rf"{key}\s*=\s*([-+0-9.eE]+)", str(d.get(idk, "")))
        if m:
            try:
                return float(m.group(1))
            except ValueError:
                return None
    return None


def _time_channel(path: Path, i: int, d: dict[str, Any]) -> tuple[Channel, float]:
    label = _record_label(path, i, d)
    spec = int(d.get("ordinate_spec_data_type", 0))
    quantity = _QUANTITY_OF_SPEC.get(spec)
    if quantity is None:
        raise DataFileError(
            f"{label}: ordinate data type {spec} is not a force (13), displacement (8), "
            "velocity (11) or acceleration (12), so the force channel cannot be recognised"
        )
    unit = str(d.get("ordinate_axis_units_lab", "NONE")).strip()
    conv = _unit_factor(quantity, unit)
    factor, si = (1.0, unit) if conv is None else conv
    try:
        chan = Channel(
            int(d["rsp_node"]),
            int(d["rsp_dir"]),
            quantity,
            unit=si,
            calibration=_calibration_of(d) * factor,
            name=str(d.get("id1", "")).strip(),
        )
    except Exception as exc:
        raise DataFileError(f"{label}: {exc}") from None
    return chan, factor


def _abscissa(path: Path, i: int, d: dict[str, Any]) -> tuple[NDArray[np.float64], float]:
    x = np.asarray(d["x"], dtype=float)
    data = np.asarray(d["data"])
    if x.size != data.size or x.size < 2:
        raise DataFileError(f"{_record_label(path, i, d)}: has {data.size} values, need >= 2")
    dx = np.diff(x)
    step = float(np.mean(dx))
    if not (step > 0 and np.allclose(dx, step, rtol=1e-6, atol=0.0)):
        raise DataFileError(f"{_record_label(path, i, d)}: abscissa is not evenly spaced")
    return x, step


def _read_time(path: Path, recs: list[tuple[int, dict[str, Any]]]) -> tuple[TimeRecords, ...]:
    if not recs:
        return ()
    vers = [int(d.get("ver_num", 0)) for _, d in recs]
    groups: list[list[tuple[int, dict[str, Any]]]] = []
    if len(set(vers)) > 1:
        order: dict[int, int] = {}
        for (i, d), v in zip(recs, vers, strict=True):
            if v not in order:
                order[v] = len(groups)
                groups.append([])
            groups[order[v]].append((i, d))
    else:  # one hit per run of distinct channels
        seen: set[tuple[int, int, int]] = set()
        for i, d in recs:
            key = (int(d["rsp_node"]), int(d["rsp_dir"]), int(d["ordinate_spec_data_type"]))
            if not groups or key in seen:
                groups.append([])
                seen = set()
            seen.add(key)
            groups[-1].append((i, d))
    first_i, first_d = recs[0]
    _, dt0 = _abscissa(path, first_i, first_d)
    n0 = np.asarray(first_d["data"]).size
    hits = []
    for k, group in enumerate(groups):
        chans, rows = [], []
        t0 = float(np.asarray(group[0][1]["x"], dtype=float)[0])
        for i, d in group:
            x, dt = _abscissa(path, i, d)
            data = np.asarray(d["data"])
            label = _record_label(path, i, d)
            if data.size != n0:
                raise DataFileError(
                    f"{label}: has {data.size} samples but record {first_i + 1} has {n0}: "
                    "records of different lengths"
                )
            if not math.isclose(dt, dt0, rel_tol=1e-6) or not math.isclose(
                float(x[0]), t0, rel_tol=1e-9, abs_tol=1e-6 * dt0
            ):
                raise DataFileError(
                    f"{label}: sampled at dt = {dt:g} s from t = {x[0]:g} s but record "
                    f"{first_i + 1} at dt = {dt0:g} s: records of different sampling"
                )
            if np.iscomplexobj(data):
                raise DataFileError(f"{label}: a time record must be real")
            if not np.all(np.isfinite(data)):
                j = int(np.argmax(~np.isfinite(data)))
                raise DataFileError(f"{label}: sample {j} is not finite (NaN or inf)")
            chan, factor = _time_channel(path, i, d)
            chans.append(chan)
            rows.append(data.astype(float) * factor)
        hits.append(TimeRecords(np.vstack(rows), dt0, chans, t0=t0, source=f"{path} hit {k + 1}"))
    return tuple(hits)


def _read_frf(
    path: Path,
    recs: list[tuple[int, dict[str, Any]]],
    coh_recs: list[tuple[int, dict[str, Any]]],
    form: str | None,
) -> FRFData | None:
    if not recs:
        return None
    outs: dict[tuple[int, int], Channel] = {}
    ins: dict[tuple[int, int], Channel] = {}
    forms = set()
    for i, d in recs:
        label = _record_label(path, i, d)
        spec = int(d.get("ordinate_spec_data_type", 0))
        f = form or _FORM_OF_SPEC.get(spec)
        if f is None:
            raise DataFileError(
                f"{label}: ordinate data type {spec} does not say whether the FRF is a "
                "receptance (8), mobility (11) or accelerance (12); pass form="
            )
        forms.add(f)
        quantity = {"receptance": "displacement", "mobility": "velocity"}.get(f, "acceleration")
        ko = (int(d["rsp_node"]), int(d["rsp_dir"]))
        ki = (int(d["ref_node"]), int(d["ref_dir"]))
        try:
            outs.setdefault(ko, Channel(*ko, quantity))
            ins.setdefault(ki, Channel(*ki, "force"))
        except Exception as exc:
            raise DataFileError(f"{label}: {exc}") from None
    if len(forms) > 1:
        raise _err(path, f"FRF records mix forms {sorted(forms)}")
    x0, _ = _abscissa(path, *recs[0])
    okeys, ikeys = list(outs), list(ins)
    H = np.full((len(okeys), len(ikeys), x0.size), np.nan + 0j)
    for i, d in recs:
        x, _ = _abscissa(path, i, d)
        label = _record_label(path, i, d)
        if x.size != x0.size or not np.allclose(x, x0, rtol=1e-9, atol=1e-12):
            raise DataFileError(
                f"{label}: frequency lines differ from record {recs[0][0] + 1}: records of "
                "different lengths or sampling"
            )
        data = np.asarray(d["data"])
        if not np.all(np.isfinite(data)):
            raise DataFileError(f"{label}: a value is not finite (NaN or inf)")
        o = okeys.index((int(d["rsp_node"]), int(d["rsp_dir"])))
        j = ikeys.index((int(d["ref_node"]), int(d["ref_dir"])))
        H[o, j] = data
    missing = np.argwhere(np.isnan(H[:, :, 0]))
    if missing.size:
        o, j = missing[0]
        raise _err(
            path,
            f"no FRF record for output node {okeys[o][0]} dir {okeys[o][1]} and reference "
            f"node {ikeys[j][0]} dir {ikeys[j][1]} (the FRF matrix must be complete)",
        )
    coh = None
    if coh_recs:
        coh = np.full(H.shape, np.nan)
        for _, d in coh_recs:
            ko = (int(d["rsp_node"]), int(d["rsp_dir"]))
            ki = (int(d["ref_node"]), int(d["ref_dir"]))
            if ko in outs and ki in ins and np.asarray(d["data"]).size == x0.size:
                coh[okeys.index(ko), ikeys.index(ki)] = np.real(np.asarray(d["data"]))
        if np.isnan(coh).any():
            coh = None
    d0 = recs[0][1]
    n_av = _tag(d0, "n_averages")
    decay = _tag(d0, "window_decay")
    return FRFData(
        H,
        2 * np.pi * x0,
        list(outs.values()),
        list(ins.values()),
        forms.pop(),
        coherence=coh,
        n_averages=None if n_av is None or n_av < 1 else int(n_av),
        window_decay=0.0 if decay is None or decay < 0 else decay,
        source=str(path),
    )


def _read_modes(path: Path, recs: list[tuple[int, dict[str, Any]]]) -> ModalTable | None:
    if not recs:
        return None
    nodes0 = None
    omegas, zetas, cols = [], [], []
    for i, d in recs:
        where = f"{path}, record {i + 1} (UFF 55)"
        at = int(d.get("analysis_type", 0))
        if at in (3, 7):
            lam = complex(d["eig"])
            w = abs(lam)
            z = -lam.real / w if w > 0 else 0.0
        elif at == 2:
            w = 2 * np.pi * float(d["freq"])
            z = float(d.get("modal_damp_vis", 0.0))
        else:
            raise DataFileError(f"{where}: analysis type {at} is not a mode shape (2, 3 or 7)")
        nodes = np.asarray(d["node_nums"], dtype=int)
        if nodes0 is None:
            nodes0 = nodes
        elif not np.array_equal(nodes, nodes0):
            raise DataFileError(f"{where}: nodes differ from the first UFF 55 record")
        col = np.stack([np.asarray(d[k], dtype=complex) for k in ("r1", "r2", "r3")], axis=1)
        omegas.append(w)
        zetas.append(z)
        cols.append(col.reshape(-1))
    assert nodes0 is not None
    order = np.argsort(omegas, kind="stable")
    dofs = [Channel(int(n), k, "displacement") for n in nodes0 for k in (1, 2, 3)]
    return ModalTable(
        np.asarray(omegas)[order],
        np.asarray(zetas)[order],
        np.stack(cols, axis=1)[:, order],
        dofs,
        source=str(path),
    )


def read_uff(path: str | Path, *, form: str | None = None) -> UFFContents:
    """Read a UFF file: 58 time records and FRFs, 55 shapes, 15/2411 nodes, 82 lines.

    Parameters
    ----------
    path : str or Path
        The file (ASCII or binary 58b).
    form : str, optional
        FRF form to assume when the FRF records do not say (ordinate data type 0).

    Returns
    -------
    UFFContents

    Raises
    ------
    DataFileError
        If the file is not UFF, holds a set type or function type flexpkm does not read,
        records of different lengths or sampling, a time record whose ordinate data type
        is neither force nor response, an incomplete FRF matrix, or non-finite values —
        naming the file and the record.
    """
    p = _check_file(path)
    sets = _uff_sets(p)
    time_recs, frf_recs, coh_recs, mode_recs = [], [], [], []
    numbers: list[int] = []
    coords: list[list[float]] = []
    lines: list[tuple[int, ...]] = []
    for i, d in sets:
        t = int(d["type"])
        if t == 58:
            ft = int(d.get("func_type", -1))
            if ft == 1:
                time_recs.append((i, d))
            elif ft == 4:
                frf_recs.append((i, d))
            elif ft == 6:
                coh_recs.append((i, d))
            else:
                raise DataFileError(
                    f"{_record_label(p, i, d)}: function type {ft} is not read (flexpkm reads "
                    "1 time response, 4 FRF and 6 coherence)"
                )
        elif t == 55:
            mode_recs.append((i, d))
        elif t in (15, 2411):
            numbers.extend(int(n) for n in d["node_nums"])
            coords.extend(
                [float(a), float(b), float(c)]
                for a, b, c in zip(d["x"], d["y"], d["z"], strict=True)
            )
        elif t == 82:
            lines.append(tuple(int(n) for n in d["nodes"]))
    coords_arr = np.asarray(coords, dtype=float).reshape(-1, 3).T
    return UFFContents(
        path=str(p),
        time=_read_time(p, time_recs),
        frf=_read_frf(p, frf_recs, coh_recs, form),
        modes=_read_modes(p, mode_recs),
        node_numbers=readonly(np.asarray(numbers, dtype=np.int64)),
        node_coordinates=readonly(np.ascontiguousarray(coords_arr)),
        lines=tuple(lines),
    )


def read_frf(path: str | Path, *, form: str | None = None) -> FRFData:
    """The FRFs (UFF 58 function type 4) of a UFF file; see :func:`read_uff`.

    Raises
    ------
    DataFileError
        If the file holds no FRF records (or is bad, see :func:`read_uff`).
    """
    contents = read_uff(path, form=form)
    if contents.frf is None:
        raise _err(path, "holds no FRF records (UFF 58 function type 4)")
    return contents.frf


# ------------------------------------------------------------------------- CSV/LVM/TDMS


def _channels_for(
    path: Path, names: Sequence[str], channels: Sequence[Channel] | None
) -> list[Channel]:
    if channels is not None:
        chans = list(channels)
        if len(chans) != len(names) or any(not isinstance(c, Channel) for c in chans):
            raise _err(path, f"channels must be {len(names)} Channel objects (one per column)")
        return chans
    out = []
    for name in names:
        c = channel_from_name(name)
        if c is None:
            raise _err(
                path,
                f"cannot tell what channel {name!r} measures: name it like 'F1+Z' or "
                "'A2-Y' (quantity letter, node, sign, axis) or pass channels=",
            )
        out.append(c)
    return out


def _scaled(path: Path, chan: Channel, unit: str, calibration: float) -> tuple[Channel, float]:
    conv = _unit_factor(chan.quantity, unit)
    if conv is None:
        known = ", ".join(sorted(_UNIT_FACTORS[chan.quantity]))
        raise _err(
            path, f"unit {unit!r} of channel {chan.name or chan.label} is not known ({known})"
        )
    factor, si = conv
    return (
        Channel(
            chan.node,
            chan.direction,
            chan.quantity,
            unit=si,
            calibration=chan.calibration * calibration * factor,
            name=chan.name,
        ),
        chan.calibration * calibration * factor,
    )


def _hit(
    path: Path,
    raw: NDArray[np.float64],
    dt: float,
    chans: Sequence[Channel],
    units: Sequence[str],
    calibrations: Sequence[float],
    where: str,
    t0: float,
    source: str,
) -> TimeRecords:
    """One record set from raw samples (n_channels, n_t): NaN check, calibration and SI units."""
    bad = ~np.isfinite(raw)
    if np.any(bad):
        c, j = np.argwhere(bad)[0]
        name = chans[c].name or chans[c].label
        raise _err(path, f"{where}, channel {name}: sample {j} is not finite (NaN or inf)")
    scaled = [_scaled(path, c, units[k], calibrations[k]) for k, c in enumerate(chans)]
    factors = np.array([f for _, f in scaled])
    return TimeRecords(raw * factors[:, None], dt, [c for c, _ in scaled], t0=t0, source=source)


def read_csv(
    path: str | Path, *, channels: Sequence[Channel] | None = None
) -> tuple[TimeRecords, ...]:
    """Read time records from a CSV file in the layout of the module notes.

    Parameters
    ----------
    path : str or Path
        The file.
    channels : sequence of Channel, optional
        Metadata of the channel columns; by default taken from the ``# quantity/node/
        direction`` rows or from the column names.

    Returns
    -------
    tuple of TimeRecords
        One per hit.

    Raises
    ------
    DataFileError
        Bad layout, non-numeric or non-finite cells, non-uniform time column.
    """
    p = _check_file(path)
    meta: dict[str, list[str]] = {}
    header: list[str] | None = None
    n_skip = 0
    with open(p, encoding="utf-8", errors="replace") as fh:
        for line in fh:
            n_skip += 1
            s = line.strip()
            if not s:
                continue
            if s.startswith("#"):
                parts = [v.strip() for v in s[1:].split(",")]
                if len(parts) >= 2 and parts[0]:
                    meta[parts[0].lower()] = parts[1:]
                continue
            header = [v.strip() for v in s.split(",")]
            break
    if header is None:
        raise _err(p, "no header row (column names) found")
    low = [h.lower() for h in header]
    t_col = low.index("time") if "time" in low else None
    h_col = low.index("hit") if "hit" in low else None
    ch_cols = [k for k in range(len(header)) if k not in (t_col, h_col)]
    if not ch_cols:
        raise _err(p, "no channel columns")
    try:
        table = np.loadtxt(p, delimiter=",", skiprows=n_skip, ndmin=2, dtype=float)
    except ValueError as exc:
        raise _err(p, f"a data cell is not a number ({exc})") from None
    if table.shape[1] != len(header):
        raise _err(p, f"rows have {table.shape[1]} values but the header names {len(header)}")
    names = [header[k] for k in ch_cols]
    n_ch = len(names)

    def row(key: str) -> list[str] | None:
        vals = meta.get(key)
        if vals is not None and len(vals) != n_ch:
            raise _err(p, f"'# {key}' gives {len(vals)} values for {n_ch} channel columns")
        return vals

    q, nd, di, un, ca = (row(k) for k in ("quantity", "node", "direction", "unit", "calibration"))
    if channels is None and q is not None:
        try:
            chans = [
                Channel(
                    int(nd[k]) if nd else k + 1,
                    int(di[k]) if di else 0,
                    q[k].lower(),
                    name=names[k],
                )
                for k in range(n_ch)
            ]
        except (ValueError, TypeError) as exc:
            raise _err(p, f"bad channel metadata ({exc})") from None
    else:
        chans = _channels_for(p, names, channels)
    try:
        cals = [float(v) for v in ca] if ca else [1.0] * n_ch
    except ValueError as exc:
        raise _err(p, f"bad calibration ({exc})") from None
    units = list(un) if un else [""] * n_ch
    if t_col is not None:
        t = table[:, t_col]
    elif "dt" in meta:
        try:
            dt_meta = float(meta["dt"][0])
        except ValueError as exc:
            raise _err(p, f"bad dt ({exc})") from None
        t = None
    else:
        raise _err(p, "neither a 'time' column nor a '# dt, <seconds>' line")
    hit_ids = table[:, h_col] if h_col is not None else np.zeros(table.shape[0])
    hits = []
    for k, hid in enumerate(dict.fromkeys(hit_ids.tolist())):
        rows = hit_ids == hid
        if t is not None:
            tt = t[rows]
            if tt.size < 2:
                raise _err(p, f"hit {k + 1} has fewer than 2 samples")
            dts = np.diff(tt)
            dt = float(np.mean(dts))
            if not (dt > 0 and np.allclose(dts, dt, rtol=1e-4, atol=0)):
                raise _err(p, f"hit {k + 1}: the time column is not uniformly spaced")
            t0 = float(tt[0])
        else:
            dt, t0 = dt_meta, 0.0
        raw = table[rows][:, ch_cols].T
        hits.append(_hit(p, raw, dt, chans, units, cals, f"hit {k + 1}", t0, f"{p} hit {k + 1}"))
    _check_same_sampling(hits, p)
    return tuple(hits)


def read_lvm(
    path: str | Path, *, channels: Sequence[Channel] | None = None
) -> tuple[TimeRecords, ...]:
    """Read time records from an NI LabVIEW measurement file (one hit per segment).

    lvm-read is called without its pickle cache (it would write next to the file and
    later unpickle it).

    Parameters
    ----------
    path : str or Path
        The ``.lvm`` file.
    channels : sequence of Channel, optional
        Metadata of the channels; by default parsed from the channel names.

    Raises
    ------
    DataFileError
        Unreadable file, unknown channels, unequal sampling, non-numeric samples.
    """
    import lvm_read

    p = _check_file(path)
    try:
        lvm = lvm_read.read(str(p), read_from_pickle=False, dump_file=False)
    except Exception as exc:  # lvm-read raises ValueError and friends
        raise _err(p, f"cannot parse as LabVIEW measurement file ({exc})") from None
    hits = []
    for s in range(int(lvm.get("Segments", 0))):
        seg = lvm[s]
        names = list(seg.get("Channel names", []))
        data = np.asarray(seg.get("data", np.zeros((0, 0))), dtype=float)
        if data.ndim != 2 or data.shape[0] < 2:
            raise _err(p, f"segment {s + 1} holds no samples")
        if names and names[0] == "X_Value":
            names, data = names[1:], data[:, 1:]
        if names and names[-1] == "Comment":
            names = names[:-1]
        data = data[:, : len(names)]
        chans = _channels_for(p, names, channels)
        dxs = [float(v) for v in seg.get("Delta_X", [])[: len(names)] if v == v]
        if not dxs or any(not math.isclose(v, dxs[0], rel_tol=1e-9) for v in dxs):
            raise _err(p, f"segment {s + 1}: channels have no common Delta_X (sampling)")
        units = list(seg.get("Y_Unit_Label", [""] * len(names)))[: len(names)]
        units += [""] * (len(names) - len(units))
        x0 = [float(v) for v in seg.get("X0", [0.0])]
        hits.append(
            _hit(
                p,
                data.T,
                dxs[0],
                chans,
                units,
                [1.0] * len(chans),
                f"segment {s + 1}",
                x0[0] if x0 and x0[0] == x0[0] else 0.0,
                f"{p} segment {s + 1}",
            )
        )
    if not hits:
        raise _err(p, "holds no data segment")
    _check_same_sampling(hits, p)
    return tuple(hits)


def read_tdms(
    path: str | Path, *, channels: Sequence[Channel] | None = None
) -> tuple[TimeRecords, ...]:
    """Read time records from a TDMS file (one hit per group).

    A channel's node, direction and quantity come from its properties ``node``,
    ``direction`` and ``quantity`` where present, else from its name; its sampling from
    ``wf_increment`` and its unit from ``unit_string``.

    Raises
    ------
    DataFileError
        Unreadable file, unknown channels, unequal lengths or sampling, NaN samples.
    """
    from nptdms import TdmsFile

    p = _check_file(path)
    try:
        tdms = TdmsFile.read(str(p))
    except Exception as exc:  # npTDMS raises ValueError and friends
        raise _err(p, f"cannot parse as TDMS ({exc})") from None
    hits = []
    for k, group in enumerate(tdms.groups()):
        tchans = group.channels()
        if not tchans:
            continue
        names = [c.name for c in tchans]
        if channels is None:
            chans = []
            for c in tchans:
                props = c.properties
                if {"node", "direction", "quantity"} <= set(props):
                    try:
                        chans.append(
                            Channel(
                                int(props["node"]),
                                int(props["direction"]),
                                str(props["quantity"]).lower(),
                                name=c.name,
                            )
                        )
                    except Exception as exc:
                        raise _err(p, f"group {group.name!r} channel {c.name!r}: {exc}") from None
                else:
                    chans.extend(_channels_for(p, [c.name], None))
        else:
            chans = _channels_for(p, names, channels)
        lengths = {len(c) for c in tchans}
        if len(lengths) != 1:
            raise _err(p, f"group {group.name!r}: channels of different lengths {sorted(lengths)}")
        dts = [float(c.properties.get("wf_increment", float("nan"))) for c in tchans]
        if not all(math.isfinite(v) and v > 0 for v in dts) or any(
            not math.isclose(v, dts[0], rel_tol=1e-9) for v in dts
        ):
            raise _err(p, f"group {group.name!r}: channels have no common wf_increment (sampling)")
        data = np.vstack([np.asarray(tc[:], dtype=float) for tc in tchans])
        hits.append(
            _hit(
                p,
                data,
                dts[0],
                chans,
                [str(tc.properties.get("unit_string", "")) for tc in tchans],
                [1.0] * len(chans),
                f"group {group.name!r}",
                float(tchans[0].properties.get("wf_start_offset", 0.0)),
                f"{p} group {group.name!r} (hit {k + 1})",
            )
        )
    if not hits:
        raise _err(p, "holds no channel data")
    _check_same_sampling(hits, p)
    return tuple(hits)


def read_time_records(
    path: str | Path, *, channels: Sequence[Channel] | None = None
) -> tuple[TimeRecords, ...]:
    """Time records of a test file, by its suffix: UFF, ``.csv``, ``.lvm`` or ``.tdms``.

    Parameters
    ----------
    path : str or Path
        The file.
    channels : sequence of Channel, optional
        Channel metadata for CSV/LVM/TDMS files whose channel names do not say it (UFF
        files always say it).

    Returns
    -------
    tuple of TimeRecords
        One per hit, all with the same channels, length and sampling.

    Raises
    ------
    DataFileError
        Unknown suffix, a file without time records, or any problem of the reader.
    """
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix in _UFF_SUFFIXES:
        hits = read_uff(p).time
        if not hits:
            raise _err(p, "holds no time records (UFF 58 function type 1)")
    elif suffix in (".csv", ".txt"):
        hits = read_csv(p, channels=channels)
    elif suffix == ".lvm":
        hits = read_lvm(p, channels=channels)
    elif suffix == ".tdms":
        hits = read_tdms(p, channels=channels)
    else:
        raise _err(
            p,
            f"unknown test-file suffix {suffix!r} "
            f"(UFF {', '.join(_UFF_SUFFIXES)}, .csv, .lvm, .tdms)",
        )
    _check_same_sampling(hits, p)
    return hits


# ----------------------------------------------------------------------------- writers


def _base58(func_type: int, rsp: Channel, ref: Channel | None) -> dict[str, Any]:
    return {
        "type": 58,
        "func_type": func_type,
        "rsp_node": rsp.node,
        "rsp_dir": rsp.direction,
        "ref_node": 0 if ref is None else ref.node,
        "ref_dir": 0 if ref is None else ref.direction,
        "rsp_ent_name": "NONE",
        "ref_ent_name": "NONE",
        "orddenom_spec_data_type": 0,
    }


def _x_spacing(x: NDArray[np.float64]) -> int:
    dx = np.diff(x)
    return int(bool(np.allclose(dx, dx[0], rtol=1e-12, atol=0.0)))


def _write_sets(path: str | Path, dsets: list[dict[str, Any]]) -> Path:
    import pyuff

    with atomic_path(path) as tmp:
        # 'add' into the fresh empty temporary file: pyuff's 'overwrite' truncates the
        # first binary (58b) record's header when it reopens the file for the samples
        pyuff.UFF(str(tmp)).write_sets(dsets, mode="add")
    return Path(path)


def write_uff_time(path: str | Path, hits: Sequence[TimeRecords], *, binary: bool = False) -> Path:
    """Write time records as UFF 58 (function type 1), atomically.

    Record 6 carries the channel's node and direction, the function identification
    number the channel (1-based) and the version number the hit (1-based); record 9 the
    quantity (force 13, displacement 8, velocity 11, acceleration 12) and the unit label;
    ID line 4 the calibration (``calibration=<factor>``).

    Parameters
    ----------
    path : str or Path
        Target file.
    hits : sequence of TimeRecords
        The measurements (all with the same channels).
    binary : bool
        Write 58b binary records (exact doubles) instead of ASCII (12 digits).

    Returns
    -------
    Path
    """
    if not hits:
        raise DataFileError(f"{path}: nothing to write (no time records)")
    dsets = []
    for k, h in enumerate(hits):
        for c, (chan, row) in enumerate(zip(h.channels, h.data, strict=True)):
            d = _base58(1, chan, None)
            d.update(
                {
                    "id1": (chan.name or chan.label)[:80] or "NONE",
                    "id2": f"flexpkm time record hit={k + 1}",
                    "id4": f"calibration={chan.calibration:.12g}",
                    "func_id": c + 1,
                    "ver_num": k + 1,
                    "load_case_id": 0,
                    "binary": int(bool(binary)),
                    "abscissa_spacing": 1,
                    "abscissa_spec_data_type": 17,
                    "abscissa_axis_lab": "Time",
                    "abscissa_axis_units_lab": "s",
                    "ordinate_spec_data_type": SPEC_DATA_TYPE[chan.quantity],
                    "ordinate_axis_lab": chan.quantity,
                    "ordinate_axis_units_lab": chan.unit[:20],
                    "orddenom_spec_data_type": 0,
                    "x": h.time.copy(),
                    "data": np.array(row, dtype=float),
                }
            )
            dsets.append(d)
    return _write_sets(path, dsets)


def write_uff_frf(path: str | Path, frf: FRFData, *, binary: bool = False) -> Path:
    """Write FRFs as UFF 58 (function type 4, complex double) and coherence (type 6).

    The FRF form goes into the ordinate numerator data type (8/11/12, denominator 13);
    ID line 2 carries ``n_averages=<n>`` and ``window_decay=<sigma>`` [1/s], so that a fit
    of the file read back removes an exponential window's damping.

    Returns
    -------
    Path
    """
    f_hz = np.asarray(frf.freq_hz, dtype=float)
    spacing = _x_spacing(f_hz)
    tags = f"n_averages={frf.n_averages or 0} window_decay={frf.window_decay:.12g}"
    dsets = []
    for o, out in enumerate(frf.outputs):
        for j, inp in enumerate(frf.inputs):
            d = _base58(4, out, inp)
            d.update(
                {
                    "id1": f"FRF {out.label}/{inp.label}",
                    "id2": tags,
                    "func_id": o * frf.n_in + j + 1,
                    "ver_num": 0,
                    "load_case_id": 0,
                    "binary": int(bool(binary)),
                    "abscissa_spacing": spacing,
                    "abscissa_spec_data_type": 18,
                    "abscissa_axis_lab": "Frequency",
                    "abscissa_axis_units_lab": "Hz",
                    "ordinate_spec_data_type": _FORM_SPEC[frf.form],
                    "ordinate_axis_lab": frf.form,
                    "orddenom_spec_data_type": 13,
                    "orddenom_axis_units_lab": "N",
                    "x": f_hz.copy(),
                    "data": np.array(frf.H[o, j], dtype=complex),
                }
            )
            dsets.append(d)
    if frf.coherence is not None:
        for o, out in enumerate(frf.outputs):
            for j, inp in enumerate(frf.inputs):
                d = _base58(6, out, inp)
                d.update(
                    {
                        "id1": f"coherence {out.label}/{inp.label}",
                        "id2": tags,
                        "func_id": frf.n_out * frf.n_in + o * frf.n_in + j + 1,
                        "binary": int(bool(binary)),
                        "abscissa_spacing": spacing,
                        "abscissa_spec_data_type": 18,
                        "abscissa_axis_units_lab": "Hz",
                        "x": f_hz.copy(),
                        "data": np.array(frf.coherence[o, j], dtype=float),
                    }
                )
                dsets.append(d)
    return _write_sets(path, dsets)


def write_uff_modes(path: str | Path, modes: ModalTable) -> Path:
    """Write mode shapes as UFF 55 complex-eigenvalue records (analysis type 3), atomically.

    Each mode's translational components at its nodes (X, Y, Z; a direction's sign is
    applied) with the pole ``lambda_r`` and modal A = ``2 i omega_d`` and B = ``-lambda_r A``
    (the first-order normalisation of a shape scaled as ``phi phi^T = 2 i omega_d R``).

    Raises
    ------
    DataFileError
        If a dof is a rotation or a scalar (UFF 55 complex data hold three translations).
    """
    nodes: dict[int, int] = {}
    for c in modes.dofs:
        if not 1 <= abs(c.direction) <= 3:
            raise DataFileError(
                f"{path}: dof {c.label} is not a translation; UFF 55 complex shapes hold X, Y, Z"
            )
        nodes.setdefault(c.node, len(nodes))
    dsets = []
    lam = modes.poles
    for r in range(modes.n_modes):
        vals = np.zeros((len(nodes), 3), dtype=complex)
        for c, v in zip(modes.dofs, modes.shapes[:, r], strict=True):
            vals[nodes[c.node], abs(c.direction) - 1] = np.sign(c.direction) * v
        a = 2j * lam[r].imag
        dsets.append(
            {
                "type": 55,
                "id1": "flexpkm identified mode",
                "id2": f"mode {r + 1} freq_hz={modes.freq_hz[r]:.9g} zeta={modes.zeta[r]:.9g}",
                "id3": "NONE",
                "id4": "NONE",
                "id5": "NONE",
                "model_type": 1,
                "analysis_type": 3,
                "data_ch": 2,
                "spec_data_type": 8,
                "load_case": 1,
                "mode_n": r + 1,
                "eig": complex(lam[r]),
                "modal_a": complex(a),
                "modal_b": complex(-lam[r] * a),
                "node_nums": np.array(list(nodes), dtype=int),
                "r1": vals[:, 0].copy(),
                "r2": vals[:, 1].copy(),
                "r3": vals[:, 2].copy(),
            }
        )
    if not dsets:
        raise DataFileError(f"{path}: nothing to write (no modes)")
    return _write_sets(path, dsets)


# ---------------------------------------------------------------------- modal tables, models


def read_modal_table(path: str | Path) -> ModalTable:
    """A modal table from UFF 55 shapes or from the JSON of ``flexpkm ema fit --json``.

    Parameters
    ----------
    path : str or Path
        ``.json`` (:meth:`ModalTable.to_dict`, as ``ema fit --json`` prints it) or a UFF
        file with dataset 55 records.

    Raises
    ------
    DataFileError
        Unreadable file, no modes, malformed entries — naming the file.
    """
    import json

    p = _check_file(path)
    suffix = p.suffix.lower()
    if suffix == ".json":
        try:
            data = json.loads(p.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise _err(p, f"cannot read as JSON ({exc})") from None
        try:
            return ModalTable.from_dict(data, source=str(p))
        except DataFileError:
            raise
        except InputError as exc:
            msg = str(exc)
            raise DataFileError(msg if msg.startswith(str(p)) else f"{p}: {msg}") from None
    if suffix in _UFF_SUFFIXES:
        modes = read_uff(p).modes
        if modes is None:
            raise _err(p, "holds no mode shapes (UFF 55)")
        return modes
    raise _err(p, f"a modal table must be .json (flexpkm ema fit --json) or UFF 55, got {suffix!r}")


def _plain_toml(x: Any) -> Any:
    if isinstance(x, dict):
        return {k: _plain_toml(v) for k, v in x.items() if v is not None}
    if isinstance(x, (list, tuple)):
        return [_plain_toml(v) for v in x]
    return x


def write_model_toml(path: str | Path, model: Any, *, header: Sequence[str] = ()) -> Path:
    """Write a model (any kind) as a TOML model file, atomically.

    The file holds every value of the resolved model (defaults included, ``None`` values
    left out since they are the defaults), so that :func:`flexpkm.models.load_model`
    reads back an equal model; ``header`` lines become comments at the top.

    Returns
    -------
    Path
    """
    import tomli_w
    from pydantic import BaseModel

    if not isinstance(model, BaseModel):
        raise InputError(f"model must be a loaded model, got {type(model).__name__}")
    comments = "".join(f"# {line}\n" for line in header)
    body = tomli_w.dumps(_plain_toml(model.model_dump(mode="python")))
    return write_text(path, comments + ("\n" if comments else "") + body)
