"""The friction-clutch state machine that every locking-friction block shares.

Ports B (base) and F (follower).  Slip ``w = w_F - w_B``; ``t`` is the torque passed from B to F
(positive when it accelerates F forward), so the through variables are ``t_B = t`` and
``t_F = -t``.  A subclass supplies, through ``friction(b, w)``, four expressions: the kinetic
(contact) friction torque magnitude tau_K >= 0, the static limits tau_S+ > 0 > tau_S-, the
viscous drag torque and an engagement margin (> 0 when the clutch can lock: tau_K > 0, or
pressure above threshold).  A clutch that is not engaged holds no static torque: its limits are
zero then.

The discrete ``state``: +1 slipping forward (w > 0), 0 locked, -1 slipping in reverse, and 2
"initial unlocked" (slipping with no direction yet, only before the decision at the start).  The
mode signal M (the reference's table) is the state, with 0 for initial unlocked.  While slipping,
t = -state * tau_K - drag: the friction opposes the slip.  While locked, the velocity constraint
w = 0 holds (its differentiated form in the equations, the velocity form by projection when the
clutch locks) and t is its reaction.

Transitions, decided on one consistent state at each event (``transition``):

- locking needs engagement and either |w| <= velocity tolerance (entering the band from outside)
  or a sign change of w while slipping; a sign change without engagement keeps slipping, with M
  following the sign of the slip once it is beyond the band (a hysteresis against round-off);
- a locked clutch stays locked while tau_S- < t < tau_S+; outside it breaks away in the
  direction the torque demands (t above tau_S+: the follower lags, reverse; below tau_S-:
  forward), and returns to locked if the relative acceleration then points the other way;
- just after a break-away the slip is inside the band: no lock test until it leaves the band
  (flag ``breakaway``), except the acceleration check above;
- initial state ``unlocked`` decides locked / forward / reverse at the start; ``locked`` starts
  locked with no test;
- a lock that other locks or gear paths already impose (state 3, "locked by others") carries no
  torque and adds no constraint; the lock that held first carries the torque, and when it lets
  go the other takes over (Runtime.share_redundant_locks tests this at every event).  The
  others must hold its slip still: a one-way part whose slip they drive forward lets go, one
  they drive backward claims the torque (the others are relieved first); a bidirectional lock
  whose slip they drive (both sides prescribed) is an error.

Unidirectional clutches add a one-way clutch in parallel: the slip may not become negative; the
one-way part locks at zero slip whatever tau_K is and holds any torque that would drive the slip
negative (it lets go when the torque it carries would push the slip forward).
"""

import casadi as ca

from drivetrain.core import Component, Rotational
from drivetrain.errors import InitializationError

LOCKED, FORWARD, REVERSE, INITIAL, SHARED = 0, 1, -1, 2, 3
BAND_EDGE = 1e-6  # relative width of the edge of the velocity band where events are located
ROUND_OFF_ACCELERATION = 1e-9  # rad/s^2 (m/s^2): slip accelerations below this are round-off
# the relative round-off of a slip acceleration that other locks hold at zero: the consistent
# state after an event meets their constraints only to the solver's tolerance
SHARED_ROUND_OFF = 1e-6
# The torque (force) a locked one-way part may carry past its limit before it lets go.  Not
# exactly zero: a one-way lock that starts carrying no torque (at rest at t = 0) must see its
# release as a sign change of its event function, and the integrator's error in the held
# torque near the release must not make the release and re-lock alternate.
ONE_WAY_RELEASE = 1e-6  # N*m (N)
STATE_LABELS = {LOCKED: "locked", FORWARD: "forward", REVERSE: "reverse",
                INITIAL: "initial unlocked", SHARED: "locked by others"}


class FrictionClutchBase(Component):
    """Shared equations and state machine of the friction clutches (not a block itself).

    Rotational by default; a translational block sets ``ports`` to two Translational ports and
    ``across, through = "v", "f"`` (slip ``w`` is then in m/s and ``t`` in N)."""

    ports = (Rotational("B", "base"), Rotational("F", "follower"))
    across, through = "w", "t"
    unidirectional = False      # subclasses with a directionality option override is_one_way()
    mode_port = None            # name of the signal output carrying the mode, if any

    def is_one_way(self):
        return self.unidirectional

    def starts_locked(self):
        return self.values.get("initial_state") == "locked"

    tolerance_parameter = "clutch_velocity_tolerance"  # the velocity tolerance's parameter

    def tolerance(self):
        return self.values[self.tolerance_parameter]

    def tolerance_symbol(self, b):
        return b.parameter(self.tolerance_parameter)

    def friction(self, b, w):
        """Return (tau_K, tau_S_plus, tau_S_minus, drag, engagement) expressions."""
        raise TypeError(f"{type(self).__name__} declares no friction")

    def build(self, b):
        self.build_friction(b, b.port("B"), b.port("F"))

    def build_friction(self, b, B, F, *, log=True, dissipation="power_dissipated"):
        """The clutch between B and F: objects with the ``across`` and ``through`` attributes
        (ports, or, for a block that uses the clutch as one of its parts, the velocities and
        the clutch's shares of its port torques).  ``log``: whether the slip and torque
        variables are logged; ``dissipation``: the name of the logged dissipated power.
        Returns the dissipated power."""
        domain = self.ports[0].domain
        speed_unit, force_unit = domain.across_unit, domain.through_unit
        w_B, w_F = getattr(B, self.across), getattr(F, self.across)
        w = b.variable(self.across, speed_unit, log=log)
        b.equation(w - (w_F - w_B))
        t = b.variable(self.through, force_unit, log=log)
        b.equation(getattr(B, self.through) - t)
        b.equation(getattr(F, self.through) + t)
        state = b.mode("state", LOCKED if self.starts_locked() else INITIAL, labels=STATE_LABELS,
                       log=False)
        breakaway = b.mode("breakaway", 0, log=False)
        tau_k, tau_plus, tau_minus, drag, engagement = self.friction(b, w)
        # a clutch that is not engaged holds no static torque either
        tau_plus = ca.if_else(engagement > 0, tau_plus, 0.0)
        tau_minus = ca.if_else(engagement > 0, tau_minus, 0.0)
        if self.is_one_way():
            tau_minus = tau_minus - ONE_WAY_RELEASE
        locked = state == LOCKED
        # the mode signal M: 0 for initial unlocked and for a lock that others carry
        direction = ca.if_else(ca.logic_or(state == INITIAL, state == SHARED), 0.0, state)
        slipping_torque = -direction * tau_k - drag
        b.constraint("lock", w_F - w_B, force_unit, active=locked, otherwise=t - slipping_torque,
                     reaction=False)
        tolerance = self.tolerance_symbol(b)
        b.output("a", b.der(w_F) - b.der(w_B), f"({speed_unit})/s", log=False)
        # the size of the two sides' accelerations: how much round-off there is in a
        b.output("a_scale", ca.fabs(b.der(w_F)) + ca.fabs(b.der(w_B)), f"({speed_unit})/s",
                 log=False)
        b.output("tau_k", tau_k, force_unit, log=False)
        b.output("tau_plus", tau_plus, force_unit, log=False)
        b.output("tau_minus", tau_minus, force_unit, log=False)
        b.output("engagement", engagement, "1", log=False)
        dissipated = ca.if_else(locked, 0.0, -t * w)
        b.output(dissipation, dissipated, "W")
        if self.mode_port:
            b.equation(b.port(self.mode_port).u - direction)
        else:
            b.output("mode", direction, "1")
        # an engaged clutch tests locking when the slip changes sign; a disengaged one only
        # follows the sign of its slip, once the slip is past the band on the other side (so
        # that a slip that is zero but for round-off does not make M flicker)
        reversal = ca.if_else(engagement > 0, w, w + direction * tolerance)
        band = ca.fabs(w) - tolerance
        # just after a break-away the slip sits at zero, where its sign is round-off: the
        # events are its leaving the band ahead (the break-away done) and, if it turns back,
        # behind; each crossed once by a slip that passes the band however fast
        breaking_away = breakaway == 1
        reversal = ca.if_else(breaking_away, w * direction + tolerance, reversal)
        band = ca.if_else(breaking_away, w * direction - tolerance, band)
        shared = state == SHARED  # no event of its own: the runtime re-tests it at every event
        # a locked one-way part holds any torque above its lower limit: no upper limit
        upper = 1.0 if self.is_one_way() else t - tau_plus
        b.zero_crossing(ca.if_else(shared, 1.0, ca.if_else(locked, upper, reversal)),
                        "slip reversal / upper static limit")
        b.zero_crossing(ca.if_else(shared, 1.0,
                                   ca.if_else(locked, t - tau_minus, band)),
                        "velocity band / lower static limit")
        b.zero_crossing(engagement, "engagement")
        b.energy(dissipated=dissipated)
        return dissipated

    # ---- the state machine -------------------------------------------------------------
    # a lock whose constraint the others already impose is "locked by others": no constraint,
    # no torque (the runtime decides this, see Runtime.share_redundant_locks)
    carry_modes = {"state": LOCKED}
    share_modes = {"state": SHARED}

    def holds_lock(self, mode):
        return mode("state") in (LOCKED, SHARED)

    def slip_capacity(self, state):
        """The torque it passes while slipping, its kinetic friction: of locks that break away
        together, the one with the least slips (Runtime.hold_simultaneous_breakaways)."""
        return state["tau_k"]

    def mode_quantities(self, state):
        """(what, value, unit) of the quantities its state machine decides on."""
        domain = self.ports[0].domain
        return [("slip", state[self.across], domain.across_unit),
                ("torque" if self.through != "f" else "force", state[self.through],
                 domain.through_unit),
                ("engagement", state["engagement"], "")]

    def transition(self, state):
        mode = int(state.mode("state"))
        if mode == SHARED:
            return self._when_locked_by_others(state)
        if mode == INITIAL:
            return self._initial(state)
        if mode == LOCKED:
            return self._when_locked(state)
        return self._when_slipping(state, mode)

    def _when_locked_by_others(self, state):
        # the others impose the lock only if they keep the slip from accelerating.  A one-way
        # part lets a slip that they drive forward go (its free direction); one they drive
        # backward it holds itself: it claims the torque, and the runtime relieves the others
        # first (one of them may then let go in its own free direction).  A bidirectional lock
        # whose slip they drive (both sides' motions prescribed) no clutch can hold
        a = state["a"]
        if not self._engaged(state):
            # no longer engaged (its normal force gone), it holds nothing: it slips with them
            return {"state": _sign(state[self.across], a), "breakaway": 1}
        if abs(a) <= ROUND_OFF_ACCELERATION + SHARED_ROUND_OFF * state["a_scale"]:
            return None
        if self.is_one_way():
            return {"state": FORWARD, "breakaway": 1} if a > 0 else {"state": LOCKED}
        raise InitializationError(
            f"{self.where()}: locks at t = {state.t:g} s between motions that other blocks "
            f"prescribe (its slip accelerates at {a:g} ({self.ports[0].domain.across_unit})/s "
            "whatever torque it carries); no clutch can hold that: let one side move freely "
            "(an inertia instead of a velocity source)")

    def _engaged(self, state):
        return state["engagement"] > 0

    def _initial(self, state):
        w = state[self.across]
        if self._engaged(state) and abs(w) <= self.tolerance():
            return {"state": LOCKED}
        if self.is_one_way() and w <= 0:
            return {"state": LOCKED}
        return {"state": _sign(w, state["a"])}

    def _when_locked(self, state):
        t = state[self.through]
        if self.is_one_way():
            # the one-way part holds any torque that would make the follower lag (t above its
            # release limit); it lets go when the torque pushes the follower forward, reaching
            # the limit included: an event located exactly on the limit (a torque ramp, where
            # regula falsi is exact) must release, as the event function stays at zero after it
            if t <= state["tau_minus"]:
                return {"state": FORWARD, "breakaway": 1}
            return None
        if state["tau_minus"] < t < state["tau_plus"]:
            return None
        return {"state": REVERSE if t >= state["tau_plus"] else FORWARD, "breakaway": 1}

    def _when_slipping(self, state, mode):
        w, a = state[self.across], state["a"]
        # events sit on the band's edge: there, the slip counts as inside only while it moves
        # inwards (entering), not when it is leaving
        tolerance = self.tolerance()
        inside = abs(w) < tolerance * (1 - BAND_EDGE) or (
            abs(w) <= tolerance * (1 + BAND_EDGE) and w * a < 0)
        engaged = self._engaged(state)
        if state.mode("breakaway"):
            # the flag ends where the slip leaves the band; a slip outside it that still moves
            # towards zero (a one-way part let go while the others drove its slip back up
            # through zero) keeps it
            if abs(w) >= tolerance * (1 - BAND_EDGE) and w * a >= 0:
                return {"breakaway": 0}
            # an acceleration that is zero but for round-off (the slip held by another lock)
            # does not count as pointing back
            if (engaged or self.is_one_way()) and a * mode < -ROUND_OFF_ACCELERATION:
                return {"state": LOCKED, "breakaway": 0}
            return None
        crossed = w * mode < 0
        if self.is_one_way() and w <= 0:
            return {"state": LOCKED}
        if engaged and (inside or crossed):
            return {"state": LOCKED}
        if w * mode <= -self.tolerance() * (1 - 1e-9):
            return {"state": -mode}
        return None


def _sign(w, a):
    if w > 0:
        return FORWARD
    if w < 0:
        return REVERSE
    return REVERSE if a < 0 else FORWARD
