"""Gears that couple rotation and translation."""
