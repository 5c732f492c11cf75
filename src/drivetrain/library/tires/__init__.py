"""Tires and vehicles: tire models, rolling resistance and the two-axle vehicle body."""
