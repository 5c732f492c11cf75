"""Clutches: friction clutches and synchronizers with locking (stick-slip) friction."""
