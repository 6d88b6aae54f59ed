"""``quadlab simulate``: fly a scenario, print the metrics, save CSV/NPZ and plots."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

from quadlab.params.loader import load_airframe
from quadlab.sim.closed_loop import hover_summary, simulate
from quadlab.sim.metrics import metrics_table, run_step_metrics
from quadlab.sim.scenario import load_scenario, scenario_names

HELP = "fly a scenario in closed loop (default: attitude steps on the F450) and report metrics"

DEFAULT_SCENARIO = "attitude_steps"


def add_arguments(p):
    p.add_argument("scenario", nargs="?", default=DEFAULT_SCENARIO,
                   help=f"shipped scenario ({', '.join(scenario_names())}) or a scenario .toml "
                        f"(default: {DEFAULT_SCENARIO})")
    p.add_argument("--airframe", "--config", dest="airframe", default=None,
                   help="preset name (f450, thesis) or airframe .toml; default: the scenario's")
    p.add_argument("--duration", type=float, default=None, help="override the duration, s")
    p.add_argument("--out", default="quadlab-out", help="output folder (default: quadlab-out)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    p.add_argument("--no-show", action="store_true", help="accepted for symmetry; nothing is shown")
    p.add_argument("--seed", type=int, default=0, help="random seed (sensor noise, gusts)")
    p.add_argument("--progress", action="store_true", default=None, help="force the progress bar")


def run(args) -> int:
    sc = load_scenario(args.scenario)
    if args.duration is not None:
        sc = replace(sc, duration_s=args.duration)
    af = load_airframe(args.airframe or sc.airframe)
    print(f"quadlab simulate: scenario '{sc.name}' — {sc.description}")
    print(f"  airframe '{af.name}': {af.description}")
    h = hover_summary(af)
    print(f"  hover: {h['rotor_speed_rad_s']:.1f} rad/s ({h['rotor_speed_rpm']:.0f} rpm) per rotor, "
          f"{h['thrust_per_motor_N']:.2f} N, {h['shaft_power_per_motor_W']:.1f} W shaft power, "
          f"{h['motor_current_A']:.1f} A per motor")
    res = simulate(af, sc, progress=args.progress, seed=args.seed)
    info = res.info
    if info["compile_s"] > 2.0:
        print(f"  compiled the simulator in {info['compile_s']:.0f} s (first run only: the machine code is cached)")
    print(f"  ran {sc.duration_s:g} s at {info['physics_hz']:g} Hz physics / {info['controller_hz']:g} Hz "
          f"control in {_duration(info['wall_time_s'])} wall "
          f"({sc.duration_s / max(info['wall_time_s'], 1e-9):.0f}× real time)")
    if info["diverged"]:
        print("  the simulation DIVERGED (non-finite state); the log stops there")
    print()
    print(metrics_table(run_step_metrics(res, sc)))
    print()
    if "est_rms_total" in res.metrics:
        m = res.metrics
        print(f"  estimator '{sc.estimator.filter}' in the loop: attitude error RMS "
              f"{math.degrees(m['est_rms_total']):.2f} deg total, {math.degrees(m['est_rms_inclination']):.2f} "
              f"inclination, {math.degrees(m['est_rms_heading']):.2f} heading (truth vs estimate)")
    fl = info.get("flight_time_s")
    if fl is not None:
        msg = "∞" if math.isinf(fl) else f"{fl / 60:.1f} min"
        print(f"  battery: mean {info['mean_current_A']:.1f} A, lowest {info['min_cell_voltage_V']:.3f} V/cell, "
              f"estimated flight time {msg} (to {af.battery.cutoff_cell_V} V/cell under load)")
        if info.get("cutoff_reached_s") is not None:
            print(f"  battery floor {af.battery.cutoff_cell_V} V/cell reached at t = {info['cutoff_reached_s']:.1f} s")
    out = Path(args.out) / sc.name
    paths = res.save(out)
    print(f"  wrote {paths['csv']} and {paths['npz']}")
    if not args.no_plots:
        from quadlab.sim.plots import plot_all

        pngs = plot_all(res, out, cells=af.battery.cells, cutoff=af.battery.cutoff_cell_V)
        print(f"  wrote {', '.join(str(p) for p in pngs)}")
    return 0


def _duration(seconds: float) -> str:
    """A wall time for people: ms below a second (a 12 s flight takes ~4 ms), s above."""
    return f"{seconds * 1e3:.1f} ms" if seconds < 1.0 else f"{seconds:.2f} s"
