"""Synchronizer: a cone clutch that brings ring and hub to one speed, a translational detent,
and a dog clutch that then locks them; built from those blocks."""

from drivetrain.core import Composite, Rotational, SignalOut, Translational
from drivetrain.library.clutches._dog_teeth import (
    BACK_STOP, FAR, NEGATIVE, add_cone_clutch, add_detent_and_cone_linkage, add_dog_clutch,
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
    * the cone-clutch linkage: a massless slider held by a Translational Hard Stop
      [cone_stop] between 0 (or nowhere, without the back stop) and the cone clutch's
      ring-hub clearance z_c (mirrored for a negative travel direction); its position
      [position] is X2;
    * the modified Cone Clutch: a Cone Clutch [cone] between H (its B) and R (its F) whose
      normal force is the force of the cone linkage on its stop [normal], measured positive
      in the engaging direction (a pull counts as zero, as for the Cone Clutch).

    So, shifting: the linkage carries the cone ring with it through the detent until the cone
    faces meet at z_c; the detent then passes up to its peak force as normal force, and the
    cone's friction brings R and H together; a force beyond the peak force pushes S through
    the detent to the dog clutch, whose teeth enter once the slip is below the maximum
    engagement speed (and, with backlash, the teeth face the gaps), and engage beyond the
    tooth overlap.  X1 and X2 are the signed positions (the reference calls them magnitudes; for a
    negative travel direction they are negative, as for the Double-Sided Synchronizer).

    Choices where the reference is silent: the contact surface minimum diameter (100 mm) is the
    Cone Clutch's default; the threshold force defaults to 0 N (the cone's normal force falls
    through any positive threshold when the linkage passes the detent, and the Cone Clutch's
    torque steps there, which the consistent-state solve at that event cannot always
    follow); the stops act as spring and damper;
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
        gap = v["ring_hub_clearance_when_cone_clutch_disengaged"]
        behind = 0.0 if back == BACK_STOP else FAR
        if self.sign() > 0:
            add_detent_and_cone_linkage(c, self, gap, -behind, 1.0, cone_locked)
            normal = "normal.F"
        else:
            add_detent_and_cone_linkage(c, self, behind, -gap, -1.0, cone_locked)
            c.add("pull", "Gain", gain=-1.0)
            c.connect("normal.F", "pull.in")
            normal = "pull.out"
        add_cone_clutch(c, self, "cone", cone_locked)
        c.connect(normal, "cone.N")
        c.connect("dog.S", "detent.R")
        c.connect("dog.R", "cone.F")
        c.connect("dog.H", "cone.B")
        c.expose("S", "dog.S")
        c.expose("R", "dog.R")
        c.expose("H", "dog.H")
        c.expose("X1", "dog.X")
        c.expose("X2", "position.P")
