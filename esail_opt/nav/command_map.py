"""Thrust-vector commands flown by any sail law: the attitude and throttle that give a command, and the commands a law can give.

The closed-loop guidance (:mod:`esail_opt.nav.guidance`) plans in thrust-vector space: a command w
is the propulsive acceleration in RTN in units of a_c (r0/r)^k, the cone model's own control. A
sail-normal law (flat, shaped, coned; :data:`esail_opt.physics.laws.SAIL_NORMAL`) gives, at pitch
alpha (the angle of its normal n from the Sun line R), a thrust in the plane of R and n at the thrust
angle psi(alpha) and of relative size m(alpha). :class:`CommandMap` tabulates psi and m at r0 and full
throttle, on the branch where psi grows with alpha (up to the law's largest thrust angle, e.g.
19.47 deg at 54.74 deg of pitch for the flat sail, Bassetto et al. 2019 Eq. 7) and up to the largest
pitch the plan itself flies (a plan carries no pitch limit; the guidance commands no attitude the plan
did not use). A command w is then flown at the pitch whose thrust angle is w's, turned about R into
w's plane, at the throttle |w| / m(alpha); the commands the law can give are those within the
largest thrust angle whose length is at most m(psi) times the throttle available.

For the cone model (Mengali et al. 2008) the map is the identity: psi = alpha up to its cone, m = 1.
For the coned sail (Toivanen & Janhunen 2017) psi and m also change with the force ratio k (the
voltage and the Sun distance); the table at r0 and full voltage is then the onboard model, and the
difference is a thrust-model error of the flight.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from esail_opt.physics.laws import info_of
from esail_opt.units import AU_M

PITCH_SAMPLES = 1801
LARGEST_PITCH_RAD = math.radians(89.0)


@dataclass(frozen=True)
class CommandMap:
    """Thrust angle psi and relative size m against the pitch of a law (tables; see the module docstring)."""

    law: object
    pitch_rad: np.ndarray  # increasing, from 0
    angle_rad: np.ndarray  # psi(alpha), increasing
    size: np.ndarray  # m(alpha) = |a| / (a_c (r0/r)^k) at full throttle

    @property
    def thrust_vector(self) -> bool:
        return info_of(self.law).is_thrust_vector

    @property
    def max_angle_rad(self) -> float:
        return float(self.angle_rad[-1])

    def size_at(self, angle_rad):
        """The relative thrust m at a thrust angle (the largest |w| at full throttle there)."""
        return np.interp(np.minimum(angle_rad, self.max_angle_rad), self.angle_rad, self.size)

    def pitch_at(self, angle_rad):
        """The pitch that gives a thrust angle (the map's inverse on its branch)."""
        return np.interp(np.minimum(angle_rad, self.max_angle_rad), self.angle_rad, self.pitch_rad)

    def project(self, w: np.ndarray, cap) -> np.ndarray:
        """The nearest command (3, ...) within the law's thrust angle, at most cap m(psi) long (cap: number or of w[0]'s shape)."""
        side = np.sqrt(w[1] ** 2 + w[2] ** 2)
        cos_c, sin_c = math.cos(self.max_angle_rad), math.sin(self.max_angle_rad)
        out = w.copy()
        outside = side * cos_c > sin_c * w[0] + 1e-15  # also every command with a sunward component
        along = np.maximum(w[0] * cos_c + side * sin_c, 0.0)  # onto the cone's surface, in the (R, side) plane
        scale = np.where(side > 0, along * sin_c / np.maximum(side, 1e-300), 0.0)
        out[0] = np.where(outside, along * cos_c, w[0])
        out[1] = np.where(outside, w[1] * scale, w[1])
        out[2] = np.where(outside, w[2] * scale, w[2])
        norm = np.sqrt(np.sum(out**2, axis=0))
        angle = np.arctan2(np.sqrt(out[1] ** 2 + out[2] ** 2), np.maximum(out[0], 1e-300))
        largest = np.asarray(cap) * self.size_at(angle)
        return out * np.minimum(1.0, largest / np.maximum(norm, 1e-300))

    def attitude(self, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The attitude (3, n: the cone model's unit thrust direction, or the sail normal) and throttle (n) of commands w."""
        w = np.asarray(w, dtype=float)
        norm = np.linalg.norm(w, axis=0)
        side = np.hypot(w[1], w[2])
        angle = np.arctan2(side, np.maximum(w[0], 1e-300))
        pitch = self.pitch_at(angle)
        # the azimuth about R of the command (a command along R, or a coast, keeps the T axis)
        c_az = np.where(side > 1e-300, w[1] / np.maximum(side, 1e-300), 1.0)
        s_az = np.where(side > 1e-300, w[2] / np.maximum(side, 1e-300), 0.0)
        n = np.stack([np.cos(pitch), np.sin(pitch) * c_az, np.sin(pitch) * s_az])
        throttle = np.where(norm > 1e-12, norm / self.size_at(angle), 0.0)
        return n, throttle


def command_of(law, acceleration_rtn_m_s2: np.ndarray, r_m: np.ndarray) -> np.ndarray:
    """The thrust-vector command (3, n) of an acceleration (RTN, m/s^2) at Sun distances r_m: a / (a_c (r0/r)^k)."""
    r0 = getattr(law, "reference_distance_m", AU_M)
    unit = law.characteristic_acceleration_m_s2 * (r0 / np.asarray(r_m)) ** law.radial_exponent
    return np.asarray(acceleration_rtn_m_s2) / unit


def command_map(law, plan_pitch_rad: float | None = None) -> CommandMap:
    """The command map of a law; ``plan_pitch_rad``: the largest pitch the plan flies (sail-normal laws)."""
    if info_of(law).is_thrust_vector:
        cone = float(law.max_cone_angle_rad)
        return CommandMap(law, np.array([0.0, cone]), np.array([0.0, cone]), np.ones(2))
    pitch = np.linspace(0.0, LARGEST_PITCH_RAD, PITCH_SAMPLES)
    r0 = getattr(law, "reference_distance_m", AU_M)
    unit = law.characteristic_acceleration_m_s2
    acc = (
        np.array(
            [
                np.asarray(law.acceleration_rtn(np.array([math.cos(a), math.sin(a), 0.0]), 1.0, r0), dtype=float)
                for a in pitch
            ]
        ).T
        / unit
    )
    angle = np.arctan2(acc[1], acc[0])
    size = np.hypot(acc[0], acc[1])
    last = int(np.argmax(angle))  # the branch on which the thrust angle grows with the pitch
    if plan_pitch_rad is not None:
        last = min(last, int(np.searchsorted(pitch, plan_pitch_rad, side="right")))
    last = max(last, 1)
    keep = slice(0, last + 1)
    angle_k = np.maximum.accumulate(angle[keep])  # strictly a table of an increasing function
    return CommandMap(law, pitch[keep], angle_k, size[keep])


__all__ = ["CommandMap", "command_map", "command_of"]
