"""Events of a simulation: the changes of the blocks' discrete modes, as small records.

    for event in result.events:
        print(event)  # t = 1.2034 s: clutch state slipping forward -> locked (zero crossing)
        event.time, event.block, event.mode, event.before, event.after, event.cause
"""

import dataclasses

START = "start"
ZERO_CROSSING = "zero crossing"
LOCK_SHARED = "another lock holds the same motion"
LOCK_CLAIMED = "takes back the torque of a shared lock"


@dataclasses.dataclass(frozen=True)
class Event:
    """One change of one discrete mode of one block.

    ``time`` (s) is when it happened; ``block`` the block's path (``sub.clutch`` inside a
    subsystem); ``mode`` which of its modes changed (``state`` for a friction clutch, ``mode``
    for most others); ``before`` and ``after`` the mode's values by name where the block names
    them (``slipping forward``, ``locked``), else as numbers; ``cause`` what led to it:
    ``start`` (the decision at the start time), ``zero crossing`` (a quantity of the model
    crossed a threshold, e.g. a slip reaching zero), ``time event of <block>`` (a signal of that
    block jumps, e.g. a step), or the sharing of one motion between several locks."""

    time: float
    block: str
    mode: str
    before: str
    after: str
    cause: str

    @property
    def change(self) -> str:
        """The change in a few words: ``state slipping forward -> locked``."""
        return f"{self.mode} {self.before} -> {self.after}"

    def __str__(self) -> str:
        return f"t = {self.time:.6g} s: {self.block} {self.change} ({self.cause})"


def cause_of(runtime, t, path, before, after):
    """Why the modes of block ``path`` changed from the mode vector ``before`` to ``after`` at
    time ``t`` (see ``Event.cause``)."""
    sharer = dict(runtime.sharers).get(path)  # a block whose lock others may share
    if sharer is not None and _modes_are(runtime, path, after, sharer.share_modes):
        return LOCK_SHARED
    if sharer is not None and _modes_are(runtime, path, before, sharer.share_modes):
        return LOCK_CLAIMED
    if t == runtime.t0:
        return START
    tolerance = 1e-12 * max(1.0, abs(t))
    for other, block in runtime.components.items():
        if any(abs(float(x) - t) <= tolerance for x in block.time_events(t + tolerance)):
            return f"time event of {other}"
    return ZERO_CROSSING


def _modes_are(runtime, path, modes, values):
    return all(modes[runtime.mode_index[(path, name)]] == value for name, value in values.items())
