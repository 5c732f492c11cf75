"""Engines: the generic internal combustion engine."""
