"""Software-in-the-loop: the firmware's own loop (FlightLoop, built for the host, through
the ctypes C ABI in targets/host/sitl_api.cpp) in lock-step with quadlab's physics
(quadlab.sim.kernel.physics_step: ESC, Li-Po, motors, rigid body, RK4 at 1 kHz).

Each 2 ms controller tick the driver builds the IMU sample from the plant state (ideal
gyro and specific force in FRD; optional white noise), feeds the scripted radio packets
(50 Hz, the transmitter's format), runs one firmware tick and applies the four pulses to
the physics for two 1 ms steps.  A flat ground at z = 0 (NED) holds the vehicle while
the thrust cannot lift it, so the firmware can calibrate its IMU and arm as on a bench.

The same driver can run the Python controller (quadlab.control.attitude.controller_tick)
instead of the firmware, for the SITL-vs-Python comparison.

Not here yet: MAVLink over UDP on 127.0.0.1 and the `quadlab sitl` command.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import fwbuild
import numpy as np

__all__ = ["Script", "SitlRun", "fly", "params_from_airframe", "fly_scenario", "step_metrics_of"]

G0 = 9.80665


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
):
    """Fly ``script`` for ``duration_s`` with the firmware (or ``controller="python"``).

    ``mavlink_udp=(local, remote)``: the firmware's MAVLink link on UDP, bound to
    127.0.0.1:local (0 = any free port) and sending to 127.0.0.1:remote; the bound port is
    in ``info["mavlink_port"]``.  ``on_tick(t, info)`` is called every tick (a test's GCS).
    ``realtime``: pace the loop to the wall clock (for a ground station on the UDP link).
    ``round_pwm``: the Python controller's pulses rounded to whole us, as the firmware's
    output registers hold them (for comparisons).  ``disturbance``: per-tick external
    force and torque, shape (ticks, >= 6): N in NED, N m in FRD
    (``Scenario.disturbance_table``).  ``in_air``: start hovering at the rotors' hover
    speed with no ground (as ``quadlab simulate`` does), IMU calibration marked done
    (zero offsets) and an arm request with the throttle low in the first packet, so the
    firmware is flying from the first ticks.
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

    rng = np.random.default_rng(seed)
    dt_phys, dt_ctrl = 0.001, 0.002
    c = derive(af, dt_phys)
    x = np.zeros(L.NX)
    x[L.QUAT] = [1.0, 0.0, 0.0, 0.0]
    if in_air:
        x[L.W] = af.hover_rotor_speed()
    aux = _initial_aux(c)
    f0, m0 = np.zeros(3), np.zeros(3)
    lib = fwbuild.load_shim()
    h = lib.ql_sitl_new(1000)
    for k, v in (params or {}).items():
        rc = lib.ql_sitl_set_param(h, k.encode(), float(v))
        if rc != 0:
            raise ValueError(f"parameter {k}={v} rejected ({rc})")
    hover = af.body.mass_kg * G0
    thr_hover = lib.ql_sitl_throttle_for_thrust(h, hover)
    info = {"throttle_hover": thr_hover}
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
        on_ground = x[2] >= 0.0 and x[5] >= 0.0
        f_b = _specific_force_b(q, np.zeros(3) if on_ground else acc_n)
        gyro = x[L.OMEGA] + (rng.normal(0, imu_noise, 3) if imu_noise else 0.0)
        f_b = f_b + (rng.normal(0, imu_noise * 10, 3) if imu_noise else 0.0)
        mag_b = quat_rotate_inv(q, mag_n)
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
            imu = fwbuild.f32(np.r_[gyro, f_b, mag_b])
            qo = fwbuild.f32(q) if truth_attitude else None
            lib.ql_sitl_step(
                h,
                now_us,
                fwbuild.ptr(imu),
                1 | (2 if k % 5 == 0 else 0),
                float(aux[0]),
                _sonar(x),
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
        if disturbance is not None and k < len(disturbance):
            f0[:] = disturbance[k, 0:3]
            m0[:] = disturbance[k, 3:6]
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


def fly_scenario(sc, af=None, seed: int = 0, extra_params: dict | None = None, **kw):
    """Fly a quadlab scenario (its attitude and thrust setpoints) with the firmware in the
    loop, starting in the air like ``quadlab simulate``; returns the :class:`SitlRun`."""
    from quadlab.params import load_airframe

    af = af or load_airframe(sc.airframe)
    dt = 0.002
    t = np.arange(int(round(sc.duration_s / dt))) * dt
    table = sc.setpoint_table(t)

    def row(tt):
        return table[min(len(t) - 1, int(round(tt / dt)))]

    lib = fwbuild.load_shim()
    h = lib.ql_sitl_new(1000)
    for k, v in params_from_airframe(af).items():
        lib.ql_sitl_set_param(h, k.encode(), v)
    thr_hover = lib.ql_sitl_throttle_for_thrust(h, af.body.mass_kg * G0)
    lib.ql_sitl_free(h)
    script = Script(
        throttle=lambda tt: row(tt)[3] * thr_hover, euler_sp=lambda tt: tuple(row(tt)[0:3])
    )
    dist = np.ascontiguousarray(
        sc.disturbance_table(t, af.body.drag_translational_Ns_m, np.random.default_rng(seed))
    )
    params = {**params_from_airframe(af), **(extra_params or {})}
    run = fly(
        af, script, sc.duration_s, params=params, in_air=True, disturbance=dist, seed=seed, **kw
    )
    run.info["setpoints"] = table
    return run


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


def compare_with_simulate(name: str, extra_params: dict | None = None, out=None) -> dict:
    """Fly scenario ``name`` with the firmware in the loop and with ``quadlab simulate``;
    print quadlab's step-metric table for both and the largest angle difference."""
    import sys

    from quadlab.params import load_airframe
    from quadlab.sim.closed_loop import simulate
    from quadlab.sim.metrics import run_step_metrics
    from quadlab.sim.scenario import load_scenario

    out = out or sys.stdout
    sc = load_scenario(name)
    af = load_airframe(sc.airframe)
    run = fly_scenario(sc, af, truth_attitude=True, extra_params=extra_params)
    res = simulate(af, sc)
    n = len(run.t)
    ref = np.c_[res.log["roll"], res.log["pitch"], res.log["yaw"]][1 : n + 1]
    d = np.abs(np.angle(np.exp(1j * (run.euler[: len(ref)] - ref)))).max(axis=0)
    m_fw, m_py = step_metrics_of(run, sc), run_step_metrics(res, sc)
    print(
        f"scenario {name} ({sc.airframe}), {sc.duration_s:g} s: firmware in the loop vs simulate",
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
    return {"max_angle_diff": d, "firmware": m_fw, "simulate": m_py}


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
    a = ap.parse_args(argv)
    extra = {}
    for p in a.param:
        k, _, v = p.partition("=")
        extra[k] = float(v)
    compare_with_simulate(a.scenario, extra)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
