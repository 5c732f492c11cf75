"""Unidirectional Clutch: an ideal one-way (ring-hub) clutch."""

from types import SimpleNamespace

from drivetrain.core import Choice, Rotational
from drivetrain.library.clutches._friction_clutch import FrictionClutchBase

POSITIVE = "from_hub_to_ring_for_positive_rotation"
NEGATIVE = "from_hub_to_ring_for_negative_rotation"
# The reference has no velocity tolerance; the state machine's band only serves its break-away
# bookkeeping and the hysteresis of a free-wheeling slip's sign, so it is kept tiny: the slip
# is reset to zero from at most this value when the clutch locks.
TOLERANCE = 1e-9  # rad/s
# HOLD stands for "no limit" in the transmitting direction.  (The base lets the locked
# clutch go once the held torque is ONE_WAY_RELEASE past zero: see _friction_clutch.)
HOLD = 1e20     # N*m


class UnidirectionalClutch(FrictionClutchBase):
    """Ideal one-way clutch between the hub H and the ring R; slip w = w_H - w_R.

    ``from_hub_to_ring_for_positive_rotation`` (default): the clutch locks when the hub would
    overrun the ring (w reaching zero from below, or w >= 0 at the start: the slip is reset to
    zero) and then transmits the torque t from hub to ring that keeps w = 0; it unlocks, and
    transmits nothing, as soon as the ring is driven ahead of the hub (the torque it holds
    would have to pull: t < 0), after which w < 0.  ``..._for_negative_rotation`` is the mirror
    image: locked with w = 0 while the hub is held back against the ring (t <= 0), free with
    w > 0.  No friction, so no power is dissipated: free, t = 0; locked, w = 0.  (The release
    happens once the held torque is ONE_WAY_RELEASE = 1e-6 N*m past zero, and a lock from a
    free-wheeling slip within TOLERANCE = 1e-9 rad/s of zero: numerical margins.)

    Built on FrictionClutchBase as its one-way part alone (zero friction, never engaged): its
    base/follower are (H, R) for positive rotation and (R, H) for negative, so that the slip it
    forbids to go negative is w_R - w_H = -w, resp. w_H - w_R = w.  Logged: ``w`` (w_H - w_R),
    ``t`` (the torque passed from hub to ring, the through variable at H) and ``mode`` (1 free,
    0 locked or not yet decided at t = 0).  ``initial_state``: ``unlocked`` decides at the
    start from the initial slip, ``locked`` starts locked.
    """

    library = "clutches"
    ports = (Rotational("H", "hub"), Rotational("R", "ring"))
    across, through = "slip", "torque"   # FrictionClutchBase's own (internal) variables
    parameters = (
        Choice("transmission_direction", (POSITIVE, NEGATIVE), "Transmission direction"),
        Choice("initial_state", ("unlocked", "locked"), "Initial state"),
    )

    def is_one_way(self):
        return True

    def tolerance(self):
        return TOLERANCE

    def tolerance_symbol(self, b):
        return TOLERANCE

    def build(self, b):
        hub, ring = b.port("H"), b.port("R")
        positive = b.option("transmission_direction") == POSITIVE
        # the internal through variables are the torques at the mapped ports
        base, follower = (hub, ring) if positive else (ring, hub)
        self.build_friction(b, SimpleNamespace(slip=base.w, torque=base.t),
                            SimpleNamespace(slip=follower.w, torque=follower.t), log=False)
        b.output("w", hub.w - ring.w, "rad/s")
        b.output("t", hub.t, "N*m")

    def friction(self, b, w):
        # no friction; the one-way part holds any torque in the transmitting direction
        # (HOLD stands for no limit) and lets go below zero.  It is "engaged" (can lock)
        # always, so that the state machine tests locking at zero slip itself.
        return 0.0, HOLD, 0.0, 0.0, 1.0
