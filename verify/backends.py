"""Backends that run the generated functions on a batch of inputs: the C (compiled here,
double and float, loaded with ctypes), the CasADi module and the numpy module."""

from __future__ import annotations

import ctypes
import importlib.util
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

Signature = dict[str, Any]  # a manifest entry: inputs, outputs, returns_status

# The project's warning flags for generated C (the developers' guide): any warning is an error.
STRICT_C_FLAGS = (
    "-std=c99",
    "-Wall",
    "-Wextra",
    "-Wpedantic",
    "-Werror",
    "-Wconversion",
    "-Wdouble-promotion",
)
C_FLAGS = (*STRICT_C_FLAGS, "-fPIC", "-shared")
# the optimisation level firmware builds use; the test suite compiles at -O0, which computes
# the same values (ISO C: no contraction into fused multiply-adds, SSE arithmetic on x86-64)
# several times faster to build (tests/test_compile.py builds every file at -O2)
C_OPTIMISATION = "-O2"


@dataclass
class Result:
    """Outputs by name, each (N, *shape), and the status per sample (zeros if none)."""

    outputs: dict[str, np.ndarray]
    status: np.ndarray


class Backend:
    name: str
    precision: str = "double"

    def call(self, function: str, signature: Signature, inputs: dict[str, np.ndarray]) -> Result:
        raise NotImplementedError


def compile_shared_library(
    source: Path,
    prefix: str,
    real: str,
    build_dir: Path,
    cc: str = "gcc",
    extra: tuple[Path, ...] = (),
    optimisation: str = C_OPTIMISATION,
) -> Path:
    """Compile one generated C file (and the `extra` ones beside it) into a shared library
    with the project's warning flags."""
    library = build_dir / f"lib{source.stem}_{real}_{cc}.so"
    sources = [str(source), *(str(path) for path in extra)]
    command = [
        cc,
        *C_FLAGS,
        optimisation,
        f"-D{prefix}_REAL={real}",
        *sources,
        "-o",
        str(library),
        "-lm",
    ]
    built = subprocess.run(command, capture_output=True, text=True)
    if built.returncode != 0:
        raise CompileError(
            f"{source}: {cc} refused the generated C ({real}):\n"
            + " ".join(command)
            + "\n"
            + (built.stderr or built.stdout).strip()
        )
    return library


class CompileError(RuntimeError):
    """The generated C did not compile with the project's warning flags: the command and
    the compiler's own messages, so that the harness names the line at fault."""


class CBackend(Backend):
    def __init__(
        self,
        robot: str,
        c_dir: Path,
        real: str,
        build_dir: Path | None = None,
        optimisation: str = C_OPTIMISATION,
    ) -> None:
        self.name = f"C {real}"
        self.precision = real
        self.robot = robot
        self._ctype = ctypes.c_float if real == "float" else ctypes.c_double
        self._dtype = np.float32 if real == "float" else np.float64
        self._tmp = (
            tempfile.TemporaryDirectory(prefix="dhgen-verify-") if build_dir is None else None
        )
        directory = Path(self._tmp.name) if self._tmp else build_dir
        assert directory is not None
        # the numerical inverse kinematics, when generated, is in a file of its own
        solver = c_dir / f"{robot}_ik_solve.c"
        extra = (solver,) if solver.exists() else ()
        source = c_dir / f"{robot}.c"
        path = compile_shared_library(
            source, robot.upper(), real, directory, extra=extra, optimisation=optimisation
        )
        self._lib = ctypes.CDLL(str(path))

    def call(self, function: str, signature: Signature, inputs: dict[str, np.ndarray]) -> Result:
        fn = getattr(self._lib, f"{self.robot}_{function}")
        returned = signature.get("returns")
        fn.restype = ctypes.c_int if signature["returns_status"] or returned else None
        args_in = [
            np.ascontiguousarray(inputs[a["name"]], dtype=self._dtype) for a in signature["inputs"]
        ]
        N = args_in[0].shape[0] if args_in else 1
        outs = {
            o["name"]: np.zeros(
                (N, int(np.prod(o["shape"]))),
                dtype=np.intc if o.get("dtype") == "int" else self._dtype,
            )
            for o in signature["outputs"]
        }
        value_of = np.zeros(N, dtype=int)
        # sample k's rows by address arithmetic on the C-contiguous (N, m) arrays: building a
        # ctypes pointer object per row and argument cost more than the calls themselves
        arrays = [*args_in, *outs.values()]
        if any(a.ndim == 0 or a.shape[0] != N for a in arrays):
            raise ValueError(f"{function}: every input needs one row per sample ({N})")
        bases = [a.ctypes.data for a in arrays]
        strides = [a.strides[0] for a in arrays]
        fn.argtypes = [ctypes.c_void_p] * len(arrays)
        for k in range(N):
            value = fn(*[base + k * stride for base, stride in zip(bases, strides, strict=True)])
            if fn.restype is not None:
                value_of[k] = value
        shaped = {
            o["name"]: outs[o["name"]].astype(np.float64).reshape((N, *o["shape"]))
            for o in signature["outputs"]
        }
        if returned:
            shaped[returned] = value_of.astype(np.float64)
        status = value_of if signature["returns_status"] else np.zeros(N, dtype=int)
        return Result(shaped, status)


def load_module(path: Path) -> ModuleType:
    """Import a generated Python file by path (it is standalone)."""
    spec = importlib.util.spec_from_file_location(path.stem, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


class NumpyBackend(Backend):
    def __init__(self, robot: str, python_dir: Path) -> None:
        self.name = "numpy"
        self.module = load_module(python_dir / f"{robot}_numpy.py")

    def call(self, function: str, signature: Signature, inputs: dict[str, np.ndarray]) -> Result:
        values = getattr(self.module, function)(*(inputs[a["name"]] for a in signature["inputs"]))
        values = values if isinstance(values, tuple) else (values,)
        outputs = {
            o["name"]: np.asarray(v, dtype=np.float64)
            for o, v in zip(signature["outputs"], values, strict=False)
        }
        if signature.get("returns"):
            outputs[signature["returns"]] = np.asarray(values[-1], dtype=np.float64)
        N = next(iter(inputs.values())).shape[0] if inputs else 1
        outputs = {k: v if inputs else v[None] for k, v in outputs.items()}
        status = np.asarray(values[-1]) if signature["returns_status"] else np.zeros(N, dtype=int)
        return Result(outputs, status.astype(int))


class CasadiBackend(Backend):
    def __init__(self, robot: str, python_dir: Path) -> None:
        self.name = "CasADi"
        self.module = load_module(python_dir / f"{robot}_casadi.py")
        self._maps: dict[tuple[str, int], Any] = {}  # fn.map(N), built once per size

    def call(self, function: str, signature: Signature, inputs: dict[str, np.ndarray]) -> Result:
        fn = getattr(self.module, function)
        args = [inputs[a["name"]] for a in signature["inputs"]]
        N = args[0].shape[0] if args else 1
        if args and (function, N) not in self._maps:
            self._maps[function, N] = fn.map(N)
        values = self._maps[function, N](*(a.T for a in args)) if args else fn()
        if isinstance(values, dict):
            values = tuple(values.values())
        values = values if isinstance(values, tuple) else (values,)
        unpacked = []
        for value in values:
            matrix = np.array(value)
            rows, cols = matrix.shape[0], matrix.shape[1] // N
            unpacked.append(matrix.reshape(rows, N, cols).transpose(1, 0, 2))
        outputs = {
            o["name"]: v.reshape((N, *o["shape"]))
            for o, v in zip(signature["outputs"], unpacked, strict=False)
        }
        if signature.get("returns"):
            outputs[signature["returns"]] = unpacked[-1].reshape(N)
        status = unpacked[-1].reshape(N) if signature["returns_status"] else np.zeros(N)
        return Result(outputs, np.rint(status).astype(int))
