"""Planetary gear subcomponents: single meshes referred to a carrier."""
