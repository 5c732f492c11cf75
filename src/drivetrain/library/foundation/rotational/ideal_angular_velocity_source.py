"""Ideal source of angular velocity between ports R and C, commanded by a physical signal."""

from drivetrain.core import Component, Param, Rotational, SignalIn, rules


class IdealAngularVelocitySource(Component):
    """Imposes the relative angular velocity w = w_R - w_C given by the signal S (rad/s).

    * ``input_filter_time_constant`` tau = 0: w = S.  The compiler's index reduction
      differentiates S symbolically where the network needs dw/dt (an inertia on R).
    * tau > 0: w = w_f, with the first-order filter state w_f: tau * d(w_f)/dt = S - w_f,
      starting at w_f(0) = S(0) (the filter starts settled, so w(0) = S(0) as with tau = 0; an
      explicitly set initial velocity elsewhere that differs is a conflict).

    Whether tau is zero decides which equations exist (a structural decision): changing tau
    between zero and non-zero recompiles the model, other changes of tau do not.
    t is the torque the source applies, with the sign convention of IdealTorqueSource:
    t_R = -t, t_C = t (through variables), so t > 0 drives R forward relative to C.  The source
    supplies the power t * w.
    """

    library = "foundation/rotational"
    ports = (Rotational("R", "driven port"), Rotational("C", "reference port"),
             SignalIn("S", "rad/s", "angular velocity command"))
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
        t = b.variable("t", "N*m")
        w = b.variable("w", "rad/s")
        b.equation(w - (R.w - C.w))
        if b.value("input_filter_time_constant") > 0.0:
            w_f = b.variable("w_f", "rad/s")
            b.equation(b.p.input_filter_time_constant * b.der(w_f) - (S - w_f))
            b.initial(w_f - S, 0.0, must=True, label="filter state starts at the input S(0)")
            b.equation(w - w_f)
        else:
            b.equation(w - S)
        b.equation(R.t + t)
        b.equation(C.t - t)
        b.energy(supplied=t * w)
