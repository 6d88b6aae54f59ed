"""The core's unit tests compiled for the Cortex-M3 (arm-none-eabi-g++, -mcpu=cortex-m3
-mthumb, newlib-nano, own start-up + semihosting) run on qemu-system-arm's mps2-an385,
and the exit status comes back; the benchmark stays within its instruction budget."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import fwbuild as fw  # firmware/tools, on sys.path from conftest.py
import pytest

_root = Path(__file__).resolve().parents[1]

pytestmark = [
    pytest.mark.firmware,
    pytest.mark.skipif(
        bool(fw.have("arm-none-eabi-g++", "qemu-system-arm", "make")),
        reason="needs gcc-arm-none-eabi and qemu-system-arm",
    ),
]

QEMU = fw.QEMU_M3


def _run(elf: str, *extra: str):
    """Run an ELF; QEMU's semihosting console writes to stderr, merged into stdout here."""
    return subprocess.run(
        [*QEMU, *extra, "-kernel", str(fw.BUILD / "m3" / elf)],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        timeout=120,
    )


def test_core_tests_pass_on_cortex_m3_under_qemu():
    fw.make("build/m3/core_tests.elf")
    p = _run("core_tests.elf")
    assert p.returncode == 0, p.stdout
    m = re.search(r"core tests: (\d+) checks, (\d+) failures", p.stdout)
    assert m and int(m.group(2)) == 0 and int(m.group(1)) > 250, p.stdout


def test_failing_test_binary_exits_nonzero_under_qemu():
    fw.make("build/m3/core_tests_fail.elf")
    p = _run("core_tests_fail.elf")
    assert p.returncode == 1, p.stdout
    assert "FAIL forced" in p.stdout


def test_m3_binaries_are_thumb2_soft_float():
    fw.make("build/m3/size_probe.elf")
    p = subprocess.run(
        ["arm-none-eabi-readelf", "-A", str(fw.BUILD / "m3" / "size_probe.elf")],
        capture_output=True,
        text=True,
        check=True,
    )
    assert "Tag_CPU_arch: v7" in p.stdout and "Tag_THUMB_ISA_use: Thumb-2" in p.stdout
    assert "Tag_FP_arch" not in p.stdout  # no FPU instructions: the Due's M3 has none


def test_benchmark_reports_instruction_counts():
    import sys

    sys.path.insert(0, str(_root / "benchmarks"))
    import firmware as bench  # benchmarks/firmware.py

    b = bench.run_bench()
    # the calibration loop must see QEMU's 25 MHz SysTick on a 1 ns/instruction clock
    assert b["calibration_insns_per_tick"] == pytest.approx(40.0, rel=1e-3)
    assert b["armed_during_benchmark"] == 1
    for k in (
        "madgwick_marg",
        "madgwick_imu",
        "thesis_controller",
        "mixer_and_esc",
        "flight_core_step_thesis",
    ):
        assert 100 < b[k] < 200000, (k, b[k])
    assert b["madgwick_imu"] < b["madgwick_marg"]
    # the 20 000-instruction budget in every configuration (the battery reading changes on
    # every tick, so omega_max is recomputed on every tick: no libm, no soft-float division)
    for k in bench.STEP_PASSES:
        assert b[k] <= bench.BUDGET, (k, b[k])
    assert b["esc_steady_speed"] < 600, b["esc_steady_speed"]  # 1 281 with sqrtf and 3 divisions
    s = bench.sizes()
    assert s["size_probe"]["flash"] < 64 * 1024  # the Due has 512 KiB; the core is small


def test_whole_flight_loop_keeps_500hz_at_an_emulated_due_speed():
    """FlightLoop on the M3 under QEMU with 16 ns per instruction (-icount shift=4: a
    62.5 MIPS core, the 84 MHz Due at ~1.34 cycles per instruction): 3 s of virtual time
    give 1500 ticks at 500 Hz, no overruns, and the scripted flight arms and flies."""
    import sys

    sys.path.insert(0, str(_root / "benchmarks"))
    import firmware as bench

    d = bench.run_flight_demo(4)
    assert d["exit"] == "0", d
    assert int(d["ticks"]) == 1500 and int(d["overruns"]) == 0, d
    assert int(d["max_tick_us"]) < 1000, d  # under half the 2 ms period
