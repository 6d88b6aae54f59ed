"""The closed loop: hover, the thesis scenarios, batch = single, results on disk."""

import dataclasses
import math

import numpy as np
import pytest

from quadlab.errors import ConfigError
from quadlab.params import load_airframe
from quadlab.sim.closed_loop import simulate, simulate_batch
from quadlab.sim.metrics import run_step_metrics, step_metrics
from quadlab.sim.result import SimResult
from quadlab.sim.scenario import load_scenario, scenario_from_dict, scenario_names


def test_hover_holds_at_sqrt_mg_over_4b(thesis):
    # Ideal battery + the 2.61 motor's static gain: the ESC map is exact, so the rotors
    # settle at sqrt(m g / 4 b) and the vehicle neither climbs nor sinks.
    sc = scenario_from_dict({"name": "hover", "duration_s": 3.0})
    r = simulate(thesis, sc)
    wh = math.sqrt(0.95 * 9.80665 / (4 * 2.52e-6))
    for i in range(1, 5):
        assert r[f"w{i}"][-1] == pytest.approx(wh, rel=1e-9)
    assert abs(r["pos_n_z"][-1]) < 1e-9
    np.testing.assert_allclose(np.linalg.norm([r[f"q_{a}"] for a in "wxyz"], axis=0), 1.0, atol=1e-12)


def test_shipped_thesis_scenarios_exist():
    assert {"fig_III_13", "fig_III_14_rad", "fig_III_14_deg", "attitude_steps", "hover_endurance"} <= set(
        scenario_names())


def test_fig_III_13_tracks_every_setpoint_change(thesis):
    sc = load_scenario("fig_III_13")
    r = simulate(thesis, sc)
    ms = run_step_metrics(r, sc)
    assert len(ms) == 8
    for m in ms:
        # III.5: "the measured values follow the desired values": settled, small error.
        assert abs(m.steady_state_error) < math.radians(0.15), m
        assert m.overshoot_pct < 10.0, m
        assert m.settling_time < 5.0, m
    # the run is deterministic: metrics are stable bit for bit
    r2 = simulate(thesis, sc)
    np.testing.assert_array_equal(r.log.data, r2.log.data)


def test_fig_III_14_as_printed_leaves_the_small_angle_model(thesis):
    # 1 rad on all three axes: attitude is reached, but with thrust held at m g the
    # vertical thrust is m g cos(1) cos(1) = 0.29 m g, so the quadrotor falls.
    r = simulate(thesis, load_scenario("fig_III_14_rad"))
    assert r["roll"][-1] == pytest.approx(1.0, abs=0.02)
    assert r["pitch"][-1] == pytest.approx(1.0, abs=0.02)
    assert r["yaw"][-1] == pytest.approx(1.0, abs=0.02)
    t = r.t[-1] - 0.5
    fall = 0.5 * 9.80665 * (1 - math.cos(1) ** 2) * t**2
    assert r["pos_n_z"][-1] == pytest.approx(fall, rel=0.1)  # falling, ~ as predicted


def test_fig_III_14_in_degrees_stays_near_hover(thesis):
    r = simulate(thesis, load_scenario("fig_III_14_deg"))
    for ax in ("roll", "pitch", "yaw"):
        assert r[ax][-1] == pytest.approx(math.radians(1.0), abs=math.radians(0.02))
    # without tilt compensation even 1 deg sinks it slowly: g (1 - cos^2 1deg) t^2 / 2
    t = r.t[-1] - 0.5
    assert r["pos_n_z"][-1] == pytest.approx(0.5 * 9.80665 * (1 - math.cos(math.radians(1)) ** 2) * t**2, rel=0.2)


def test_default_scenario_metrics(f450):
    sc = load_scenario("attitude_steps")
    r = simulate(f450, sc)
    ms = {(m.axis, round(m.t_step)): m for m in run_step_metrics(r, sc)}
    assert set(ms) == {("roll", 1), ("roll", 4), ("pitch", 5), ("pitch", 8), ("yaw", 9)}
    for m in ms.values():
        assert 0.1 < m.rise_time < 0.6
        assert abs(m.steady_state_error) < math.radians(0.2)
    assert not r.info["diverged"]
    assert r.info["flight_time_s"] > 5 * 60


def test_batch_equals_single_runs(f450):
    sc = load_scenario("attitude_steps")
    sc = dataclasses.replace(sc, duration_s=3.0)
    heavy = dataclasses.replace(f450, body=dataclasses.replace(f450.body, mass_kg=1.1))
    b = simulate_batch([f450, heavy, f450], sc, nominal=f450, log_hz=50.0)
    single = simulate(heavy, sc, nominal=f450)
    assert b["iae_roll"][1] == pytest.approx(single.metrics["iae_roll"], rel=1e-12)
    np.testing.assert_array_equal(b.metrics[0], b.metrics[2])
    assert b["iae_roll"][1] != b["iae_roll"][0]
    assert b.log.shape[0] == 3 and b.vehicle_steps == 3 * 3000


def test_result_round_trip(tmp_path, f450):
    sc = dataclasses.replace(load_scenario("attitude_steps"), duration_s=1.0)
    r = simulate(f450, sc)
    paths = r.save(tmp_path)
    back = SimResult.load_npz(paths["npz"])
    np.testing.assert_array_equal(back.log.data, r.log.data)
    assert back.log.unit("v_batt") == "V"
    header = paths["csv"].read_text().splitlines()[0]
    assert header.startswith("t [s],pos_n_x [m]")
    data = np.loadtxt(paths["csv"], delimiter=",", skiprows=1)
    np.testing.assert_allclose(data, r.log.data, rtol=1e-8, atol=1e-12)


def test_progress_bar_shows_on_long_runs(f450, capsys):
    sc = scenario_from_dict({"name": "p", "duration_s": 1.0})
    simulate(f450, sc, progress=True)
    err = capsys.readouterr().err
    assert "100.0 %" in err and "[" in err


def test_step_metrics_of_a_second_order_response():
    # Underdamped 2nd order, zeta = 0.5, wn = 2: overshoot exp(-pi z / sqrt(1-z^2)) = 16.3 %
    z, wn = 0.5, 2.0
    t = np.linspace(0, 20, 200001)
    wd = wn * math.sqrt(1 - z * z)
    y = 1 - np.exp(-z * wn * t) * (np.cos(wd * t) + z / math.sqrt(1 - z * z) * np.sin(wd * t))
    m = step_metrics(t, y, 0.0, 1.0, 0.0, 20.0)
    assert m.overshoot_pct == pytest.approx(100 * math.exp(-math.pi * z / math.sqrt(1 - z * z)), rel=1e-3)
    assert m.iae > 0 and abs(m.steady_state_error) < 1e-6


@pytest.mark.parametrize(
    "patch, message",
    [
        ({"duration_s": -1.0}, "duration_s must be > 0"),
        ({"rates": {"physics_hz": 1000.0, "controller_hz": 300.0}}, "integer multiple"),
        ({"setpoint": {"roll": [{"at_s": 1.0}]}}, r"setpoint.roll\[0\]: missing key 'value'"),
        ({"setpoint": {"roll": [{"at_s": 2.0, "value": 1}, {"at_s": 1.0, "value": 0}]}}, "time order"),
        ({"setpoint": {"rol": []}}, "did you mean 'roll'"),
        ({"setpoint": {"unit": "grad"}}, "'deg' or 'rad'"),
        ({"disturbance": [{"kind": "wind", "start_s": 0, "stop_s": 1, "value": [0, 0, 0]}]}, "expected one of"),
        ({"initial": {"euler_deg": [0, 0]}}, "list of 3 numbers"),
    ],
)
def test_bad_scenarios_get_one_line(patch, message):
    d = {"name": "bad", "duration_s": 1.0, **patch}
    with pytest.raises(ConfigError, match=message) as exc:
        sc = scenario_from_dict(d, "bad.toml")
        simulate(load_airframe("f450"), sc)
    assert "\n" not in str(exc.value)


def test_batch_with_one_controller_per_vehicle(f450):
    # A population of gain sets flown as one batch equals flying each on its own.
    sc = dataclasses.replace(load_scenario("attitude_steps"), duration_s=3.0)
    soft = dataclasses.replace(f450, controller=dataclasses.replace(
        f450.controller, roll=dataclasses.replace(f450.controller.roll, kp=1.5)))
    b = simulate_batch([f450, f450], sc, nominal=[f450, soft])
    assert b["iae_roll"][0] == pytest.approx(simulate(f450, sc).metrics["iae_roll"], rel=1e-12)
    assert b["iae_roll"][1] == pytest.approx(simulate(f450, sc, nominal=soft).metrics["iae_roll"], rel=1e-12)
    assert b["iae_roll"][0] != b["iae_roll"][1]
    with pytest.raises(ConfigError, match="nominal airframes for"):
        simulate_batch([f450, f450], sc, nominal=[f450])


def _structure(af, structure, error="euler"):
    return dataclasses.replace(af, controller=dataclasses.replace(af.controller, structure=structure,
                                                                   attitude_error=error))


def _assert_batch_matches_singles(b, plants, sc, nominal, picks, log_hz=50.0):
    every = int(round((sc.controller_hz or nominal.controller.rate_hz) / log_hz))  # simulate(): every tick
    for i in picks:
        r = simulate(plants[i], sc, nominal=nominal)
        for name in ("iae_roll", "ise_pitch", "effort_z", "sat_time", "max_motor_current", "charge_C"):
            assert b[name][i] == pytest.approx(r.metrics[name], rel=1e-12, abs=1e-15), name
        np.testing.assert_allclose(b.log[i], r.log.data[::every], rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("structure", ["angle_pid", "cascade"])
def test_simd_block_batch_equals_single_runs(f450, structure):
    # 40 vehicles: one full SIMD block of 32 and a padded one of 8 (kernel._run_block: the
    # controller ticks and the physics as SIMD loops over the block's vehicles).
    # Reference: the same vehicles flown one at a time by simulate() (run_vehicle).
    from quadlab.sim import kernel as K

    nominal = _structure(f450, structure)
    sc = dataclasses.replace(load_scenario("attitude_steps"), duration_s=2.0)
    masses = np.linspace(0.95, 1.15, 40)
    plants = [dataclasses.replace(nominal, body=dataclasses.replace(f450.body, mass_kg=float(m))) for m in masses]
    assert 40 >= K.BLOCK // 2
    b = simulate_batch(plants, sc, nominal=nominal, log_hz=50.0)
    _assert_batch_matches_singles(b, plants, sc, nominal, (0, 17, 31, 32, 39))
    assert len(set(b["iae_roll"])) > 30  # the vehicles differ
    assert (np.max(np.abs(b.log[:, :, 47])) > 0.0) == (structure == "cascade")  # p_sp: the cascade's only


def test_simd_block_batch_with_outer_loops_equals_single_runs(f450):
    # Altitude and position hold under a gust: the outer loops run per vehicle before the
    # block's SIMD controller loop (kernel._block_inputs); a partial block of 34 = 32 + 2.
    sc = scenario_from_dict({
        "name": "hold", "duration_s": 3.0, "initial": {"position_m": [0.0, 0.0, -1.0]},
        "setpoint": {"north": [{"at_s": 0.0, "value": 0.0}, {"at_s": 1.0, "value": 0.5}],
                     "east": [{"at_s": 0.0, "value": 0.0}], "altitude": [{"at_s": 0.0, "value": 1.5}]},
        "disturbance": [{"kind": "gust", "start_s": 0.5, "stop_s": 1.5, "value": [0.0, 4.0, 0.0]}]})
    assert sc.has_outer
    masses = np.linspace(0.95, 1.15, 34)
    plants = [dataclasses.replace(f450, body=dataclasses.replace(f450.body, mass_kg=float(m))) for m in masses]
    b = simulate_batch(plants, sc, nominal=f450, log_hz=50.0)
    _assert_batch_matches_singles(b, plants, sc, f450, (0, 20, 33))
    assert np.nanmax(np.abs(b.log[:, :, 1])) > 0.1  # it flew north


def test_vehicles_dying_inside_a_simd_block_are_scored_as_one_by_one(f450, monkeypatch):
    # Two of 34 vehicles get a non-finite push at t = 1 s and die mid-block; the block path
    # (kernel._run_block: dead lanes keep being computed, their scores frozen at death) must
    # give the same metrics, logs and final states of the living as the one-by-one path
    # (kernel._run_vehicles -> run_vehicle, which returns at the failing tick).
    from quadlab.sim import kernel as K

    sc = dataclasses.replace(load_scenario("attitude_steps"), duration_s=2.0)
    captured = {}
    monkeypatch.setattr(K, "run_batch", lambda *a: captured.setdefault("args", a))
    simulate_batch(f450, sc, n=34, log_hz=50.0)
    monkeypatch.undo()
    X, C, CC, CN, CS, sp, DIST, k0, n, sub, dtc, LOG, every, ACC, AUX, onoise, outer = captured["args"]
    DIST = np.ascontiguousarray(np.repeat(DIST, 34, axis=0))
    k_push = int(round(1.0 / dtc))
    for v in (3, 33):
        DIST[v, k_push:, 0] = np.inf
    runs = {}
    for path in ("block", "one_by_one"):
        x, cs, acc, aux, log = X.copy(), CS.copy(), ACC.copy(), AUX.copy(), LOG.copy()
        if path == "block":  # blocks of 32 and 2 (padded)
            K.run_batch(x, C, CC, CN, cs, sp, DIST, k0, n, sub, dtc, log, every, acc, aux, onoise, outer)
        else:
            K._run_vehicles(x, C, CC, CN, cs, sp, DIST, False, k0, n, sub, dtc, log, every, acc, aux, onoise, outer)
        runs[path] = (acc, log, x)
    (acc_b, log_b, x_b), (acc_1, log_1, x_1) = runs["block"], runs["one_by_one"]
    assert acc_b[3, 15] == acc_b[33, 15] == 1.0 and np.all(np.delete(acc_b[:, 15], [3, 33]) == 0.0)
    np.testing.assert_allclose(acc_b, acc_1, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(log_b, log_1, rtol=1e-10, atol=1e-12)  # NaN rows after death on both
    assert np.all(np.isnan(log_b[3, k_push // every + 1:]))
    alive = np.delete(np.arange(34), [3, 33])
    np.testing.assert_allclose(x_b[alive], x_1[alive], rtol=1e-12, atol=1e-12)


def test_batch_with_a_quaternion_error_controller_runs_one_by_one(f450):
    # The quaternion attitude error takes library trig: not a lean_controller, so the batch
    # runs run_vehicle per vehicle (same results as simulate()).
    from quadlab.control.attitude import controller_coefficients, lean_controller

    nominal = _structure(f450, "cascade", "quaternion")
    assert not lean_controller(controller_coefficients(nominal))
    assert lean_controller(controller_coefficients(f450))
    sc = dataclasses.replace(load_scenario("attitude_steps"), duration_s=1.0)
    plants = [dataclasses.replace(nominal, body=dataclasses.replace(f450.body, mass_kg=float(m)))
              for m in np.linspace(0.95, 1.15, 20)]
    b = simulate_batch(plants, sc, nominal=nominal, log_hz=50.0)
    _assert_batch_matches_singles(b, plants, sc, nominal, (0, 19))


def test_batch_of_non_lean_vehicles_runs_one_by_one(thesis):
    # tf2 motors (the thesis preset): not lean, so the batch takes run_vehicle per vehicle.
    from quadlab.dynamics.coefficients import derive
    from quadlab.dynamics.motor import lean_vehicle

    assert not lean_vehicle(derive(thesis, 1e-3))
    sc = dataclasses.replace(load_scenario("fig_III_13"), duration_s=1.0)
    b = simulate_batch(thesis, sc, n=20)
    r = simulate(thesis, sc)
    assert np.all(b["iae_pitch"] == pytest.approx(r.metrics["iae_pitch"], rel=1e-12))
