"""``quadlab sitl``: fly a scenario with the firmware in the loop, compare with the Python
simulator; or show the link-loss and low-battery failsafes.

Needs the source checkout (the ``firmware/`` folder beside ``src/``) and g++/make: the
firmware is built for the host on first use (``make -C firmware shim``).
"""

from __future__ import annotations

import dataclasses
import importlib.util
import math
import sys
from pathlib import Path

from quadlab.errors import QuadlabError

HELP = "fly a scenario with the Due firmware's own loop in lock-step with quadlab's physics (SITL)"

#: firmware/core/safety.hpp FlightMode, and DisarmReason
_MODES = {0: "DISARMED", 1: "ARMED", 2: "FAILSAFE (level, descend)", 3: "LANDING (battery)",
          4: "ESC CALIBRATION (high)", 5: "ESC CALIBRATION (low)", 6: "IMU CALIBRATION"}
_REASONS = {0: "", 1: "command", 2: "link-loss timeout", 3: "IMU failure", 4: "kill", 5: "battery: landed"}


def _firmware_tools() -> Path:
    here = Path(__file__).resolve()
    for root in here.parents:
        tools = root / "firmware" / "tools"
        if (tools / "sitl.py").exists():
            return tools
    raise QuadlabError("quadlab sitl needs the source checkout (its firmware/ folder); "
                       "clone the repository and install it with pip install -e .")


def _load():
    tools = _firmware_tools()
    spec = importlib.util.spec_from_file_location("fwbuild", tools / "fwbuild.py")
    fw = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(fw)
    missing = fw.have("g++", "make")
    if missing:
        raise QuadlabError(f"quadlab sitl needs {' and '.join(missing)} (apt-get install g++ make)")
    try:
        import pymavlink  # noqa: F401  (mavgen generates the firmware's MAVLink headers)
    except ImportError:
        raise QuadlabError("quadlab sitl builds the firmware, whose MAVLink headers pymavlink generates: "
                           "pip install -e '.[gcs]'") from None
    sys.modules.setdefault("fwbuild", fw)
    if str(tools) not in sys.path:
        sys.path.insert(0, str(tools))
    import sitl

    print("  building the firmware for the host (make -C firmware shim) ...", flush=True)
    try:
        fw.make("shim")
    except RuntimeError as exc:
        lines = [ln for ln in str(exc).splitlines() if ln.strip()]
        why = next((ln for ln in lines if "rror" in ln and not ln.startswith("make")), lines[0])
        raise QuadlabError(f"firmware build failed: {why.strip()}") from None
    return sitl


def add_arguments(p):
    p.add_argument("scenario", nargs="?", default=None,
                   help="scenario to fly (default fig_III_13, the thesis's Figure III-13)")
    p.add_argument("--airframe", default=None, help="preset or airframe .toml (default: the scenario's)")
    p.add_argument("--failsafe", choices=["link-loss", "low-battery"], default=None,
                   help="instead of a scenario: take off, then lose the radio link / run the pack low")
    p.add_argument("--mavlink-port", type=int, default=None,
                   help="also send the firmware's MAVLink to udp 127.0.0.1:PORT (quadlab link watch)")
    p.add_argument("--sensors", choices=["ideal", "model"], default="ideal",
                   help="ideal: the firmware flies on the true attitude (default); model: on its own "
                        "Madgwick estimate, fed by quadlab's MPU9250/AK8963/HC-SR04 models, compared "
                        "with quadlab simulate's estimator loop on the same sensors and noise")
    p.add_argument("--duration", type=float, default=None, metavar="S",
                   help="fly only the first S seconds of the scenario (not with --failsafe)")
    p.add_argument("--no-compare", action="store_true", help="skip the Python simulator run")
    p.add_argument("--seed", type=int, default=0, help="seed of the disturbances and the sensor noise")


def _transitions(run):
    import numpy as np

    idx = np.flatnonzero(np.diff(run.mode)) + 1
    return [(float(run.t[j]), _MODES.get(int(run.mode[j]), str(int(run.mode[j])))) for j in idx]


def run(args) -> int:

    from quadlab.params.loader import load_airframe
    from quadlab.sim.scenario import load_scenario

    if args.failsafe and args.duration is not None:
        raise QuadlabError("--duration cuts a scenario; the --failsafe flights have fixed lengths (9 s / 10 s)")
    if args.failsafe and (args.scenario is not None or args.no_compare):
        what = f"a scenario ('{args.scenario}')" if args.scenario is not None else "--no-compare"
        raise QuadlabError(f"--failsafe flies its own take-off script with no Python comparison: {what} "
                           f"does not apply")
    sitl = _load()
    udp = (0, args.mavlink_port) if args.mavlink_port else None
    if args.failsafe:
        af = load_airframe(args.airframe or "f450")

        def flags(t):  # IMU calibration on the ground, then arm (the transmitter's buttons)
            return (1 << 4) if 0.1 <= t < 0.2 else (1 if 1.5 <= t < 1.6 else 0)

        thr = lambda t: 0.0 if t < 1.7 else (0.6 if t < 2.2 else None)  # noqa: E731
        how = dict(truth_attitude=True) if args.sensors == "ideal" else dict(sensors="model", seed=args.seed)
        if args.sensors == "model":
            print("  the firmware on its own estimate, fed by quadlab's sensor models")
        if args.failsafe == "link-loss":
            script = sitl.Script(throttle=thr, flags=flags, link=lambda t: t < 4.0)
            r = sitl.fly(af, script, 9.0, params={"FS_DESC_MS": 3000}, mavlink_udp=udp, **how)
            print("  radio link lost at t = 4.0 s")
        else:
            af = dataclasses.replace(af, battery=dataclasses.replace(af.battery, initial_soc=0.05))
            script = sitl.Script(throttle=thr, flags=flags)
            r = sitl.fly(af, script, 10.0, mavlink_udp=udp,
                         params={"BAT_WARN_V": 3.58, "BAT_LAND_V": 3.54, "FS_DESC_MS": 3000}, **how)
            print("  pack at 5 % charge, warning / landing thresholds 3.58 / 3.54 V per cell")
        for t, m in _transitions(r):
            print(f"  t = {t:6.3f} s  {m}")
        reason = _REASONS.get(int(r.disarm_reason[-1]), str(int(r.disarm_reason[-1])))
        print(f"  final: {_MODES.get(int(r.mode[-1]), r.mode[-1])}" + (f" ({reason})" if reason else "")
              + f", altitude {-r.pos[-1, 2]:.2f} m")
        return 0

    sc = load_scenario(args.scenario or "fig_III_13")
    if args.duration is not None:
        if not (args.duration > 0 and math.isfinite(args.duration)):
            raise QuadlabError(f"--duration: expected a positive number of seconds, got {args.duration}")
        sc = dataclasses.replace(sc, duration_s=min(sc.duration_s, args.duration))
    af = load_airframe(args.airframe or sc.airframe)
    print(f"quadlab sitl: scenario '{sc.name}' on '{af.name}' with the firmware in the loop")
    if args.sensors == "model":
        return _run_on_estimate(sitl, sc, af, args, udp)
    # both on the true attitude (the Python side whatever the scenario's [estimator] says)
    _fly_and_compare(sitl, sc, af, args, udp, "ideal", "firmware on the true attitude",
                     "quadlab simulate (Python controller, true attitude)")
    return 0


def _fly_and_compare(sitl, sc, af, args, udp, sensors, fw_title, py_title):
    """Fly ``sc`` with the firmware and print its step metrics; unless ``--no-compare``,
    beside quadlab simulate's and with the largest attitude difference.  Returns
    :func:`sitl.compare`'s result, or None."""
    import numpy as np

    from quadlab.sim.metrics import metrics_table

    how = dict(truth_attitude=True) if sensors == "ideal" else dict(sensors="model")
    print(f"\n{fw_title} (float32, whole-µs pulses):")
    if args.no_compare:
        run = sitl.fly_scenario(sc, af, seed=args.seed, mavlink_udp=udp, **how)
        print(metrics_table(sitl.step_metrics_of(run, sc)))
        return None
    r = sitl.compare(sc, af, sensors=sensors, seed=args.seed, mavlink_udp=udp)
    print(metrics_table(r["m_firmware"]))
    print(f"\n{py_title}:")
    print(metrics_table(r["m_simulate"]))
    d = np.degrees(r["max_angle_diff"])
    print(f"\nmax |firmware − Python| attitude: roll {d[0]:.3f}°, pitch {d[1]:.3f}°, yaw {d[2]:.3f}°")
    return r


def _run_on_estimate(sitl, sc, af, args, udp) -> int:
    """--sensors model: the firmware on its own Madgwick fed by the sensor models, beside
    quadlab simulate's estimator loop on the same suite, gains, seed (so the same noise)."""
    import numpy as np

    try:
        cfg = sitl.estimator_for(sc)
    except ValueError as exc:
        raise QuadlabError(str(exc)) from None
    mag = "MARG, AK8963 at 100 Hz" if cfg.use_mag else "IMU only (no magnetometer)"
    print(f"  sensors: quadlab's MPU9250/AK8963/HC-SR04 models as the Due sets its chips up, seed {args.seed}; "
          f"Madgwick beta {cfg.beta:g}, zeta {cfg.zeta:g}, {mag}")
    r = _fly_and_compare(sitl, sc, af, args, udp, "model", "firmware on its own estimate",
                         "quadlab simulate, estimator in the loop (Python Madgwick, same sensors and noise)")
    if r is None:
        return 0
    ef, ep = np.degrees(r["est_rms_firmware"]), np.degrees(r["est_rms_simulate"])
    print(f"RMS estimation error firmware / Python: roll {ef[0]:.2f}° / {ep[0]:.2f}°, "
          f"pitch {ef[1]:.2f}° / {ep[1]:.2f}°, yaw {ef[2]:.2f}° / {ep[2]:.2f}°")
    return 0
