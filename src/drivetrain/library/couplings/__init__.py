"""Couplings and drives: compliant shaft couplings."""
