"""Mechanical foundation blocks and physical-signal blocks (not in the block reference)."""
