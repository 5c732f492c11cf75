"""Planetary Gear, Compound Planetary Gear, Ravigneaux Gear and Differential: kinematics and
directions, torque transfer, power conservation, meshing and viscous losses, agreement with
networks of the planetary sub-gears, energy balance, parameters and their rules.

Every case drives all but the last port(s) of the gear with ideal angular velocity sources and
loads the rest with inertias and dampers; the gear's port velocities and torques are read from
the blocks connected to it (torque on the gear = minus the sum of the other torques at the
node), so the checks do not depend on how a block is built inside.
"""

import math

import numpy as np
import pytest

import drivetrain as dt
from drivetrain.core.network import Network
from drivetrain.library import catalog
from drivetrain.library.gears.compound_planetary_gear import CompoundPlanetaryGear
from drivetrain.library.gears.differential import Differential
from drivetrain.library.gears.planetary_gear import PlanetaryGear
from drivetrain.library.gears.ravigneaux_gear import (EFFICIENCIES, THRESHOLDS, VISCOUS,
                                                      RavigneauxGear)

TIGHT = dict(relative_tolerance=1e-10, absolute_tolerance=1e-12)
RIGHT, LEFT = "to_the_right_of_the_center_line", "to_the_left_of_the_center_line"
PG_ETA = "sun_planet_and_ring_planet_ordinary_efficiencies"
PG_TH = "sun_carrier_and_planet_carrier_velocity_thresholds"
PG_MU = "sun_carrier_and_planet_carrier_viscous_friction_coefficients"
D_ETA = "sun_sun_and_carrier_driveshaft_ordinary_efficiencies"
D_TH = "sun_carrier_and_driveshaft_casing_velocity_thresholds"
D_MU = "sun_carrier_and_driveshaft_casing_viscous_friction_coefficients"


def sine(amplitude, frequency, bias=0.0, phase=0.0):
    return ("Sine", dict(amplitude=amplitude, frequency=frequency, bias=bias, phase=phase))


def const(value):
    return ("Constant", dict(value=value))


class Rig:
    """A gear named ``gear`` with velocity sources on ``driven`` ports and inertia/damper loads
    on ``loads`` ports (port: (inertia or 0, damping or 0)); unlisted ports are free."""

    def __init__(self, gear, driven, loads, **params):
        self.model = m = dt.Model("rig")
        m.add("gear", gear, **params)
        m.add("ground", "MechanicalRotationalReference")
        grounded = ["ground.W"]
        self.members = {}
        for port, (kind, values) in driven.items():
            m.add(f"s_{port}", kind, unit="rad/s", **values)
            m.add(f"v_{port}", "IdealAngularVelocitySource")
            m.connect(f"s_{port}.out", f"v_{port}.S")
            m.connect(f"v_{port}.R", f"gear.{port}")
            grounded.append(f"v_{port}.C")
            self.members[port] = [f"v_{port}.R"]
        for port, (inertia, damping) in loads.items():
            ends = []
            if inertia:
                m.add(f"J_{port}", "Inertia", inertia=inertia)
                ends.append(f"J_{port}.I")
            if damping:
                m.add(f"d_{port}", "RotationalDamper", damping_coefficient=damping)
                ends.append(f"d_{port}.R")
                grounded.append(f"d_{port}.C")
            m.connect(f"gear.{port}", *ends)
            self.members[port] = ends
        m.connect(*grounded)

    def run(self, stop_time=1.0, **settings):
        self.result = self.model.simulate(stop_time=stop_time, **{**TIGHT, **settings})
        return self

    def w(self, port):
        return self.result[f"{self.members[port][0]}.w"]

    def t(self, port):
        """Torque the network applies to the gear at ``port``."""
        return -sum(self.result[f"{end}.t"] for end in self.members[port])

    def power(self, port):
        return self.t(port) * self.w(port)

    def power_in(self):
        return sum(self.power(p) for p in self.members)

    def power_scale(self):
        return max(float(np.max(sum(np.abs(self.power(p)) for p in self.members))), 1e-300)


def known(*types):
    missing = [t for t in types if t not in catalog.entries()]
    if missing:
        pytest.skip(f"block types not in the library yet: {', '.join(missing)}")


# ---- ideal kinematics, directions, torques, power -------------------------------------------
PLANETARY_PORTS = ("C", "R", "S")


@pytest.mark.parametrize("free", PLANETARY_PORTS)
def test_planetary_key_constraint_and_power(free):
    g = 2.5
    signals = iter([sine(3.0, 1.0, 0.5), sine(2.0, 0.7, -1.0, 0.3)])
    driven = {p: next(signals) for p in PLANETARY_PORTS if p != free}
    rig = Rig("PlanetaryGear", driven, {free: (0.1, 0.7)}, ring_to_sun_teeth_ratio=g).run()
    residual = (1 + g) * rig.w("C") - rig.w("S") - g * rig.w("R")
    assert np.max(np.abs(residual)) < 1e-9 * np.max(np.abs(rig.w("S")))
    assert np.max(np.abs(rig.power_in())) < 1e-9 * rig.power_scale()
    assert rig.power_scale() > 0.1
    # ideal torque transfer in our convention: t_R = g t_S, t_C = -(1 + g) t_S
    scale = np.max(np.abs(rig.t("C")))
    assert scale > 0.05
    assert np.allclose(rig.t("R"), g * rig.t("S"), rtol=0, atol=1e-9 * scale)
    assert np.allclose(rig.t("C"), -(1 + g) * rig.t("S"), rtol=0, atol=1e-9 * scale)


def test_planetary_directions_with_the_carrier_held():
    rig = Rig("PlanetaryGear", {"C": const(0.0), "S": const(3.0)}, {"R": (0, 0.5)}).run(0.2)
    # default g_RS = 2: the ring turns against the sun, half as fast; the sun torque is halved
    assert np.allclose(rig.w("R"), -1.5, atol=1e-12)
    assert np.allclose(rig.t("R"), 0.5 * 1.5, atol=1e-12)      # the damper holds the ring back
    assert np.allclose(rig.t("S"), 0.75 / 2, atol=1e-12)        # t_R = g t_S
    # and with the ring held the carrier follows the sun at 1/(1 + g)
    rig = Rig("PlanetaryGear", {"R": const(0.0), "S": const(3.0)}, {"C": (0.2, 0.5)}).run(0.2)
    assert np.allclose(rig.w("C"), 1.0, atol=1e-12)
    assert np.allclose(rig.result["gear.w_P"], 1.0 - (3.0 - 1.0) / 0.5, atol=1e-12)


def test_compound_key_constraint_directions_and_power():
    g_rp, g_ps = 3.0, 0.7
    g = g_rp * g_ps
    rig = Rig("CompoundPlanetaryGear", {"S": sine(3.0, 1.0, 0.5), "R": sine(2.0, 0.7, -1.0)},
              {"C": (0.1, 0.7)}, ring_to_planet_teeth_ratio=g_rp,
              planet_to_sun_teeth_ratio=g_ps).run()
    residual = (1 + g) * rig.w("C") - rig.w("S") - g * rig.w("R")
    assert np.max(np.abs(residual)) < 1e-9 * np.max(np.abs(rig.w("S")))
    assert np.max(np.abs(rig.power_in())) < 1e-9 * rig.power_scale()
    scale = np.max(np.abs(rig.t("C")))
    assert np.allclose(rig.t("R"), g * rig.t("S"), rtol=0, atol=1e-9 * scale)
    # planet shaft: sun-planet mesh u_S = -g_PS u_P
    u_P = rig.result["gear.w_P"] - rig.w("C")
    assert np.allclose(rig.w("S") - rig.w("C"), -g_ps * u_P, rtol=0, atol=1e-9)
    # carrier held: ring against the sun, g_RP g_PS times slower (defaults 2 and 1)
    rig = Rig("CompoundPlanetaryGear", {"C": const(0.0), "S": const(4.0)}, {"R": (0, 1.0)}).run(0.2)
    assert np.allclose(rig.w("R"), -2.0, atol=1e-12)
    assert np.allclose(rig.t("R"), 2.0 * rig.t("S"), atol=1e-12)


def test_ravigneaux_key_constraints_directions_and_power():
    g_rsl, g_rss = 2.5, 4.0
    rig = Rig("RavigneauxGear", {"SS": sine(3.0, 1.0, 0.5), "C": sine(2.0, 0.7, -1.0)},
              {"R": (0.1, 0.7), "SL": (0.05, 0.3)}, ring_to_large_sun_teeth_ratio=g_rsl,
              ring_to_small_sun_teeth_ratio=g_rss).run()
    w = {p: rig.w(p) for p in ("C", "R", "SL", "SS")}
    scale = np.max(np.abs(w["SS"]))
    assert np.max(np.abs((g_rss - 1) * w["C"] - g_rss * w["R"] + w["SS"])) < 1e-9 * scale
    assert np.max(np.abs((g_rsl + 1) * w["C"] - g_rsl * w["R"] - w["SL"])) < 1e-9 * scale
    assert np.max(np.abs(rig.power_in())) < 1e-9 * rig.power_scale()
    # the four port torques add up to zero (no housing)
    total = sum(rig.t(p) for p in ("C", "R", "SL", "SS"))
    assert np.max(np.abs(total)) < 1e-9 * np.max(np.abs(rig.t("C")))
    # carrier held: small sun with the ring, large sun against it
    held = Rig("RavigneauxGear", {"C": const(0.0), "SS": const(6.0)}, {"R": (0, 1.0)}).run(0.2)
    assert np.allclose(held.w("R"), 2.0, atol=1e-12)                 # g_RSS = 3
    assert np.allclose(held.result["gear.SL.w"], -4.0, atol=1e-12)   # g_RSL = 2, SL free
    assert np.allclose(held.t("R"), -3.0 * held.t("SS"), atol=1e-12)
    held = Rig("RavigneauxGear", {"C": const(0.0), "SL": const(6.0)}, {"R": (0, 1.0)}).run(0.2)
    assert np.allclose(held.w("R"), -3.0, atol=1e-12)
    assert np.allclose(held.result["gear.SS.w"], -9.0, atol=1e-12)
    assert np.allclose(held.t("R"), 2.0 * held.t("SL"), atol=1e-12)


@pytest.mark.parametrize("crown,sign", [(RIGHT, 1.0), (LEFT, -1.0)])
def test_differential_kinematics_torque_split_and_power(crown, sign):
    g = 3.5
    rig = Rig("Differential", {"S1": sine(3.0, 1.0, 0.5), "S2": sine(2.0, 0.7, 1.0)},
              {"D": (0.1, 0.7)}, crown_wheel_located=crown,
              carrier_to_driveshaft_teeth_ratio=g).run()
    expected = sign * 0.5 * g * (rig.w("S1") + rig.w("S2"))
    assert np.max(np.abs(rig.w("D") - expected)) < 1e-9 * np.max(np.abs(expected))
    assert np.max(np.abs(rig.power_in())) < 1e-9 * rig.power_scale()
    scale = np.max(np.abs(rig.t("D")))
    assert scale > 0.1
    assert np.allclose(rig.t("S1"), rig.t("S2"), rtol=0, atol=1e-9 * scale)
    assert np.allclose(rig.t("S1"), -sign * 0.5 * g * rig.t("D"), rtol=0, atol=1e-9 * scale)
    # the other way round: driveshaft and one side shaft driven, the other side loaded
    rig = Rig("Differential", {"D": sine(6.0, 1.0, 2.0), "S1": sine(1.0, 2.0)},
              {"S2": (0.1, 0.7)}, crown_wheel_located=crown,
              carrier_to_driveshaft_teeth_ratio=g).run()
    expected = sign * 0.5 * g * (rig.w("S1") + rig.w("S2"))
    assert np.max(np.abs(rig.w("D") - expected)) < 1e-9 * np.max(np.abs(rig.w("D")))
    assert np.max(np.abs(rig.power_in())) < 1e-9 * rig.power_scale()


def test_differential_side_shafts_turn_oppositely_with_the_driveshaft_held():
    rig = Rig("Differential", {"D": const(0.0), "S1": const(5.0)}, {"S2": (0, 1.0)}).run(0.2)
    assert np.allclose(rig.w("S2"), -5.0, atol=1e-12)
    assert np.allclose(rig.t("S1"), rig.t("S2"), atol=1e-12)


# ---- losses -----------------------------------------------------------------------------
def efficiency_measured(rig, source, sink):
    """Power delivered at ``sink`` over power taken in at ``source`` (at the last time)."""
    p_in, p_out = rig.power(source)[-1], -rig.power(sink)[-1]
    assert p_in > 1.0 and p_out > 0
    return p_out / p_in


@pytest.mark.parametrize("source,sink", [("S", "R"), ("R", "S")])
def test_planetary_constant_efficiency_above_the_threshold(source, sink):
    rig = Rig("PlanetaryGear", {"C": const(0.0), source: const(50.0)}, {sink: (0, 0.2)},
              friction_model="constant_efficiency", **{PG_ETA: [0.9, 0.8]}).run(0.2)
    assert efficiency_measured(rig, source, sink) == pytest.approx(0.9 * 0.8, rel=1e-9)
    loss = rig.power_in()
    assert np.allclose(rig.result["gear.power_dissipated"], loss, rtol=1e-9, atol=1e-12)
    assert loss[-1] == pytest.approx((1 - 0.72) * rig.power(source)[-1], rel=1e-9)


def test_planetary_constant_efficiency_with_a_moving_carrier():
    """Ordinary efficiency: relative to the carrier, the power passed from sun to ring (or
    back) is eta_SP * eta_RP of what enters."""
    rig = Rig("PlanetaryGear", {"S": const(40.0), "C": const(10.0)}, {"R": (0, 0.3)},
              friction_model="constant_efficiency", **{PG_ETA: [0.95, 0.9]}).run(0.2)
    rel = {p: rig.t(p)[-1] * (rig.w(p)[-1] - rig.w("C")[-1]) for p in ("S", "R")}
    incoming, outgoing = max(rel.values()), -min(rel.values())
    assert incoming > 1.0
    assert outgoing / incoming == pytest.approx(0.95 * 0.9, rel=1e-9)
    assert rig.power_in()[-1] == pytest.approx(incoming - outgoing, rel=1e-9)


def test_compound_constant_efficiency_above_the_threshold():
    params = dict(friction_model="constant_efficiency", **{PG_ETA: [0.85, 0.95]})
    for source, sink in (("S", "R"), ("R", "S")):
        rig = Rig("CompoundPlanetaryGear", {"C": const(0.0), source: const(30.0)},
                  {sink: (0, 0.2)}, **params).run(0.2)
        assert efficiency_measured(rig, source, sink) == pytest.approx(0.85 * 0.95, rel=1e-9)


def test_ravigneaux_constant_efficiency_above_the_threshold():
    eta = [0.9, 0.85, 0.95, 0.8]  # large sun-planet, small sun-planet, ring-planet, planet-planet
    params = dict(friction_model="constant_efficiency", **{EFFICIENCIES: eta})
    rig = Rig("RavigneauxGear", {"C": const(0.0), "SS": const(30.0)}, {"R": (0, 0.2)},
              **params).run(0.2)
    assert efficiency_measured(rig, "SS", "R") == pytest.approx(0.85 * 0.8 * 0.95, rel=1e-9)
    rig = Rig("RavigneauxGear", {"C": const(0.0), "R": const(30.0)}, {"SL": (0, 0.2)},
              **params).run(0.2)
    assert efficiency_measured(rig, "R", "SL") == pytest.approx(0.95 * 0.9, rel=1e-9)


def test_differential_constant_efficiency_above_the_threshold():
    params = dict(friction_model="constant_efficiency", **{D_ETA: [0.9, 0.8]})
    # straight ahead: only the crown mesh works
    rig = Rig("Differential", {"D": const(60.0)}, {"S1": (0, 0.2), "S2": (0, 0.2)},
              **params).run(0.2)
    delivered = -(rig.power("S1")[-1] + rig.power("S2")[-1])
    assert delivered / rig.power("D")[-1] == pytest.approx(0.8, rel=1e-9)
    # driveshaft held: power from one side shaft to the other passes the bevel set (eta_SS)
    rig = Rig("Differential", {"D": const(0.0), "S1": const(30.0)}, {"S2": (0, 0.2)},
              **params).run(0.2)
    assert efficiency_measured(rig, "S1", "S2") == pytest.approx(0.9, rel=1e-9)


LOSSY_CASES = [
    ("PlanetaryGear", {"S": sine(3.0, 1.0, 0.2), "R": sine(2.0, 1.7, -0.1, 0.4)}, {"C": (0.1, 0.7)},
     {"friction_model": "constant_efficiency", PG_ETA: [0.9, 0.8], PG_TH: [0.5, 0.3],
      PG_MU: [0.01, 0.02]}),
    ("CompoundPlanetaryGear", {"S": sine(3.0, 1.0, 0.2), "C": sine(2.0, 1.7, -0.1, 0.4)},
     {"R": (0.1, 0.7)},
     {"friction_model": "constant_efficiency", PG_ETA: [0.9, 0.8], PG_TH: [0.5, 0.3]}),
    ("RavigneauxGear", {"SS": sine(3.0, 1.0, 0.2), "C": sine(2.0, 1.7, -0.1, 0.4)},
     {"R": (0.1, 0.7), "SL": (0.05, 0.2)},
     {"friction_model": "constant_efficiency", EFFICIENCIES: [0.9, 0.85, 0.95, 0.8],
      THRESHOLDS: [0.5, 0.4, 0.3, 0.2], VISCOUS: [0.01, 0.0, 0.02, 0.0]}),
    ("Differential", {"S1": sine(3.0, 1.0, 0.2), "D": sine(2.0, 1.7, -0.1, 0.4)},
     {"S2": (0.1, 0.7)},
     {"friction_model": "constant_efficiency", D_ETA: [0.9, 0.8], D_TH: [0.5, 0.3],
      D_MU: [0.01, 0.02]}),
]


@pytest.mark.parametrize("gear,driven,loads,params", LOSSY_CASES,
                         ids=[c[0] for c in LOSSY_CASES])
def test_losses_are_never_negative(gear, driven, loads, params):
    """Sines through zero in both directions of power flow, thresholds in the range crossed."""
    rig = Rig(gear, driven, loads, **params).run(2.0)
    loss = rig.power_in()
    scale = rig.power_scale()
    assert np.min(loss) > -1e-9 * scale
    assert np.max(loss) > 1e-3 * scale            # the losses are at work
    assert np.all(loss < sum(np.abs(rig.power(p)) for p in rig.members) + 1e-12)


def test_planetary_viscous_losses():
    g, mu_s, mu_p = 3.0, 0.05, 0.2
    rig = Rig("PlanetaryGear", {"S": sine(3.0, 1.0, 0.5), "R": sine(2.0, 0.7, -1.0)},
              {"C": (0.1, 0.7)}, ring_to_sun_teeth_ratio=g, **{PG_MU: [mu_s, mu_p]}).run()
    u_s = rig.w("S") - rig.w("C")
    u_p = -u_s / ((g - 1) / 2)        # planet from the geometry r_R = r_S + 2 r_P
    expected = mu_s * u_s ** 2 + mu_p * u_p ** 2
    assert np.allclose(rig.power_in(), expected, rtol=1e-8, atol=1e-10)
    assert np.allclose(rig.result["gear.w_P"] - rig.w("C"), u_p, rtol=0, atol=1e-9)


def test_ravigneaux_viscous_losses():
    g_rsl, g_rss = 2.5, 4.0
    mu = [0.05, 0.1, 0.2, 0.3]
    rig = Rig("RavigneauxGear", {"SS": sine(3.0, 1.0, 0.5), "C": sine(2.0, 0.7, -1.0)},
              {"R": (0.1, 0.7), "SL": (0.05, 0.3)}, ring_to_large_sun_teeth_ratio=g_rsl,
              ring_to_small_sun_teeth_ratio=g_rss, **{VISCOUS: mu}).run()
    u_sl, u_ss = rig.w("SL") - rig.w("C"), rig.w("SS") - rig.w("C")
    u_po = -u_sl / ((g_rsl - 1) / 2)
    u_pi = -u_ss / ((g_rss / g_rsl - 1) / 2)
    expected = mu[0] * u_sl ** 2 + mu[1] * u_ss ** 2 + mu[2] * u_po ** 2 + mu[3] * u_pi ** 2
    assert np.allclose(rig.power_in(), expected, rtol=1e-8, atol=1e-10)


def test_differential_viscous_losses():
    mu_s, mu_d = 0.05, 0.02
    rig = Rig("Differential", {"S1": sine(3.0, 1.0, 0.5), "S2": sine(2.0, 0.7, 1.0)},
              {"D": (0.1, 0.7)}, **{D_MU: [mu_s, mu_d]}).run()
    w_c = 0.5 * (rig.w("S1") + rig.w("S2"))
    expected = mu_s * ((rig.w("S1") - w_c) ** 2 + (rig.w("S2") - w_c) ** 2) + mu_d * rig.w("D") ** 2
    assert np.allclose(rig.power_in(), expected, rtol=1e-8, atol=1e-10)


def test_loss_fades_out_below_the_velocity_threshold():
    """At a sun-carrier velocity far below the threshold the mesh is nearly ideal."""
    params = dict(friction_model="constant_efficiency", **{PG_ETA: [0.8, 1.0], PG_TH: [10.0, 1.0]})
    rig = Rig("PlanetaryGear", {"C": const(0.0), "S": const(0.1)}, {"R": (0, 100.0)},
              **params).run(0.1)
    eta = -rig.power("R")[-1] / rig.power("S")[-1]
    expected = 1 - 0.2 * math.tanh(4 * 0.1 / 10.0)
    assert eta == pytest.approx(expected, rel=1e-9)


# ---- agreement with networks of the sub-gears -----------------------------------------------
def compare(rig_a, rig_b, ports):
    for port in ports:
        for a, b in ((rig_a.w(port), rig_b.w(port)), (rig_a.t(port), rig_b.t(port))):
            assert np.max(np.abs(a - b)) <= 1e-9 * max(np.max(np.abs(a)), 1.0), port


def planetary_network(g_ps, g_rp, eta=None, threshold=None, mu=(0.0, 0.0)):
    net = Network("PlanetaryBySubGears")
    sp = dict(planet_to_sun_teeth_ratio=g_ps, sun_carrier_viscous_friction_coefficient=mu[0])
    rp = dict(ring_to_planet_teeth_ratio=g_rp, planet_carrier_viscous_friction_coefficient=mu[1])
    if eta is not None:
        sp.update(friction_model="constant_efficiency", ordinary_efficiency=eta[0],
                  sun_carrier_velocity_threshold=threshold[0])
        rp.update(friction_model="constant_efficiency", ordinary_efficiency=eta[1],
                  planet_carrier_velocity_threshold=threshold[1])
    net.add("sp", "SunPlanet", **sp)
    net.add("rp", "RingPlanet", **rp)
    net.connect("sp.C", "rp.C")
    net.connect("sp.P", "rp.P")
    net.expose("C", "sp.C")
    net.expose("R", "rp.R")
    net.expose("S", "sp.S")
    return net


PLANETARY_DRIVE = ({"S": sine(3.0, 1.0, 0.2), "R": sine(2.0, 1.7, -0.1, 0.4)}, {"C": (0.1, 0.7)})


def test_planetary_gear_equals_sun_planet_plus_ring_planet():
    known("SunPlanet", "RingPlanet")
    g = 5.0                     # g_PS = (g - 1)/2 = 2, g_RP = 2g/(g - 1) = 2.5
    eta, th, mu = [0.9, 0.8], [0.5, 0.3], [0.01, 0.02]
    block = Rig("PlanetaryGear", *PLANETARY_DRIVE, ring_to_sun_teeth_ratio=g,
                friction_model="constant_efficiency", **{PG_ETA: eta, PG_TH: th, PG_MU: mu})
    network = Rig(planetary_network(2.0, 2.5, eta, th, mu), *PLANETARY_DRIVE)
    compare(block.run(2.0), network.run(2.0), PLANETARY_PORTS)
    assert np.allclose(block.result["gear.w_P"], network.result["gear.sp.P.w"], atol=1e-9)
    ideal = Rig("PlanetaryGear", *PLANETARY_DRIVE, ring_to_sun_teeth_ratio=g)
    compare(ideal.run(1.0), Rig(planetary_network(2.0, 2.5), *PLANETARY_DRIVE).run(1.0),
            PLANETARY_PORTS)


def test_compound_planetary_gear_equals_sun_planet_plus_ring_planet():
    known("SunPlanet", "RingPlanet")
    eta, th, mu = [0.85, 0.9], [0.4, 0.2], [0.03, 0.01]
    block = Rig("CompoundPlanetaryGear", *PLANETARY_DRIVE, ring_to_planet_teeth_ratio=3.0,
                planet_to_sun_teeth_ratio=1.5, friction_model="constant_efficiency",
                **{PG_ETA: eta, PG_TH: th, PG_MU: mu})
    network = Rig(planetary_network(1.5, 3.0, eta, th, mu), *PLANETARY_DRIVE)
    compare(block.run(2.0), network.run(2.0), PLANETARY_PORTS)


def test_ravigneaux_gear_equals_its_four_sub_gears():
    known("SunPlanet", "RingPlanet", "PlanetPlanet")
    g_rsl, g_rss = 4.0, 16.0    # sub-gear ratios 1.5, 1.5, 8/3 and g_oi = 4
    eta, th, mu = [0.9, 0.85, 0.95, 0.8], [0.5, 0.4, 0.3, 0.2], [0.01, 0.02, 0.03, 0.04]
    net = Network("RavigneauxBySubGears")
    lossy = lambda k, threshold: dict(friction_model="constant_efficiency",  # noqa: E731
                                      ordinary_efficiency=eta[k], **{threshold: th[k]})
    net.add("lsp", "SunPlanet", planet_to_sun_teeth_ratio=1.5,
            sun_carrier_viscous_friction_coefficient=mu[0],
            **lossy(0, "sun_carrier_velocity_threshold"))
    net.add("ssp", "SunPlanet", planet_to_sun_teeth_ratio=1.5,
            sun_carrier_viscous_friction_coefficient=mu[1],
            **lossy(1, "sun_carrier_velocity_threshold"))
    net.add("rp", "RingPlanet", ring_to_planet_teeth_ratio=8.0 / 3.0,
            planet_carrier_viscous_friction_coefficient=mu[2],
            **lossy(2, "planet_carrier_velocity_threshold"))
    net.add("pp", "PlanetPlanet", outer_planet_to_inner_planet_teeth_ratio=4.0,
            inner_planet_carrier_viscous_friction_coefficient=mu[3],
            **lossy(3, "inner_planet_carrier_velocity_threshold"))
    net.connect("lsp.C", "ssp.C", "rp.C", "pp.C")
    net.connect("lsp.P", "rp.P", "pp.Po")
    net.connect("ssp.P", "pp.Pi")
    for port, inner in (("C", "lsp.C"), ("R", "rp.R"), ("SL", "lsp.S"), ("SS", "ssp.S")):
        net.expose(port, inner)
    drive = ({"SS": sine(3.0, 1.0, 0.2), "C": sine(2.0, 1.7, -0.1, 0.4)},
             {"R": (0.1, 0.7), "SL": (0.05, 0.2)})
    block = Rig("RavigneauxGear", *drive, ring_to_large_sun_teeth_ratio=g_rsl,
                ring_to_small_sun_teeth_ratio=g_rss, friction_model="constant_efficiency",
                **{EFFICIENCIES: eta, THRESHOLDS: th, VISCOUS: mu})
    network = Rig(net, *drive)
    compare(block.run(2.0), network.run(2.0), ("C", "R", "SL", "SS"))
    assert np.allclose(block.result["gear.w_Po"], network.result["gear.rp.P.w"], atol=1e-9)
    assert np.allclose(block.result["gear.w_Pi"], network.result["gear.pp.Pi.w"], atol=1e-9)


@pytest.mark.parametrize("crown", [RIGHT, LEFT])
def test_differential_equals_simple_gear_plus_two_sun_planet_bevels(crown):
    """Written out by hand, with a bevel ratio other than the block's: the side shafts do not
    see the (internal) bevel ratio."""
    known("SimpleGear", "SunPlanetBevel")
    g, eta, th, mu = 3.0, [0.9, 0.8], [0.5, 0.3], [0.01, 0.02]
    net = Network("DifferentialBySubGears")
    net.add("gear", "SimpleGear", follower_to_base_teeth_ratio=g,
            output_shaft_rotates=("in_same_direction_as_input_shaft" if crown == RIGHT
                                  else "in_opposite_direction_to_input_shaft"),
            friction_model="constant_efficiency", efficiency=eta[1],
            follower_angular_velocity_threshold=th[1] / g,
            viscous_friction_coefficients_at_base_and_follower=[mu[1], 0.0])
    for name, orientation in (("b1", "left"), ("b2", "right")):
        net.add(name, "SunPlanetBevel", planet_to_sun_teeth_ratio=3.0,
                assembly_orientation=orientation, friction_model="constant_efficiency",
                ordinary_efficiency=math.sqrt(eta[0]), sun_carrier_velocity_threshold=th[0],
                sun_carrier_viscous_friction_coefficient=mu[0])
    net.connect("gear.F", "b1.C", "b2.C")
    net.connect("b1.P", "b2.P")
    net.expose("D", "gear.B")
    net.expose("S1", "b1.S")
    net.expose("S2", "b2.S")
    drive = ({"S1": sine(3.0, 1.0, 0.2), "D": sine(2.0, 1.7, -0.1, 0.4)}, {"S2": (0.1, 0.7)})
    block = Rig("Differential", *drive, crown_wheel_located=crown,
                carrier_to_driveshaft_teeth_ratio=g, friction_model="constant_efficiency",
                **{D_ETA: eta, D_TH: th, D_MU: mu})
    compare(block.run(2.0), Rig(net, *drive).run(2.0), ("D", "S1", "S2"))
    assert "gear.bevel1.S.t" in block.result.names      # inner blocks logged under the block


# ---- energy balance -------------------------------------------------------------------------
def test_energy_balance_of_a_lossy_train():
    """Torque source -> inertia -> planetary (ring held) -> compound (ring held) -> Ravigneaux
    (carrier held) -> differential -> two wheels with inertia and damping, all gears lossy."""
    m = dt.Model("train")
    m.add("ground", "MechanicalRotationalReference")
    m.add("torque", "Sine", amplitude=20.0, frequency=0.5, bias=5.0, unit="N*m")
    m.add("motor", "IdealTorqueSource")
    m.add("J0", "Inertia", inertia=0.05)
    m.add("pg", "PlanetaryGear", ring_to_sun_teeth_ratio=2.6, friction_model="constant_efficiency",
          **{PG_ETA: [0.95, 0.97], PG_TH: [0.5, 0.5], PG_MU: [0.001, 0.002]})
    m.add("cp", "CompoundPlanetaryGear", planet_to_sun_teeth_ratio=0.8,
          friction_model="constant_efficiency", **{PG_MU: [0.001, 0.001]})
    m.add("J1", "Inertia", inertia=0.02)
    m.add("rv", "RavigneauxGear", friction_model="constant_efficiency",
          **{VISCOUS: [0.001, 0.001, 0.002, 0.002]})
    m.add("df", "Differential", friction_model="constant_efficiency", **{D_MU: [0.01, 0.001]})
    m.add("JL", "Inertia", inertia=1.0)
    m.add("JR", "Inertia", inertia=1.2)
    m.add("dL", "RotationalDamper", damping_coefficient=0.5)
    m.add("dR", "RotationalDamper", damping_coefficient=0.8)
    m.connect("torque.out", "motor.S")
    m.connect("motor.R", "J0.I", "pg.S")
    m.connect("pg.C", "cp.S")
    m.connect("cp.C", "J1.I", "rv.SS")
    m.connect("rv.R", "df.D")
    m.connect("df.S1", "JL.I", "dL.R")
    m.connect("df.S2", "JR.I", "dR.R")
    m.connect("ground.W", "motor.C", "pg.R", "cp.R", "rv.C", "dL.C", "dR.C")
    result = m.simulate(stop_time=3.0, relative_tolerance=1e-9, absolute_tolerance=1e-12)
    balance = result.energy_balance()
    assert balance["relative_closure"] < 1e-6
    gear_loss = sum(result[f"{name}.power_dissipated"] for name in ("pg", "cp", "rv"))
    assert np.min(gear_loss) > -1e-9 and np.max(gear_loss) > 0.1
    assert np.max(np.abs(result["JL.w"])) > 1.0


# ---- parameters: defaults, units, rules, visibility ------------------------------------------
DEFAULTS = {
    PlanetaryGear: {"ring_to_sun_teeth_ratio": (2.0, "1"),
                    "friction_model": ("no_meshing_losses", None),
                    PG_ETA: ([0.96, 0.98], "1"), PG_TH: ([0.01, 0.01], "rad/s"),
                    PG_MU: ([0.0, 0.0], "N*m/(rad/s)")},
    CompoundPlanetaryGear: {"ring_to_planet_teeth_ratio": (2.0, "1"),
                            "planet_to_sun_teeth_ratio": (1.0, "1"),
                            "friction_model": ("no_meshing_losses", None),
                            PG_ETA: ([0.96, 0.98], "1"), PG_TH: ([0.01, 0.01], "rad/s"),
                            PG_MU: ([0.0, 0.0], "N*m/(rad/s)")},
    RavigneauxGear: {"ring_to_large_sun_teeth_ratio": (2.0, "1"),
                     "ring_to_small_sun_teeth_ratio": (3.0, "1"),
                     "friction_model": ("no_meshing_losses", None),
                     EFFICIENCIES: ([0.96, 0.96, 0.98, 0.98], "1"),
                     THRESHOLDS: ([0.01] * 4, "rad/s"), VISCOUS: ([0.0] * 4, "N*m/(rad/s)")},
    Differential: {"crown_wheel_located": (RIGHT, None),
                   "carrier_to_driveshaft_teeth_ratio": (4.0, "1"),
                   "friction_model": ("no_meshing_losses", None),
                   D_ETA: ([0.96, 0.98], "1"), D_TH: ([0.01, 0.01], "rad/s"),
                   D_MU: ([0.0, 0.0], "N*m/(rad/s)")},
}
PORTS = {PlanetaryGear: ["C", "R", "S"], CompoundPlanetaryGear: ["C", "R", "S"],
         RavigneauxGear: ["C", "R", "SL", "SS"], Differential: ["D", "S1", "S2"]}


@pytest.mark.parametrize("cls", list(DEFAULTS), ids=lambda c: c.__name__)
def test_defaults_units_ports_and_options(cls):
    block = cls("x")
    assert [d.name for d in cls.parameters] == list(DEFAULTS[cls])
    for name, (value, unit) in DEFAULTS[cls].items():
        got = block.values[name]
        assert (list(got) if isinstance(value, list) else got) == value, name
        assert cls.declaration(name).unit == unit, name
    assert [p.name for p in cls.ports] == PORTS[cls]
    assert cls.declaration("friction_model").options == ("no_meshing_losses",
                                                         "constant_efficiency")
    assert cls.library == "gears"
    assert cls.type_name() in catalog.entries()
    block.finalize()


def test_differential_crown_options():
    assert Differential.declaration("crown_wheel_located").options == (RIGHT, LEFT)


VALIDATION = [
    (PlanetaryGear, {"ring_to_sun_teeth_ratio": 1.0}, "must be greater than 1"),
    (PlanetaryGear, {"ring_to_sun_teeth_ratio": 0.5}, "must be greater than 1"),
    (PlanetaryGear, {PG_ETA: [0.0, 0.9]}, r"must be in \(0, 1\] \(element 1\)"),
    (PlanetaryGear, {PG_ETA: [0.9, 1.01]}, r"must be in \(0, 1\] \(element 2\)"),
    (PlanetaryGear, {PG_ETA: [0.9]}, "needs 2 elements"),
    (PlanetaryGear, {PG_TH: [0.0, 0.1]}, "must be greater than zero"),
    (PlanetaryGear, {PG_MU: [0.0, -0.1]}, "must be greater than or equal to zero"),
    (PlanetaryGear, {"friction_model": "load_dependent_efficiency"}, "is not an option"),
    (CompoundPlanetaryGear, {"ring_to_planet_teeth_ratio": 1.0}, "must be greater than 1"),
    (CompoundPlanetaryGear, {"planet_to_sun_teeth_ratio": 0.0}, "must be greater than zero"),
    (CompoundPlanetaryGear, {PG_ETA: [-0.5, 0.9]}, r"must be in \(0, 1\]"),
    (CompoundPlanetaryGear, {PG_TH: [0.1, -1.0]}, "must be greater than zero"),
    (CompoundPlanetaryGear, {PG_MU: [-1.0, 0.0]}, "must be greater than or equal to zero"),
    (RavigneauxGear, {"ring_to_large_sun_teeth_ratio": 1.0}, "must be greater than 1"),
    (RavigneauxGear, {"ring_to_small_sun_teeth_ratio": 1.0}, "must be greater than 1"),
    (RavigneauxGear, {EFFICIENCIES: [0.9, 0.9, 0.0, 0.9]}, r"must be in \(0, 1\] \(element 3\)"),
    (RavigneauxGear, {EFFICIENCIES: [0.9, 0.9, 0.9]}, "needs 4 elements"),
    (RavigneauxGear, {THRESHOLDS: [0.1, 0.1, 0.1, 0.0]}, "must be greater than zero"),
    (RavigneauxGear, {VISCOUS: [0.0, -0.1, 0.0, 0.0]}, "must be greater than or equal to zero"),
    (Differential, {"carrier_to_driveshaft_teeth_ratio": 0.0}, "must be greater than zero"),
    (Differential, {"crown_wheel_located": "right"}, "is not an option"),
    (Differential, {D_ETA: [0.9, 0.0]}, r"must be in \(0, 1\]"),
    (Differential, {D_TH: [0.0, 0.1]}, "must be greater than zero"),
    (Differential, {D_MU: [0.0, -0.1]}, "must be greater than or equal to zero"),
]


@pytest.mark.parametrize("cls,values,message", VALIDATION,
                         ids=[f"{c.__name__}-{next(iter(v))[:30]}" for c, v, _ in VALIDATION])
def test_parameter_rules(cls, values, message):
    params = dict(values)
    if any(k in (PG_ETA, PG_TH, EFFICIENCIES, THRESHOLDS, D_ETA, D_TH) for k in params):
        params["friction_model"] = "constant_efficiency"
    with pytest.raises(dt.ParameterError, match=message):
        cls("x", **params).finalize()


def test_ravigneaux_small_sun_ratio_must_exceed_large_sun_ratio():
    for small in (2.0, 1.5):
        block = RavigneauxGear("rv", ring_to_small_sun_teeth_ratio=small)
        with pytest.raises(dt.ParameterError,
                           match="'ring_to_small_sun_teeth_ratio'.*must be greater than the ring "
                                 r"\(R\) to large sun \(SL\) teeth ratio \(2\)"):
            block.finalize()
    RavigneauxGear("rv", ring_to_small_sun_teeth_ratio=2.01).finalize()
    # the rule is checked when a model is built, too
    m = dt.Model("m")
    m.add("rv", "RavigneauxGear", ring_to_large_sun_teeth_ratio=5.0)
    with pytest.raises(dt.ParameterError, match="ring_to_small_sun_teeth_ratio"):
        m.compile()


@pytest.mark.parametrize("cls,name", [(PlanetaryGear, PG_ETA), (CompoundPlanetaryGear, PG_TH),
                                      (RavigneauxGear, EFFICIENCIES), (RavigneauxGear, THRESHOLDS),
                                      (Differential, D_ETA), (Differential, D_TH)])
def test_loss_parameters_are_hidden_without_meshing_losses(cls, name):
    value = list(DEFAULTS[cls][name][0])
    with pytest.raises(dt.ParameterError, match="hidden by the current options.*"
                                                "friction_model: constant_efficiency"):
        cls("x", **{name: value}).finalize()
    cls("x", friction_model="constant_efficiency", **{name: value}).finalize()


def test_values_with_units_and_changes_without_recompiling():
    rig = Rig("PlanetaryGear", {"S": const(3.0), "R": const(0.0)}, {"C": (0.1, 0.0)},
              friction_model="constant_efficiency", **{PG_TH: {"value": [6, 6], "unit": "rpm"}})
    assert list(rig.model.blocks["gear"].values[PG_TH]) == pytest.approx([0.2 * math.pi] * 2)
    first = rig.model.compile()
    rig.model.set("gear.ring_to_sun_teeth_ratio", 5.0)
    assert rig.model.compile() is first
    rig.run(0.1)
    assert np.allclose(rig.w("C"), 0.5, atol=1e-10)          # 3 / (1 + 5)
    # a composite's numbers reach its inner blocks without recompiling either
    rig = Rig("Differential", {"S1": const(1.0), "S2": const(3.0)}, {"D": (0.1, 0.0)})
    first = rig.model.compile()
    rig.model.set("gear.carrier_to_driveshaft_teeth_ratio", 2.0)
    assert rig.model.compile() is first
    rig.run(0.1)
    assert np.allclose(rig.w("D"), 4.0, atol=1e-10)
