"""Minimum-time E-sail transfers by direct collocation (IPOPT through CasADi).

Above :mod:`esail_opt.physics` and :mod:`esail_opt.astro`; knows nothing of navigation. The path of
a solve: :mod:`~esail_opt.ocp.problem` (the TOML schema) and :mod:`~esail_opt.ocp.catalog` (shipped
problems) -> :mod:`~esail_opt.ocp.model` (dynamics and control limits) and
:mod:`~esail_opt.ocp.boundary` (endpoints) -> :mod:`~esail_opt.ocp.guess` (initial values) ->
:mod:`~esail_opt.ocp.transcription` and :mod:`~esail_opt.ocp.nlp` (collocation, IPOPT) ->
:mod:`~esail_opt.ocp.phases` (thrust/coast structure) and :mod:`~esail_opt.ocp.mesh` (error
estimate) -> :mod:`~esail_opt.ocp.solve` (the driver) -> :mod:`~esail_opt.ocp.solution`.
"""
