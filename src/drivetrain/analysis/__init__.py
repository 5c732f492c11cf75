"""Tools around simulation: sweeps, linearisation, fitting, FMU export and reports.

Each tool has its own module; ``drivetrain.sweep``, ``drivetrain.linearize`` and
``drivetrain.fit`` are imported from them on first use.
"""
