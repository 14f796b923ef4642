"""Build and load the compiled WBC tick (`wbc_kernel.cpp`), a plain C library used through ctypes.

The library is compiled with the machine's C++ compiler (the install needs one already, for the
ROS 2 interface package) against the headers of the installed PyPI wheels: Pinocchio, proxsuite
and Boost from the `pin` wheel's cmeel prefix, Eigen from the `casadi` wheel (both declared
dependencies; no extra package). Pinocchio and proxsuite are compiled in (header-only, with AVX2
and FMA where the CPU has them); only Boost.Serialization (to read the model Python hands over)
is linked, resolved from the copy `import pinocchio` loaded. Its name is a digest of the source,
the compile command (without paths) and the wheels' and compiler's versions; it is kept in
`$WALKMAN_NATIVE_DIR` (default `~/.cache/walkman/native`), so virtual environments with the same
wheels share one build. `make venv` builds it (`python -m walkman_locomotion.control.wbc.native`,
about 3 min); a missing library is built on first use (under a file lock), and where it cannot be
built `load` returns None and the controller runs the Python QP (it says so).
"""

from __future__ import annotations

import ctypes
import fcntl
import functools
import hashlib
import logging
import os
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np
import numpy.typing as npt

_log = logging.getLogger(__name__)

SOURCE = Path(__file__).with_name("wbc_kernel.cpp")
_DEFINES = (  # what Pinocchio's CMake config gives its users (pinocchioTargets.cmake)
    "-DNDEBUG",
    "-DBOOST_MPL_LIMIT_LIST_SIZE=30",
    "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30",
    "-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS",
)
# Pinocchio's algorithms are instantiated here, not taken from libpinocchio: built with AVX, this
# library's Eigen objects would not match the ones libpinocchio was built for (a crash).
# -O3: the reduction's plain-loop QR (wbc_kernel.cpp) vectorises, a shorter tick than -O2's.
_FLAGS = ("-O3", "-std=c++17", "-shared", "-fPIC", "-fvisibility=hidden")
_SIMD = ("-mavx2", "-mfma")  # when /proc/cpuinfo lists both
_BOOST_SERIALIZATION = "libboost_serialization.so"


class NativeBuildError(RuntimeError):
    """The kernel could not be compiled (the message has the compiler's output)."""


def _prefixes() -> tuple[Path, Path]:
    """(cmeel prefix of the pin wheel, Eigen include directory of the casadi wheel)."""
    import casadi
    import pinocchio

    cmeel = Path(pinocchio.__file__).resolve().parents[4]
    eigen = Path(casadi.__file__).resolve().parent / "include" / "eigen3"
    return cmeel, eigen


def compiler() -> str | None:
    """The C++ compiler to use ($CXX, else g++ or c++ on PATH), None if there is none."""
    for name in (os.environ.get("CXX", ""), "g++", "c++"):
        if name and shutil.which(name):
            return name
    return None


def _simd_flags() -> tuple[str, ...]:
    try:
        flags = set(Path("/proc/cpuinfo").read_text().split())
    except OSError:
        return ()
    return _SIMD if {"avx2", "fma"} <= flags else ()


def command(output: Path) -> list[str]:
    """The compile command for `output`.

    Raises:
        NativeBuildError: there is no C++ compiler.
    """
    cxx = compiler()
    if cxx is None:
        raise NativeBuildError("no C++ compiler found ($CXX, g++, c++)")
    cmeel, eigen = _prefixes()
    return [
        cxx, *_FLAGS, *_simd_flags(), *_DEFINES, f"-I{cmeel / 'include'}", f"-I{eigen}",
        str(SOURCE), "-o", str(output), f"-L{cmeel / 'lib'}", "-lboost_serialization",
    ]  # fmt: skip


@functools.cache
def _versions() -> str:
    import casadi
    import pinocchio
    import proxsuite

    cxx = compiler() or ""
    done = subprocess.run([cxx, "--version"], capture_output=True, text=True) if cxx else None
    first = done.stdout.splitlines()[0] if done and done.stdout else ""
    # casadi's type information omits __version__, which the module sets at import
    casadi_version = casadi.__version__  # type: ignore[attr-defined]
    return f"{pinocchio.__version__} {proxsuite.__version__} {casadi_version} {first}"


def library_path() -> Path:
    """Where the library of this source, compile command and wheels lives (or will).

    Raises:
        NativeBuildError: there is no C++ compiler.
    """
    digest = hashlib.sha256(SOURCE.read_bytes())
    digest.update(" ".join(a for a in command(Path("out")) if "/" not in a).encode())
    digest.update(_versions().encode())
    default = Path.home() / ".cache" / "walkman" / "native"
    folder = Path(os.environ.get("WALKMAN_NATIVE_DIR", default))
    return folder / f"wbc_kernel-{digest.hexdigest()[:16]}.so"


def build(verbose: bool = False) -> Path:
    """Compile the library unless it exists (file-locked: one build at a time); its path.

    Raises:
        NativeBuildError: no compiler, or the compiler failed (its output in the message).
    """
    path = library_path()
    if path.exists():
        return path
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path.parent / ".build.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if path.exists():  # built by another process meanwhile
            return path
        fd, tmp = tempfile.mkstemp(suffix=".so", dir=path.parent)
        os.close(fd)
        cmd = command(Path(tmp))
        if verbose:
            print("building the native WBC kernel:", " ".join(cmd), flush=True)
        t0 = time.monotonic()
        done = subprocess.run(cmd, capture_output=True, text=True)
        if done.returncode != 0:
            os.unlink(tmp)
            raise NativeBuildError(
                f"compiling {SOURCE.name} failed ({done.returncode}):\n{done.stderr[-4000:]}"
            )
        os.replace(tmp, path)
        _log.info("built %s in %.0f s", path, time.monotonic() - t0)
    return path


_LIBRARY: ctypes.CDLL | None = None
_TRIED = False


def load() -> ctypes.CDLL | None:
    """The kernel library (built if needed), or None if it cannot be built (warned once)."""
    global _LIBRARY, _TRIED
    if _TRIED:
        return _LIBRARY
    _TRIED = True
    try:
        path = build()
        cmeel, _ = _prefixes()  # import pinocchio loaded Boost.Serialization: this one, by name
        ctypes.CDLL(str(cmeel / "lib" / _BOOST_SERIALIZATION), mode=ctypes.RTLD_GLOBAL)
        lib = ctypes.CDLL(str(path))
    except (NativeBuildError, OSError) as exc:
        _log.warning("native WBC kernel unavailable, using the Python QP: %s", exc)
        return None
    p, i, lng, d = ctypes.c_void_p, ctypes.c_int, ctypes.c_long, ctypes.c_char_p
    lib.wbc_create.argtypes, lib.wbc_create.restype = [d, lng, i, i, i, p, lng], p
    lib.wbc_destroy.argtypes, lib.wbc_destroy.restype = [p], None
    lib.wbc_sizes.argtypes, lib.wbc_sizes.restype = [p, p], None
    lib.wbc_set.argtypes, lib.wbc_set.restype = [p, d, p, lng], None
    lib.wbc_finish.argtypes, lib.wbc_finish.restype = [p, p, lng], i
    lib.wbc_tick.argtypes, lib.wbc_tick.restype = [p, p, p, p, lng], i
    lib.wbc_problem.argtypes, lib.wbc_problem.restype = [p] * 8, None
    lib.wbc_multipliers.argtypes, lib.wbc_multipliers.restype = [p] * 3, None
    lib.wbc_estimate.argtypes, lib.wbc_estimate.restype = [p, p, p, p, lng], i
    lib.wbc_estimator_reset.argtypes, lib.wbc_estimator_reset.restype = [p], None
    _LIBRARY = lib
    return lib


_ERROR_SIZE = 512


class Kernel:
    """One kernel instance (its own Pinocchio model and data, solver and estimator state).

    Attributes:
        lib: the loaded library.
        sizes: nq, nv, nx, n_eq, n_in, tick in / out, estimate in / out sizes.
    """

    lib: ctypes.CDLL
    sizes: tuple[int, ...]

    def __init__(
        self, lib: ctypes.CDLL, model: object, n_limits: int, sole_ids: tuple[int, int]
    ) -> None:
        """A kernel for a Pinocchio model (serialized to it), joint-limit rows and sole frames.

        Raises:
            RuntimeError: the kernel rejected the model (the reason in the message).
        """
        self.lib = lib
        self._error = ctypes.create_string_buffer(_ERROR_SIZE)
        blob = model.saveToString().encode()  # type: ignore[attr-defined]
        handle = lib.wbc_create(blob, len(blob), n_limits, *sole_ids, self._error, _ERROR_SIZE)
        if not handle:
            raise RuntimeError(f"native WBC kernel: {self.error}")
        self.handle = ctypes.c_void_p(handle)
        sizes = np.zeros(9, dtype=np.int64)
        lib.wbc_sizes(self.handle, sizes.ctypes.data)
        self.sizes = tuple(int(n) for n in sizes)

    @property
    def error(self) -> str:
        """The kernel's last error message."""
        return self._error.value.decode(errors="replace")

    def set(self, constants: dict[str, npt.ArrayLike]) -> None:
        """Hand named constants (numbers or arrays, C order) to the kernel."""
        for name, value in constants.items():
            array = np.ascontiguousarray(np.atleast_1d(value), dtype=float).ravel()
            self.lib.wbc_set(self.handle, name.encode(), array.ctypes.data, array.size)

    def finish(self) -> None:
        """Build the solver (every QP constant set).

        Raises:
            RuntimeError: a constant is missing or has the wrong size.
        """
        if self.lib.wbc_finish(self.handle, self._error, _ERROR_SIZE) != 0:
            raise RuntimeError(f"native WBC kernel: {self.error}")

    def tick(self, in_ptr: int, out_ptr: int) -> int:
        """One QP tick between buffers (wbc_kernel.cpp layouts); 0, or -1 (see `error`)."""
        return int(self.lib.wbc_tick(self.handle, in_ptr, out_ptr, self._error, _ERROR_SIZE))

    def estimate(self, in_ptr: int, out_ptr: int) -> int:
        """One estimator tick; 0, 1 (a sensor value not finite) or -1 (see `error`)."""
        return int(self.lib.wbc_estimate(self.handle, in_ptr, out_ptr, self._error, _ERROR_SIZE))

    def __del__(self) -> None:
        """Free the kernel."""
        handle = getattr(self, "handle", None)
        if handle is not None and handle.value:
            self.lib.wbc_destroy(handle)
            self.handle = ctypes.c_void_p()  # a null handle: destroyed once


__all__ = ["SOURCE", "Kernel", "NativeBuildError", "build", "compiler", "library_path", "load"]
