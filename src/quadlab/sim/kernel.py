"""The compiled closed loop: one physics step, and the time loop around it.

Reads top to bottom as the signal chain (STYLE rule 27):
controller tick (ZOH at the controller rate) → ESC → battery → motors → rigid body (RK4)
→ log.  Every stage is one named call into the pure kernels of ``quadlab.dynamics`` and
``quadlab.control``; nothing here allocates inside the loop.

The physics and the attitude controller are written with values, not arrays (tuples in,
tuples out, selects instead of branches; see :func:`physics_step_at` and
:func:`~quadlab.control.attitude.controller_tick`), so the same code serves one vehicle and
the batch.  The batch runs blocks of :data:`BLOCK` vehicles in parallel (``prange``);
inside a block everything a vehicle's loop reads or writes is transposed (one row per
quantity, one column per vehicle), and the controller ticks and the physics steps are each
one loop over the block's vehicles that LLVM compiles to SIMD code (4 vehicles per AVX2
instruction).  Each vehicle keeps its own state, coefficients, controller and
accumulators; the setpoint schedule is shared, the disturbance schedule shared or per vehicle.
"""

from __future__ import annotations

import numpy as np
from numba import prange

from quadlab._jit import column, kernel, parallel_kernel
from quadlab.control.attitude import NCC, NCS, controller_tick, lean_controller
from quadlab.control.outer import outer_loop
from quadlab.control.pid import wrap_pi
from quadlab.dynamics import layout as L
from quadlab.dynamics.battery import battery_update, loaded_voltage, ocv_cell, soc_of
from quadlab.dynamics.motor import lean_vehicle, motor_advance, motor_currents
from quadlab.dynamics.rigid_body import body_rates, body_state, rk4_combine, rk4_stage, store_body
from quadlab.rotations import quat_normalize_k, quat_to_euler_k

__all__ = ["physics_step", "physics_step_at", "plant_step", "control_tick", "run_vehicle", "run_batch",
           "LOG_CHANNELS", "NLOG", "NACC", "ACC_NAMES", "NSCRATCH", "NAUX"]

# (name, unit) of each logged column, in order.
LOG_CHANNELS = (
    [("t", "s")]
    + [(f"pos_n_{a}", "m") for a in "xyz"]
    + [(f"vel_n_{a}", "m/s") for a in "xyz"]
    + [(f"q_{a}", "-") for a in "wxyz"]
    + [("roll", "rad"), ("pitch", "rad"), ("yaw", "rad")]
    + [(f"omega_b_{a}", "rad/s") for a in "xyz"]
    + [(f"w{i}", "rad/s") for i in range(1, 5)]
    + [(f"pwm{i}", "us") for i in range(1, 5)]
    + [("roll_sp", "rad"), ("pitch_sp", "rad"), ("yaw_sp", "rad"), ("thrust_sp", "N")]
    + [("thrust_cmd", "N"), ("torque_x_cmd", "N m"), ("torque_y_cmd", "N m"), ("torque_z_cmd", "N m")]
    + [(f"w{i}_cmd", "rad/s") for i in range(1, 5)]
    + [("sat_roll_pitch", "-"), ("sat_thrust", "-"), ("sat_yaw", "-")]
    + [("v_batt", "V"), ("i_batt", "A"), ("soc", "-")]
    + [(f"i_motor{i}", "A") for i in range(1, 5)]
    + [("p_sp", "rad/s"), ("q_sp", "rad/s"), ("r_sp", "rad/s")]
    + [("north_sp", "m"), ("east_sp", "m"), ("altitude_sp", "m")]
)
NLOG = len(LOG_CHANNELS)

ACC_NAMES = (
    "iae_roll", "iae_pitch", "iae_yaw", "ise_roll", "ise_pitch", "ise_yaw",
    "effort_x", "effort_y", "effort_z", "sat_time", "maxerr_roll", "maxerr_pitch",
    "maxerr_yaw", "charge_C", "max_motor_current", "nonfinite",
)
NACC = len(ACC_NAMES)
NSCRATCH = 34  # run_vehicle's scratch: pulses 0:4, controller outputs 4:24, disturbance 24:30, setpoint 30:34
_NO_MEAS = np.zeros((1, 7))
NAUX = 8  # v_batt, i_batt, i_motor(4), spare(2)


@kernel
def physics_step(c, x, pwm, f_ext, m_ext, aux):
    """Advance state ``x`` (NX,) by one physics step ``c[C_DT]`` under ESC pulses ``pwm``.

    ``aux`` receives the pack voltage and current and the motor currents at the start of
    the step.  Everything between reading ``x`` and writing it back is values, not arrays
    (no workspace, no views): one vehicle's step stays in registers, and the batch's loop
    over vehicles compiles to SIMD code (with the battery's table lookup done before it:
    :func:`physics_step_at`).
    """
    physics_step_at(c, x, pwm, f_ext, m_ext, aux, ocv_cell(c, soc_of(c, x[L.BQ])))


@kernel(inline=True)
def physics_step_at(c, x, pwm, f_ext, m_ext, aux, v_ocv_cell, lean=False):
    """:func:`physics_step` given the open-circuit cell voltage at the start of the step.

    ``lean``: the caller guarantees :func:`~quadlab.dynamics.motor.lean_vehicle` (free
    flight, bldc motors with real Riccati roots), and the other branches are compiled out.
    In a SIMD loop every lane computes every branch, so this halves the batch's cost for
    the common case; the results are the same.
    """
    dt = c[L.C_DT]
    # ESC: pulse -> duty cycle.
    lo = c[L.C_PWM_MIN]
    inv_span = c[L.C_INV_PWM_SPAN]
    duty = (min(1.0, max(0.0, (pwm[0] - lo) * inv_span)), min(1.0, max(0.0, (pwm[1] - lo) * inv_span)),
            min(1.0, max(0.0, (pwm[2] - lo) * inv_span)), min(1.0, max(0.0, (pwm[3] - lo) * inv_span)))
    w0 = (x[13], x[14], x[15], x[16])
    wd0 = (x[17], x[18], x[19], x[20])
    # Battery: loaded voltage with these duties (closed form), motor voltages.
    vb, ib = loaded_voltage(c, v_ocv_cell, x[L.BVRC], duty, w0, wd0, lean)
    vm = (duty[0] * vb, duty[1] * vb, duty[2] * vb, duty[3] * vb)
    # Motors: exact to t + dt/2 and t + dt (a cascade upstream of the body).
    wd0, wh, wdh, wf, wdf = motor_advance(c, w0, wd0, vm, lean)
    # Rigid body: classic RK4, the stages reading the rotor speeds at their own times.
    fe = (f_ext[0], f_ext[1], f_ext[2])
    me = (m_ext[0], m_ext[1], m_ext[2])
    s0 = body_state(x)
    k1 = body_rates(c, s0, w0, wd0, fe, me, lean)
    k2 = body_rates(c, rk4_stage(s0, 0.5 * dt, k1), wh, wdh, fe, me, lean)
    k3 = body_rates(c, rk4_stage(s0, 0.5 * dt, k2), wh, wdh, fe, me, lean)
    k4 = body_rates(c, rk4_stage(s0, dt, k3), wf, wdf, fe, me, lean)
    store_body(x, rk4_combine(s0, dt / 6.0, k1, k2, k3, k4))
    quat_normalize_k(x, 6)
    x[13], x[14], x[15], x[16] = wf
    x[17], x[18], x[19], x[20] = wdf
    aux[0] = vb
    aux[1] = ib
    aux[2], aux[3], aux[4], aux[5] = motor_currents(c, w0, wd0, vm, lean)
    battery_update(c, x, ib, dt)


@parallel_kernel
def _plant_step_batch(X, PWM, C, F, M, AUX):
    for v in prange(X.shape[0]):
        physics_step(C[v], X[v], PWM[v], F[v], M[v], AUX[v])


def plant_step(x, pwm, c, f_ext=None, m_ext=None):
    """Advance one vehicle or a batch by one physics step (``c[C_DT]``), in place.

    Parameters
    ----------
    x : ndarray, shape (NX,) or (N, NX)
        Plant state(s), float64, C-contiguous; updated in place.
    pwm : array_like, shape (4,) or (N, 4)
        ESC pulses, µs (held over the step).
    c : array_like, shape (NC,) or (N, NC)
        Coefficients (:func:`quadlab.dynamics.coefficients.derive`).
    f_ext, m_ext : array_like, shape (3,) or (N, 3), optional
        External force (NED, N) and moment (FRD, N·m).

    Returns
    -------
    aux : ndarray, shape (NAUX,) or (N, NAUX)
        Pack voltage (V), pack current (A) and the four motor currents (A) of the step.
    """
    single = x.ndim == 1
    X = x[None] if single else x
    n = X.shape[0]

    def b(a, k):
        return np.ascontiguousarray(np.broadcast_to(np.asarray(a, dtype=float), (n, k)))

    PWM, C = b(pwm, 4), b(c, L.NC)
    F = b(np.zeros(3) if f_ext is None else f_ext, 3)
    M = b(np.zeros(3) if m_ext is None else m_ext, 3)
    AUX = np.zeros((n, NAUX))
    if n < 64:
        for v in range(n):
            physics_step(C[v], X[v], PWM[v], F[v], M[v], AUX[v])
    else:
        _plant_step_batch(X, PWM, C, F, M, AUX)
    return AUX[0] if single else AUX


@kernel
def log_row(row, t, x, c, aux, pwm, spk, cmd, sp_k, outer):
    """Write one log row (the columns of :data:`LOG_CHANNELS`) at time ``t``: plant state
    ``x``, pulses ``pwm``, the attitude/thrust setpoint ``spk``, the controller's outputs
    ``cmd`` (its ``cmd_out``, the true Euler angles at 11..13), aux, and the scenario's
    position setpoints ``sp_k[4:7]`` when ``outer``."""
    row[0] = t
    # columns: t, pos3, vel3, q4 (1..10), euler (11..13), omega (14..16), ...
    for j in range(10):
        row[1 + j] = x[j]
    row[11] = cmd[11]
    row[12] = cmd[12]
    row[13] = cmd[13]
    for j in range(3):
        row[14 + j] = x[10 + j]
    for i in range(4):
        row[17 + i] = x[13 + i]
        row[21 + i] = pwm[i]
        row[25 + i] = spk[i]
    for j in range(11):
        row[29 + j] = cmd[j]
    row[40] = aux[0]
    row[41] = aux[1]
    row[42] = soc_of(c, x[L.BQ])
    for i in range(4):
        row[43 + i] = aux[2 + i]
    for j in range(3):
        row[47 + j] = cmd[14 + j]
        row[50 + j] = sp_k[4 + j] if outer else np.nan


@kernel
def _score_axis(acc, a, e, u, dt):
    acc[a] += abs(e) * dt
    acc[3 + a] += e * e * dt
    acc[6 + a] += abs(u) * dt
    acc[10 + a] = max(acc[10 + a], abs(e))


@kernel(inline=True)
def score_tick(acc, spk, cmd, dt):
    """Running metrics of one controller tick (rectangle rule at the controller rate) on
    the true attitude ``cmd[11:14]`` against the setpoint ``spk``: IAE, ISE, effort and
    largest error per axis, time in saturation (:data:`ACC_NAMES`).  Stores only, no
    branches: the batch runs it in its SIMD loop."""
    _score_axis(acc, 0, spk[0] - cmd[11], cmd[1], dt)
    _score_axis(acc, 1, spk[1] - cmd[12], cmd[2], dt)
    _score_axis(acc, 2, wrap_pi(spk[2] - cmd[13]), cmd[3], dt)
    acc[9] += dt if cmd[8] + cmd[9] + cmd[10] > 0.0 else 0.0


@kernel(inline=True)
def control_tick(x, c, cc, cn, cs, sp, dist, k, dt_ctrl, log, log_every, acc, aux, s, pwm, u_ext,
                 meas, use_meas, onoise, outer):
    """Everything of controller tick ``k`` before the physics: outer loops, attitude
    controller, log row, running metrics; writes the pulses ``pwm`` (4) and the
    disturbance ``u_ext`` (force NED, moment FRD: 6) held over the tick.

    Arguments as in :func:`run_vehicle`; ``s`` is this vehicle's scratch (NSCRATCH,).
    """
    cmd = s[4:24]  # the controller's outputs; 11..13 the Euler angles it measured
    spk = s[30:34]  # the attitude/thrust setpoint the controller gets this tick
    # The attitude and body rates the loops see: the estimate and the gyro (sensors -> filter)
    # or the truth.  (One call of each below: every call site is a copy of the compiled code.)
    q = meas[k, 0:4] if use_meas else x[6:10]
    omega = meas[k, 4:7] if use_meas else x[10:13]
    # 0. outer loops (altitude, position) turn position setpoints into attitude ones.
    if outer:
        outer_loop(cc, cs, x, q, sp[k], onoise[k], k, spk, use_meas)
    else:
        for i in range(4):
            spk[i] = sp[k, i]
    # 1. controller, fed the measured state and the pack voltage.
    controller_tick(cc, cn, cs, q, omega, spk, aux[0], dt_ctrl, pwm, cmd)
    if use_meas:
        quat_to_euler_k(x[6:10], cmd[11:14])  # log and score the true attitude, not the estimate
    # 2. log at the tick.
    if log_every > 0 and k % log_every == 0:
        log_row(log[k // log_every], k * dt_ctrl, x, c, aux, pwm, spk, cmd, sp[k], outer)
    # 3. running metrics, on the true attitude.
    score_tick(acc, spk, cmd, dt_ctrl)
    # 4. the disturbance, held over the tick like the pulses.
    for j in range(6):
        u_ext[j] = dist[k, j]


@kernel(inline=True)
def _peak_current(peak, aux):
    return max(peak, abs(aux[2]), abs(aux[3]), abs(aux[4]), abs(aux[5]))


@kernel(inline=True)
def _finite(x):
    return np.isfinite(x[0]) and np.isfinite(x[6]) and np.isfinite(x[10])


@kernel
def run_vehicle(x, c, cc, cn, cs, sp, dist, k_start, k_stop, substeps, dt_ctrl,
                log, log_every, acc, aux, s, meas, use_meas, onoise, outer):
    """Closed loop for one vehicle over controller ticks ``k_start..k_stop-1``.

    Parameters
    ----------
    x : ndarray (NX,)
        Plant state (updated in place).
    c, cn : ndarray (NC,)
        True plant coefficients; nominal coefficients the controller believes.
    cc, cs : ndarray
        Controller coefficients and state.
    sp : ndarray (n_ticks, 4)
        Setpoint per tick: roll, pitch, yaw (rad), thrust (N, NaN = hover).
    dist : ndarray (n_ticks, 6)
        Disturbance per tick: force (NED, N), moment (FRD, N·m).
    substeps : int
        Physics steps per controller tick.
    dt_ctrl : float
        Controller period, s.
    log : ndarray (n_rows, NLOG)
        Log rows, one every ``log_every`` ticks (``log_every = 0``: no log).
    acc : ndarray (NACC,)
        Running metrics (updated).
    aux : ndarray (NAUX,)
        Last physics step's pack voltage, current, motor currents (updated).
    s : ndarray (NSCRATCH,)
        Scratch.
    meas : ndarray (n_ticks, 7)
        With ``use_meas``: the estimated attitude (4) and measured body rates (3) the
        controller sees at each tick (sensors → filter, computed outside); otherwise
        unused (the controller is fed the true state).
    use_meas : bool
    onoise : ndarray (n_ticks, 6)
        Outer-loop measurement noise (sonar, GPS, vertical velocity), see
        :func:`quadlab.control.outer.outer_noise`.
    outer : bool
        The scenario commands position/altitude: run the outer loops before the
        attitude controller.  ``sp`` then has 7 columns.
    """
    pwm = s[0:4]
    u_ext = s[24:30]
    for k in range(k_start, k_stop):
        control_tick(x, c, cc, cn, cs, sp, dist, k, dt_ctrl, log, log_every, acc, aux, s, pwm, u_ext,
                     meas, use_meas, onoise, outer)
        # physics, zero-order hold on the pulses and the disturbance.
        for _ in range(substeps):
            physics_step(c, x, pwm, u_ext[0:3], u_ext[3:6], aux)
            acc[14] = _peak_current(acc[14], aux)
        acc[13] = x[L.BQ]
        if not _finite(x):
            acc[15] = 1.0
            return k + 1
    return k_stop


#: Vehicles per block of the batch: the physics and the controller ticks of a block run
#: as loops over its vehicles, compiled to SIMD code (4 doubles per AVX2 register).  A
#: partial last block is padded with copies of its last vehicle (stepped, never read back).
BLOCK = 32

# Rows of a block's array ``B`` (one column per vehicle): everything the SIMD loops read
# or write lives in one C-ordered array with a constant row stride (BLOCK), see
# :func:`quadlab._jit.column`.
_R_X = 0                  # plant state (NX)
_R_C = _R_X + L.NX        # true plant coefficients (NC)
_R_AUX = _R_C + L.NC      # aux of the last physics step (NAUX)
_R_PWM = _R_AUX + NAUX    # ESC pulses held over the tick (4)
_R_F = _R_PWM + 4         # external force held over the tick (3)
_R_M = _R_F + 3           # external moment held over the tick (3)
_R_OCV = _R_M + 3         # open-circuit cell voltage at the step's start (1)
_R_CC = _R_OCV + 1        # controller coefficients (NCC)
_R_CN = _R_CC + NCC       # nominal plant coefficients the controller believes (NC)
_R_CS = _R_CN + L.NC      # controller state (NCS)
_R_ACC = _R_CS + NCS      # running metrics (NACC)
_R_SPK = _R_ACC + NACC    # the attitude/thrust setpoint of the tick (4)
_R_CMD = _R_SPK + 4       # the controller's outputs (17, see controller_tick)
_R_ROWS = _R_CMD + 17


@kernel(inline=True)
def _col(B, v, r0, n):
    return column(B, v, r0, n, BLOCK)


@kernel
def _block_physics(B):
    """One physics step of every vehicle of a block: a SIMD loop.

    The battery's table lookup (a data-dependent gather) runs in a pass of its own; the
    second loop is :func:`physics_step_at` on column views, nothing else, with
    ``lean=True``: every vehicle of the block is a :func:`lean_vehicle`.  (The loops
    run to ``B.shape[1]`` (= BLOCK), a run-time value: with a constant trip count LLVM
    unrolls the vectorised body in full, which only costs compile time.)"""
    n = B.shape[1]
    for v in range(n):
        x = _col(B, v, _R_X, L.NX)
        c = _col(B, v, _R_C, L.NC)
        _col(B, v, _R_OCV, 1)[0] = ocv_cell(c, soc_of(c, x[L.BQ]))
    for v in range(n):
        aux = _col(B, v, _R_AUX, NAUX)
        physics_step_at(_col(B, v, _R_C, L.NC), _col(B, v, _R_X, L.NX), _col(B, v, _R_PWM, 4),
                        _col(B, v, _R_F, 3), _col(B, v, _R_M, 3), aux, _col(B, v, _R_OCV, 1)[0], True)
        acc = _col(B, v, _R_ACC, NACC)
        acc[14] = _peak_current(acc[14], aux)


@kernel
def _block_inputs(B, m, sp, DIST, shared, k, onoise, outer, live):
    """The inputs of controller tick ``k`` of a block: the attitude setpoint (the
    scenario's, or the outer loops' of each live vehicle) and the disturbance held over
    the tick (padding columns take their vehicle's)."""
    n = B.shape[1]
    if outer:
        for v in range(m):
            if live[v]:
                x = _col(B, v, _R_X, L.NX)
                outer_loop(_col(B, v, _R_CC, NCC), _col(B, v, _R_CS, NCS), x, _col(B, v, _R_X + 6, 4), sp[k],
                           onoise[k], k, _col(B, v, _R_SPK, 4), False)
        for v in range(m, n):
            for i in range(4):
                B[_R_SPK + i, v] = B[_R_SPK + i, m - 1]
    else:
        for i in range(4):
            for v in range(n):
                B[_R_SPK + i, v] = sp[k, i]
    for j in range(3):
        if shared:
            for v in range(n):
                B[_R_F + j, v] = DIST[0, k, j]
                B[_R_M + j, v] = DIST[0, k, 3 + j]
        else:
            for v in range(n):
                B[_R_F + j, v] = DIST[min(v, m - 1), k, j]
                B[_R_M + j, v] = DIST[min(v, m - 1), k, 3 + j]


@kernel
def _block_tick(B, dt_ctrl):
    """The attitude controller and the running metrics of every vehicle of a block: a
    SIMD loop (every vehicle's controller is a :func:`lean_controller`).  A vehicle whose
    state turned non-finite keeps being computed here; its scores were saved when it did
    (:func:`_block_check`)."""
    for v in range(B.shape[1]):
        spk = _col(B, v, _R_SPK, 4)
        cmd = _col(B, v, _R_CMD, 17)
        controller_tick(_col(B, v, _R_CC, NCC), _col(B, v, _R_CN, L.NC), _col(B, v, _R_CS, NCS),
                        _col(B, v, _R_X + 6, 4), _col(B, v, _R_X + 10, 3), spk, _col(B, v, _R_AUX, 1)[0], dt_ctrl,
                        _col(B, v, _R_PWM, 4), cmd, True)
        score_tick(_col(B, v, _R_ACC, NACC), spk, cmd, dt_ctrl)


@kernel
def _block_log(B, C, sp, k, dt_ctrl, LOG, log_every, live, outer):
    """The log rows of controller tick ``k`` of a block's live vehicles."""
    for v in range(len(live)):
        if live[v]:
            log_row(LOG[v, k // log_every], k * dt_ctrl, _col(B, v, _R_X, L.NX), C[v], _col(B, v, _R_AUX, NAUX),
                    _col(B, v, _R_PWM, 4), _col(B, v, _R_SPK, 4), _col(B, v, _R_CMD, 17), sp[k], outer)


@kernel
def _into_block(B, r0, A):
    """Rows ``r0:r0 + A.shape[1]`` of ``B`` ← the rows of ``A`` (one per vehicle) as
    columns; the padding columns past ``len(A)`` take the last vehicle's."""
    m = A.shape[0]
    for v in range(B.shape[1]):
        u = min(v, m - 1)
        for j in range(A.shape[1]):
            B[r0 + j, v] = A[u, j]


@kernel
def _from_block(B, r0, A, v):
    """``A[v]`` ← column ``v`` of rows ``r0:r0 + A.shape[1]`` of ``B``."""
    for j in range(A.shape[1]):
        A[v, j] = B[r0 + j, v]


@kernel
def _block_check(B, ACC, live):
    """After a tick's physics: charge drawn, and which vehicles' states turned
    non-finite — those stop being scored: their metrics are saved now, as
    :func:`run_vehicle` returns them."""
    for v in range(B.shape[1]):
        B[_R_ACC + 13, v] = B[_R_X + L.BQ, v]
    for v in range(len(live)):
        if live[v] and not _finite(_col(B, v, _R_X, L.NX)):
            live[v] = False
            B[_R_ACC + 15, v] = 1.0
            _from_block(B, _R_ACC, ACC, v)


@kernel(allocates=True)
def _run_block(X, C, CC, CN, CS, sp, DIST, shared, k_start, k_stop, substeps, dt_ctrl, LOG, log_every,
               ACC, AUX, onoise, outer):
    """A block of up to :data:`BLOCK` vehicles: per tick, the controller ticks of all of
    them at once, then ``substeps`` physics steps of all of them at once.

    The block's plant state, coefficients, controller state, pulses and metrics are
    transposed into one array (one row per quantity, one column per vehicle) so that
    consecutive vehicles are consecutive in memory and both loops compile to SIMD code
    across vehicles — the same :func:`physics_step_at` and
    :func:`~quadlab.control.attitude.controller_tick` as one vehicle's, on column views.
    """
    m = X.shape[0]
    B = np.zeros((_R_ROWS, BLOCK))
    _into_block(B, _R_X, X)
    _into_block(B, _R_C, C)
    _into_block(B, _R_AUX, AUX)
    _into_block(B, _R_CC, CC)
    _into_block(B, _R_CN, CN)
    _into_block(B, _R_CS, CS)
    _into_block(B, _R_ACC, ACC)
    for v in range(B.shape[1]):
        for i in range(4):
            B[_R_PWM + i, v] = B[_R_C + L.C_PWM_MIN, v]
    live = np.ones(m, dtype=np.bool_)
    for k in range(k_start, k_stop):
        _block_inputs(B, m, sp, DIST, shared, k, onoise, outer, live)
        _block_tick(B, dt_ctrl)
        if log_every > 0 and k % log_every == 0:
            _block_log(B, C, sp, k, dt_ctrl, LOG, log_every, live, outer)
        for _ in range(substeps):
            _block_physics(B)
        _block_check(B, ACC, live)
    for v in range(m):
        _from_block(B, _R_X, X, v)
        _from_block(B, _R_AUX, AUX, v)
        if live[v]:  # a dead vehicle's controller and scores stay as they were when it died
            _from_block(B, _R_CS, CS, v)
            _from_block(B, _R_ACC, ACC, v)


@kernel(allocates=True)
def _run_vehicles(X, C, CC, CN, CS, sp, DIST, shared, k_start, k_stop, substeps, dt_ctrl, LOG, log_every,
                  ACC, AUX, onoise, outer):
    """Vehicles one after the other (:func:`run_vehicle`): a batch too small for a block,
    or one with a vehicle that is not a :func:`~quadlab.dynamics.motor.lean_vehicle` or
    whose controller is not a :func:`~quadlab.control.attitude.lean_controller`."""
    no_meas = np.zeros((1, 7))
    use_meas = X.shape[0] < 0
    s = np.zeros(NSCRATCH)
    for v in range(X.shape[0]):
        s[:] = 0.0
        run_vehicle(X[v], C[v], CC[v], CN[v], CS[v], sp, DIST[0] if shared else DIST[v], k_start, k_stop,
                    substeps, dt_ctrl, LOG[v], log_every, ACC[v], AUX[v], s, no_meas, use_meas, onoise, outer)


def run_batch(X, C, CC, CN, CS, sp, DIST, k_start, k_stop, substeps, dt_ctrl, LOG, log_every,
              ACC, AUX, onoise, outer):
    """:func:`run_vehicle` for every row of the batch arrays, in parallel blocks of
    :data:`BLOCK` vehicles (:func:`_run_block`, SIMD across vehicles).  A batch of fewer
    than ``BLOCK / 2`` vehicles, or one with a vehicle that is not a
    :func:`~quadlab.dynamics.motor.lean_vehicle` (on a bench, tf2 motors) or whose
    controller is not a :func:`~quadlab.control.attitude.lean_controller` (quaternion
    attitude error), runs its vehicles one by one instead (in parallel, :func:`run_vehicle`).

    ``DIST`` is ``(1, n_ticks, 6)`` (shared) or ``(N, n_ticks, 6)`` (one per vehicle).
    A vehicle whose state turns non-finite stops being scored and logged (where
    :func:`run_vehicle` returns), and its metrics and controller state are those of that
    tick; in a block its (non-finite) lanes keep being computed and its final plant state
    ``X`` is the non-finite state stepped on.
    """
    # Both block drivers are first called here, outside the parallel loop, for zero ticks
    # on the first vehicle (nothing changes): compiled from inside a prange body, numba
    # takes about twice as long over them (measured: 38 s instead of 18 s for _run_block).
    # From the on-disk cache both calls cost microseconds.
    if X.shape[0] == 0:
        return
    args = (sp, DIST[:1], DIST.shape[0] == 1, k_start, k_start, substeps, dt_ctrl, LOG[:1], log_every,
            ACC[:1], AUX[:1], onoise, outer)
    _run_block(X[:1], C[:1], CC[:1], CN[:1], CS[:1], *args)
    _run_vehicles(X[:1], C[:1], CC[:1], CN[:1], CS[:1], *args)
    _run_batch(X, C, CC, CN, CS, sp, DIST, k_start, k_stop, substeps, dt_ctrl, LOG, log_every,
               ACC, AUX, onoise, outer)


@parallel_kernel
def _run_batch(X, C, CC, CN, CS, sp, DIST, k_start, k_stop, substeps, dt_ctrl, LOG, log_every,
               ACC, AUX, onoise, outer):
    """The parallel loop of :func:`run_batch` (over blocks, or over vehicles)."""
    n = X.shape[0]
    shared = DIST.shape[0] == 1
    small = n < BLOCK // 2
    for v in range(n):
        small = small or not (lean_vehicle(C[v]) and lean_controller(CC[v]))
    size = 1 if small else BLOCK
    nblk = (n + size - 1) // size
    for b in prange(nblk):
        v0 = b * size
        v1 = min(n, v0 + size)
        dist = DIST if shared else DIST[v0:v1]
        if small:
            _run_vehicles(X[v0:v1], C[v0:v1], CC[v0:v1], CN[v0:v1], CS[v0:v1], sp, dist, shared, k_start, k_stop,
                          substeps, dt_ctrl, LOG[v0:v1], log_every, ACC[v0:v1], AUX[v0:v1], onoise, outer)
        else:
            _run_block(X[v0:v1], C[v0:v1], CC[v0:v1], CN[v0:v1], CS[v0:v1], sp, dist, shared, k_start, k_stop,
                       substeps, dt_ctrl, LOG[v0:v1], log_every, ACC[v0:v1], AUX[v0:v1], onoise, outer)
