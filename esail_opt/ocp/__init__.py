"""Minimum-time E-sail transfers by direct collocation (IPOPT through CasADi)."""
