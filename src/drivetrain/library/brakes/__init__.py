"""Brakes and detents: loaded-contact friction with locking (stick-slip)."""
