"""Every block of the block reference exists under the name MODEL_FORMAT's naming rule gives
it, in the library folder that mirrors the reference's library."""

import re

import pytest

from drivetrain.library import catalog

# the reference's blocks, by library (its "Blocks - Alphabetical List" and library pages)
REFERENCE_BLOCKS = {
    "gears": ["Compound Planetary Gear", "Differential", "Planetary Gear", "Ravigneaux Gear",
              "Simple Gear", "Worm Gear"],
    "gears/planetary_subcomponents": ["Planet-Planet", "Ring-Planet", "Sun-Planet",
                                      "Sun-Planet Bevel", "Sun-Planet Worm Gear"],
    "gears/rotational_translational": ["Leadscrew", "Rack & Pinion"],
    "couplings": ["Belt Drive", "Belt Pulley", "Chain Drive", "Flexible Shaft", "Rope Drum",
                  "Torque Converter", "Torsional Spring-Damper",
                  "Variable Ratio Transmission"],
    "brakes": ["Band Brake", "Double-Shoe Brake", "Loaded-Contact Rotational Friction",
               "Loaded-Contact Translational Friction", "Rotational Detent",
               "Translational Detent"],
    "clutches": ["Cone Clutch", "Disk Friction Clutch", "Dog Clutch",
                 "Double-Sided Synchronizer", "Fundamental Friction Clutch", "Synchronizer",
                 "Unidirectional Clutch"],
    "engines": ["Generic Engine"],
    "tires": ["Tire (Friction Parameterized)", "Tire (Magic Formula)", "Tire (Simple)",
              "Tire-Road Interaction (Magic Formula)", "Vehicle Body", "Rolling Resistance"],
}


def type_name(title):
    """MODEL_FORMAT's rule: each word capitalised and joined, & written as And, punctuation
    dropped."""
    words = re.split(r"[^A-Za-z0-9&]+", title.replace("&", " & "))
    return "".join("And" if w == "&" else w[:1].upper() + w[1:] for w in words if w)


@pytest.mark.parametrize("title, expected", [
    ("Simple Gear", "SimpleGear"), ("Rack & Pinion", "RackAndPinion"),
    ("Tire (Magic Formula)", "TireMagicFormula"),
    ("Tire-Road Interaction (Magic Formula)", "TireRoadInteractionMagicFormula"),
    ("Loaded-Contact Rotational Friction", "LoadedContactRotationalFriction"),
    ("Double-Sided Synchronizer", "DoubleSidedSynchronizer"),
    ("Sun-Planet Worm Gear", "SunPlanetWormGear"), ("Ravigneaux Gear", "RavigneauxGear"),
])
def test_the_naming_rule_as_model_format_states_it(title, expected):
    assert type_name(title) == expected


@pytest.mark.parametrize("folder, title", [(folder, title) for folder, titles in
                                           REFERENCE_BLOCKS.items() for title in titles])
def test_every_reference_block_exists_in_its_library_folder(folder, title):
    entries = catalog.entries()
    name = type_name(title)
    assert name in entries, f"{title!r} has no block type {name!r}"
    assert entries[name][1] == folder


def test_every_parameter_name_is_snake_case():
    for name in catalog.all_types():
        for declaration in getattr(catalog.load(name), "parameters", ()):
            assert re.fullmatch(r"[a-z][a-z0-9_]*", declaration.name), (name, declaration.name)
