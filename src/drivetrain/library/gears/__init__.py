"""Gears: fixed-ratio couplings of shafts, with optional meshing and viscous losses."""
