"""Firmware benchmark on the Cortex-M3: instructions per control-loop iteration, flash and
RAM, and the loop rate that leaves on an 84 MHz Arduino Due.

How instructions are counted: QEMU does not emulate the DWT cycle counter, and the Debian
QEMU build ships no TCG plugins (no ``libinsn.so``).  With ``-icount shift=0`` QEMU
advances its virtual clock by exactly 1 ns per executed guest instruction, and the
Cortex-M3 SysTick counts on that clock (25 MHz on mps2-an385, i.e. one tick per 40
instructions).  ``targets/m3/bench.cpp`` calibrates the ticks-to-instructions ratio at run
time against an assembly loop of known length (2 instructions per pass), then times each
block over 500 iterations, so the per-iteration count has a resolution of 0.1 instruction.
The battery voltage fed to the flight-core passes changes on every tick (a 15.6 V pack
read through the Due's ADC, dithering by +-1 LSB: ``targets/m3/pack_reading.hpp``), so
the omega_max recomputation the loop does on a changed reading is in every count.
These are *instructions*, not cycles: on the Due's Cortex-M3 (no FPU: every float
operation is a soft-float library call, counted here) a cycle count needs a CPI
assumption; the table gives the loop rate at CPI 1.0 (an upper bound: every M3
instruction takes >= 1 cycle) and CPI 1.5 (a planning figure for soft-float code running
from flash with wait states; not measured).

Run: ``python3 benchmarks/firmware.py [--json]``.
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "firmware" / "tools"))
import fwbuild  # noqa: E402

DUE_HZ = 84e6
BUDGET = 20000
#: the FlightCore::step passes of targets/m3/bench.cpp; each must stay within BUDGET
STEP_PASSES = (
    "flight_core_step_thesis",
    "flight_core_step_thesis_mag100hz",
    "flight_core_step_thesis_imu",
    "flight_core_step_cascaded",
)
QEMU = [*fwbuild.QEMU_M3, "-icount", "shift=0"]


def run_bench() -> dict[str, float]:
    fwbuild.make("build/m3/bench.elf", "build/m3/size_probe.elf")
    elf = fwbuild.BUILD / "m3" / "bench.elf"
    p = subprocess.run([*QEMU, "-kernel", str(elf)], capture_output=True, text=True, timeout=120)
    if p.returncode != 0:
        raise RuntimeError(f"benchmark failed ({p.returncode}): {p.stdout}{p.stderr}")
    out = {}
    for name, value in re.findall(
        r"BENCH (\S+) ([-0-9.]+)", p.stdout + p.stderr
    ):  # semihosting console -> stderr
        out[name] = float(value)
    return out


def run_flight_demo(shift: int) -> dict[str, str]:
    """The whole FlightLoop on the M3 for 3 s of virtual time at -icount shift=N
    (2^N ns per instruction: shift 4 = 62.5 MIPS, the Due at ~1.34 cycles/instruction)."""
    fwbuild.make("build/m3/flight_demo.elf")
    cmd = [
        *fwbuild.QEMU_M3,
        "-icount",
        f"shift={shift}",
        "-kernel",
        str(fwbuild.BUILD / "m3" / "flight_demo.elf"),
    ]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    out = dict(re.findall(r"DEMO (\S+) (.+)", p.stdout + p.stderr))
    out["exit"] = str(p.returncode)
    return out


def sizes() -> dict[str, dict[str, int]]:
    res = {}
    for name in ("size_probe", "bench"):
        p = subprocess.run(
            ["arm-none-eabi-size", str(fwbuild.BUILD / "m3" / f"{name}.elf")],
            capture_output=True,
            text=True,
            check=True,
        )
        text, data, bss = (int(v) for v in p.stdout.splitlines()[1].split()[:3])
        res[name] = {
            "text": text,
            "data": data,
            "bss": bss,
            "flash": text + data,
            "static_ram": data + bss,
        }
    return res


def report(b: dict[str, float], s: dict[str, dict[str, int]]) -> dict:
    loop = b["flight_core_step_thesis"]
    loop_imu = b.get("flight_core_step_thesis_imu", float("nan"))
    chain = b["madgwick_marg"] + b["thesis_controller"] + b["mixer_and_esc"]
    return {
        "instructions_per_iteration": b,
        "chain_madgwick_marg_plus_controller_plus_mixer_esc": chain,
        "loop_iteration": loop,
        "loop_iteration_imu_only": loop_imu,
        "budget": BUDGET,
        "within_budget": all(b[k] <= BUDGET for k in STEP_PASSES),
        "due_loop_rate_hz_cpi1": DUE_HZ / loop,
        "due_loop_rate_hz_cpi1.5": DUE_HZ / (1.5 * loop),
        "cpu_share_at_500hz_cpi1.5": 500 * 1.5 * loop / DUE_HZ,
        "sizes": s,
        "ram_flight_core_bytes": b.get("sizeof_flight_core"),
        "method": "qemu-system-arm mps2-an385 -icount shift=0, "
        "SysTick calibrated against a known loop",
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print JSON instead of a table")
    args = ap.parse_args(argv)
    r = report(run_bench(), sizes())
    r["flight_demo"] = {f"shift{k}": run_flight_demo(k) for k in (4, 5)}
    if args.json:
        print(json.dumps(r, indent=2))
        return 0
    b = r["instructions_per_iteration"]
    print("Cortex-M3 (QEMU mps2-an385, -icount shift=0): instructions per iteration")
    for k, v in b.items():
        if not k.startswith(("sizeof", "armed", "pwm0", "calibration")):
            print(f"  {k:34s} {v:10.1f}")
    print(f"  {'calibration (insns per SysTick tick)':34s} {b['calibration_insns_per_tick']:10.4f}")
    print(
        f"loop iteration (FlightCore::step, thesis controller, MARG): {r['loop_iteration']:.0f} "
        f"instructions; budget {BUDGET} in every configuration "
        f"(max {max(b[k] for k in STEP_PASSES):.0f}): {'OK' if r['within_budget'] else 'OVER'}"
    )
    print(
        f"Due at 84 MHz: {r['due_loop_rate_hz_cpi1']:.0f} Hz at CPI 1.0 (upper bound), "
        f"{r['due_loop_rate_hz_cpi1.5']:.0f} Hz at CPI 1.5; CPU share at 500 Hz (CPI 1.5): "
        f"{100 * r['cpu_share_at_500hz_cpi1.5']:.0f} %"
    )
    for name, z in r["sizes"].items():
        print(
            f"{name:11s} flash {z['flash']:6d} B (text {z['text']}, data {z['data']}), "
            f"static RAM {z['static_ram']} B"
        )
    print(
        "FlightCore object (caller-owned, on the stack or static): "
        f"{r['ram_flight_core_bytes']:.0f} B RAM"
    )
    for k, d in r["flight_demo"].items():
        print(
            f"whole FlightLoop on QEMU, -icount {k} (2^{k[5:]} ns/instruction): "
            f"{d.get('ticks')} ticks in 3 s, {d.get('overruns')} overruns, "
            f"longest tick {d.get('max_tick_us')} us of 2000, mode {d.get('mode')}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
