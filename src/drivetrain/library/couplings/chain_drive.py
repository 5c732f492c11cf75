"""Chain Drive: sprockets A and B joined by a roller chain with slack, stiffness and damping."""

import casadi as ca

from drivetrain.core import Choice, Component, Param, Rotational, rules

MAX_TENSION = {"maximum_tension": "specify_maximum_tension"}
SLACK, TAUT_POSITIVE, TAUT_NEGATIVE = 0, 1, -1
LABELS = {SLACK: "slack", TAUT_POSITIVE: "taut (x > S/2)", TAUT_NEGATIVE: "taut (x < -S/2)"}


class ChainDrive(Component):
    """Sprockets of pitch radii R_A and R_B (ports A, B) joined by a chain with slack S.

    The chain displacement x (state, starting at the chain initial displacement) moves with
    the difference of the pitch-line speeds, dx/dt = w_A R_A - w_B R_B.  Within the slack,
    |x| <= S/2, only the damping b acts; beyond it one leg is taut and the stiffness k acts on
    the overshoot:

        F = -k (x - S/2) - b dx/dt   (x > S/2)
        F = -b dx/dt                 (|x| <= S/2)
        F = -k (x + S/2) - b dx/dt   (x < -S/2)

    and the torques (through variables) are t_A = -F R_A + mu_A w_A, t_B = F R_B + mu_B w_B,
    mu_A and mu_B the sprockets' bearing viscous friction coefficients.  Both sprockets turn
    the same way (the chain is not crossed); the speed ratio is R_A / R_B.

    The force is continuous at the slack limits; they are zero crossings (the integrator
    steps onto them) and the mode ``mode`` (0 slack, 1 taut with x > S/2, -1 taut with
    x < -S/2) records each change as an event.  The chain tension |F| meeting the chain
    maximum tension stops the run with an error.  Energy: stored k (|x| - S/2)^2 / 2 beyond
    the slack; dissipated b (dx/dt)^2 + mu_A w_A^2 + mu_B w_B^2 (``power_dissipated``).
    Logged: ``x``, ``v`` (= dx/dt), ``f`` (= F, as the reference signs it).  The reference prints
    no rules; here radii and stiffness must be greater than zero, slack, damping and viscous
    coefficients at least zero; the initial displacement may lie outside the slack (a chain
    that starts stretched).
    """

    library = "couplings"
    ports = (Rotational("A", "sprocket A"), Rotational("B", "sprocket B"))
    parameters = (
        Param("sprocket_a_pitch_radius", 80.0, "mm", "Sprocket A pitch radius",
              rule=rules.positive()),
        Param("sprocket_b_pitch_radius", 40.0, "mm", "Sprocket B pitch radius",
              rule=rules.positive()),
        Param("chain_slack_length", 50.0, "mm", "Chain slack length", rule=rules.nonnegative()),
        Param("chain_initial_displacement", 0.0, "mm", "Chain initial displacement"),
        Param("chain_stiffness", 1e5, "N/m", "Chain stiffness", rule=rules.positive()),
        Param("chain_damping", 5.0, "N/(m/s)", "Chain damping", rule=rules.nonnegative()),
        Param("viscous_friction_coefficient_of_sprocket_a", 0.001, "N*m/(rad/s)",
              "Viscous friction coefficient of sprocket A", rule=rules.nonnegative()),
        Param("viscous_friction_coefficient_of_sprocket_b", 0.001, "N*m/(rad/s)",
              "Viscous friction coefficient of sprocket B", rule=rules.nonnegative()),
        Choice("maximum_tension", ("no_maximum_tension", "specify_maximum_tension"),
               "Maximum tension"),
        Param("chain_maximum_tension", 1e6, "N", "Chain maximum tension", rule=rules.positive(),
              visible=MAX_TENSION),
    )

    def build(self, b):
        p = b.p
        A, B = b.port("A"), b.port("B")
        R_A, R_B = p.sprocket_a_pitch_radius, p.sprocket_b_pitch_radius
        k, damping, half = p.chain_stiffness, p.chain_damping, p.chain_slack_length / 2
        x = b.state("x", "m", start="chain_initial_displacement")
        v = b.variable("v", "m/s")
        b.equation(v - (A.w * R_A - B.w * R_B))
        b.equation(b.der(x) - v)
        over = ca.if_else(x > half, x - half, ca.if_else(x < -half, x + half, 0.0))
        F = b.variable("f", "N")
        b.equation(F - (-k * over - damping * v))
        mu_A = p.viscous_friction_coefficient_of_sprocket_a
        mu_B = p.viscous_friction_coefficient_of_sprocket_b
        b.equation(A.t - (-F * R_A + mu_A * A.w))
        b.equation(B.t - (F * R_B + mu_B * B.w))
        loss = damping * v * v + mu_A * A.w * A.w + mu_B * B.w * B.w
        b.output("power_dissipated", loss, "W")
        b.energy(stored=0.5 * k * over * over, dissipated=loss)
        b.mode("mode", initial=self.initial_region(), labels=LABELS)
        b.zero_crossing(x - half, "upper slack limit")
        b.zero_crossing(x + half, "lower slack limit")
        if b.option("maximum_tension") == "specify_maximum_tension":
            limit = p.chain_maximum_tension
            b.fail_if(F - limit, "chain tension reached the chain maximum tension")
            b.fail_if(-F - limit, "chain tension reached the chain maximum tension")

    def _region(self, x, v, current):
        """The leg state at displacement x moving at v: beyond a slack limit the chain is taut;
        on a limit (within a small band, where an event leaves it) the direction of motion
        decides."""
        half = self.values["chain_slack_length"] / 2
        band = 1e-6 * max(half, 1e-3)
        if x > half + band:
            return TAUT_POSITIVE
        if x < -half - band:
            return TAUT_NEGATIVE
        upper, lower = x >= half - band, x <= -half + band
        if upper and v > 0:
            return TAUT_POSITIVE
        if lower and v < 0:
            return TAUT_NEGATIVE
        if (upper or lower) and v == 0:
            return current
        return SLACK

    def initial_region(self):
        return self._region(self.values["chain_initial_displacement"], 0.0, SLACK)

    def signature(self):
        # the initial mode is part of the compiled system: a changed region recompiles
        return super().signature() + (("initial_region", self.initial_region()),)

    def transition(self, state):
        current = int(state.mode("mode"))
        region = self._region(state["x"], state["v"], current)
        return {"mode": region} if region != current else None
