"""Double-Sided Synchronizer: a ring between two hubs, each side with a cone clutch and a dog
clutch, one detent in the middle; built from those blocks."""

from drivetrain.core import Composite, Rotational, SignalOut, Translational
from drivetrain.library.clutches._dog_teeth import (
    NEGATIVE, NO_BACK_STOP, POSITIVE, add_cone_clutch, add_detent_and_cone_linkage,
    add_dog_clutch, synchronizer_parameters, validate_synchronizer)

INITIAL_STATES = ("cone_clutch_a_and_dog_clutch_a_locked", "cone_clutch_a_locked",
                  "all_clutches_unlocked", "cone_clutch_b_locked",
                  "cone_clutch_b_and_dog_clutch_b_locked")


class DoubleSidedSynchronizer(Composite):
    """Double-sided synchronizer: S shifted negative couples the ring R to hub A (HA),
    positive to hub B (HB); in between (|x| below the cone clutch clearance) it is neutral.

    Built from (inner names in brackets, logged as ``<block>.<inner>.*``):

    * two Dog Clutches on the common shift linkage S: [dog_a] between R and HA engaged by a
      negative displacement, [dog_b] between R and HB engaged by a positive one; neither has
      a back stop (each side's retracted position is the other side's travel); each carries
      half of the shift linkages' viscous friction, so S feels all of it once; X1 is the
      linkage position (negative towards A: -(z_gap + h) fully engaged with A);
    * one Translational Detent [detent] between S and the cone linkage, a massless slider
      between the two cones' seats, Translational Hard Stops [cone_stop_a] at -z_c and
      [cone_stop_b] at +z_c (z_c the cone clutch clearance); its position [position] is X2;
    * two Cone Clutches, [cone_a] between HA and R and [cone_b] between HB and R, each pressed
      by the force of the linkage on its own seat ([normal_a], [normal_b]), positive when the
      linkage pushes onto that cone: neither cone ever sees the other's seat force, and a seat
      that pulls as the linkage leaves it counts as zero.

    The reference's description of the assembly mentions "two modified Dog Clutch blocks" where
    the schematic and the text mean two modified Cone Clutches; that is what is built.  Other
    choices (thresholds, the tab-named viscous friction coefficients, the zero-drag case) are
    as for the Synchronizer; see its docstring.  Initial states: A states need negative
    positions beyond the engagement thresholds, B states positive ones, and with all
    clutches unlocked both positions must be within the thresholds on either side; the cone
    linkage starts seated as for the Synchronizer, with the same known limitation for
    locked initial states.  Energy is declared by the inner blocks.
    """

    library = "clutches"
    ports = (Translational("S", "shift linkage"), Rotational("R", "ring shaft"),
             Rotational("HA", "hub shaft A"), Rotational("HB", "hub shaft B"),
             SignalOut("X1", "m", "dog clutch shift linkage position"),
             SignalOut("X2", "m", "cone clutch shift linkage position"))
    parameters = synchronizer_parameters(False, INITIAL_STATES)

    def locks(self):
        """(dog locked, cone locked, side: -1 A, +1 B, 0 none)."""
        state = self.values["initial_state"]
        index = INITIAL_STATES.index(state)
        side = (-1.0, -1.0, 0.0, 1.0, 1.0)[index]
        return index in (0, 4), index != 2, side

    def validate(self):
        dog, cone, side = self.locks()
        validate_synchronizer(self, dog, cone, side)

    def compose(self, c):
        v = self.values
        dog, cone, side = self.locks()
        drag = v["shift_linkages_viscous_friction_coefficient"] / 2.0
        add_dog_clutch(c, self, "dog_a", NEGATIVE, NO_BACK_STOP, drag, dog and side < 0)
        add_dog_clutch(c, self, "dog_b", POSITIVE, NO_BACK_STOP, drag, dog and side > 0)
        add_cone_clutch(c, self, "cone_a", cone and side < 0)
        add_cone_clutch(c, self, "cone_b", cone and side > 0)
        add_detent_and_cone_linkage(c, self, [("cone_a", -1.0), ("cone_b", 1.0)], None, side,
                                    cone)
        c.connect("dog_a.S", "dog_b.S", "detent.R")
        c.connect("dog_a.R", "dog_b.R", "cone_a.F", "cone_b.F")
        c.connect("dog_a.H", "cone_a.B")
        c.connect("dog_b.H", "cone_b.B")
        c.expose("S", "dog_a.S")
        c.expose("R", "dog_a.R")
        c.expose("HA", "dog_a.H")
        c.expose("HB", "dog_b.H")
        c.expose("X1", "dog_b.X")
        c.expose("X2", "position.P")
