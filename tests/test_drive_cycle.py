"""DriveCycle (bundled standard cycles, user CSV files with units) and LongitudinalDriver."""

import numpy as np
import pytest

import drivetrain as dt
from drivetrain import ParameterError
from drivetrain.examples import __file__ as examples_init
from drivetrain.library.foundation.signals.drive_cycle import BUNDLED, bundled_cycle

EXAMPLES = __import__("pathlib").Path(examples_init).parent


def distance_km(time, speed):
    return float(np.sum(0.5 * (speed[1:] + speed[:-1]) * np.diff(time))) / 1000.0


# published durations (s) and distances (km) of the cycles
PUBLISHED = {"ftp75": (1874, 17.77), "hwfet": (765, 16.45), "udds": (1369, 11.99),
             "us06": (600, 12.89), "wltc3b": (1800, 23.266), "nedc": (1180, 11.023)}


@pytest.mark.parametrize("cycle", sorted(PUBLISHED))
def test_bundled_cycles_match_published_duration_and_distance(cycle):
    time, speed = bundled_cycle(cycle)
    duration, distance = PUBLISHED[cycle]
    assert time[0] == 0.0 and time[-1] == pytest.approx(duration, abs=1e-9)
    assert distance_km(time, speed) == pytest.approx(distance, rel=0.005)
    assert speed.min() >= 0.0 and speed[0] == 0.0 and speed[-1] == 0.0


def test_every_bundled_cycle_is_an_option_and_has_its_source_noted():
    readme = (EXAMPLES.parent / "library" / "foundation" / "signals" / "data" / "README.md")
    text = readme.read_text(encoding="utf-8")
    for cycle in BUNDLED:
        assert f"`{cycle}.csv`" in text
    assert "SC03" in text and "licen" in text.lower()


def test_ftp75_is_the_udds_and_its_first_505_seconds_again():
    ftp_t, ftp_v = bundled_cycle("ftp75")
    udds_t, udds_v = bundled_cycle("udds")
    np.testing.assert_array_equal(ftp_v[:1370], udds_v)
    np.testing.assert_array_equal(ftp_v[1370:], udds_v[1:506])


def test_the_block_outputs_the_cycle_exactly_in_m_per_s():
    m = dt.Model("cycle")
    m.add("cycle", "DriveCycle", cycle="hwfet")
    result = m.simulate(stop_time=120.0, output_interval=0.25)
    time, speed = bundled_cycle("hwfet")
    np.testing.assert_allclose(result["cycle.out"], np.interp(result.time, time, speed),
                               rtol=0, atol=1e-9)
    assert result.unit("cycle.out") == "m/s"


def test_a_user_csv_with_units_in_its_header(tmp_path):
    path = tmp_path / "trip.csv"
    path.write_text("# a short trip\ntime [min],speed [mph]\n0,0\n0.5,30\n1.5,30\n2,0\n")
    m = dt.Model("trip")
    m.add("cycle", "DriveCycle", cycle="file", file=str(path))
    result = m.simulate(stop_time=150.0, output_interval=1.0)
    mph = 0.44704
    expected = np.interp(result.time, [0, 30, 90, 120], [0, 30 * mph, 30 * mph, 0])
    np.testing.assert_allclose(result["cycle.out"], expected, atol=1e-9)
    # no units in the header: seconds and the block's unit
    plain = tmp_path / "plain.csv"
    plain.write_text("0,0\n10,36\n")
    m = dt.Model("plain")
    m.add("cycle", "DriveCycle", cycle="file", file=str(plain), unit="km/h")
    assert m.simulate(stop_time=10.0)["cycle.out"][-1] == pytest.approx(10.0)


def test_bad_cycle_input_is_named(tmp_path):
    m = dt.Model("bad")
    with pytest.raises(ParameterError, match="DriveCycle block 'c', parameter 'cycle'.*SC03"):
        m.add("c", "DriveCycle", cycle="sc03")
        m.compile()
    bad = tmp_path / "bad.csv"
    bad.write_text("time [s],speed [N]\n0,0\n1,1\n")
    with pytest.raises(ParameterError, match="speed unit 'N' is not a speed"):
        m = dt.Model("bad")
        m.add("c", "DriveCycle", cycle="file", file=str(bad))
        m.compile()
    with pytest.raises(ParameterError, match="needs the file parameter"):
        m = dt.Model("bad")
        m.add("c", "DriveCycle", cycle="file")
        m.compile()
    with pytest.raises(ParameterError, match="'ftp72' is not an option"):
        dt.Model("bad").add("c", "DriveCycle", cycle="ftp72")


def mass_with_driver(reference, start, **gains):
    """A 1000 kg mass pushed by F = 4000 N * (accelerator - brake)."""
    m = dt.Model("driver")
    m.add("ref", "Constant", value=reference, unit="m/s")
    m.add("driver", "LongitudinalDriver", **gains)
    m.add("push", "Expression", expression="4000*(u1 - u2)", unit="N")
    m.add("force", "IdealForceSource")
    m.add("car", "Mass", mass=1000, initial_velocity=start)
    m.add("sensor", "IdealTranslationalMotionSensor")
    m.add("road", "MechanicalTranslationalReference")
    m.connect("ref.out", "driver.reference")
    m.connect("sensor.V", "driver.speed")
    m.connect("driver.accelerator", "push.in1")
    m.connect("driver.brake", "push.in2")
    m.connect("push.out", "force.S")
    m.connect("force.R", "car.M", "sensor.R")
    m.connect("force.C", "sensor.C", "road.V")
    return m


def test_driver_pedals_follow_the_pi_law_and_reach_the_reference():
    gains = dict(proportional_gain=10, integral_gain=2, feed_forward_gain=0.1,
                 nominal_speed=30, initial_integral=15)
    m = mass_with_driver(20.0, 10.0, **gains)
    result = m.simulate(stop_time=60.0, output_interval=0.05,
                        log=["driver.accelerator", "driver.brake", "car.v", "driver.error"])
    # t = 0: u = (0.1 * 20 + 10 * 10 + 2 * 15) / 30 > 1, saturated
    assert result["driver.accelerator"][0] == pytest.approx(1.0)
    assert result["car.v"][-1] == pytest.approx(20.0, abs=1e-3)   # no steady error (integral)
    accelerator, brake = result["driver.accelerator"], result["driver.brake"]
    assert accelerator.min() >= -1e-9 and accelerator.max() <= 1 + 1e-9
    assert brake.min() >= -1e-9 and brake.max() <= 1 + 1e-9
    assert np.all(np.minimum(accelerator, brake) < 1e-9)             # never both pedals
    # unsaturated start, no error: u = (Kff * v_ref + Ki * I0) / v_n exactly
    m = mass_with_driver(20.0, 20.0, **dict(gains, initial_integral=1.0))
    start = m.simulate(stop_time=0.01, log=["driver.accelerator"])["driver.accelerator"][0]
    assert start == pytest.approx((0.1 * 20 + 2 * 1.0) / 30, rel=1e-9)


def test_driver_brakes_when_the_car_is_too_fast():
    m = mass_with_driver(5.0, 15.0)
    result = m.simulate(stop_time=60.0, log=["driver.brake", "driver.accelerator", "car.v"])
    assert result["driver.brake"][0] == pytest.approx(1.0)
    assert result["car.v"][-1] == pytest.approx(5.0, abs=1e-2)


def test_example_vehicle_tracks_ftp75_within_2_kmh_rms():
    model = dt.load(EXAMPLES / "vehicle_ftp75.yaml")
    result = model.simulate()
    error_kmh = 3.6 * result["driver.error"]
    rms = float(np.sqrt(np.mean(error_kmh ** 2)))
    assert rms < 2.0
    distance = distance_km(result.time, result["body.V"])
    assert distance == pytest.approx(17.77, rel=0.01)
    # traction energy at the wheels: at least the work against drag and rolling resistance
    # and at most that plus every acceleration's kinetic energy
    v = result["body.V"]
    resistive = np.sum((0.5 * 1.2 * 0.3 * 2.2 * v ** 3 + 10 * v ** 2)[1:] * np.diff(result.time))
    energy = result["wheel_energy.out"][-1]
    kinetic = 0.5 * (1500 + 3.0 / 0.31 ** 2) * np.sum(np.maximum(np.diff(v ** 2), 0))
    assert resistive < energy < resistive + kinetic * 1.01
    # fuel: plausible for a 1500 kg car in town (5 to 12 l/100 km at 0.745 kg/l)
    litres_per_100km = result["fuel.out"][-1] / 0.745 / distance * 100
    assert 5.0 < litres_per_100km < 12.0
