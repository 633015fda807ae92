"""Solar wind records at 1 au: observed (OMNI2, files or the embedded 1999-2018 record), synthetic, nominal.

Above the physics layer (whose :mod:`~esail_opt.physics.solar_wind` scales a wind with the Sun
distance) and beside :mod:`esail_opt.astro`: :mod:`~esail_opt.wind.omni` reads NASA's OMNI2 hourly
files and the embedded record, :mod:`~esail_opt.wind.synthetic` draws a calibrated synthetic wind,
:mod:`~esail_opt.wind.statistics` measures a record. The navigation layer flies plans through them.
"""
