"""Rigid body, motors and integrator against analytic solutions, conservation laws and
scipy.integrate.solve_ivp."""

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from quadlab.constants import G0
from quadlab.dynamics import layout as L
from quadlab.dynamics.coefficients import derive, tf2_discretization
from quadlab.dynamics.motor import bldc_acceleration, steady_speed, voltage_for_speed
from quadlab.dynamics.rigid_body import state_derivative
from quadlab.rotations import quat_from_euler, quat_to_dcm
from quadlab.sim.kernel import NAUX, physics_step


def _ideal(af):
    """The airframe with an ideal battery (constant voltage), so the plant is one ODE."""
    return dataclasses.replace(af, battery=dataclasses.replace(af.battery, model="ideal"))


def _x0(w=0.0, euler=(0, 0, 0), omega=(0, 0, 0), vel=(0, 0, 0)):
    x = np.zeros(L.NX)
    x[L.QUAT] = quat_from_euler(*euler)
    x[L.OMEGA] = omega
    x[L.VEL] = vel
    x[L.W] = w
    return x


def _run(c, x, pwm, n, f=None, m=None):
    f = np.zeros(3) if f is None else np.asarray(f, float)
    m = np.zeros(3) if m is None else np.asarray(m, float)
    aux = np.zeros(NAUX)
    pwm = np.asarray(pwm, float)
    for _ in range(n):
        physics_step(c, x, pwm, f, m, aux)
    return x


def test_hover_thrust_balances_weight(f450):
    # GIVEN rotors at sqrt(m g / 4 b) (thesis 3.12), level: THEN no acceleration.
    c = derive(f450, 1e-3)
    xd = state_derivative(0.0, _x0()[:13], np.full(4, f450.hover_rotor_speed()), c)
    np.testing.assert_allclose(xd[3:6], 0.0, atol=1e-12)
    np.testing.assert_allclose(xd[10:13], 0.0, atol=1e-12)


def test_free_fall_is_half_g_t_squared(f450):
    # GIVEN stopped rotors, no drag: z(t) = g t^2 / 2 (RK4 is exact on a quadratic).
    af = dataclasses.replace(f450, body=dataclasses.replace(f450.body, drag_translational_Ns_m=(0, 0, 0)))
    c = derive(_ideal(af), 1e-3)
    x = _run(c, _x0(), np.full(4, 1000.0), 1500)
    assert x[2] == pytest.approx(0.5 * G0 * 1.5**2, rel=1e-12)
    assert x[5] == pytest.approx(G0 * 1.5, rel=1e-12)
    np.testing.assert_allclose(x[L.W], 0.0)


def test_pure_roll_torque_gives_tau_over_ixx(f450):
    # Euler's equation from rest: p' = tau_x / Ixx exactly (no coupling at omega = 0).
    c = derive(f450, 1e-3)
    tau = 0.02
    xd = state_derivative(0.0, _x0()[:13], np.zeros(4), c, m_ext=[tau, 0, 0])
    assert xd[10] == pytest.approx(tau / f450.body.inertia_kgm2[0], rel=1e-14)
    assert xd[11] == 0.0 and xd[12] == 0.0
    # ...and integrated: roll(t) = alpha t^2 / 2 about a fixed axis.
    x = _run(derive(_ideal(f450), 1e-3), _x0(), np.full(4, 1000.0), 500, m=[tau, 0, 0])
    roll = 2 * math.atan2(x[7], x[6])
    assert roll == pytest.approx(0.5 * tau / f450.body.inertia_kgm2[0] * 0.5**2, rel=1e-9)


def test_rotor_thrust_difference_rolls_right(f450):
    # thesis 2.14: M_x = (sqrt(2)/2) l [(F1 + F4) - (F2 + F3)]: left rotors faster -> +roll.
    c = derive(f450, 1e-3)
    wh = f450.hover_rotor_speed()
    w = np.array([wh + 10, wh - 10, wh - 10, wh + 10])
    xd = state_derivative(0.0, _x0()[:13], w, c)
    b, l = f450.rotors.thrust_coeff_N_s2, f450.rotors.arm_length_m
    mx = math.sqrt(2) / 2 * l * b * ((w[0]**2 + w[3]**2) - (w[1]**2 + w[2]**2))
    assert xd[10] == pytest.approx(mx / f450.body.inertia_kgm2[0], rel=1e-12)
    # 2.16 (in FRD the sign of M_z flips with z): M1, M3 spin ccw -> their drag yaws +r.
    w = np.array([wh + 10, wh - 10, wh + 10, wh - 10])
    xd = state_derivative(0.0, _x0()[:13], w, c)
    d = f450.rotors.torque_coeff_Nm_s2
    mz = d * (w[0]**2 - w[1]**2 + w[2]**2 - w[3]**2)
    assert xd[12] == pytest.approx(mz / f450.body.inertia_kgm2[2], rel=1e-12)


def _torque_free(af, omega0, seconds, dt=1e-3):
    c = derive(_ideal(af), dt)
    x = _x0(omega=omega0)
    xs = [x.copy()]
    aux = np.zeros(NAUX)
    pwm, z = np.full(4, 1000.0), np.zeros(3)
    for _ in range(int(round(seconds / dt))):
        physics_step(c, x, pwm, z, z, aux)
        xs.append(x.copy())
    return np.array(xs), c


def test_torque_free_body_conserves_energy_and_angular_momentum(f450):
    # A tumbling asymmetric body (rotors stopped): T = w.Jw/2 and |L| = |R J w| are constants.
    af = dataclasses.replace(f450, body=dataclasses.replace(f450.body, inertia_kgm2=(0.011, 0.013, 0.021)))
    xs, c = _torque_free(af, (2.0, 0.5, 1.0), 10.0)
    j = c[L.C_J:L.C_J + 9].reshape(3, 3)
    w = xs[:, 10:13]
    energy = 0.5 * np.einsum("ni,ij,nj->n", w, j, w)
    l_n = np.einsum("nij,nj->ni", quat_to_dcm(xs[:, 6:10]), w @ j.T)
    assert np.ptp(energy) / energy[0] < 1e-9
    assert np.max(np.linalg.norm(l_n - l_n[0], axis=1)) / np.linalg.norm(l_n[0]) < 1e-8
    # the quaternion stays a unit quaternion
    np.testing.assert_allclose(np.linalg.norm(xs[:, 6:10], axis=1), 1.0, atol=1e-14)


def test_axisymmetric_body_precesses_as_the_analytic_solution(f450):
    # I1 = I2 = I: body rates rotate about z at Omega = (I3 - I)/I * w3 (Euler's equations).
    i, i3 = 0.011, 0.021
    af = dataclasses.replace(f450, body=dataclasses.replace(f450.body, inertia_kgm2=(i, i, i3)))
    wp, w3 = 1.5, 4.0
    xs, _ = _torque_free(af, (wp, 0.0, w3), 5.0)
    t = np.arange(len(xs)) * 1e-3
    om = (i3 - i) / i * w3
    np.testing.assert_allclose(xs[:, 10], wp * np.cos(om * t), atol=1e-9)
    np.testing.assert_allclose(xs[:, 11], wp * np.sin(om * t), atol=1e-9)
    np.testing.assert_allclose(xs[:, 12], w3, atol=1e-12)


def _full_ode(c, v_motor):
    """The plant as one continuous ODE (rigid body + 4 bldc motors at fixed voltages)."""

    def f(t, y):
        w = np.maximum(y[13:17], 0.0)
        wd = np.array([bldc_acceleration(c, wi, vi) for wi, vi in zip(w, v_motor, strict=False)])
        xd = state_derivative(t, y[:13], np.concatenate([w, wd]), c)
        return np.concatenate([xd, wd])

    return f


def test_rk4_step_matches_solve_ivp(f450):
    # GIVEN a tumbling, translating vehicle with unequal motor voltages (ideal battery),
    # WHEN stepped 1 s at 1 kHz, THEN it matches DOP853 at rtol 1e-12.
    af = _ideal(dataclasses.replace(f450, body=dataclasses.replace(f450.body, drag_rotational_Nms2=(1e-4, 1e-4, 2e-4))))
    c = derive(af, 1e-3)
    vb = af.battery.cells * af.battery.nominal_cell_V
    pwm = np.array([1620.0, 1580.0, 1650.0, 1600.0])
    duty = (pwm - 1000.0) / 1000.0
    x = _x0(w=900.0, euler=(0.2, -0.1, 0.5), omega=(0.5, -0.3, 0.8), vel=(1.0, 0.5, -0.2))
    y0 = np.concatenate([x[:13], x[13:17]])
    sol = solve_ivp(_full_ode(c, duty * vb), (0, 1.0), y0, method="DOP853", rtol=1e-12, atol=1e-12)
    ref = sol.y[:, -1]
    ours = _run(c, x, pwm, 1000)
    ref_q = ref[6:10] / np.linalg.norm(ref[6:10])
    np.testing.assert_allclose(ours[13:17], ref[13:17], rtol=1e-9)     # motors: exact solution
    np.testing.assert_allclose(ours[10:13], ref[10:13], atol=1e-8)     # body rates
    np.testing.assert_allclose(ours[6:10], ref_q, atol=1e-9)           # attitude
    np.testing.assert_allclose(ours[0:6], ref[0:6], atol=1e-8)         # position, velocity


def test_bldc_steady_state_and_inverse_map(f450):
    c = derive(f450, 1e-3)
    wh = f450.hover_rotor_speed()
    v = voltage_for_speed(c, wh)
    assert steady_speed(c, v) == pytest.approx(wh, rel=1e-12)
    assert bldc_acceleration(c, wh, v) == pytest.approx(0.0, abs=1e-9)
    # ERRATA 1.2: Kv*V = 1000 rpm/V * 14.8 V = 14 800 rpm unloaded (no drag, no friction)
    noload = dataclasses.replace(f450, rotors=dataclasses.replace(f450.rotors, torque_coeff_Nm_s2=1e-15),
                                 motor=dataclasses.replace(f450.motor, no_load_current_A=0.0))
    w = steady_speed(derive(noload, 1e-3), 14.8)
    assert w * 60 / (2 * math.pi) == pytest.approx(14800.0, rel=1e-6)


def test_bldc_time_constant_includes_propeller_and_load(f450):
    # Linearised about hover: tau = J_r / (K_e^2/R + 2 d w) (ERRATA: 2.58 ignores both).
    c = derive(f450, 1e-3)
    wh = f450.hover_rotor_speed()
    v = voltage_for_speed(c, wh)
    ke, r = f450.motor.ke_V_s_per_rad, f450.motor.resistance_ohm
    tau = f450.rotors.inertia_kgm2 / (ke**2 / r + 2 * f450.rotors.torque_coeff_Nm_s2 * wh)
    eps = 1e-3
    slope = (bldc_acceleration(c, wh + eps, v) - bldc_acceleration(c, wh - eps, v)) / (2 * eps)
    assert -1.0 / slope == pytest.approx(tau, rel=1e-6)
    assert 0.015 < tau < 0.03  # ~22 ms, against the thesis's 1.7 ms


def test_tf2_motor_is_the_exact_step_response_of_2_61(thesis):
    # 2.61: K/((1 + s/p1)(1 + s/p2)) step: w(t) = K V (1 - (p2 e^{-p1 t} - p1 e^{-p2 t})/(p2 - p1))
    k, tm, tmte = 83.7758, 0.0017223, 8.6808e-10
    p = np.sort(-np.roots([tmte, tm, 1.0]))
    p1, p2 = p
    v, h = 10.0, 1e-3
    phi, gam = tf2_discretization(k, tm, tmte, h)
    s = np.zeros(2)
    for n in range(1, 11):
        s = phi @ s + gam * v
        t = n * h
        ref = k * v * (1 - (p2 * np.exp(-p1 * t) - p1 * np.exp(-p2 * t)) / (p2 - p1))
        assert s[0] == pytest.approx(ref, rel=1e-10)
    # ...and the same inside the simulator (ideal battery 14.8 V, full duty).
    c = derive(thesis, h)
    x = _run(c, _x0(), np.full(4, 2000.0), 10)
    ref = k * 14.8 * (1 - (p2 * np.exp(-p1 * 0.01) - p1 * np.exp(-p2 * 0.01)) / (p2 - p1))
    np.testing.assert_allclose(x[L.W], ref, rtol=1e-10)


def test_gyroscopic_moment_sign_follows_the_spin_directions(f450):
    # Spin only M2 and M4 (cw from above: angular momentum along +z_b) and roll at p:
    # -omega x h_r = -(p, 0, 0) x (0, 0, h) = (0, p h, 0): a nose-up pitch acceleration.
    c = derive(f450, 1e-3)
    w = np.array([0.0, 800.0, 0.0, 800.0])
    p = 1.0
    xd0 = state_derivative(0.0, _x0()[:13], w, c)
    xd = state_derivative(0.0, _x0(omega=(p, 0, 0))[:13], w, c)
    h = f450.rotors.inertia_kgm2 * 1600.0
    ixx, iyy, izz = f450.body.inertia_kgm2
    expected = (p * h) / iyy  # plus Euler coupling (zero here: q = r = 0)
    assert xd[11] - xd0[11] == pytest.approx(expected, rel=1e-12)


def test_batch_plant_step_equals_one_at_a_time(f450, thesis):
    # a leading batch axis: two airframes, different pulses, stepped at once
    from quadlab.sim.kernel import plant_step

    c = np.stack([derive(f450, 1e-3), derive(thesis, 1e-3)] * 40)
    x = np.stack([_x0(w=900.0, omega=(0.1, -0.2, 0.3))] * 80)
    pwm = np.linspace(1500.0, 1700.0, 80)[:, None] * np.ones(4)
    ref = x.copy()
    for k in range(80):
        plant_step(ref[k], pwm[k], c[k])
    plant_step(x, pwm, c)          # 80 >= 64: the parallel path
    np.testing.assert_array_equal(x, ref)
