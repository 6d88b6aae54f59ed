"""The Arduino Due sketches: assembled into the Arduino IDE layout, compiled with g++
against a *mock* of the Arduino SAM core / Wire / RF24 / DueFlashStorage API
(firmware/targets/due/mock; the real SAM core cannot be fetched here), and run:
setup() plus a few simulated seconds of loop() against a simulated MPU9250 register file
and nRF24L01, checking PWM set-up, arming refusal, calibration, kill, link-loss and I2C
failure.  And the layering rules: only the Due target includes Arduino headers."""

from __future__ import annotations

import re
import subprocess

import fwbuild as fw  # firmware/tools, on sys.path from conftest.py
import pytest

pytestmark = [
    pytest.mark.firmware,
    pytest.mark.skipif(bool(fw.have("g++", "make")), reason="needs g++ and make"),
]


@pytest.fixture(scope="module")
def built():
    fw.make("build/due/mock_fc", "build/due/mock_tx")
    return fw.BUILD / "due"


def test_flight_controller_sketch_runs_on_the_mock(built):
    p = subprocess.run([str(built / "mock_fc")], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stdout + p.stderr
    assert "mock_fc: ok" in p.stdout


def test_transmitter_sketch_runs_on_the_mock(built):
    p = subprocess.run([str(built / "mock_tx")], capture_output=True, text=True, timeout=60)
    assert p.returncode == 0, p.stdout + p.stderr
    assert "mock_tx: ok" in p.stdout


def test_sketch_is_assembled_for_the_arduino_ide(built):
    sk = built / "sketch" / "quadlab_fc"
    for rel in (
        "quadlab_fc.ino",
        "src/core/flight_core.hpp",
        "src/app/flight_loop.cpp",
        "src/due/hal_due.cpp",
        "src/link/mavlink_link.cpp",
        "src/mavlink/common/mavlink.h",
    ):
        assert (sk / rel).exists(), rel
    assert (built / "sketch" / "quadlab_tx" / "src" / "core" / "radio_packet.cpp").exists()


def test_only_the_due_target_includes_arduino_headers():
    root = fw.FIRMWARE
    arduino = re.compile(r'#include\s*[<"](Arduino|Wire|SPI|RF24|DueFlashStorage)\.h[>"]')
    for f in root.rglob("*"):
        if f.suffix not in (".cpp", ".hpp", ".h", ".ino") or "build" in f.parts:
            continue
        rel = f.relative_to(root).as_posix()
        if arduino.search(f.read_text(errors="replace")):
            assert rel.startswith(("targets/due/", "due/quadlab_tx/")), rel


def test_fc_loop_reads_as_the_signal_chain():
    ino = (fw.FIRMWARE / "due" / "quadlab_fc" / "quadlab_fc.ino").read_text()
    body = ino[ino.index("void loop()") :]
    order = ["serviceLink", "due(", "sense(", "command(", "control(", "actuate(", "report("]
    pos = [body.index(k) for k in order]
    assert pos == sorted(pos)
    # the same sequence as FlightLoop::tick, which the host runner and SITL use
    src = (fw.FIRMWARE / "app" / "flight_loop.cpp").read_text()
    tick = src[src.index("bool FlightLoop::tick") :]
    assert [tick.index(k) for k in order] == sorted(tick.index(k) for k in order)


def test_wiring_follows_the_thesis_and_errata():
    h = (fw.FIRMWARE / "targets" / "due" / "hal_due.hpp").read_text()
    assert "kRadioCe = 8" in h and "kRadioCsn = 9" in h  # Tables IV-4/IV-5
    assert "kSonarTrig = 7" in h and "kSonarEcho = 6" in h  # Table IV-5
    assert "kIr = 12" in h and "kLed = 13" in h  # ERRATA: IR moved off the LED pin
    assert "RX3 (pin 15)" in h  # ERRATA: GPS TX to RX3
    assert "kEsc[4] = {35, 37, 39, 41}" in h
