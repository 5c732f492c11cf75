"""What the source blocks share: their ``unit`` text parameter and its conversion to SI."""

from drivetrain import units


def check_unit(text, where):
    units.parse_unit(text if text not in ("1", "") else "dimensionless", where)


def scale(component):
    """(factor, offset) that turn a value in the block's unit into SI."""
    text = component.values["unit"]
    return units.si_factor("dimensionless" if text in ("1", "") else text,
                           component.where("unit"))
