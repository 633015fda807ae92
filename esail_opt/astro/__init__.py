"""Orbital mechanics: heliocentric equations of motion, Kepler arcs, equinoctial elements, ephemerides.

Above the physics layer and below the optimizer and the navigation: :mod:`~esail_opt.astro.dynamics`
(polar and Cartesian equations of motion, canonical units, the RTN frame),
:mod:`~esail_opt.astro.kepler`, :mod:`~esail_opt.astro.equinoctial` (modified equinoctial elements),
:mod:`~esail_opt.astro.ephemeris` (Standish mean elements of the planets, dates) and
:mod:`~esail_opt.astro.symbolic_ephemeris` (the same positions as CasADi expressions).
"""
