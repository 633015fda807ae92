"""The registry of thrust-vector laws: each law describes itself, and everything else asks it.

A law is a frozen dataclass with ``acceleration_rtn(attitude_rtn, throttle, r_m)`` written with
:mod:`esail_opt.backend` (so that it takes CasADi symbols and numbers alike; see
:mod:`esail_opt.physics.vectoring`) and the fields ``characteristic_acceleration_m_s2`` and
``radial_exponent``. Its :class:`LawInfo`, registered under the name problems and plans give it
(:func:`register_law`), says:

* its **control layout** (:attr:`LawInfo.control`): :data:`THRUST_VECTOR`, a thrust-vector
  fraction w whose length is the throttle (``|w| <= 1``, inside a cone about the Sun line whose
  half-angle is the law's ``max_cone_angle_rad`` field), or :data:`SAIL_NORMAL`, the unit sail normal
  (pitch limited by the problem's ``max_cone_angle_deg``) followed by a throttle in [0, 1] where the
  problem allows coasting;
* its **parameters** beyond the common ones (:class:`LawParameter`: the ``[sail]`` key, which is
  also the field's name, with its default, range and meaning);
* its **capabilities**: the navigation modes that can fly its plans (:attr:`LawInfo.navigation`) and
  whether the closed-loop guidance can re-solve its control (:attr:`LawInfo.guidance`);
* where it comes from (:attr:`LawInfo.reference`).

The problem file validates ``[sail]`` with it, the transfer model builds the law and its control
constraints from it, plans write and check the law's parameters with it, and the navigation modes
refuse by name what a law cannot do.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from esail_opt.physics.vectoring import ConedSail, ConeModel, FlatSail, ShapedSail

THRUST_VECTOR = "thrust_vector"
SAIL_NORMAL = "sail_normal"
CONTROLS = (THRUST_VECTOR, SAIL_NORMAL)
NAVIGATION_MODES = ("passive", "active", "closed-loop")


@dataclass(frozen=True)
class LawParameter:
    """A parameter of a law set from the problem's ``[sail]`` section: the key is the law's field name."""

    key: str
    doc: str
    default: float
    low: float
    high: float


@dataclass(frozen=True)
class LawInfo:
    """What a thrust-vector law says about itself (see the module docstring)."""

    name: str
    law_class: type
    control: str
    summary: str
    reference: str
    parameters: tuple[LawParameter, ...] = ()
    navigation: tuple[str, ...] = NAVIGATION_MODES
    guidance: bool = False

    def __post_init__(self) -> None:
        if self.control not in CONTROLS:
            raise ValueError(f"law {self.name!r}: control = {self.control!r}; allowed: {', '.join(CONTROLS)}")
        fields = {f.name for f in dataclasses.fields(self.law_class)}
        needed = {"characteristic_acceleration_m_s2", "radial_exponent"} | {p.key for p in self.parameters}
        if self.control == THRUST_VECTOR:
            needed.add("max_cone_angle_rad")
        if not needed <= fields:
            raise ValueError(f"law {self.name!r}: {self.law_class.__name__} lacks the fields {sorted(needed - fields)}")
        unknown = set(self.navigation) - set(NAVIGATION_MODES)
        if unknown:
            raise ValueError(
                f"law {self.name!r}: navigation modes {sorted(unknown)}; allowed: {', '.join(NAVIGATION_MODES)}"
            )

    @property
    def is_thrust_vector(self) -> bool:
        return self.control == THRUST_VECTOR

    def build(
        self,
        characteristic_acceleration_m_s2: float,
        radial_exponent: float,
        max_cone_angle_rad: float,
        parameters: dict | None = None,
    ):
        """The law with these values (``parameters``: its own, by key; absent ones take their defaults)."""
        kwargs = {p.key: p.default for p in self.parameters}
        kwargs.update(parameters or {})
        kwargs.update(
            characteristic_acceleration_m_s2=characteristic_acceleration_m_s2, radial_exponent=radial_exponent
        )
        if self.is_thrust_vector:
            kwargs["max_cone_angle_rad"] = max_cone_angle_rad
        return self.law_class(**kwargs)

    def control_rows(self, planar: bool, with_throttle: bool) -> tuple[str, ...]:
        """The names of the control rows of a plan of this law (w or n in R, T[, N], then the throttle)."""
        rows = tuple(f"{'w' if self.is_thrust_vector else 'n'}_{c}" for c in ("RT" if planar else "RTN"))
        return rows + (("throttle",) if with_throttle and not self.is_thrust_vector else ())


LAWS: dict[str, LawInfo] = {}
"""The thrust-vector laws by the names problems and plans give them."""


def register_law(info: LawInfo) -> LawInfo:
    """Make ``info`` the law called ``info.name``; returns it."""
    if not isinstance(info, LawInfo):
        raise TypeError(f"register_law takes a LawInfo, got {type(info).__name__}")
    LAWS[info.name] = info
    return info


def law_info(name) -> LawInfo:
    """The law called ``name``; KeyError naming the registered laws when there is none."""
    try:
        return LAWS[name]
    except (KeyError, TypeError):
        raise KeyError(f"thrust law {name!r} is not registered; registered: {', '.join(LAWS)}") from None


def info_of(law) -> LawInfo:
    """The registered description of a law object (by its class)."""
    for info in LAWS.values():
        if type(law) is info.law_class:
            return info
    raise KeyError(f"{type(law).__name__} is not a registered thrust law; registered: {', '.join(LAWS)}")


register_law(
    LawInfo(
        "cone",
        ConeModel,
        THRUST_VECTOR,
        "thrust of magnitude a_c (r0/r)^k along any direction within max_cone_angle of the Sun line",
        "Mengali, Quarta & Janhunen (2008), as used by Toivanen & Janhunen (2009)",
        guidance=True,
    )
)
register_law(
    LawInfo(
        "flat",
        FlatSail,
        SAIL_NORMAL,
        "flat sail, F = 1/2 N L sigma u [r + (r . n) n] (attitude: the sail normal)",
        "Bassetto, Mengali & Quarta (2019), Eq. (7)",
        guidance=True,
    )
)
register_law(
    LawInfo(
        "shaped",
        ShapedSail,
        SAIL_NORMAL,
        "axisymmetric shaped sail with shape coefficients P and M",
        "Bassetto, Mengali & Quarta (2019), Eqs. (2)-(3)",
        (
            LawParameter("p_coefficient", "shape coefficient P of the thrust (1: flat)", 1.0, 0.0, 1.0),
            LawParameter("m_coefficient", "shape coefficient M of the torque (0: flat)", 0.0, 0.0, 1.0),
        ),
        guidance=True,
    )
)
register_law(
    LawInfo(
        "coned",
        ConedSail,
        SAIL_NORMAL,
        "coned sail with torque-free voltage modulation",
        "Toivanen & Janhunen (2017), Eqs. (22)-(24), (33), (37)-(38)",
        (LawParameter("force_ratio_k", "force ratio k of Eq. (22) at 1 au and full voltage", 0.1, 0.0, 1.0),),
        guidance=True,
    )
)

__all__ = [
    "CONTROLS",
    "LAWS",
    "NAVIGATION_MODES",
    "SAIL_NORMAL",
    "THRUST_VECTOR",
    "LawInfo",
    "LawParameter",
    "info_of",
    "law_info",
    "register_law",
]
