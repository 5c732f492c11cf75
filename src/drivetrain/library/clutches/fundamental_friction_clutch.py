"""Fundamental Friction Clutch: friction torques given as signals."""

import casadi as ca

from drivetrain.core import Choice, Param, SignalIn, SignalOut, rules
from drivetrain.library.clutches._friction_clutch import FrictionClutchBase


ENGAGED_TORQUE = 1e-12  # N*m


class FundamentalFrictionClutch(FrictionClutchBase):
    """Friction clutch driven by its kinetic torque tK and static limits t+ and t- (signals).

    Slip w = w_F - w_B (output S), mode M (+1 forward, 0 locked or initial unlocked, -1
    reverse).  Slipping: t = -M * max(tK, 0), the torque passed from B to F opposing the slip.
    Locked (needs tK > 0 and |w| <= tolerance or a slip reversal): w = 0, held while
    t- < t < t+.  Unidirectional: a one-way clutch in parallel keeps w >= 0.  The state machine
    is FrictionClutchBase's; dissipated power |w * tK| while slipping, zero while locked.
    """

    library = "clutches"
    ports = FrictionClutchBase.ports + (
        SignalIn("tK", "N*m", "kinetic friction torque (>= 0)"),
        SignalIn("t+", "N*m", "static friction upper limit (> 0)"),
        SignalIn("t-", "N*m", "static friction lower limit (< 0)"),
        SignalOut("S", "rad/s", "slip w_F - w_B"),
        SignalOut("M", "1", "mode"),
    )
    mode_port = "M"
    parameters = (
        Choice("directionality", ("bidirectional", "unidirectional"), "Directionality"),
        Param("clutch_velocity_tolerance", 0.001, "rad/s", "Clutch velocity tolerance",
              rule=rules.positive()),
        Choice("initial_state", ("unlocked", "locked"), "Initial state"),
    )

    def is_one_way(self):
        return self.values["directionality"] == "unidirectional"

    def friction(self, b, w):
        b.equation(b.port("S").u - w)
        tau_k = ca.fmax(b.port("tK").u, 0.0)
        # engaged when tK > 0; the tiny offset keeps the event function from being exactly
        # zero while tK is zero
        return tau_k, b.port("t+").u, b.port("t-").u, 0.0, b.port("tK").u - ENGAGED_TORQUE
