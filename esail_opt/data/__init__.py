"""Package data of esail_opt (found through :mod:`importlib.resources`): the compact OMNI2 1999-2018
hourly record, ``omni2_1999_2018.npz``, with its provenance in ``omni2_1999_2018.json``."""
