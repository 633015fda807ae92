"""The IPOPT options a problem may set (``[solver.ipopt]``), each checked for type and range.

IPOPT accepts hundreds of options, some of which write files (``output_file`` truncates any file
the user can write) or print to standard output, and a few of which make "converged" meaningless
(``tol = 1e6`` converges after 0 iterations). A problem may set only the options below, within
their ranges; anything else is refused with a :class:`~esail_opt.errors.ProblemError` that names the
option, the value and what is allowed. IPOPT's printing (``print_level`` > 0, for diagnosis) is
sent to standard error by :func:`stdout_to_stderr`, so it never mixes into ``--json`` output.
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
from dataclasses import dataclass

from esail_opt.errors import ProblemError

LINEAR_SOLVERS = ("mumps", "ma27", "ma57", "ma77", "ma86", "ma97", "pardiso", "spral")


@dataclass(frozen=True)
class _Number:
    low: float
    high: float
    integer: bool = False

    def check(self, key: str, value, source: str):
        kind = "an integer" if self.integer else "a number"
        ok_type = isinstance(value, int) if self.integer else isinstance(value, (int, float))
        if isinstance(value, bool) or not ok_type or not math.isfinite(value):
            raise ProblemError(f"{source}: {key} = {value!r} must be {kind} in [{self.low:g}, {self.high:g}]")
        if not self.low <= value <= self.high:
            raise ProblemError(f"{source}: {key} = {value!r} is out of range; allowed: [{self.low:g}, {self.high:g}]")
        return int(value) if self.integer else float(value)


@dataclass(frozen=True)
class _Choice:
    choices: tuple

    def check(self, key: str, value, source: str):
        if value not in self.choices:
            raise ProblemError(f"{source}: {key} = {value!r} is not allowed; choose one of: {', '.join(self.choices)}")
        return value


_TOL = _Number(1e-14, 1e-2)
_PUSH = _Number(1e-12, 0.5)
YES_NO = _Choice(("yes", "no"))
ALLOWED: dict[str, _Number | _Choice] = {
    "tol": _TOL,
    "acceptable_tol": _Number(1e-14, 1e-1),
    "acceptable_iter": _Number(0, 1000, integer=True),
    "constr_viol_tol": _TOL,
    "acceptable_constr_viol_tol": _Number(1e-14, 1e-1),
    "dual_inf_tol": _Number(1e-14, 1e2),
    "compl_inf_tol": _TOL,
    "max_iter": _Number(1, 100000, integer=True),
    "max_wall_time": _Number(1e-3, 1e6),
    "max_cpu_time": _Number(1e-3, 1e6),
    "linear_solver": _Choice(LINEAR_SOLVERS),
    "mu_strategy": _Choice(("adaptive", "monotone")),
    "mu_oracle": _Choice(("quality-function", "probing", "loqo")),
    "mu_init": _Number(1e-12, 1e3),
    "nlp_scaling_method": _Choice(("gradient-based", "none", "equilibration-based")),
    "hessian_approximation": _Choice(("exact", "limited-memory")),
    "limited_memory_max_history": _Number(1, 100, integer=True),
    "bound_push": _PUSH,
    "bound_frac": _PUSH,
    "bound_relax_factor": _Number(0.0, 1e-2),
    "warm_start_init_point": YES_NO,
    "warm_start_bound_push": _PUSH,
    "warm_start_bound_frac": _PUSH,
    "warm_start_mult_bound_push": _PUSH,
    "max_soc": _Number(0, 100, integer=True),
    "recalc_y": YES_NO,
    "fixed_variable_treatment": _Choice(("make_parameter", "make_constraint", "relax_bounds")),
    "print_level": _Number(0, 12, integer=True),
}


def validate_ipopt_options(options: dict, source: str) -> dict:
    """The checked copy of a problem's ``[solver.ipopt]`` table; ProblemError for anything else."""
    checked = {}
    for name, value in options.items():
        key = f"solver.ipopt.{name}"
        rule = ALLOWED.get(name)
        if rule is None:
            why = (
                "writes files or prints, which a problem may not ask for"
                if any(w in name for w in ("file", "print", "output"))
                else "is not among the options a problem may set"
            )
            raise ProblemError(f"{source}: {key} {why}; allowed: {', '.join(sorted(ALLOWED))}")
        checked[name] = rule.check(key, value, source)
    return checked


@contextlib.contextmanager
def stdout_to_stderr(enabled: bool = True):
    """Send what native code prints on file descriptor 1 to standard error while the block runs."""
    if not enabled:
        yield
        return
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        os.dup2(2, 1)
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)
