"""Data shipped with esail_opt (package data, found through :mod:`importlib.resources`)."""
