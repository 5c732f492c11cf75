"""The side of a zero crossing, for the mode rules that blocks decide at events.

At a zero crossing the solver stops where the crossing quantity is on its new side or exactly
0.  A block's rule must then decide as on the side being entered, or the run, restarted there,
would go on with the mode of the side it left.  ``CrossingSides`` remembers, for each quantity,
the side it was on at the last decision where it was not 0.
"""


class CrossingSides:
    """The sides of a block's crossing quantities, remembered between its decisions."""

    def __init__(self):
        self._seen = {}  # key -> (sign, time of the decision)

    def side(self, key, value, t):
        """+1 or -1: the side of zero that ``value`` is on just after t; 0 when it has been
        exactly 0 at every decision so far.

        Exactly 0 is the side being entered: the opposite of the side last seen, unless that
        side was seen at this same instant (the state was re-initialised onto 0 after a
        decision there), which is then the side already entered."""
        if value != 0.0:
            self._seen[key] = (1.0 if value > 0.0 else -1.0, t)
            return self._seen[key][0]
        if key not in self._seen:
            return 0.0
        sign, seen_at = self._seen[key]
        return sign if seen_at == t else -sign
