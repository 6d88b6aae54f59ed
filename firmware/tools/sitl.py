"""Software-in-the-loop: the firmware's own loop (FlightLoop, built for the host, through
the ctypes C ABI in targets/host/sitl_api.cpp) in lock-step with quadlab's physics
(quadlab.sim.kernel.physics_step: ESC, Li-Po, motors, rigid body, RK4 at 1 kHz).

Each 2 ms controller tick the driver builds the sensor sample, feeds the scripted radio
packets (50 Hz, the transmitter's format), runs one firmware tick and applies the four
pulses to the physics for two 1 ms steps.  A flat ground at z = 0 (NED) holds the vehicle
while the thrust cannot lift it, so the firmware can calibrate its IMU and arm as on a
bench.  The firmware's MAVLink can go out on UDP (127.0.0.1), see ``fly(mavlink_udp=)``.

Sensors (``fly(sensors=)``):

* ``"ideal"``: the IMU sample is built from the plant state (true gyro, specific force
  from the velocity's finite difference, FRD; optional white noise ``imu_noise``), the
  sonar is a noise-free range with a 30 deg cut-off.
* ``"model"``: quadlab's own sensor models (``quadlab.sensors.suite``: MPU9250 with noise,
  bias random walk, g-sensitivity, DLPF, motor vibration, int16 codes; AK8963 at 100 Hz;
  HC-SR04 at 20 Hz with its cone and dropouts), configured as the Due firmware sets its
  chips up (``due_suite``) and stepped at the loop's 2 ms, on the same truth the Python
  estimator loop gives them (``quadlab.sim.estimator_loop.specific_force``).  The register
  codes are converted exactly as ``targets/due/hal_due.cpp`` converts them (its float32
  scale constants and its axis remaps, ``due_hal_sample``), so the firmware reads what its
  HAL would hand it on the board.  The GPS model runs inside the suite, but the
  firmware's loop does not read the GPS (``Hal::gpsRead`` has no caller yet), so nothing
  of it reaches the firmware.

The same driver can run the Python controller (quadlab.control.attitude.controller_tick)
instead of the firmware, for the SITL-vs-Python comparison on the true attitude; the
comparison on the estimate is ``quadlab simulate`` with ``[estimator]``
(``compare_with_simulate(sensors="model")``).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import fwbuild
import numpy as np

__all__ = [
    "Script",
    "SitlRun",
    "fly",
    "params_from_airframe",
    "fly_scenario",
    "step_metrics_of",
    "due_suite",
    "due_hal_sample",
    "estimator_for",
    "simulate_like",
    "compare",
    "compare_with_simulate",
]

G0 = 9.80665
SENSORS = ("ideal", "model")

# --- the Due's MPU9250 / AK8963 set-up and conversion (targets/due/hal_due.{hpp,cpp}) --
# imuInit: SMPLRT_DIV 0 (1 kHz), CONFIG 0x03 (gyro DLPF 41 Hz), GYRO_CONFIG 0x18
# (+-2000 dps), ACCEL_CONFIG 0x10 (+-8 g), ACCEL_CONFIG2 0x03 (44.8 Hz); AK8963 16-bit
# continuous mode 2 (100 Hz).  tests/test_firmware_sitl.py checks these against the source.
DUE_GYRO_RANGE_DPS = 2000
DUE_ACCEL_RANGE_G = 8
DUE_GYRO_DLPF_CFG = 3
DUE_ACCEL_DLPF_CFG = 3
DUE_SMPLRT_DIV = 0
DUE_IMU_REMAP = "+X-Y-Z"  # DueHal::kImuRemap: chip -> FRD body
DUE_MAG_TO_CHIP = "+Y+X-Z"  # DueHal::kMagToChip: AK8963 -> MPU9250 chip axes
_f32 = np.float32
# the HAL's float constants, evaluated as the C++ compiler does (float arithmetic)
DUE_GYRO_SCALE = _f32(_f32(2000.0) / _f32(32768.0)) * _f32(0.0174532925)  # rad/s per LSB
DUE_ACCEL_SCALE = _f32(_f32(8.0) * _f32(9.80665)) / _f32(32768.0)  # m/s^2 per LSB
DUE_MAG_SCALE = _f32(0.15)  # uT per LSB (ASA adjustment 1: fuse ROM 128)


@dataclass
class Script:
    """The pilot: what the transmitter sends, as functions of time (s)."""

    throttle: callable = lambda t: 0.0  # fraction 0..1, or None -> hover thrust
    euler_sp: callable = lambda t: (0.0, 0.0, 0.0)  # rad
    flags: callable = lambda t: 0  # RadioFlag bits
    link: callable = lambda t: True  # False: the transmitter is silent


@dataclass
class SitlRun:
    t: np.ndarray
    euler: np.ndarray  # true roll, pitch, yaw (rad)
    euler_fc: np.ndarray  # what the controller used
    pos: np.ndarray
    pwm: np.ndarray
    mode: np.ndarray  # FlightMode codes (firmware only)
    armed: np.ndarray
    vbatt: np.ndarray
    vel: np.ndarray  # NED velocity, m/s
    disarm_reason: np.ndarray  # DisarmReason codes (firmware only)
    info: dict = field(default_factory=dict)


SONAR_HEIGHT_M = 0.08  # HC-SR04 under the frame: its reading with the vehicle landed


def _sonar(x) -> float:
    """HC-SR04 range (m) to a flat ground at z = 0 (pointing down the body z axis);
    -1 outside its 2 cm .. 4.5 m range or beyond 30 deg of tilt (no echo)."""
    q = x[6:10]
    c = 1.0 - 2.0 * (q[1] * q[1] + q[2] * q[2])  # cos(tilt)
    if c < 0.866:
        return -1.0
    r = (SONAR_HEIGHT_M - x[2]) / c
    return float(r) if 0.02 <= r <= 4.5 else -1.0


def _specific_force_b(q, acc_n):
    from quadlab.rotations import quat_rotate_inv

    return quat_rotate_inv(q, np.asarray(acc_n) - np.array([0.0, 0.0, G0]))


def due_suite(af, estimator=None):
    """quadlab's sensor suite (``quadlab.sensors.suite.SuiteParams``) as the Due firmware
    configures its chips: the estimator loop's suite (``estimator_loop.make_suite``: the
    airframe's ``[sensors]`` if it has them, else the MPU9250 defaults with the
    estimator config's turn-on gyro bias and motor vibration), then the registers
    ``DueHal::imuInit`` writes (ranges, DLPFs, sample-rate divider), the chip mounted as
    ``DueHal::kImuRemap`` assumes, the AK8963 inside it, and the HC-SR04
    ``SONAR_HEIGHT_M`` above the ground plane z = 0 (what it reads when landed).

    ``estimator``: an ``EstimatorConfig`` (default Madgwick with the config defaults)."""
    from dataclasses import replace

    from quadlab.sensors._common import compose_remap
    from quadlab.sim.estimator_loop import EstimatorConfig, make_suite

    cfg = estimator or EstimatorConfig(filter="madgwick")
    base = make_suite(cfg, af.hover_rotor_speed(), af.sensors)
    imu = base.imu
    imu = replace(
        imu,
        gyro=replace(imu.gyro, range_dps=DUE_GYRO_RANGE_DPS, dlpf_cfg=DUE_GYRO_DLPF_CFG, dlpf_bypass=False),
        accel=replace(
            imu.accel, range_g=DUE_ACCEL_RANGE_G, dlpf_cfg=DUE_ACCEL_DLPF_CFG, dlpf_bypass=False
        ),
        mounting=DUE_IMU_REMAP,
        sample_rate_div=DUE_SMPLRT_DIV,
    )
    mag = replace(base.mag, mounting=compose_remap(DUE_IMU_REMAP, DUE_MAG_TO_CHIP), bits=16, rate_hz=100.0)
    sonar = replace(base.sonar, ground_down_m=SONAR_HEIGHT_M, mounting="+X+Y+Z")
    return replace(base, imu=imu, mag=mag, sonar=sonar)


def _remap32(name: str, v):
    """``applyRemap`` of core/remap.hpp on float32 values: sign flips and a permutation."""
    from quadlab.frames import remap_matrix

    r = remap_matrix(name)
    axis = np.abs(r).argmax(axis=1)
    sign = r[np.arange(3), axis]
    v = np.asarray(v, np.float32)
    return np.where(sign > 0, v[axis], -v[axis]).astype(np.float32)


def due_hal_sample(rd, use_mag: bool = True):
    """The ``ImuSample`` ``DueHal::readImu`` makes of the chip's registers, from one
    ``SuiteReadings``: int16 codes x the HAL's float32 scales, ``kImuRemap`` (and
    ``kMagToChip`` for the magnetometer, in uT), the magnetometer only when it has a new
    sample (ST1.DRDY; zero otherwise, as the HAL leaves it).  Returns ``(imu9 float32:
    gyro rad/s, accel m/s^2, mag uT; ql_sitl_step flags: bit0 valid, bit1 mag fresh)``."""
    gyro = _remap32(DUE_IMU_REMAP, np.asarray(rd.imu.gyro_raw, np.float32) * DUE_GYRO_SCALE)
    accel = _remap32(DUE_IMU_REMAP, np.asarray(rd.imu.accel_raw, np.float32) * DUE_ACCEL_SCALE)
    fresh = bool(use_mag and rd.mag.new_sample)
    mag = np.zeros(3, np.float32)
    if fresh:
        m = np.asarray(rd.mag.raw, np.float32) * DUE_MAG_SCALE * _f32(1.0)
        mag = _remap32(DUE_IMU_REMAP, _remap32(DUE_MAG_TO_CHIP, m))
    return np.r_[gyro, accel, mag].astype(np.float32), 1 | (2 if fresh else 0)


def _model_f_b(c, x, dist_row, held_by_ground: bool):
    """True specific force at the IMU for the sensor models: the estimator loop's
    ``specific_force`` (the rigid body's own derivative at the tick), or, resting on the
    ground plane while the thrust cannot lift the vehicle, gravity's reaction only."""
    from quadlab.rotations import quat_rotate
    from quadlab.sim.estimator_loop import specific_force

    f_b = specific_force(c, x, dist_row)
    if held_by_ground:
        a_down = quat_rotate(x[6:10], f_b)[2] + G0
        if a_down >= 0.0:  # pushed into the ground: the ground holds it
            f_b = _specific_force_b(x[6:10], np.zeros(3))
    return f_b


def estimator_for(sc, firmware_beta: float = 0.12):
    """The Python estimator loop's config that matches the firmware's own estimator for
    scenario ``sc``: its ``[estimator]`` if it asks for Madgwick, else Madgwick with the
    firmware's default gains (``MADG_BETA`` ``firmware_beta``, ``MADG_ZETA`` 0, MARG).
    The firmware has no other filter: Mahony or the robust filter raise ``ValueError``."""
    from dataclasses import replace

    cfg = sc.estimator
    if cfg.filter == "truth":
        return replace(cfg, filter="madgwick", beta=float(firmware_beta), zeta=0.0, use_mag=True)
    if cfg.filter != "madgwick":
        raise ValueError(
            f"scenario {sc.name}: estimator {cfg.filter!r}; the firmware's own estimator is Madgwick"
        )
    return cfg


def fly(
    af,
    script: Script,
    duration_s: float,
    *,
    controller: str = "firmware",
    truth_attitude: bool = False,
    imu_noise: float = 0.0,
    seed: int = 0,
    params: dict | None = None,
    mag_n=(0.22, 0.0, 0.42),
    mavlink_udp: tuple[int, int] | None = None,
    on_tick=None,
    in_air: bool = False,
    disturbance=None,
    round_pwm: bool = False,
    realtime: bool = False,
    sensors: str = "ideal",
    suite=None,
    use_mag: bool = True,
    mag_schedule: str = "drdy",
    rng=None,
    x0=None,
    imu_fault=None,
):
    """Fly ``script`` for ``duration_s`` with the firmware (or ``controller="python"``).

    ``mavlink_udp=(local, remote)``: the firmware's MAVLink link on UDP, bound to
    127.0.0.1:local (0 = any free port) and sending to 127.0.0.1:remote; the bound port is
    in ``info["mavlink_port"]``.  ``on_tick(t, info)`` is called every tick (a test's GCS).
    ``realtime``: pace the loop to the wall clock (for a ground station on the UDP link).
    ``round_pwm``: the Python controller's pulses rounded to whole us, as the firmware's
    output registers hold them (for comparisons).  ``disturbance``: per-tick external
    force and torque, shape (ticks, >= 6): N in NED, N m in FRD
    (``Scenario.disturbance_table``); past its last row that row is held (for the physics
    and, with ``sensors="model"``, the specific force the sensor models see).  ``in_air``:
    start hovering at the rotors' hover speed with no ground (as ``quadlab simulate``
    does), IMU calibration marked done (zero offsets) and an arm request with the throttle
    low in the first packet, so the firmware is flying from the first ticks.

    ``sensors="model"``: the firmware reads quadlab's sensor models (``suite``, default
    ``due_suite(af)``) through ``due_hal_sample``; ``use_mag=False`` flies without the
    AK8963 (the firmware then runs Madgwick IMU-only).  ``mag_schedule``: ``"drdy"`` (the
    board: a magnetometer sample only when the AK8963 has a new one, 100 Hz, so the
    firmware runs MARG 1 tick in 5 and IMU-only in between) or ``"every_tick"`` (the last
    sample handed over as fresh on every tick: MARG every tick on the held value, as the
    Python estimator loop fuses it; for the comparison only).  ``rng``: the generator for the
    sensor noise (default ``numpy.random.default_rng(seed)``; ``fly_scenario`` passes the
    one it drew the disturbances from, in the order ``quadlab simulate`` draws them).
    ``x0``: the initial plant state (default at the origin, level, rotors at rest or, in
    the air, at hover).  ``imu_fault(t)``: ``None``, ``"nan"`` (the sample's gyro and
    accelerometer are NaN, flagged valid: what a broken model would hand over) or
    ``"invalid"`` (the HAL's read failed: ``valid`` cleared, an all-zero sample, as
    ``DueHal::readImu`` returns on a bus error).  ``info`` counts ``ticks_run``,
    ``imu_nonfinite`` and ``imu_stale`` (the model's registers not refreshed since the
    last read: passed on as the board would, the Due reads them without DATA_RDY).
    """
    from quadlab.control.attitude import (
        NCS,
        controller_coefficients,
        controller_reset,
        controller_tick,
    )
    from quadlab.dynamics import layout as L
    from quadlab.dynamics.coefficients import derive
    from quadlab.rotations import quat_rotate_inv, quat_to_euler
    from quadlab.sim import kernel as K
    from quadlab.sim.closed_loop import _initial_aux

    if sensors not in SENSORS:
        raise ValueError(f"sensors: expected one of {SENSORS}, got {sensors!r}")
    if sensors == "model" and controller != "firmware":
        raise ValueError("sensors='model' feeds the firmware; the Python side is quadlab simulate")
    rng = np.random.default_rng(seed) if rng is None else rng
    dt_phys, dt_ctrl = 0.001, 0.002
    c = derive(af, dt_phys)
    if x0 is not None:
        x = np.array(x0, dtype=float)
    else:
        x = np.zeros(L.NX)
        x[L.QUAT] = [1.0, 0.0, 0.0, 0.0]
        if in_air:
            x[L.W] = af.hover_rotor_speed()
    aux = _initial_aux(c)
    if mag_schedule not in ("drdy", "every_tick"):
        raise ValueError(f"mag_schedule: expected 'drdy' or 'every_tick', got {mag_schedule!r}")
    if sensors == "model":
        from quadlab.sensors.suite import SensorTruth, suite_init, suite_step

        mag_held = None
        suite = suite or due_suite(af)
        st_s = suite_init(suite, rng=rng, dt=dt_ctrl)
    f0, m0 = np.zeros(3), np.zeros(3)
    # this tick's disturbance row; past the end of the table the last row is held, for the
    # physics and the sensor models alike
    drow = np.zeros(6)
    lib = fwbuild.load_shim()
    h = lib.ql_sitl_new(1000)
    for k, v in (params or {}).items():
        rc = lib.ql_sitl_set_param(h, k.encode(), float(v))
        if rc != 0:
            raise ValueError(f"parameter {k}={v} rejected ({rc})")
    hover = af.body.mass_kg * G0
    thr_hover = lib.ql_sitl_throttle_for_thrust(h, hover)
    info = {"throttle_hover": thr_hover, "ticks_run": 0, "imu_nonfinite": 0, "imu_stale": 0}
    if in_air:
        lib.ql_sitl_preflight(h)
    if mavlink_udp is not None:
        port = lib.ql_sitl_enable_mavlink(h, int(mavlink_udp[0]), int(mavlink_udp[1]))
        if port == 0:
            raise OSError("could not bind the SITL MAVLink port on 127.0.0.1")
        info["mavlink_port"] = port
        info["param"] = lambda name: lib.ql_sitl_get_param(h, name.encode())
    cc = controller_coefficients(af)
    cs = np.zeros(NCS)
    controller_reset(cs)
    py_pwm = np.zeros(4)
    cmd = np.zeros(17)
    n = int(round(duration_s / dt_ctrl))
    out = np.zeros(15, np.float32)
    log = {
        k: [] for k in ("t", "eul", "eulfc", "pos", "pwm", "mode", "armed", "vb", "vel", "disarm")
    }
    seq = 0
    acc_n = np.zeros(3)
    v_prev = x[L.VEL].copy()
    wall0 = time.monotonic()
    for k in range(n):
        t = k * dt_ctrl
        if realtime:
            lag = wall0 + t - time.monotonic()
            if lag > 0:
                time.sleep(lag)
        now_us = 3000 + int(round(t * 1e6))  # the first tick is due at 1000 + one period
        q = x[L.QUAT].copy()
        on_ground = not in_air and x[2] >= 0.0 and x[5] >= 0.0  # in the air there is no ground
        if disturbance is not None and k < len(disturbance):
            drow = disturbance[k]
        if sensors == "model":
            truth = SensorTruth(
                f_b=_model_f_b(c, x, drow, on_ground),
                omega_b=x[L.OMEGA].copy(),
                q_nb=q,
                pos_n=x[L.POS].copy(),
                vel_n=x[L.VEL].copy(),
                w_rotor=x[L.W].copy(),
                current_A=float(aux[1]),
            )
            rd, st_s = suite_step(suite, st_s, truth, t, dt_ctrl, rng)
            imu, imu_flags = due_hal_sample(rd, use_mag)
            if mag_schedule == "every_tick" and use_mag:
                if imu_flags & 2:
                    mag_held = imu[6:9].copy()
                if mag_held is not None:
                    imu[6:9], imu_flags = mag_held, imu_flags | 2
            info["imu_stale"] += 0 if bool(rd.imu.new_sample) else 1
            sonar_m = float(rd.sonar.range_m) if bool(rd.sonar.valid) else -1.0
        else:
            f_b = _specific_force_b(q, np.zeros(3) if on_ground else acc_n)
            gyro = x[L.OMEGA] + (rng.normal(0, imu_noise, 3) if imu_noise else 0.0)
            f_b = f_b + (rng.normal(0, imu_noise * 10, 3) if imu_noise else 0.0)
            mag_b = quat_rotate_inv(q, mag_n)
            imu, imu_flags = fwbuild.f32(np.r_[gyro, f_b, mag_b]), 1 | (2 if k % 5 == 0 else 0)
            sonar_m = _sonar(x)
        fault = imu_fault(t) if imu_fault is not None else None
        if fault == "nan":
            imu = imu.copy()
            imu[0:6] = np.nan
        elif fault == "invalid":
            imu, imu_flags = np.zeros(9, np.float32), 0
        elif fault is not None:
            raise ValueError(f"imu_fault: expected None, 'nan' or 'invalid', got {fault!r}")
        if not np.isfinite(imu[0:6]).all():
            info["imu_nonfinite"] += 1
        thr = script.throttle(t)
        thr = round(1000 * (thr_hover if thr is None else thr)) / 1000  # the packet's 0.1 % steps
        sp = tuple(round(1e4 * a) / 1e4 for a in script.euler_sp(t))  # the packet's 1e-4 rad
        if controller == "firmware":
            radio = None
            if script.link(t) and (k % 10 == 0 or (in_air and k < 2)):  # 50 Hz
                seq = (seq + 1) & 0xFFFF
                thr_pm = 0 if in_air and k == 0 else int(round(1000 * thr))  # arm: throttle low
                buf = np.zeros(32, np.uint8)
                lib.ql_radio_encode(
                    seq,
                    min(1000, max(0, thr_pm)),
                    fwbuild.ptr(np.array([0xFFFF] * 3, np.int32)),
                    fwbuild.ptr(np.array([round(1e4 * a) for a in sp], np.int32)),
                    int(script.flags(t)) | (1 if in_air and k == 0 else 0),
                    0,
                    fwbuild.ptr(buf),
                )
                radio = buf
            imu = np.ascontiguousarray(imu, np.float32)
            qo = fwbuild.f32(q) if truth_attitude else None
            info["ticks_run"] += lib.ql_sitl_step(
                h,
                now_us,
                fwbuild.ptr(imu),
                imu_flags,
                float(aux[0]),
                sonar_m,
                fwbuild.ptr(radio) if radio is not None else None,
                fwbuild.ptr(qo) if qo is not None else None,
                fwbuild.ptr(out),
            )
            pwm = out[0:4].astype(float)
            mode, armed, eul_fc = int(out[4]), bool(out[5]), out[10:13].astype(float)
            disarm = int(out[14])
        else:  # the Python controller on the truth attitude, always armed
            spk = np.array([sp[0], sp[1], sp[2], thr / thr_hover * hover])
            controller_tick(cc, c, cs, q, x[L.OMEGA], spk, aux[0], dt_ctrl, py_pwm, cmd)
            pwm = np.round(py_pwm) if round_pwm else py_pwm.copy()
            mode, armed, eul_fc = 1, True, cmd[11:14].copy()
            disarm = 0
        f0[:] = drow[0:3]
        m0[:] = drow[3:6]
        for _ in range(2):
            K.physics_step(c, x, pwm, f0, m0, aux)
            if not in_air and x[2] > 0.0:  # the ground: z = 0, resting when pushed into it
                x[2] = 0.0
                x[3:6] = 0.0
                x[L.QUAT] = [1.0, 0.0, 0.0, 0.0]
                x[L.OMEGA] = 0.0
        acc_n = (x[L.VEL] - v_prev) / dt_ctrl
        v_prev = x[L.VEL].copy()
        log["t"].append(t)
        log["eul"].append(x[L.QUAT].copy())
        log["eulfc"].append(eul_fc)
        log["pos"].append(x[L.POS].copy())
        log["pwm"].append(pwm)
        log["mode"].append(mode)
        log["armed"].append(armed)
        log["vb"].append(aux[0])
        log["vel"].append(x[L.VEL].copy())
        if on_tick is not None:
            on_tick(t, info)
        log["disarm"].append(disarm)
    lib.ql_sitl_free(h)
    info.pop("param", None)  # the handle is gone
    a = {k: np.asarray(v) for k, v in log.items()}
    a["eul"] = quat_to_euler(a["eul"])
    return SitlRun(
        a["t"],
        a["eul"],
        a["eulfc"],
        a["pos"],
        a["pwm"],
        a["mode"],
        a["armed"],
        a["vb"],
        a["vel"],
        a["disarm"],
        info,
    )


def params_from_airframe(af) -> dict:
    """Firmware parameters (core/params.hpp names, SI) for a quadlab airframe, so one
    TOML file configures both the simulator and the board.  Every value goes through the
    firmware's own range checks when applied."""
    c = af.controller
    g = af.torque_gains()
    p = {}
    for axis, row in zip("RPY", g, strict=True):
        for name, v in zip(("KP", "KI", "KD"), row, strict=True):
            p[f"ATT_{axis}_{name}"] = float(v)
    lim = c.torque_limit_Nm
    if lim[0] != lim[1]:
        raise ValueError("the firmware has one torque limit for roll and pitch (ATT_OUT_RP)")
    m = af.motor
    p.update(
        {
            "ATT_I_LIM": c.integrator_limit,
            "ATT_OUT_RP": lim[0],
            "ATT_OUT_Y": lim[2],
            "ATT_D_FC": c.d_cutoff_hz,
            "ATT_D_SRC": 2.0 if c.derivative == "error" else 0.0,
            "CTRL_MODE": 1.0 if c.structure == "cascade" else 0.0,
            "TILT_COMP": 1.0 if c.tilt_compensation else 0.0,
            "I_RESET_THR": c.i_reset_thrust,
            "LOOP_HZ": c.rate_hz,
            "MASS_KG": af.body.mass_kg,
            "ARM_LEN": af.rotors.arm_length_m,
            "ROTOR_B": af.rotors.thrust_coeff_N_s2,
            "ROTOR_D": af.rotors.torque_coeff_Nm_s2,
            "MOT_MODEL": 1.0 if m.model == "tf2" else 0.0,
            "MOT_TF2_K": m.gain_rad_s_per_V,
            "MOT_KV": m.kv_rpm_per_V,
            "MOT_R": m.resistance_ohm,
            "MOT_I0": m.no_load_current_A,
            "PWM_MIN": af.esc.pwm_min_us,
            "PWM_MAX": af.esc.pwm_max_us,
            "PWM_IDLE": af.esc.pwm_idle_us,
            "BAT_CELLS": af.battery.cells,
        }
    )
    if c.structure == "cascade":
        if c.attitude_error != "quaternion":
            raise ValueError("the firmware's cascade uses the quaternion attitude error")
        rg = af.torque_gains("rate")
        p.update(
            {
                "ANG_RP_P": c.angle_kp[0],
                "ANG_Y_P": c.angle_kp[2],
                "RATE_MAX_RP": math.radians(c.rate_limit_dps[0]),
                "RATE_MAX_Y": math.radians(c.rate_limit_dps[2]),
                "RATE_RP_KP": rg[0, 0],
                "RATE_RP_KI": rg[0, 1],
                "RATE_RP_KD": rg[0, 2],
                "RATE_Y_KP": rg[2, 0],
                "RATE_Y_KI": rg[2, 1],
                "RATE_D_FC": c.d_cutoff_hz,
            }
        )
    return {k: float(v) for k, v in p.items()}


def fly_scenario(
    sc,
    af=None,
    seed: int = 0,
    extra_params: dict | None = None,
    sensors: str = "ideal",
    estimator=None,
    suite=None,
    **kw,
):
    """Fly a quadlab scenario (its attitude and thrust setpoints) with the firmware in the
    loop, starting in the air from the scenario's initial state like ``quadlab
    simulate``; returns the :class:`SitlRun`.

    ``sensors="model"``: the firmware flies on its own Madgwick estimate, fed by
    ``suite`` (default ``due_suite(af, estimator)``); ``estimator`` (default
    ``estimator_for(sc)``: the scenario's ``[estimator]``, else the firmware's own
    defaults, with ``MADG_BETA``/``MADG_ZETA`` from ``extra_params`` if given there) sets
    ``MADG_BETA``, ``MADG_ZETA`` and whether the AK8963 is fitted.  ``estimator`` or
    ``suite`` without ``sensors="model"``, or ``estimator`` together with ``MADG_BETA`` or
    ``MADG_ZETA`` in ``extra_params``, raise ``ConfigError`` (either would be ignored).  The random draws happen in
    ``quadlab simulate``'s order (the disturbances, then the sensor suite's set-up, then
    each tick's noise, all from ``numpy.random.default_rng(seed)``), so
    ``simulate(replace(af, sensors=suite), replace(sc, estimator=cfg), seed=seed)`` flies
    the same noise (``info["suite"]``, ``info["estimator"]``)."""
    from quadlab.errors import ConfigError
    from quadlab.params import load_airframe
    from quadlab.sim.closed_loop import initial_state

    if sensors != "model" and (estimator is not None or suite is not None):
        raise ConfigError(
            f"fly_scenario: estimator= and suite= configure the sensor models, which fly only "
            f"with sensors='model' (got sensors={sensors!r})"
        )
    if estimator is not None and {"MADG_BETA", "MADG_ZETA"} & set(extra_params or {}):
        raise ConfigError(
            "fly_scenario: estimator= sets MADG_BETA and MADG_ZETA; give the Madgwick gains "
            "either there or in extra_params, not both"
        )
    af = af or load_airframe(sc.airframe)
    dt = 0.002
    t = np.arange(int(round(sc.duration_s / dt))) * dt
    table = sc.setpoint_table(t)

    def row(tt):
        return table[min(len(t) - 1, int(round(tt / dt)))]

    params = {**params_from_airframe(af), **(extra_params or {})}
    lib = fwbuild.load_shim()
    h = lib.ql_sitl_new(1000)
    for k, v in params.items():
        lib.ql_sitl_set_param(h, k.encode(), v)
    thr_hover = lib.ql_sitl_throttle_for_thrust(h, af.body.mass_kg * G0)
    beta0 = float(lib.ql_sitl_get_param(h, b"MADG_BETA"))
    lib.ql_sitl_free(h)
    script = Script(
        throttle=lambda tt: row(tt)[3] * thr_hover, euler_sp=lambda tt: tuple(row(tt)[0:3])
    )
    rng = np.random.default_rng(seed)
    dist = np.ascontiguousarray(sc.disturbance_table(t, af.body.drag_translational_Ns_m, rng))
    extra = {}
    if sensors == "model":
        if estimator is None:
            from dataclasses import replace

            estimator = estimator_for(sc, beta0)
            given = extra_params or {}
            if "MADG_BETA" in given or "MADG_ZETA" in given:  # an explicit override wins
                estimator = replace(
                    estimator,
                    beta=float(given.get("MADG_BETA", estimator.beta)),
                    zeta=float(given.get("MADG_ZETA", estimator.zeta)),
                )
        suite = suite or due_suite(af, estimator)
        params.update({"MADG_BETA": estimator.beta, "MADG_ZETA": estimator.zeta})
        extra = {"suite": suite, "use_mag": estimator.use_mag, "rng": rng}
    run = fly(
        af,
        script,
        sc.duration_s,
        params=params,
        in_air=True,
        disturbance=dist,
        seed=seed,
        sensors=sensors,
        x0=initial_state(af, sc),
        **extra,
        **kw,
    )
    run.info["setpoints"] = table
    if sensors == "model":
        run.info["suite"], run.info["estimator"] = suite, estimator
    return run


def simulate_like(run: SitlRun, sc, af, seed: int = 0):
    """``quadlab simulate`` of scenario ``sc`` with the estimator in the loop exactly as
    the SITL run ``run`` (``sensors="model"``) fed the firmware: the same sensor suite
    (as the airframe's ``[sensors]``), Madgwick with the same gains, the same seed."""
    from dataclasses import replace

    from quadlab.sim.closed_loop import simulate

    return simulate(
        replace(af, sensors=run.info["suite"]),
        replace(sc, estimator=run.info["estimator"]),
        seed=seed,
    )


class _RunView:
    """What quadlab.sim.metrics.run_step_metrics reads from a result."""

    def __init__(self, run: SitlRun):
        self.t = run.t
        sp = run.info["setpoints"][: len(run.t)]
        self._d = {
            "roll": run.euler[:, 0],
            "pitch": run.euler[:, 1],
            "yaw": run.euler[:, 2],
            "roll_sp": sp[:, 0],
            "pitch_sp": sp[:, 1],
            "yaw_sp": sp[:, 2],
        }

    def __getitem__(self, k):
        return self._d[k]


def step_metrics_of(run: SitlRun, sc):
    """quadlab's step metrics (rise, overshoot, settling, error, IAE) of a SITL run."""
    from quadlab.sim.metrics import run_step_metrics

    return run_step_metrics(_RunView(run), sc)


def _wrap(a):
    return np.angle(np.exp(1j * np.asarray(a)))


def compare(
    sc,
    af=None,
    *,
    sensors: str = "ideal",
    extra_params: dict | None = None,
    seed: int = 0,
    mag_schedule: str = "drdy",
    **kw,
) -> dict:
    """Fly scenario ``sc`` with the firmware in the loop and with ``quadlab simulate``.

    ``sensors="ideal"``: both on the true attitude.  ``sensors="model"``: the firmware on
    its own Madgwick fed by the sensor models, ``quadlab simulate`` with the estimator in
    the loop on the same suite, gains and noise (:func:`simulate_like`).  Returns the two
    runs, their step metrics, the largest true-attitude difference (rad, per axis, the
    SITL log being one tick behind simulate's) and, with the models, each one's RMS
    estimation error (estimate - truth at the instant of the sample it came from, Euler
    angles, rad)."""
    from quadlab.params import load_airframe
    from quadlab.sim.closed_loop import simulate
    from quadlab.sim.metrics import run_step_metrics

    af = af or load_airframe(sc.airframe)
    if sensors == "model":
        run = fly_scenario(
            sc, af, seed=seed, extra_params=extra_params, sensors="model", mag_schedule=mag_schedule, **kw
        )
        res = simulate_like(run, sc, af, seed=seed)
    else:  # both on the true attitude, whatever the scenario's [estimator] asks for
        from dataclasses import replace

        from quadlab.sim.estimator_loop import EstimatorConfig

        run = fly_scenario(sc, af, seed=seed, truth_attitude=True, extra_params=extra_params, **kw)
        res = simulate(af, replace(sc, estimator=EstimatorConfig()), seed=seed)
    n = len(run.t)
    true_py = np.c_[res.log["roll"], res.log["pitch"], res.log["yaw"]]
    ref = true_py[1 : n + 1]  # simulate logs the state at the start of each tick, SITL after it
    d = np.abs(_wrap(run.euler[: len(ref)] - ref)).max(axis=0)
    out = {
        "run": run,
        "sim_result": res,
        "max_angle_diff": d,
        "m_firmware": step_metrics_of(run, sc),
        "m_simulate": run_step_metrics(res, sc),
    }
    if sensors == "model":
        est_py = np.c_[res.log["roll_est"], res.log["pitch_est"], res.log["yaw_est"]]
        # the estimate of tick k is from the sample at the start of the tick, i.e. of the
        # state logged after tick k - 1 (euler[k - 1]); simulate logs both at the start
        out["est_rms_firmware"] = np.sqrt((_wrap(run.euler_fc[1:] - run.euler[:-1]) ** 2).mean(axis=0))
        out["est_rms_simulate"] = np.sqrt((_wrap(est_py - true_py) ** 2).mean(axis=0))
    return out


def compare_with_simulate(
    name: str,
    extra_params: dict | None = None,
    out=None,
    sensors: str = "ideal",
    seed: int = 0,
    mag_schedule: str = "drdy",
) -> dict:
    """Fly scenario ``name`` with the firmware in the loop and with ``quadlab simulate``;
    print quadlab's step-metric table for both and the largest angle difference (and,
    with ``sensors="model"``, both estimators' RMS error).  Returns :func:`compare`'s
    dict, with ``"firmware"``/``"simulate"`` the two metric lists."""
    import sys

    from quadlab.sim.scenario import load_scenario

    out = out or sys.stdout
    sc = load_scenario(name)
    r = compare(sc, sensors=sensors, extra_params=extra_params, seed=seed, mag_schedule=mag_schedule)
    m_fw, m_py, d = r["m_firmware"], r["m_simulate"], r["max_angle_diff"]
    how = (
        "both on the true attitude"
        if sensors == "ideal"
        else f"both on Madgwick fed by quadlab's sensor models (seed {seed}, "
        f"magnetometer {mag_schedule})"
    )
    print(
        f"scenario {name} ({sc.airframe}), {sc.duration_s:g} s: firmware in the loop vs simulate, {how}",
        file=out,
    )
    print(
        f"{'axis':6s} {'t_step':>6s} {'rise fw/py (s)':>16s} {'overshoot fw/py (%)':>20s} "
        f"{'IAE fw/py (rad s)':>20s}",
        file=out,
    )
    for a, b in zip(m_fw, m_py, strict=False):
        print(
            f"{a.axis:6s} {a.t_step:6.2f} {a.rise_time:7.3f}/{b.rise_time:<7.3f} "
            f"{a.overshoot_pct:9.2f}/{b.overshoot_pct:<9.2f} {a.iae:9.4f}/{b.iae:<9.4f}",
            file=out,
        )
    print(f"max |angle difference| roll {d[0]:.2e}, pitch {d[1]:.2e}, yaw {d[2]:.2e} rad", file=out)
    if sensors == "model":
        ef, ep = r["est_rms_firmware"], r["est_rms_simulate"]
        print(
            f"RMS estimation error fw/py: roll {ef[0]:.2e}/{ep[0]:.2e}, pitch {ef[1]:.2e}/{ep[1]:.2e}, "
            f"yaw {ef[2]:.2e}/{ep[2]:.2e} rad",
            file=out,
        )
    r["firmware"], r["simulate"] = m_fw, m_py
    return r


def main(argv=None) -> int:
    import argparse

    ap = argparse.ArgumentParser(description="fly a quadlab scenario with the firmware in the loop")
    ap.add_argument(
        "scenario",
        nargs="?",
        default="fig_III_13",
        help="a scenario name (quadlab simulate's) [fig_III_13]",
    )
    ap.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="firmware parameter override, e.g. MAX_TILT=1.0 (repeatable)",
    )
    ap.add_argument(
        "--sensors",
        choices=SENSORS,
        default="ideal",
        help="ideal: both on the true attitude; model: both on Madgwick fed by quadlab's "
        "sensor models [ideal]",
    )
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args(argv)
    extra = {}
    for p in a.param:
        k, _, v = p.partition("=")
        extra[k] = float(v)
    compare_with_simulate(a.scenario, extra, sensors=a.sensors, seed=a.seed)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
