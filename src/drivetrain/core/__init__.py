"""The component declaration API: what a block file imports.

    from drivetrain.core import Component, Param, Choice, Rotational, rules
"""

from . import parameters as rules  # noqa: F401  (rules.positive(), rules.in_range(...))
from .component import Component, Composite  # noqa: F401
from .parameters import Choice, Param, Text  # noqa: F401
from .partials import TwoPortRotational, TwoPortTranslational  # noqa: F401
from .ports import Rotational, SignalIn, SignalOut, Translational  # noqa: F401
