"""Issue 4 features of the plant/controller: cascade, quaternion error, benches, faults,
wind.  References: analytic periods, symmetry (q and −q), statistics of the wind model."""

import dataclasses as dc
import math

import numpy as np
import pytest

from quadlab.control.attitude import NCS, controller_coefficients, controller_reset, controller_tick
from quadlab.dynamics.coefficients import derive
from quadlab.rotations import quat_from_euler
from quadlab.sim.closed_loop import simulate
from quadlab.sim.metrics import run_step_metrics
from quadlab.sim.scenario import dryden_wind, load_scenario, scenario_from_dict


def _with(af, **kw):
    return dc.replace(af, controller=dc.replace(af.controller, **kw))


def _tick(af, q, omega, sp):
    cc, cn = controller_coefficients(af), derive(af, 1e-3)
    cs = np.zeros(NCS)
    controller_reset(cs)
    pwm, cmd = np.zeros(4), np.zeros(20)
    controller_tick(cc, cn, cs, np.asarray(q, float), np.asarray(omega, float), np.asarray(sp, float),
                    16.0, 0.002, pwm, cmd)
    return pwm, cmd


@pytest.mark.parametrize("structure", ["angle_pid", "cascade"])
def test_q_and_minus_q_give_identical_commands(f450, structure):
    # PX4's antipodal sweep: over many attitudes, q and -q must command the same.
    af = _with(f450, structure=structure, attitude_error="quaternion")
    rng = np.random.default_rng(1)
    for _ in range(50):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        om = rng.normal(size=3)
        sp = [*rng.uniform(-1, 1, 3), math.nan]
        a, ca = _tick(af, q, om, sp)
        b, cb = _tick(af, -q, om, sp)
        np.testing.assert_allclose(a, b, atol=1e-9)
        np.testing.assert_allclose(ca[1:4], cb[1:4], atol=1e-12)


def test_quaternion_error_takes_the_short_way_across_yaw_wrap(f450):
    # Yaw 179 deg, setpoint -179 deg: 2 deg to go, positive yaw torque (not 358 deg back).
    af = _with(f450, structure="cascade", attitude_error="quaternion")
    q = quat_from_euler(0.0, 0.0, math.radians(179.0))
    _, cmd = _tick(af, q, [0, 0, 0], [0, 0, math.radians(-179.0), math.nan])
    assert cmd[16] == pytest.approx(af.controller.angle_kp[2] * math.radians(2.0), rel=1e-6)
    assert cmd[3] > 0


@pytest.mark.parametrize("structure", ["angle_pid", "cascade"])
def test_zero_error_commands_zero_torque(f450, structure):
    # PX4 AllZeroCase: level, still, setpoint level -> no torque, hover thrust.
    _, cmd = _tick(_with(f450, structure=structure), [1, 0, 0, 0], [0, 0, 0], [0, 0, 0, math.nan])
    np.testing.assert_array_equal(cmd[1:4], 0.0)
    assert cmd[0] == pytest.approx(0.95 * 9.80665)


def test_cascade_tracks_attitude_steps(f450):
    sc = load_scenario("attitude_steps")
    r = simulate(_with(f450, structure="cascade"), sc)
    for m in run_step_metrics(r, sc):
        assert abs(m.steady_state_error) < math.radians(0.3), m
        assert m.rise_time < 0.6, m


def _bench(mode, **kw):
    return scenario_from_dict({
        "name": f"bench_{mode}", "duration_s": 8.0,
        "initial": {"euler_deg": [5.0, -4.0, 3.0] if mode != "single_axis" else [5.0, 0.0, 0.0],
                    "omega_dps": [20.0, -15.0, 10.0] if mode != "single_axis" else [20.0, 0.0, 0.0]},
        # on the hinge only roll is commanded (as on the thesis's bench: the other PIDs
        # would wind up against the bearing)
        "setpoint": {"roll": [{"at_s": 1.0, "value": 10.0}]} if mode == "single_axis" else
                    {"roll": [{"at_s": 1.0, "value": 10.0}], "pitch": [{"at_s": 2.0, "value": -8.0}],
                     "yaw": [{"at_s": 1.5, "value": 20.0}]},
        "bench": {"mode": mode, **kw},
    })


def test_single_axis_bench_frees_only_roll(f450):
    r = simulate(f450, _bench("single_axis", axis="roll", friction_Nms_rad=[0.01, 0.0, 0.0]))
    assert r["roll"][-1] == pytest.approx(math.radians(10.0), abs=math.radians(0.5))
    for ch in ("pitch", "yaw", "omega_b_y", "omega_b_z", "pos_n_x", "pos_n_y", "pos_n_z"):
        assert np.max(np.abs(r[ch])) < 1e-12, ch


def test_gimbal_frees_attitude_and_holds_position(f450):
    r = simulate(f450, _bench("gimbal", inertia_kgm2=[0.004, 0.004, 0.006]))
    assert r["pitch"][-1] == pytest.approx(math.radians(-8.0), abs=math.radians(0.5))
    assert r["yaw"][-1] == pytest.approx(math.radians(20.0), abs=math.radians(1.0))
    for ch in ("pos_n_x", "pos_n_y", "pos_n_z", "vel_n_x", "vel_n_z"):
        assert np.max(np.abs(r[ch])) < 1e-12, ch


def test_bifilar_twist_period_is_the_corrected_3_1(f450):
    # Motors off (thrust 0 → rotors stopped), yaw released from 10 deg: the cords twist it
    # back with period T = 2 pi sqrt(I L / (m g r^2)) (ERRATA 3.1, small angles).
    L, sep = 1.2, 0.4
    sc = scenario_from_dict({
        "name": "bifilar", "duration_s": 12.0, "rates": {"physics_hz": 1000.0, "controller_hz": 500.0},
        "initial": {"euler_deg": [0.0, 0.0, 10.0], "rotors": "stopped"},
        "setpoint": {"thrust": [{"at_s": 0.0, "value": 0.0}]},
        "bench": {"mode": "bifilar", "cord_length_m": L, "cord_separation_m": sep},
    })
    off = _with(f450, i_reset_thrust=0.0)
    off = dc.replace(off, esc=dc.replace(off.esc, pwm_idle_us=1000.0))
    r = simulate(off, sc)
    yaw = r["yaw"]
    up = np.flatnonzero((yaw[:-1] < 0) & (yaw[1:] >= 0))
    period = np.mean(np.diff(r.t[up]))
    izz = f450.body.inertia_kgm2[2]
    expected = 2 * math.pi * math.sqrt(izz * L / (0.95 * 9.80665 * (sep / 2) ** 2))
    assert period == pytest.approx(expected, rel=2e-3)
    assert np.max(np.abs(r["pos_n_z"])) < 1e-12


def test_com_offset_needs_a_standing_torque(f450):
    # The COM sits 1 cm to the right: the thrust's moment arm about it leaves
    # m g y = 0.95 * 9.81 * 0.01 = 0.093 N m of roll torque to cancel.  With the thesis's
    # gains (tiny Ki) proportional action supplies it first, with a standing roll error
    # e = m g y / Kp (Kp in N m/rad) that the integrator then slowly removes.
    sc = scenario_from_dict({"name": "com", "duration_s": 8.0, "plant": {"com_offset_m": [0.0, 0.01, 0.0]}})
    r = simulate(f450, sc)
    need = 0.95 * 9.80665 * 0.01
    k = np.searchsorted(r.t, 1.0)
    assert r["torque_x_cmd"][k] == pytest.approx(-need, rel=0.02)
    assert r["roll"][k] == pytest.approx(need / f450.torque_gains()[0, 0], rel=0.05)
    assert r["roll"][-1] < r["roll"][k]  # the integrator at work
    # The cascade's rate integrator rejects the constant torque completely.
    rc = simulate(_with(f450, structure="cascade"), sc)
    assert abs(rc["roll"][-1]) < math.radians(0.2)


def test_weak_motor_is_compensated(f450):
    sc = scenario_from_dict({"name": "weak", "duration_s": 8.0,
                             "plant": {"motor_thrust_factor": [1.0, 1.0, 0.85, 1.0]}})
    r = simulate(_with(f450, structure="cascade"), sc)
    assert abs(r["roll"][-1]) < math.radians(0.3) and abs(r["pitch"][-1]) < math.radians(0.3)
    assert r["w3"][-1] > 1.05 * r["w1"][-1]  # the weak rear-right motor spins faster


def test_one_minus_cosine_gust_shape(f450):
    sc = scenario_from_dict({"name": "g", "duration_s": 3.0, "disturbance": [
        {"kind": "gust", "start_s": 1.0, "stop_s": 2.0, "value": [4.0, 0.0, 0.0]}]})
    t = np.arange(1500) * 0.002
    d = sc.disturbance_table(t, f450.body.drag_translational_Ns_m)
    peak = d[np.argmin(np.abs(t - 1.5)), 0]
    assert peak == pytest.approx(0.10 * 4.0, rel=1e-6)       # K_ft * w_peak at mid-gust
    assert d[t < 1.0].max() == 0.0 and d[t >= 2.0].max() == 0.0


def test_dryden_wind_statistics():
    # stationary std = sigma; lag-k autocorrelation = exp(-V k dt / L)
    rng = np.random.default_rng(7)
    sigma, L, V, dt = np.array([1.5, 1.0, 0.5]), 20.0, 5.0, 0.01
    w = dryden_wind(200_000, dt, sigma, L, V, rng)
    np.testing.assert_allclose(w.std(axis=0), sigma, rtol=0.05)
    k = 40
    rho = np.mean(w[:-k, 0] * w[k:, 0]) / w[:, 0].var()
    assert rho == pytest.approx(math.exp(-V * k * dt / L), abs=0.03)


@pytest.mark.parametrize("structure", ["angle_pid", "cascade"])
def test_integrators_reset_at_low_throttle(f450, structure):
    # The three torque PIDs (angle PIDs, or the cascade's rate PIDs: the same state slots
    # cs[0], cs[4], cs[8]) integrate an error on every axis, then are held at zero below
    # i_reset_thrust.
    af = _with(f450, i_reset_thrust=0.5, structure=structure)
    cc, cn = controller_coefficients(af), derive(af, 1e-3)
    cs = np.zeros(NCS)
    controller_reset(cs)
    pwm, cmd = np.zeros(4), np.zeros(20)
    for thrust in (9.0, 9.0, 2.0):
        controller_tick(cc, cn, cs, np.array([1.0, 0, 0, 0]), np.zeros(3),
                        np.array([0.2, 0.1, 0.3, thrust]), 16.0, 0.002, pwm, cmd)
        if thrust > 5:
            assert cs[0] > 0 and cs[4] > 0 and cs[8] > 0
    assert cs[0] == cs[4] == cs[8] == 0.0
