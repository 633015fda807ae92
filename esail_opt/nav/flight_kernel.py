"""A whole ensemble flight in one call of compiled code: the step of :mod:`esail_opt.nav.flight` in C.

The step function (one RK4 step of one spacecraft and the hourly voltage rule, a CasADi SX
function built from the physics layer) is written out as C by CasADi's code generator, with its
common subexpressions merged (:func:`casadi.cse`, which reorders nothing and so changes no bit of
the result). A short C driver is appended: the loop over the steps outside, the loop over the
spacecraft inside, the state of every spacecraft kept in a small buffer (8 numbers each, side by
side) and every state written straight into the output arrays, already in SI units, in the layout
:class:`~esail_opt.nav.flight.EnsembleFlight` keeps (step, component, spacecraft). The per-step
inputs (controls at the start, middle and end of the step, the thrust flag, the step, the hourly
flag, the plan's reference speed) are one row per step shared by all spacecraft; the wind is read
from the caller's (hour, spacecraft) arrays through the hour of each step, so no per-step copy of
the wind is made.

Why this design (``benchmarks/ensemble_bench.py`` times both on the earth_mars plan):

* CasADi's own ``step.map(n).mapaccum(n_steps)``, generated and compiled with ``-O3``, is several
  times slower: its generated loop copies every input and output slice through work vectors, and
  its sizes are frozen at code-generation time (a new library per chunk size);
* the driver here gives bit for bit the numbers of the step-by-step path; the number of steps and
  spacecraft are arguments, so one library serves every chunk of every ensemble of a plan and
  mode, compiled once per mode. The time goes to the step itself: nine ``pow`` (two per RK4 stage:
  gravity and the (r0/r)^k law; one in Eq. 7), about 57 divisions and 15 square roots per
  spacecraft-step, all scalar. The next step would be SIMD across spacecraft (vectorized
  ``pow``/``exp``/``log`` differ from libm's by a few ulp: the same numbers only to rounding then).

The library is loaded with :mod:`ctypes` (not ``casadi.external``): the numpy arrays are passed as
pointers without a copy and the driver's signature is not a CasADi function's.

Compilation: ``$CC`` (else gcc, else cc) with ``-O3 -fno-math-errno -fvisibility=hidden``; no
``-ffast-math`` and no ``-march=native`` (both change the rounding: fused multiply-adds and
reassociation), so the compiled step gives the numbers the interpreted CasADi step gives. The
library is cached on disk under ``$ESAIL_OPT_CACHE_DIR`` (else ``$XDG_CACHE_HOME/esail_opt``, else
``~/.cache/esail_opt``), in ``flight_kernels/``, named by a SHA-256 of the C source, the compiler, its
flags and the machine, so later runs and the worker processes of an ensemble (process pool or
Dask) load it without compiling. It is written under a temporary name and renamed into place, so
concurrent processes never load a half-written library. ``ESAIL_OPT_NO_COMPILE=1`` (or no C
compiler) disables all of this; :mod:`esail_opt.nav.flight` then flies the interpreted path.
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import platform
import shutil
import subprocess
import tempfile
import threading
from pathlib import Path

import casadi as ca
import numpy as np

NO_COMPILE_ENV = "ESAIL_OPT_NO_COMPILE"
CACHE_ENV = "ESAIL_OPT_CACHE_DIR"
FLAGS = ("-O3", "-fPIC", "-shared", "-fno-math-errno", "-fvisibility=hidden")
_ENTRY = "esail_fly"
MIN_CRAFT_PER_THREAD = 16
_loaded: dict[str, ctypes.CDLL] = {}  # per process: source hash -> library
_lock = threading.Lock()

_DRIVER = r"""
/* ---- esail_opt flight driver: steps outside, spacecraft inside ---- */
#include <stdlib.h>
#include <string.h>
__attribute__((visibility("default")))
int esail_fly(long long n_steps, long long n_craft, long long ld,      /* ld: spacecraft in the whole arrays */
              const double* u0, const double* um, const double* u1,  /* (n_steps, NU) */
              const double* per,                                      /* (n_steps, 4): on, h, hourly, ref */
              const long long* row,                                   /* (n_steps,): wind row of each step */
              const double* dens, const double* spd,                  /* (rows, ld) */
              const double* z0,                                       /* (8, ld) */
              const double* scale,                                    /* (7,): canonical -> SI */
              double* states,                                         /* (n_steps + 1, 7, ld) */
              double* volts) {                                        /* (n_steps + 1, ld) */
  const casadi_real* arg[SZ_ARG + 1]; casadi_real* res[SZ_RES + 1];
  casadi_int iw[SZ_IW + 1]; casadi_real w[SZ_W + 1]; casadi_real zn[8];
  long long j, k; int i;
  double* z = (double*) malloc(sizeof(double) * 8 * (size_t) (n_craft > 0 ? n_craft : 1));
  if (!z) return -1;
  for (j = 0; j < n_craft; ++j) {
    for (i = 0; i < 8; ++i) z[8 * j + i] = z0[i * ld + j];
    for (i = 0; i < 7; ++i) states[i * ld + j] = z[8 * j + i] * scale[i];
    volts[j] = z[8 * j + 7];
  }
  for (i = 0; i <= SZ_ARG; ++i) arg[i] = 0;
  for (i = 0; i <= SZ_RES; ++i) res[i] = 0;
  res[0] = zn;
  for (k = 0; k < n_steps; ++k) {
    const double* p = per + 4 * k;
    const double* dk = dens + row[k] * ld;
    const double* sk = spd + row[k] * ld;
    double* so = states + (k + 1) * 7 * ld;
    double* vo = volts + (k + 1) * ld;
    arg[1] = u0 + NU * k; arg[2] = um + NU * k; arg[3] = u1 + NU * k;
    arg[6] = p; arg[7] = p + 1; arg[8] = p + 2; arg[9] = p + 3;
    for (j = 0; j < n_craft; ++j) {
      double* zj = z + 8 * j;
      arg[0] = zj; arg[4] = dk + j; arg[5] = sk + j;
      if (STEP(arg, res, iw, w, 0)) { free(z); return 1; }
      for (i = 0; i < 8; ++i) zj[i] = zn[i];
      for (i = 0; i < 7; ++i) so[i * ld + j] = zn[i] * scale[i];
      vo[j] = zn[7];
    }
  }
  free(z);
  return 0;
}
"""


def compiler() -> str | None:
    """The C compiler to use, or None when compilation is disabled or there is none."""
    if os.environ.get(NO_COMPILE_ENV, "").strip() not in ("", "0"):
        return None
    cc = os.environ.get("CC")
    return shutil.which(cc) if cc else (shutil.which("gcc") or shutil.which("cc"))


def cache_dir() -> Path:
    """Where compiled flight kernels are kept (see the module docstring)."""
    if os.environ.get(CACHE_ENV):
        return Path(os.environ[CACHE_ENV]) / "flight_kernels"
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "esail_opt" / "flight_kernels"


def kernel_source(step: ca.Function) -> str:
    """C source of ``step`` (common subexpressions merged) followed by the flight driver."""
    if step.size1_in(0) != 8 or step.n_in() != 10 or step.size1_out(0) != 8:
        raise ValueError(f"flight step {step.name()!r}: expected inputs (z[8], u0, um, u1, 6 scalars) -> z[8]")
    f = ca.Function("esail_step", step.sx_in(), [ca.cse(e) for e in step.call(step.sx_in())])
    cg = ca.CodeGenerator("esail_step", {"with_header": False, "casadi_real": "double", "casadi_int": "long long int"})
    cg.add(f)
    sizes = {"NU": step.size1_in(1), "SZ_ARG": f.sz_arg(), "SZ_RES": f.sz_res(), "SZ_IW": f.sz_iw(), "SZ_W": f.sz_w()}
    defines = "".join(f"#define {k} {v}\n" for k, v in sizes.items()) + "#define STEP esail_step_f0\n"
    return cg.dump() + defines + _DRIVER


def _build(source: str, cc: str, target: Path) -> None:
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_c = tempfile.mkstemp(suffix=".c", prefix=".flight_", dir=target.parent)
    tmp_so = tmp_c[:-2] + ".so"
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(source)
        subprocess.run([cc, *FLAGS, tmp_c, "-o", tmp_so, "-lm"], check=True, capture_output=True, text=True)
        os.replace(tmp_so, target)  # atomic: a concurrent process sees no library or a whole one
    finally:
        for p in (tmp_c, tmp_so):
            try:
                os.unlink(p)
            except FileNotFoundError:
                pass


def load_kernel(step: ca.Function) -> ctypes.CDLL | None:
    """The compiled flight of ``step``, from the process, the disk cache, or compiled now; None without a compiler.

    Raises ``subprocess.CalledProcessError`` when the compiler fails on the generated code.
    """
    cc = compiler()
    if cc is None:
        return None
    source = kernel_source(step)
    key = hashlib.sha256(
        "\0".join([source, cc, " ".join(FLAGS), platform.machine(), platform.system()]).encode()
    ).hexdigest()[:24]
    with _lock:
        lib = _loaded.get(key)
        if lib is not None:
            return lib
        path = cache_dir() / f"flight_{key}.so"
        if not path.exists():
            try:
                _build(source, cc, path)
            except OSError:  # cache not writable: build in a private temporary directory
                path = Path(tempfile.mkdtemp(prefix="esail_opt_")) / f"flight_{key}.so"
                _build(source, cc, path)
        lib = ctypes.CDLL(str(path))
        fn = getattr(lib, _ENTRY)
        fn.restype = ctypes.c_int
        fn.argtypes = [ctypes.c_longlong] * 3 + [ctypes.c_void_p] * 11
        _loaded[key] = lib
        return lib


def fly_compiled(
    lib: ctypes.CDLL,
    z0: np.ndarray,
    u0: np.ndarray,
    um: np.ndarray,
    u1: np.ndarray,
    per: np.ndarray,
    row: np.ndarray,
    density: np.ndarray,
    speed: np.ndarray,
    scale: np.ndarray,
    threads: int | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Fly every spacecraft over every step in one call.

    z0 (8, n_craft); u0, um, u1 (n_controls, n_steps); per (4, n_steps): thrust flag, step (TU),
    hourly flag, reference speed gain (m/s); row (n_steps,) the wind row of each step; density,
    speed (rows, n_craft); scale (7,) the SI factors of position, velocity, speed gain. Returns the
    states (n_steps + 1, 7, n_craft) in SI units and the voltages (n_steps + 1, n_craft).

    The spacecraft are shared out among ``threads`` threads (default: the machine's cores, at least
    :data:`MIN_CRAFT_PER_THREAD` spacecraft each), each flying its own columns of the same arrays;
    every spacecraft is flown alone, so the numbers do not depend on the threads.
    """
    n_craft = z0.shape[1]
    n_steps = per.shape[1]
    c = lambda a, dt=np.float64: np.ascontiguousarray(a, dtype=dt)
    args = [c(u0.T), c(um.T), c(u1.T), c(per.T), c(row, np.int64), c(density), c(speed), c(z0), c(scale)]
    if row.size and (row.min() < 0 or row.max() >= density.shape[0]):
        raise IndexError("flight kernel: a step reads a wind row outside the arrays")
    states = np.empty((n_steps + 1, 7, n_craft))
    volts = np.empty((n_steps + 1, n_craft))
    u0c, umc, u1c, perc, rowc, dens, spd, z0c, scalec = args
    shared = [a.ctypes.data for a in (u0c, umc, u1c, perc, rowc)]
    size = np.dtype(np.float64).itemsize
    fn = getattr(lib, _ENTRY)

    def fly(j0: int, j1: int) -> int:  # spacecraft j0 .. j1 - 1: the same arrays, pointers moved to column j0
        at = lambda a: int(a.ctypes.data + j0 * size)
        return fn(
            n_steps,
            int(j1 - j0),
            n_craft,
            *shared,
            at(dens),
            at(spd),
            at(z0c),
            scalec.ctypes.data,
            at(states),
            at(volts),
        )

    n_threads = max(1, min(threads or os.cpu_count() or 1, n_craft // MIN_CRAFT_PER_THREAD))
    bounds = np.linspace(0, n_craft, n_threads + 1).astype(int)
    if n_threads == 1:
        codes = [fly(0, n_craft)]
    else:  # ctypes releases the GIL for the call: the threads fly their spacecraft side by side
        from concurrent.futures import ThreadPoolExecutor

        with ThreadPoolExecutor(n_threads) as pool:
            codes = list(pool.map(fly, bounds[:-1], bounds[1:]))
    if any(codes):
        raise RuntimeError(f"flight kernel failed (codes {codes})")
    return states, volts
