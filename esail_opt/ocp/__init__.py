"""E-sail transfers by direct collocation (IPOPT through CasADi).

Above :mod:`esail_opt.physics` and :mod:`esail_opt.astro`; knows nothing of navigation. The path of
a solve: :mod:`~esail_opt.ocp.problem` (the schema, :mod:`~esail_opt.ocp.schema`) and
:mod:`~esail_opt.ocp.catalog` (shipped problems) -> :mod:`~esail_opt.ocp.model` (dynamics and control
limits of the registered law) and :mod:`~esail_opt.ocp.endpoints` (the registered endpoint kinds) ->
:mod:`~esail_opt.ocp.guess` (initial values) -> :mod:`~esail_opt.ocp.transcription` (its grid) and
:mod:`~esail_opt.ocp.nlp` (the named layout, :mod:`~esail_opt.ocp.layout`; the objective,
:mod:`~esail_opt.ocp.objectives`; built NLPs kept in :mod:`~esail_opt.ocp.nlp_cache`) ->
:mod:`~esail_opt.ocp.phases` (thrust/coast structure) and :mod:`~esail_opt.ocp.mesh` (error
estimate) -> :mod:`~esail_opt.ocp.solve` (the driver) -> :mod:`~esail_opt.ocp.solution`.
"""
