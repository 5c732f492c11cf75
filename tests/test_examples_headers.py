"""The header comment of every bundled example names only variables its result has.

A header says what to look at (``mesh2.R.w``, ``clutch.mode``, ``sync.*``); every dotted name
in it must be a logged variable of the example (``log: all``), or, with ``*``, match at least
one.  Names of files (``First.csv``) and abbreviations (``e.g.``) are not variable names.
"""

import subprocess
import sys

import pytest

import drivetrain as dt
from drivetrain import examples


def test_the_name_finder_reads_variables_patterns_and_skips_files():
    text = ("Look at: mesh2.R.w = mesh1.C.w / 7, sync.* and brake_*.mode (e.g. a fan; "
            "reference First.csv), the ratio 0.98 and r1/r2.")
    assert examples.named_variables(text) == ["mesh2.R.w", "mesh1.C.w", "sync.*",
                                                "brake_*.mode"]


def test_a_pattern_matches_within_a_part_and_a_last_star_matches_the_rest():
    names = ["detent_0.f", "detent_0.R.f", "sync.cone_b.mode", "sync.x", "syncx.y", "J1.w"]
    assert examples.matching("detent_*.f", names) == ["detent_0.f"]
    assert examples.matching("sync.*", names) == ["sync.cone_b.mode", "sync.x"]
    assert examples.matching("J1.w", names) == ["J1.w"]
    assert examples.matching("J1.v", names) == []


@pytest.mark.parametrize("name", examples.names())
def test_every_variable_a_header_names_exists(name):
    names = examples.header_variables(name)
    if not names:
        pytest.skip("the header names no variable")
    # a few output rows are enough: the logged names do not depend on the stop time
    result = dt.load(examples.path(name)).simulate(stop_time=1e-3, log="all")
    missing = [n for n in names if not examples.matching(n, result.names)]
    assert missing == [], f"{name}: the header names {missing}, which the result does not have"


# the example models the block reference names (its libraries and functions sdl_classic,
# sdl_model, sdl_update and sdl_userlib are not models)
SEED_EXAMPLES = [
    "sdl_4wd_dynamics", "sdl_Ravigneaux_4_speed", "sdl_backlash", "sdl_clutch_engage", "sdl_crcr",
    "sdl_custom_planetary_gear", "sdl_dual_clutch", "sdl_epicyclic_gearbox",
    "sdl_gearbox_efficiency", "sdl_hydraulic_clutch", "sdl_limited_slip_differential",
    "sdl_manual_transmission", "sdl_power_window", "sdl_sheet_metal_feeder", "sdl_simple_clutch",
    "sdl_simple_gear", "sdl_simple_transmission", "sdl_stepping_mechanism",
    "sdl_stepping_mechanism_with_detents", "sdl_torsen_differential", "sdl_variable_gear",
    "sdl_vehicle"]


def test_all_22_examples_of_the_reference_are_listed_by_the_command_line():
    done = subprocess.run([sys.executable, "-m", "drivetrain.cli", "examples", "--list"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    listed = [line.split()[0] for line in done.stdout.splitlines() if line.strip()]
    assert len(SEED_EXAMPLES) == 22
    assert [n for n in SEED_EXAMPLES if n not in listed] == []
    for name in SEED_EXAMPLES:
        assert examples.missing_blocks(name) == []
