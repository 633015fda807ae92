"""A body from the user's own SPK kernel (an asteroid or comet of JPL Horizons): rendezvous or departure.

``kind = "spk_body"`` with ``kernel`` (the file; a relative path is looked for beside the problem
file, then in the current folder) and ``naif_id`` (the body's NAIF integer code in it, such as
20099942 or 2099942 for Apophis, as Horizons names the file). The kernel is read by SPICE
(:mod:`esail_opt.astro.spice_kernel`, ``pip install esail_opt[spice]``), so any SPK data type serves,
the type 21 of JPL's small-body kernels among them. The optimizer flies to a B-spline of the kernel's
positions; the plan's target names the kernel and the code, and the replay measures the miss against
the kernel itself. Where the catalogue's two-body elements of a body are too coarse (a close planetary
encounter, a comet's non-gravitational forces), its kernel gives the integrated orbit.

The departure date must lie within the kernel's coverage of the body; a transfer that would end past
it is refused by the replay (the date and the coverage named), not extrapolated.
"""

from __future__ import annotations

from pathlib import Path
from typing import ClassVar

import numpy as np

from esail_opt.errors import PlanError, ProblemError
from esail_opt.ocp.endpoints.moving import ARRIVAL_DATE, MovingBody
from esail_opt.ocp.schema import DATE, INT, TEXT, Key
from esail_opt.units import DAY_S

KERNEL = Key(
    "kernel",
    TEXT,
    "the SPK kernel's path (from JPL Horizons: any SPK data type); a relative path is looked for beside "
    "the problem file, then in the current folder",
    required=True,
)
NAIF_ID = Key("naif_id", INT, "the body's NAIF integer code in the kernel (e.g. 20099942)", required=True)
NAME = Key("body", TEXT, "a name for the body (figures and plans; default: NAIF and the code)", default="")
DEPARTURE_DATE = Key("date", DATE, "departure date (ISO), within the kernel's coverage", required=True)
NAIF_ID_RANGE = (1, 2**31 - 1)  # SPICE's integer codes of bodies other than the Sun and the barycentres


def resolved_kernel(path: str, source: str) -> str:
    """The absolute path of a kernel named in the problem file ``source``: beside it when there, else the current folder's."""
    p = Path(path).expanduser()
    if not p.is_absolute():
        beside = Path(source).parent / p
        p = beside if Path(source).is_file() and beside.is_file() else Path.cwd() / p
    return str(p.resolve())


def _reader(kernel: str, naif_id: int, where: str):
    from esail_opt.astro.spice_kernel import kernel_body

    try:
        return kernel_body(kernel, naif_id)
    except ProblemError as exc:
        raise ProblemError(f"{where}: {exc}") from None


class KernelBody(MovingBody):
    kind = "spk_body"
    summary = "a body of your own SPK kernel by its NAIF code (an asteroid or comet from JPL Horizons; 3-D)"
    target_kind = "spk_body"
    target_fields: ClassVar[tuple[tuple[str, ...], tuple[str, ...]]] = (("kernel", "naif_id"), ("name",))

    @classmethod
    def keys(cls, role):
        return (KERNEL, NAIF_ID, NAME) + ((DEPARTURE_DATE,) if role == "departure" else (ARRIVAL_DATE,))

    @classmethod
    def check(cls, values, problem, role, source):
        if not NAIF_ID_RANGE[0] <= values["naif_id"] <= NAIF_ID_RANGE[1]:
            raise ProblemError(
                f"{source}: {role}.naif_id = {values['naif_id']!r} is out of range; allowed: a body's NAIF "
                f"code in [{NAIF_ID_RANGE[0]}, {NAIF_ID_RANGE[1]}] (0 is the solar-system barycentre)"
            )
        if not values["kernel"].strip():
            raise ProblemError(f"{source}: {role}.kernel is empty; allowed: the path of an SPK kernel file")
        kernel = resolved_kernel(values["kernel"], source)
        body = _reader(kernel, values["naif_id"], f"{source}: {role}")
        from esail_opt.astro.ephemeris import jd_from_iso

        date = problem.departure_date
        if date:
            start = jd_from_iso(date)
            try:
                body.check_dates([start, start + problem.departure_window_days], "the departure date")
            except ProblemError as exc:
                raise ProblemError(f"{source}: {role}: {exc}") from None
        super().check({**values, "kernel": kernel}, problem, role, source)

    @classmethod
    def orbit_elements(cls, values):
        body = _reader(values["kernel"], values["naif_id"], "spk_body")
        return body.elements(body.coverage_jd[0])

    @classmethod
    def body_name(cls, values) -> str:
        return str(values.get("body") or f"NAIF {values['naif_id']}")

    @property
    def kernel(self) -> str:
        return resolved_kernel(self["kernel"], self.problem.source)

    @property
    def reader(self):
        return _reader(self.kernel, self["naif_id"], f"{self.problem.source}: {self.role}")

    def build_state_function(self):
        import casadi as ca

        from esail_opt.astro.dynamics import CANONICAL

        body = self.reader
        start, end = self.problem.ephemeris_span_jd()
        lo, hi = body.coverage_jd
        start, end = max(start, lo), min(end, hi)  # a flight past the coverage is refused by the replay
        self.ephemeris = f"{self.kernel}:{start:.1f}-{end:.1f}"
        f = body.state_function(start, end)
        t = ca.SX.sym("t")
        r, v = f(self.epoch_jd + t * CANONICAL.time_s / DAY_S)
        return ca.Function(
            f"naif{self['naif_id']}_state", [t], [ca.vertcat(r / CANONICAL.length_m, v / CANONICAL.speed_m_s)]
        )

    def identity(self):
        from esail_opt.astro.spice_kernel import _stamp

        return ("spk_body", self.kernel, _stamp(self.kernel), int(self["naif_id"]))

    def plan_target(self):
        return {"kind": "spk_body", "name": self.label(), "kernel": self.kernel, "naif_id": int(self["naif_id"])}

    def label(self):
        return str(self.values.get("body") or f"NAIF {self['naif_id']}")

    def elements_at(self, jd):
        body = self.reader
        return body.elements(float(np.clip(jd, *body.coverage_jd)))

    # --- the plan's target ------------------------------------------------------------------------
    @classmethod
    def check_target(cls, target, check):
        if not (isinstance(target["kernel"], str) and target["kernel"]):
            check.bad("target.kernel", target["kernel"], "the path of the SPK kernel the plan was made with")
        naif = target["naif_id"]
        if isinstance(naif, bool) or not isinstance(naif, int) or not NAIF_ID_RANGE[0] <= naif <= NAIF_ID_RANGE[1]:
            check.bad("target.naif_id", naif, f"an integer NAIF code in [{NAIF_ID_RANGE[0]}, {NAIF_ID_RANGE[1]}]")
        if "name" in target:
            check.text("target.name", target["name"])

    @classmethod
    def body(cls, target):
        """A body of the catalogue by the target's name (its size and gravity), else None: a point without gravity."""
        from esail_opt.ocp.endpoints.elements import SmallBody

        return SmallBody.body(target)

    @classmethod
    def target_text(cls, target):
        return f"target: {target.get('name', 'the body')}'s state at t_f\n  (SPK kernel {Path(target['kernel']).name})"

    @classmethod
    def target_state(cls, target, epoch_jd, t_s):
        try:
            r, v = _reader(target["kernel"], target["naif_id"], "plan: target").state(epoch_jd + t_s / DAY_S)
        except ProblemError as exc:
            raise PlanError(str(exc)) from None
        return np.concatenate([r, v])


__all__ = ["KernelBody", "resolved_kernel"]
