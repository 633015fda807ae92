"""The papers' physics of the E-sail, written once for symbolic (CasADi) and numeric (numpy) use.

The ground floor above the base modules (units, errors, backend): the plasma thrust law and mass
model (:mod:`~esail_opt.physics.thrust_law`), the radial scaling of the wind
(:mod:`~esail_opt.physics.solar_wind`), thrust-vector laws (:mod:`~esail_opt.physics.vectoring`,
:mod:`~esail_opt.physics.shaped_sail`, :mod:`~esail_opt.physics.coned_sail`), the one
control-to-acceleration mapping (:mod:`~esail_opt.physics.sail_thrust`), tether shapes
(:mod:`~esail_opt.physics.tether_shape`, :mod:`~esail_opt.physics.log_shape`), and the baseline designs.
"""
