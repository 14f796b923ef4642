"""Algorithm 1 compiled: casadi's C code of a forward model + `query.c`, loaded with ctypes.

casadi's code generator writes the model's RK4 substep (`build_step`), its reference, touch-down
and placement as C; `query.c` loops over them: the current step's rollout, the secant search of
§4.2.1 over the next step, the switch, in one call (no casadi virtual machine, no Python per
secant iteration). The library is compiled with the machine's C compiler ($CC, gcc or cc) without
floating-point contraction, so it computes the same operations as the casadi path
(`ForwardModelPlanner` with `SearchConfig.native` false), which stays the reference. Its name is
a digest of the generated source, `query.c`, the compile command (without paths) and the casadi
and compiler versions; it is kept in `$WALKMAN_NATIVE_DIR` (default `~/.cache/walkman/native`,
with the WBC kernel). A missing library is built on first use (about a second, under a file lock);
`python -m walkman_locomotion.planning.forward_model.build_native` builds the default models'.
Where it cannot be built `load_query` warns and returns None: the planner runs casadi's path.
"""

from __future__ import annotations

import fcntl
import functools
import hashlib
import logging
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import casadi as ca

from walkman_locomotion.planning.forward_model.base import PlanarModel, build_step

_log = logging.getLogger(__name__)

DRIVER = Path(__file__).with_name("query.c")
# No contraction into fused multiply-adds: each operation rounded as in casadi's virtual machine.
_FLAGS = ("-O2", "-std=c99", "-shared", "-fPIC", "-fvisibility=hidden", "-ffp-contract=off")
_MODEL = "fm_model"  # the generated file's stem (query.c includes fm_model.h)


class NativeBuildError(RuntimeError):
    """The query library could not be generated or compiled (the compiler's output in it)."""


def compiler() -> str | None:
    """The C compiler to use ($CC, else gcc or cc on PATH), None if there is none."""
    for name in (os.environ.get("CC", ""), "gcc", "cc"):
        if name and shutil.which(name):
            return name
    return None


def generate(model: PlanarModel, folder: Path) -> dict[str, int]:
    """Write the model's C code (fm_model.c, fm_model.h) into `folder`; query.c's sizes.

    Returns:
        {"FM_NX": nx, "FM_NC": size of the reference c, "FM_NSTEPS": RK4 substeps per step}.
    """
    nx = model.nx
    x, x0 = ca.SX.sym("x", nx), ca.SX.sym("x0", nx)
    p, T, theta = ca.SX.sym("p"), ca.SX.sym("T"), ca.SX.sym("theta_plus")
    x_plus, p_plus = model.touchdown(x, theta, p)
    functions = (
        ca.Function("fm_reference", [x0, p, T], [model.reference(x0, p, T)]),
        build_step("fm_step", model.dynamics, model.n_steps),
        ca.Function("fm_touchdown", [x, theta, p], [x_plus, p_plus]),
        ca.Function("fm_placement", [x, theta, p], [model.placement(x, theta, p)]),
    )
    generator = ca.CodeGenerator(f"{_MODEL}.c", {"with_header": True})
    for function in functions:
        generator.add(function)
    generator.generate(f"{folder}{os.sep}")
    return {"FM_NX": nx, "FM_NC": model.dynamics.size1_in(2), "FM_NSTEPS": model.n_steps}


def command(folder: Path, sizes: dict[str, int], output: Path) -> list[str]:
    """The compile command of the library from the code generated in `folder`.

    Raises:
        NativeBuildError: there is no C compiler.
    """
    cc = compiler()
    if cc is None:
        raise NativeBuildError("no C compiler found ($CC, gcc, cc)")
    defines = [f"-D{name}={value}" for name, value in sizes.items()]
    return [cc, *_FLAGS, *defines, f"-I{folder}", str(folder / f"{_MODEL}.c"), str(DRIVER),
            "-o", str(output), "-lm"]  # fmt: skip


@functools.cache
def _versions() -> str:
    cc = compiler() or ""
    done = subprocess.run([cc, "--version"], capture_output=True, text=True) if cc else None
    first = done.stdout.splitlines()[0] if done and done.stdout else ""
    return f"{ca.__version__} {first}"  # type: ignore[attr-defined]  # set at import, not typed


def _digest(folder: Path, cmd: list[str]) -> str:
    digest = hashlib.sha256(DRIVER.read_bytes())
    for suffix in (".c", ".h"):
        digest.update((folder / f"{_MODEL}{suffix}").read_bytes())
    digest.update(" ".join(a for a in cmd if os.sep not in a).encode())
    digest.update(_versions().encode())
    return digest.hexdigest()[:16]


def build(model: PlanarModel, verbose: bool = False) -> Path:
    """The library of `model`'s query, compiled unless it exists (one build at a time).

    Raises:
        NativeBuildError: no compiler, or generating or compiling failed.
    """
    default = Path.home() / ".cache" / "walkman" / "native"
    cache = Path(os.environ.get("WALKMAN_NATIVE_DIR", default))
    with tempfile.TemporaryDirectory(prefix="walkman_fm_") as tmp:
        folder = Path(tmp)
        try:
            sizes = generate(model, folder)
        except RuntimeError as exc:  # casadi's code generator
            raise NativeBuildError(f"generating the forward model's C code failed: {exc}") from exc
        path = cache / f"forward_model-{_digest(folder, command(folder, sizes, Path('out')))}.so"
        if path.exists():
            return path
        cache.mkdir(parents=True, exist_ok=True)
        with open(cache / ".forward_model.lock", "w") as lock:  # not the WBC build's lock
            fcntl.flock(lock, fcntl.LOCK_EX)
            if path.exists():  # built by another process meanwhile
                return path
            output = folder / "query.so"
            cmd = command(folder, sizes, output)
            if verbose:
                print("building the forward-model query:", " ".join(cmd), flush=True)
            done = subprocess.run(cmd, capture_output=True, text=True)
            if done.returncode != 0:
                raise NativeBuildError(
                    f"compiling {DRIVER.name} failed ({done.returncode}):\n{done.stderr[-4000:]}"
                )
            fd, staged = tempfile.mkstemp(suffix=".so", dir=cache)
            os.close(fd)
            shutil.copyfile(output, staged)
            os.replace(staged, path)
    _log.info("built %s", path)
    return path
