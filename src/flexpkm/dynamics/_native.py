"""The compiled kernel of the independent-coordinate evaluation (internal).

At first use the C source of :mod:`flexpkm.dynamics._kernel_c` is compiled with the
system C compiler (``$CC``, default ``cc``) into a shared library in the user cache
(``$FLEXPKM_CACHE_DIR``, else ``$XDG_CACHE_HOME/flexpkm`` or ``~/.cache/flexpkm``), named by a
hash of the source, the compiler command and the platform, and loaded with :mod:`ctypes`;
later runs load it from there.  The package ships no binary.  Without a compiler, when the
build fails, or with ``FLEXPKM_KERNEL=numpy`` in the environment, ``kernel="auto"`` runs the
numpy implementation of :mod:`flexpkm.dynamics.pkm` instead: the same equations, the same
numbers to rounding (tests compare the two), about 20 times slower per evaluation.

The kernel holds no state of its own: :class:`Kernel` owns every array (numpy buffers whose
addresses the C structures carry) and the warm start of the closure lives in them.
"""

from __future__ import annotations

import atexit
import ctypes
import hashlib
import os
import platform
import shlex
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from flexpkm._io import atomic_path
from flexpkm.dynamics._kernel_c import SOURCE
from flexpkm.errors import DependencyMissingError

if TYPE_CHECKING:
    from flexpkm.dynamics.pkm import PKMDynamics

Array = NDArray[np.float64]

#: Kernel choices of :class:`~flexpkm.dynamics.IntegrationOptions`.
KERNELS = ("auto", "compiled", "numpy")

#: Compiler flags (no -ffast-math: the kernel keeps IEEE arithmetic, NaN checks included).
CFLAGS = ("-O2", "-std=c99", "-fPIC", "-shared")

# sizes of the C kernel's fixed local arrays (MAXJ, MAXN in the source)
_MAXJ = 16
_MAXN = 256

_I64 = ctypes.c_int64
_PTR = ctypes.c_void_p
_DBL = ctypes.c_double


class _Model(ctypes.Structure):
    """Mirror of ``model_t``."""

    _fields_ = [
        *(
            (k, _I64)
            for k in ("n_ch", "n_j", "ne", "n", "n_jt", "ne_tot", "n_bodies", "ix0", "ie0")
        ),
        *(
            (k, _PTR)
            for k in (
                "kinds",
                "has_origin",
                "axes",
                "origins",
                "base",
                "tip_dir",
                "lidx",
                "emask",
                "dir_out",
                "gram",
                "first",
                "tipv",
                "bL",
                "length",
                "pts",
                "centre",
                "J",
            )
        ),
        ("mass", _DBL),
        ("gravity", _DBL),
        *((k, _PTR) for k in ("body_of", "body_mass", "body_off", "K", "D", "c_joint")),
    ]


class _Reduced(ctypes.Structure):
    """Mirror of ``reduced_t``."""

    _fields_ = [
        *((k, _I64) for k in ("nz", "nd", "nf", "npr", "max_iter")),
        *((k, _PTR) for k in ("zi", "dep", "fr", "pr")),
        ("tol", _DBL),
        ("singular", _DBL),
        *((k, _PTR) for k in ("warm", "z_prev", "Gd_prev")),
        ("has_prev", _I64),
        *((k, _PTR) for k in ("z", "zd", "zdd_p", "fext")),
        *(
            (k, _PTR)
            for k in ("q", "qd", "G", "M", "h", "Q", "phi", "phi_q", "gamma", "energy", "acc")
        ),
        ("Pd_inv", _PTR),
        ("residual", _DBL),
        ("work", _PTR),
    ]


_STATE: dict[str, Any] = {}


def cache_dir() -> Path:
    """Directory of the compiled kernel (``$FLEXPKM_CACHE_DIR`` or the user cache)."""
    env = os.environ.get("FLEXPKM_CACHE_DIR")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME")
    if not base:
        try:
            base = str(Path.home() / ".cache")
        except (RuntimeError, KeyError):  # no home directory (some containers)
            base = tempfile.gettempdir()
    return Path(base) / "flexpkm"


class _Unavailable(Exception):
    """The compiled kernel cannot be built or loaded (the message says why)."""


def _compiler() -> list[str]:
    cmd = shlex.split(os.environ.get("CC") or "cc")
    if not cmd or shutil.which(cmd[0]) is None:
        raise _Unavailable(f"no C compiler: {cmd[0] if cmd else 'cc'!r} is not on PATH")
    return cmd


def _compile(cmd: list[str], target: Path) -> None:
    with tempfile.TemporaryDirectory(prefix="flexpkm-kernel-") as tmp:
        c_file = Path(tmp) / "pkm_kernel.c"
        c_file.write_text(SOURCE, encoding="utf-8")
        out = Path(tmp) / "pkm_kernel.so"
        try:
            proc = subprocess.run(
                [*cmd, *CFLAGS, "-o", str(out), str(c_file), "-lm"],
                capture_output=True,
                text=True,
                timeout=300,
                check=False,
            )
        except (OSError, subprocess.SubprocessError) as exc:
            raise _Unavailable(f"the C compiler did not run: {exc}") from None
        if proc.returncode != 0 or not out.is_file():
            first = (proc.stderr or proc.stdout).strip().splitlines()[:1]
            raise _Unavailable(f"compiling the kernel failed: {' '.join(first) or 'no output'}")
        with atomic_path(target) as part:
            shutil.copyfile(out, part)


def _build() -> ctypes.CDLL:
    cmd = _compiler()
    key = hashlib.sha256(
        "\0".join((SOURCE, *cmd, *CFLAGS, sys.platform, platform.machine())).encode()
    ).hexdigest()[:16]
    name = f"pkm_kernel_{key}.so"
    target = cache_dir() / name
    if not target.is_file():
        try:
            _compile(cmd, target)
        except OSError:  # an unwritable cache: build into a directory of this process
            tmp = Path(tempfile.mkdtemp(prefix="flexpkm-kernel-"))
            atexit.register(shutil.rmtree, tmp, True)
            target = tmp / name
            _compile(cmd, target)
    try:
        lib = ctypes.CDLL(str(target))
    except OSError as exc:
        raise _Unavailable(f"loading {target} failed: {exc}") from None
    for fn, args in (
        ("flexpkm_sizeof_model", []),
        ("flexpkm_sizeof_reduced", []),
        ("flexpkm_work_size", [_PTR, _PTR]),
    ):
        getattr(lib, fn).argtypes = args
        getattr(lib, fn).restype = _I64
    lib.flexpkm_evaluate.argtypes = [_PTR, _PTR, _I64, _I64]
    lib.flexpkm_evaluate.restype = ctypes.c_int
    lib.flexpkm_closure.argtypes = [_PTR, _PTR]
    lib.flexpkm_closure.restype = ctypes.c_int
    if lib.flexpkm_sizeof_model() != ctypes.sizeof(_Model) or lib.flexpkm_sizeof_reduced() != (
        ctypes.sizeof(_Reduced)
    ):
        raise _Unavailable("the compiled kernel's structures do not match their ctypes mirrors")
    return lib


def library() -> ctypes.CDLL | None:
    """The compiled kernel, built at the first call (None if unavailable: see
    :func:`unavailable_reason`)."""
    if "lib" not in _STATE and "error" not in _STATE:
        if os.environ.get("FLEXPKM_KERNEL", "").strip().lower() == "numpy":
            _STATE["error"] = "FLEXPKM_KERNEL=numpy is set"
        else:
            try:
                _STATE["lib"] = _build()
            except (_Unavailable, OSError) as exc:
                _STATE["error"] = str(exc)
    lib: ctypes.CDLL | None = _STATE.get("lib")
    return lib


def unavailable_reason() -> str | None:
    """Why the compiled kernel is not used (None when it is)."""
    library()
    reason: str | None = _STATE.get("error")
    return reason


def _i64(a: Any) -> NDArray[np.int64]:
    return np.ascontiguousarray(a, dtype=np.int64)


def _f64(a: Any) -> Array:
    return np.ascontiguousarray(a, dtype=np.float64)


class Kernel:
    """The compiled evaluation of one independent-coordinate set-up (internal).

    Holds the model's constants and every input, output and work array as numpy buffers;
    the C structures carry their addresses.  Outputs are overwritten by the next call.
    """

    def __init__(
        self,
        lib: ctypes.CDLL,
        dyn: PKMDynamics,
        *,
        zi: NDArray[np.int64],
        dep: NDArray[np.int64],
        free: NDArray[np.int64],
        presc: NDArray[np.int64],
        warm: Array,
        tol: float,
        max_iter: int,
        singular: float,
    ) -> None:
        self.lib = lib
        n = dyn.n_coordinates
        n_ch, n_j = dyn._cidx.shape
        ne = dyn._eidx.shape[1]
        nc = 3 * n_ch
        keep: dict[str, Any] = {
            "kinds": _i64([k == "R" for k in dyn._kinds]),
            "has_origin": _i64(dyn._has_origin),
            "axes": _f64(dyn._axes),
            "origins": _f64(dyn._origins),
            "base": _f64(dyn._base),
            "tip_dir": _f64(dyn._tip_dir),
            "lidx": _i64(dyn._lidx),
            "emask": _f64(dyn._emask),
            "dir_out": _i64(dyn._dir_out),
            "gram": _f64(dyn._gram),
            "first": _f64(dyn._first),
            "tipv": _f64(dyn._tip_values),
            "bL": _f64(dyn._bL),
            "length": _f64(dyn._length),
            "pts": _f64(dyn.machine.platform_points),
            "centre": _f64(dyn.machine.platform_centre),
            "J": _f64(dyn.platform_inertia),
            "body_of": _i64([b.body for b in dyn.bodies] or [0]),
            "body_mass": _f64([b.mass for b in dyn.bodies] or [0.0]),
            "body_off": _f64([b.offset for b in dyn.bodies] or [np.zeros(3)]),
            "K": _f64(dyn._K if dyn._K.size else np.zeros(1)),
            "D": _f64(dyn._D if dyn._D.size else np.zeros(1)),
            "c_joint": _f64(dyn._c_joint),
        }
        n_jt = dyn.n_actuated + dyn.n_passive
        self.model = _Model(
            n_ch=n_ch,
            n_j=n_j,
            ne=ne,
            n=n,
            n_jt=n_jt,
            ne_tot=dyn.n_elastic,
            n_bodies=len(dyn.bodies),
            ix0=n_jt,
            ie0=n_jt + 6,
            mass=float(dyn.platform_mass),
            gravity=float(dyn.gravity),
            **{k: v.ctypes.data for k, v in keep.items()},
        )
        nz, nd, nf, npr = zi.size, dep.size, free.size, presc.size
        bufs: dict[str, Any] = {
            "zi": _i64(zi),
            "dep": _i64(dep),
            "fr": _i64(free if nf else [0]),
            "pr": _i64(presc if npr else [0]),
            "warm": _f64(warm).copy(),
            "z_prev": np.zeros(nz),
            "Gd_prev": np.zeros((nd, nz)),
            "z": np.zeros(nz),
            "zd": np.zeros(nz),
            "zdd_p": np.zeros(max(npr, 1)),
            "fext": np.zeros(n),
            "q": np.zeros(n + 1),
            "qd": np.zeros(n + 1),
            "G": np.zeros((n, nz)),
            "M": np.zeros((n, n)),
            "h": np.zeros(n),
            "Q": np.zeros(n),
            "phi": np.zeros(nc),
            "phi_q": np.zeros((nc, n)),
            "gamma": np.zeros(nc),
            "energy": np.zeros(3),
            "acc": np.zeros(max(nf, 1)),
            "Pd_inv": np.zeros((nd, nd)),
        }
        self.red = _Reduced(
            nz=nz,
            nd=nd,
            nf=nf,
            npr=npr,
            max_iter=max_iter,
            tol=tol,
            singular=singular,
            has_prev=0,
            residual=0.0,
            **{k: v.ctypes.data for k, v in bufs.items()},
        )
        size = int(lib.flexpkm_work_size(ctypes.addressof(self.model), ctypes.addressof(self.red)))
        bufs["work"] = np.zeros(size)
        self.red.work = bufs["work"].ctypes.data
        self._keep = keep
        self.buf = bufs
        self._m = ctypes.addressof(self.model)
        self._r = ctypes.addressof(self.red)

    @staticmethod
    def fits(dyn: PKMDynamics, nz: int, nd: int) -> bool:
        """Whether the set-up fits the kernel's fixed local arrays."""
        return dyn._cidx.shape[1] <= _MAXJ and max(nz, nd, 3 * dyn.n_chains) <= _MAXN

    @property
    def residual(self) -> float:
        """Closure residual of the last call [m]."""
        return float(self.red.residual)

    def evaluate(self, *, accel: bool, bodies: bool) -> int:
        """One evaluation from the inputs ``z, zd, zdd_p, fext`` in :attr:`buf` (status)."""
        return int(self.lib.flexpkm_evaluate(self._m, self._r, int(accel), int(bodies)))

    def closure(self) -> int:
        """Newton on the closures for ``buf["q"]`` in place (status)."""
        return int(self.lib.flexpkm_closure(self._m, self._r))


def library_for(choice: str, dyn: PKMDynamics, nz: int, nd: int) -> ctypes.CDLL | None:
    """The compiled kernel for ``choice`` (``"auto"``, ``"compiled"``, ``"numpy"``) and a
    set-up of ``nz`` independent and ``nd`` dependent coordinates (None: use numpy).

    Raises
    ------
    DependencyMissingError
        ``"compiled"`` asked for and unavailable (no C compiler, a failed build).
    """
    if choice == "numpy":
        return None
    lib = library()
    if lib is not None and Kernel.fits(dyn, nz, nd):
        return lib
    if choice == "compiled":
        why = unavailable_reason() if lib is None else "the model exceeds its fixed sizes"
        raise DependencyMissingError(
            f"kernel='compiled' is unavailable ({why}); install a C compiler (cc) or "
            "use kernel='numpy'"
        )
    return None


__all__ = ["KERNELS", "Kernel", "cache_dir", "library", "library_for", "unavailable_reason"]
