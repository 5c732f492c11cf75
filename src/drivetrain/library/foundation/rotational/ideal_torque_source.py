"""Ideal source of torque between ports R and C, commanded by a physical signal."""

from drivetrain.core import Component, Rotational, SignalIn


class IdealTorqueSource(Component):
    """Applies the torque S to R and -S to C: t_R = -S, t_C = S (through variables).

    With C grounded and S > 0 it accelerates an inertia on R forward.  Logs the commanded
    torque t = S and the relative velocity w = w_R - w_C; it supplies the power S * w.
    """

    library = "foundation/rotational"
    ports = (Rotational("R", "driven port"), Rotational("C", "reference port"),
             SignalIn("S", "N*m", "torque command"))

    def build(self, b):
        R, C, S = b.port("R"), b.port("C"), b.port("S").u
        t = b.variable("t", "N*m")
        w = b.variable("w", "rad/s")
        b.equation(t - S)
        b.equation(w - (R.w - C.w))
        b.equation(R.t + t)
        b.equation(C.t - t)
        b.energy(supplied=t * w)
