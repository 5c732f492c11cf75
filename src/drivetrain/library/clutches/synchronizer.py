"""Synchronizer: a cone clutch that brings ring and hub to one speed, a translational detent,
and a dog clutch that then locks them; built from those blocks."""

from drivetrain.core import Composite, Rotational, SignalOut, Translational
from drivetrain.library.clutches._dog_teeth import (
    BACK_STOP, NEGATIVE, add_cone_clutch, add_detent_and_cone_linkage, add_dog_clutch,
    synchronizer_parameters, validate_synchronizer)

INITIAL_STATES = ("both_clutches_unlocked", "cone_clutch_locked", "both_clutches_locked")


class Synchronizer(Composite):
    """Synchronizer between the ring R and the hub H, shifted by the linkage S.

    Built as the reference describes it (inner names in brackets, logged as ``<block>.<inner>.*``):

    * a Dog Clutch [dog] between R (its ring R) and H (its hub H), its shift linkage on S:
      all the Dog Clutch tab and the dog-clutch entries of the Shift Linkages tab; its
      linkage position is X1;
    * a Translational Detent [detent] (by peak force and notch width), its slider on S, its
      case on the cone-clutch linkage;
    * the cone-clutch linkage: a massless slider between the detent and two Translational Hard
      Stops: the cone's seat [cone_stop] at the cone clutch's ring-hub clearance z_c and, with
      the back stop, [back_stop] at 0 (mirrored for a negative travel direction); its position
      [position] is X2;
    * the modified Cone Clutch: a Cone Clutch [cone] between H (its B) and R (its F) whose
      normal force is the force of the cone linkage on its seat [normal], positive when the
      linkage pushes onto the cone.  So in neutral the cone transmits no torque: the back
      stop's force never reaches it, and a seat that pulls as the linkage leaves it (its
      damping) counts as zero, as any negative N in the Cone Clutch.

    So, shifting: the linkage carries the cone ring with it through the detent until the cone
    faces meet at z_c; the detent then passes up to its peak force as normal force, and the
    cone's friction brings R and H together; a force beyond the peak force pushes S through
    the detent to the dog clutch, whose teeth enter once the slip is below the maximum
    engagement speed (and, with backlash, the teeth face the gaps), and engage beyond the
    tooth overlap.  X1 and X2 are the signed positions (the reference calls them magnitudes; for a
    negative travel direction they are negative, as for the Double-Sided Synchronizer).

    Choices where the reference is silent: the contact surface minimum diameter (100 mm) is the
    Cone Clutch's default; the threshold force defaults to 0 N (the cone then lets go where its
    normal force has vanished; with a positive threshold, where the force falls through it as
    the linkage passes the detent); the stops act as spring and damper (the reference has one
    stiffness and one damping for the cone-clutch ring stops: both stops take them);
    the shift linkages' viscous friction acts on S (in the Dog Clutch), and a zero value is
    passed on as 1e-9 N/(m/s) (the Dog Clutch's massless linkage needs a drag); the tab-named
    ``detent_viscous_friction_coefficient`` and ``shift_linkages_viscous_friction_coefficient``
    resolve the reference's two "Viscous friction coefficient" labels.  Initial states: the dog
    clutch starts engaged (locked) in ``both_clutches_locked``, the cone clutch locked in both
    locked states; the positions must then lie beyond the engagement thresholds (the reference's
    table).  The dog clutch's position is used as given (a must when set); the cone linkage's
    is made consistent with it: a cone that starts locked is seated on its stop where the
    detent presses it with the stop's force, F_d(x - x_c) = k_c (x_c - z_c) (z_c when the
    linkage is past the notch), and the detent starts deflected by x - x_c; both are guesses.
    Energy is declared by the inner blocks.

    Known limitation: with the default detent friction the consistent initialisation fails
    for the initial states with a clutch locked (the massless linkages make the start a
    nonlinear solve through the detent's steep friction that the initialiser does not
    converge on); the default ``both_clutches_unlocked`` start from 0 is not affected.
    """

    library = "clutches"
    ports = (Translational("S", "shift linkage"), Rotational("R", "ring shaft"),
             Rotational("H", "hub shaft"),
             SignalOut("X1", "m", "dog clutch shift linkage position"),
             SignalOut("X2", "m", "cone clutch shift linkage position"))
    parameters = synchronizer_parameters(True, INITIAL_STATES)

    def locks(self):
        state = self.values["initial_state"]
        return state == "both_clutches_locked", state != "both_clutches_unlocked"

    def sign(self):
        return -1.0 if self.values["linkage_travel_direction"] == NEGATIVE else 1.0

    def validate(self):
        dog, cone = self.locks()
        validate_synchronizer(self, dog, cone, self.sign())

    def compose(self, c):
        v = self.values
        dog_locked, cone_locked = self.locks()
        back = v["hard_stop_at_back_of_shift_linkage"]
        add_dog_clutch(c, self, "dog", v["linkage_travel_direction"], back,
                       v["shift_linkages_viscous_friction_coefficient"], dog_locked)
        add_cone_clutch(c, self, "cone", cone_locked)
        add_detent_and_cone_linkage(c, self, [("cone", self.sign())],
                                    0.0 if back == BACK_STOP else None, self.sign(), cone_locked)
        c.connect("dog.S", "detent.R")
        c.connect("dog.R", "cone.F")
        c.connect("dog.H", "cone.B")
        c.expose("S", "dog.S")
        c.expose("R", "dog.R")
        c.expose("H", "dog.H")
        c.expose("X1", "dog.X")
        c.expose("X2", "position.P")
