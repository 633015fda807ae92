"""Physical constants and unit conversions (SI).

CODATA 2018 values for the natural constants; IAU 2012 for the astronomical unit and IAU 2015
nominal solar mass parameter.
"""

import math

# Natural constants (CODATA 2018)
ELEMENTARY_CHARGE_C = 1.602176634e-19
PROTON_MASS_KG = 1.67262192369e-27
ELECTRON_MASS_KG = 9.1093837015e-31
VACUUM_PERMITTIVITY_F_M = 8.8541878128e-12
STANDARD_GRAVITY_M_S2 = 9.80665

# Astronomy
AU_M = 149_597_870_700.0  # IAU 2012 Resolution B2
MU_SUN_M3_S2 = 1.32712440018e20  # heliocentric gravitational parameter
DAY_S = 86_400.0
YEAR_S = 365.25 * DAY_S

# Conversions
RPH_RAD_S = 2.0 * math.pi / 3600.0  # one revolution per hour in rad/s
EV_J = ELEMENTARY_CHARGE_C  # one electronvolt in joules
PER_CM3_PER_M3 = 1.0e6  # one particle per cm^3 in m^-3
GRAM_FORCE_N = 1.0e-3 * STANDARD_GRAVITY_M_S2  # one gram-force in newtons


def deg(x_rad: float) -> float:
    """Radians to degrees."""
    return math.degrees(x_rad)


def rad(x_deg: float) -> float:
    """Degrees to radians."""
    return math.radians(x_deg)
