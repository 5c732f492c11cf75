"""Ideal velocity source between ports R and C."""

from drivetrain.core import Component, Param, SignalIn, Translational, rules


class IdealTranslationalVelocitySource(Component):
    """Imposes the relative velocity v = v_R - v_C commanded by the signal S, with whatever force
    that takes.

    With ``input_filter_time_constant`` tau = 0 the constraint is exact, v_R - v_C = S (a mass
    on R then needs the derivative of S, which the compiler obtains by differentiating the
    signal).  With tau > 0 the velocity follows S through a first-order lag,
    tau * dv/dt = S - v, so v is a state; it starts settled, v(0) = S(0) (as with tau = 0, so an
    explicitly set initial velocity elsewhere that differs is a conflict).  Whether tau is
    zero decides the structure, so switching between zero and non-zero recompiles; other
    values of tau do not.

    f is the force the source applies to the network at R, as for the force source:
    f_R = -f, f_C = +f; it is positive when the source pushes R forward.  The power supplied to
    the network is f * v.
    """

    library = "foundation/translational"
    ports = (Translational("R", "driven port"), Translational("C", "reference port"),
             SignalIn("S", "m/s", "velocity command"))
    parameters = (
        Param("input_filter_time_constant", 0.0, "s", "Input filter time constant",
              rule=rules.nonnegative()),
    )

    def filtered(self):
        return self.values["input_filter_time_constant"] > 0.0

    def signature(self):
        return super().signature() + (("filtered", self.filtered()),)

    def build(self, b):
        R, C, S = b.port("R"), b.port("C"), b.port("S").u
        f = b.variable("f", "N")
        if self.filtered():
            v = b.variable("v", "m/s")
            b.equation(b.p.input_filter_time_constant * b.der(v) - (S - v))
            b.initial(v - S, 0.0, must=True, label="filter state starts at the input S(0)")
        else:
            v = b.variable("v", "m/s")
            b.equation(v - S)
        b.equation(v - (R.v - C.v))
        b.equation(R.f + f)
        b.equation(C.f - f)
        b.energy(supplied=f * v)
