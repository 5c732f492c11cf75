"""Tire (Friction Parameterized): a tire that grips up to a static friction limit and slides with a
kinetic friction coefficient beyond it."""

from drivetrain.core import Choice, Composite, Param, Rotational, SignalIn, SignalOut, \
    Translational, rules
from drivetrain.library.tires._tire_contact import (
    ADVANCED_PARAMETERS, FRICTION_PARAMETERS, PRESSURE, ROLLING_RESISTANCE_NAMES, _TireContact,
    rolling_resistance_parameters, validate_friction)
from drivetrain.library.tires.rolling_resistance import RollingResistance

COMPLIANT = {"compliance": "specify_stiffness_and_damping"}
WITH_INERTIA = {"inertia": "specify_inertia_and_initial_velocity"}
SPECIFIED = {"rolling_resistance": "specify_rolling_resistance"}


class TireFrictionParameterized(Composite):
    """Tire on the axle A and the hub H that grips (traction) or slides (slip) on the road.

    Rolling radius r, normal force N (signal, positive pressing the tire onto the road),
    slip velocity V_sx = r*Omega - V_x (Omega = w_A, V_x the hub velocity).  In traction the
    tread does not slide: V_sx = 0, and the tire holds any longitudinal force |F_x| <
    mu_S * N.  When the force it must hold reaches mu_S * N the tire breaks loose and slides;
    the road then pushes the hub with F_x = mu_K * N * sign(V_sx) (forward when the wheel spins
    faster than it rolls) and brakes the axle with the torque r * F_x.  The tire regains traction
    when |V_sx| falls below the traction velocity tolerance (or V_sx changes sign).  mu_K is
    fixed or a table of the slip ratio kappa (a table of nonnegative slips is used at |kappa|,
    symmetric; one with negative slips at kappa itself).  Normal forces at or below the
    engagement threshold force are not applied: the tire then transmits nothing.  The output S is
    kappa = V_sx / |V_x|, for |V_x| <= V_th in the low-speed form 2 V_sx / (V_th + V_x^2 / V_th)
    of the Magic Formula tire; this block has no threshold of its own, so V_th is the traction
    velocity tolerance (the reference does not define its slip; this is our choice).

    The traction/slip decisions are the Fundamental Friction Clutch's state machine
    (``FrictionClutchBase``), translational.  "Tire is initially slipping" is the clutch's
    "unlocked" start: the state is decided at t = 0 (traction if |V_sx| is within the tolerance
    and N above the threshold).

    Built from inner blocks (variables logged as ``<tire>.<inner>.<name>``): ``wheel`` (Wheel
    and Axle, radius r: the tread speed r*Omega), ``contact`` (the stick-slip contact between
    the hub side and the tread: ``v`` = V_sx, ``f`` = force passed from the hub to the tread,
    i.e. -F_x, ``mode`` +1 spinning / 0 traction / -1 braking slide, ``normal_force``,
    ``power_dissipated``), optionally ``inertia`` (Inertia on A, tire inertia and initial
    velocity), ``spring`` and ``damper`` (longitudinal stiffness and damping, in parallel
    between H and the contact's hub side, deformation ``spring.x``) and ``rolling_resistance``
    (Rolling Resistance on H with the same normal force).  Each declares its own energy.  The
    slip output S is logged as ``<tire>.contact.S``.

    Without tire inertia the axle is massless: while the tire slides (and before the start
    decision, during which it transmits nothing) its motion must come from what drives it, so
    connect an inertia (driveline, engine) or a velocity source to A.
    """

    library = "tires"
    ports = (Rotational("A", "axle"), Translational("H", "hub"),
             SignalIn("N", "N", "normal force"), SignalOut("S", "1", "slip"))
    parameters = (
        (Param("rolling_radius", 0.30, "m", "Rolling radius", rule=rules.positive()),)
        + FRICTION_PARAMETERS
        + (
            Choice("compliance", ("no_compliance", "specify_stiffness_and_damping"),
                   "Compliance"),
            Param("longitudinal_stiffness", 1e6, "N/m", "Longitudinal stiffness",
                  rule=rules.positive(), visible=COMPLIANT),
            Param("longitudinal_damping", 1000.0, "N/(m/s)", "Longitudinal damping",
                  rule=rules.positive(), visible=COMPLIANT),
            Choice("inertia", ("no_inertia", "specify_inertia_and_initial_velocity"), "Inertia"),
            Param("tire_inertia", 1.0, "kg*m^2", "Tire inertia", rule=rules.positive(),
                  visible=WITH_INERTIA),
            Param("initial_velocity", 0.0, "rad/s", "Initial velocity", visible=WITH_INERTIA),
            Choice("rolling_resistance", ("no_rolling_resistance", "specify_rolling_resistance"),
                   "Rolling resistance", default="specify_rolling_resistance"),
        )
        + rolling_resistance_parameters(PRESSURE, visible=SPECIFIED)
        + ADVANCED_PARAMETERS
    )

    def validate(self):
        validate_friction(self)

    def _visible_values(self, names):
        return {name: self.values[name] for name in names if self.visible(name)}

    def compose(self, c):
        v = self.values
        c.add("wheel", "WheelAndAxle", wheel_radius=v["rolling_radius"])
        contact_names = [d.name for d in FRICTION_PARAMETERS + ADVANCED_PARAMETERS]
        c.add("contact", _TireContact, **self._visible_values(contact_names))
        c.connect("contact.F", "wheel.P")
        axle, hub = ["wheel.A"], []
        if v["inertia"] == "specify_inertia_and_initial_velocity":
            inertia = {"inertia": v["tire_inertia"]}
            if "initial_velocity" in self.explicit:
                inertia["initial_velocity"] = v["initial_velocity"]  # a must, as the user set it
            c.add("inertia", "Inertia", **inertia)
            axle.append("inertia.I")
        if v["compliance"] == "specify_stiffness_and_damping":
            c.add("spring", "TranslationalSpring", spring_rate=v["longitudinal_stiffness"])
            c.add("damper", "TranslationalDamper", damping_coefficient=v["longitudinal_damping"])
            c.connect("spring.C", "damper.C", "contact.B")
            hub += ["spring.R", "damper.R"]
        else:
            hub.append("contact.B")
        normal = ["contact.N"]
        if v["rolling_resistance"] == "specify_rolling_resistance":
            c.add("rolling_resistance", RollingResistance,
                  **self._visible_values(ROLLING_RESISTANCE_NAMES))
            hub.append("rolling_resistance.H")
            normal.append("rolling_resistance.N")
        # an exposed port that maps to several inner ports joins them only through an outer
        # connection, so the inner ports of one node are connected here as well
        for node in (axle, hub):
            if len(node) > 1:
                c.connect(*node)
        c.expose("A", axle[0])
        c.expose("H", hub[0])
        c.expose("N", *normal)
        c.expose("S", "contact.S")
