"""Host build of the firmware core: every unit test passes under AddressSanitizer and
UndefinedBehaviourSanitizer, with -Wall -Wextra -Werror -Wdouble-promotion; the core
includes nothing but <cmath>, <cstdint>, <cstddef> (STYLE.md rule 15)."""

from __future__ import annotations

import re
import subprocess

import fwbuild as fw  # firmware/tools, on sys.path from conftest.py
import pytest

pytestmark = [
    pytest.mark.firmware,
    pytest.mark.skipif(bool(fw.have("g++", "make")), reason="needs g++ and make"),
]


def test_core_unit_tests_pass_under_asan_ubsan():
    fw.make("build/host/core_tests")
    p = subprocess.run(
        [str(fw.BUILD / "host" / "core_tests")], capture_output=True, text=True, timeout=120
    )
    assert p.returncode == 0, p.stdout + p.stderr
    m = re.search(r"core tests: (\d+) checks, (\d+) failures", p.stdout)
    assert m and int(m.group(2)) == 0 and int(m.group(1)) > 250, p.stdout
    assert "runtime error" not in p.stderr  # UBSan reports


def test_core_is_portable():
    core = fw.FIRMWARE / "core"
    allowed = {"cmath", "cstdint", "cstddef"}
    for f in sorted(core.glob("*.[ch]pp")):
        text = f.read_text()
        system = set(re.findall(r"#include\s*<([^>]+)>", text))
        assert system <= allowed, f"{f.name} includes {system - allowed}"
        local = re.findall(r'#include\s*"([^"]+)"', text)
        assert all("/" not in inc for inc in local), f"{f.name} reaches outside core/: {local}"
        code = re.sub(r"//.*", "", text)
        assert not re.search(r"\bdouble\b", code), f"{f.name} uses double"
        assert not re.search(r"\b(new|delete|malloc|free|throw|try)\b", code), (
            f"{f.name}: heap or exceptions"
        )
        assert not re.search(r'#include\s*[<"](Arduino|Wire|SPI|RF24)', code), f.name


def test_warnings_are_errors_including_double_promotion(tmp_path):
    """The flags really reject a stray double (the M3 has no FPU)."""
    src = tmp_path / "bad.cpp"
    src.write_text("float f(float x) { return x * 0.5; }\n")
    p = subprocess.run(
        [
            "g++",
            "-std=c++17",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-Wdouble-promotion",
            "-c",
            str(src),
            "-o",
            str(tmp_path / "bad.o"),
        ],
        capture_output=True,
        text=True,
    )
    assert p.returncode != 0 and "double-promotion" in p.stderr
    mk = (fw.FIRMWARE / "Makefile").read_text()
    assert "-Wdouble-promotion" in mk and "-Werror" in mk and "-fsanitize=address,undefined" in mk


def test_parameter_defaults_match_the_f450_preset():
    """The firmware's stored defaults are quadlab's default airframe (f450.toml)."""
    import numpy as np

    from quadlab.params import load_airframe

    lib = fw.load_shim()
    af = load_airframe("f450")
    vals = {}
    out = np.zeros(3, np.float32)
    for i in range(lib.ql_param_count()):
        lib.ql_param_def(i, fw.ptr(out))
        vals[lib.ql_param_name(i).decode()] = float(out[0])
        assert out[1] <= out[0] <= out[2]
    g = af.torque_gains()
    for axis, row in zip("RPY", g, strict=True):
        for name, v in zip(("KP", "KI", "KD"), row, strict=True):
            assert vals[f"ATT_{axis}_{name}"] == pytest.approx(v, rel=1e-6), f"ATT_{axis}_{name}"
    c = af.controller
    assert vals["ATT_I_LIM"] == pytest.approx(c.integrator_limit)
    assert vals["ATT_OUT_RP"] == pytest.approx(c.torque_limit_Nm[0])
    assert vals["ATT_OUT_Y"] == pytest.approx(c.torque_limit_Nm[2])
    assert vals["LOOP_HZ"] == pytest.approx(c.rate_hz)
    assert vals["TILT_COMP"] == (1.0 if c.tilt_compensation else 0.0)
    assert vals["MASS_KG"] == pytest.approx(af.body.mass_kg)
    assert vals["ARM_LEN"] == pytest.approx(af.rotors.arm_length_m)
    assert vals["ROTOR_B"] == pytest.approx(af.rotors.thrust_coeff_N_s2)
    assert vals["ROTOR_D"] == pytest.approx(af.rotors.torque_coeff_Nm_s2)
    assert vals["MOT_KV"] == pytest.approx(af.motor.kv_rpm_per_V)
    assert vals["MOT_R"] == pytest.approx(af.motor.resistance_ohm)
    assert vals["MOT_I0"] == pytest.approx(af.motor.no_load_current_A)
    assert vals["PWM_MIN"] == af.esc.pwm_min_us and vals["PWM_MAX"] == af.esc.pwm_max_us
    assert vals["PWM_IDLE"] == af.esc.pwm_idle_us and vals["PWM_RATE"] == af.esc.update_rate_hz
    assert vals["BAT_CELLS"] == af.battery.cells
    assert vals["BAT_LAND_V"] == pytest.approx(af.battery.cutoff_cell_V)
    from quadlab.estimation.madgwick import DEFAULT_BETA

    assert vals["MADG_BETA"] == pytest.approx(DEFAULT_BETA)
