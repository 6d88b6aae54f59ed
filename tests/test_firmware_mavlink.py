"""The firmware's MAVLink v2 link, run on the host (flight loop + link + in-memory HAL,
built with ASan/UBSan): telemetry that pymavlink decodes, the parameter protocol with
range checks, COMMAND_LONG arm/disarm/calibration, MANUAL_CONTROL, link-loss failsafe,
and a fuzz run of random and corrupted bytes during which the loop keeps its rate and the
outputs stay safe.  Headers are generated at build time by pymavlink's mavgen."""

from __future__ import annotations

import random
import struct
import subprocess
from collections import Counter
from pathlib import Path

import fwbuild as fw  # firmware/tools, on sys.path from conftest.py
import pytest

mavlink2 = pytest.importorskip("pymavlink.dialects.v20.common")

pytestmark = [
    pytest.mark.firmware,
    pytest.mark.skipif(bool(fw.have("g++", "make")), reason="needs g++ and make"),
]

LOOP_HZ = 500


@pytest.fixture(scope="module")
def runner():
    fw.make("build/host/link_runner")
    return fw.BUILD / "host" / "link_runner"


class Schedule:
    """Timed byte records for link_runner: (ms, kind 0 = MAVLink bytes, 1 = radio)."""

    def __init__(self):
        self.records: list[tuple[int, int, bytes]] = []
        self.gcs = mavlink2.MAVLink(None, srcSystem=255, srcComponent=190)

    def raw(self, t_ms: int, data: bytes, kind: int = 0):
        self.records.append((int(t_ms), kind, bytes(data)))

    def msg(self, t_ms: int, m) -> bytes:
        b = bytes(m.pack(self.gcs))
        self.raw(t_ms, b)
        return b

    def manual(self, t0: int, t1: int, z: int = 0, every: int = 50):
        for t in range(t0, t1, every):
            self.msg(t, self.gcs.manual_control_encode(1, 0, 0, z, 0, 0))

    def command(self, t_ms: int, cmd: int, p1=0.0, p5=0.0, p7=0.0):
        self.msg(t_ms, self.gcs.command_long_encode(1, 1, cmd, 0, p1, 0, 0, 0, p5, 0, p7))

    def write(self, path: Path):
        with open(path, "wb") as f:
            for t, kind, d in sorted(self.records, key=lambda r: r[0]):
                f.write(struct.pack("<IHB", t, len(d), kind) + d)


def run(runner, tmp_path, sched: Schedule, seconds: float, *extra: str):
    sp, op = tmp_path / "in.bin", tmp_path / "out.bin"
    sched.write(sp)
    p = subprocess.run(
        [str(runner), str(sp), str(op), str(seconds), *extra],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert p.returncode == 0, p.stdout + p.stderr
    stats = dict(line.split("=", 1) for line in p.stdout.split())
    parser = mavlink2.MAVLink(None)
    parser.robust_parsing = False
    data = op.read_bytes()
    msgs = []
    for i in range(0, len(data), 256):
        msgs += parser.parse_buffer(data[i : i + 256]) or []
    return stats, msgs, data


def test_telemetry_decodes_in_pymavlink(runner, tmp_path):
    stats, msgs, data = run(runner, tmp_path, Schedule(), 3.0)
    kinds = Counter(m.get_type() for m in msgs)
    for k in (
        "HEARTBEAT",
        "SYS_STATUS",
        "ATTITUDE",
        "ATTITUDE_QUATERNION",
        "SCALED_IMU",
        "SERVO_OUTPUT_RAW",
        "DISTANCE_SENSOR",
        "GPS_RAW_INT",
    ):
        assert kinds[k] > 0, (k, kinds)
    assert "BAD_DATA" not in kinds  # every byte written is a valid MAVLink v2 frame
    assert all(
        m.get_header().mlen == len(m.get_msgbuf()) - 12 for m in msgs[:20]
    )  # v2 header (+CRC)
    hb = next(m for m in msgs if m.get_type() == "HEARTBEAT")
    assert hb.type == mavlink2.MAV_TYPE_QUADROTOR and hb.system_status == mavlink2.MAV_STATE_STANDBY
    assert not hb.base_mode & mavlink2.MAV_MODE_FLAG_SAFETY_ARMED
    imu = next(m for m in msgs if m.get_type() == "SCALED_IMU")
    assert imu.zacc == pytest.approx(-1000, abs=2)  # level at rest: -1 g in FRD, in mG
    servo = next(m for m in msgs if m.get_type() == "SERVO_OUTPUT_RAW")
    assert (servo.servo1_raw, servo.servo4_raw) == (1000, 1000)
    q = next(m for m in msgs if m.get_type() == "ATTITUDE_QUATERNION")
    assert q.q1 == pytest.approx(1.0, abs=1e-3)
    # rates: ~1 Hz heartbeat, ~25 Hz attitude
    assert 2 <= kinds["HEARTBEAT"] <= 4 and 60 <= kinds["ATTITUDE"] <= 80
    assert int(stats["ticks"]) == 3 * LOOP_HZ - 1 and int(stats["overruns"]) == 0
    texts = [m.text for m in msgs if m.get_type() == "STATUSTEXT"]
    assert texts == ["IR: obstacle within 30 cm", "IR: clear"]  # the runner's 1 s obstacle


def test_parameter_protocol_with_range_checks(runner, tmp_path):
    lib = fw.load_shim()
    names = [lib.ql_param_name(i).decode() for i in range(lib.ql_param_count())]
    s = Schedule()
    g = s.gcs
    s.msg(100, g.param_request_list_encode(1, 1))
    s.msg(
        600, g.param_set_encode(1, 1, b"ATT_R_KP", 99.0, mavlink2.MAV_PARAM_TYPE_REAL32)
    )  # > max 10
    s.msg(700, g.param_set_encode(1, 1, b"ATT_R_KP", 0.5, mavlink2.MAV_PARAM_TYPE_REAL32))
    s.msg(800, g.param_set_encode(1, 1, b"NO_SUCH_PARAM", 1.0, mavlink2.MAV_PARAM_TYPE_REAL32))
    s.msg(900, g.param_request_read_encode(1, 1, b"MADG_BETA", -1))
    stats, msgs, _ = run(runner, tmp_path, s, 1.5)
    values = [m for m in msgs if m.get_type() == "PARAM_VALUE"]
    listed = {m.param_id: m for m in values if m.param_index < len(names)}
    assert set(listed) == set(names) and all(m.param_count == len(names) for m in values)
    kp = [m.param_value for m in values if m.param_id == "ATT_R_KP"]
    # list value, value after the rejected set (unchanged), value after the accepted set
    assert (
        kp[0] == pytest.approx(0.4741151)
        and kp[1] == pytest.approx(0.4741151)
        and kp[2] == pytest.approx(0.5)
    )
    texts = [m.text for m in msgs if m.get_type() == "STATUSTEXT"]
    assert any("rejected: above maximum" in t for t in texts), texts
    assert any("rejected: unknown name" in t for t in texts), texts
    assert int(stats["param_set_rejected"]) == 2
    assert float(stats["param_ATT_R_KP"]) == pytest.approx(0.5)
    assert int(stats["param_saves"]) == 1  # the accepted set is persisted (disarmed)
    assert any(m.param_id == "MADG_BETA" and m.param_value == pytest.approx(0.12) for m in values)


def test_commands_arm_refusal_calibration_and_manual_control(runner, tmp_path):
    s = Schedule()
    s.manual(0, 6000, z=0)  # MANUAL_CONTROL keeps the link alive (throttle low)
    s.command(200, mavlink2.MAV_CMD_COMPONENT_ARM_DISARM, p1=1)  # refused: not calibrated
    s.command(400, mavlink2.MAV_CMD_PREFLIGHT_CALIBRATION, p1=1)  # IMU calibration (1 s)
    s.command(2000, mavlink2.MAV_CMD_COMPONENT_ARM_DISARM, p1=1)  # now accepted
    s.manual(2100, 3000, z=400)
    s.command(3000, mavlink2.MAV_CMD_COMPONENT_ARM_DISARM, p1=0)
    s.command(3500, 31000)  # an unknown command
    stats, msgs, _ = run(runner, tmp_path, s, 4.0)
    acks = [(m.command, m.result) for m in msgs if m.get_type() == "COMMAND_ACK"]
    arm = mavlink2.MAV_CMD_COMPONENT_ARM_DISARM
    assert acks[0] == (arm, mavlink2.MAV_RESULT_DENIED)
    assert (mavlink2.MAV_CMD_PREFLIGHT_CALIBRATION, mavlink2.MAV_RESULT_ACCEPTED) in acks
    assert [a for a in acks if a[0] == arm][1:] == [(arm, mavlink2.MAV_RESULT_ACCEPTED)] * 2
    assert (31000, mavlink2.MAV_RESULT_UNSUPPORTED) in acks
    texts = [m.text for m in msgs if m.get_type() == "STATUSTEXT"]
    assert any("IMU not calibrated" in t for t in texts), texts
    armed_hb = [
        m
        for m in msgs
        if m.get_type() == "HEARTBEAT" and m.base_mode & mavlink2.MAV_MODE_FLAG_SAFETY_ARMED
    ]
    assert armed_hb and all(m.system_status == mavlink2.MAV_STATE_ACTIVE for m in armed_hb)
    servo = [m.servo1_raw for m in msgs if m.get_type() == "SERVO_OUTPUT_RAW"]
    assert max(servo) > 1100  # flying at 40 % throttle from MANUAL_CONTROL
    assert servo[-1] == 1000 and stats["armed"] == "0" and stats["last_disarm"] == "1"  # Command


def test_link_loss_failsafe_then_disarm(runner, tmp_path):
    s = Schedule()
    s.manual(0, 2500, z=0)
    s.command(100, mavlink2.MAV_CMD_PREFLIGHT_CALIBRATION, p1=1)
    s.command(1500, mavlink2.MAV_CMD_COMPONENT_ARM_DISARM, p1=1)
    s.msg(50, s.gcs.param_set_encode(1, 1, b"FS_DESC_MS", 3000.0, mavlink2.MAV_PARAM_TYPE_REAL32))
    s.manual(2500, 3000, z=500)  # then silence from 3.0 s
    stats, msgs, _ = run(runner, tmp_path, s, 10.0)
    hb = [m for m in msgs if m.get_type() == "HEARTBEAT"]
    states = [m.system_status for m in hb]
    assert mavlink2.MAV_STATE_ACTIVE in states and mavlink2.MAV_STATE_CRITICAL in states
    # the failsafe (custom_mode 2) follows the loss, then disarm by timeout (reason 2)
    assert 2 in [m.custom_mode for m in hb]
    assert stats["armed"] == "0" and stats["last_disarm"] == "2"
    assert int(stats["unsafe_outputs"]) == 0


def test_imu_failure_disarms(runner, tmp_path):
    s = Schedule()
    s.manual(0, 5000, z=0)
    s.command(100, mavlink2.MAV_CMD_PREFLIGHT_CALIBRATION, p1=1)
    s.command(1500, mavlink2.MAV_CMD_COMPONENT_ARM_DISARM, p1=1)
    s.manual(1600, 5000, z=500)
    stats, msgs, _ = run(runner, tmp_path, s, 4.0, "--imu-fail-after-ms", "3000")
    assert stats["armed"] == "0" and stats["last_disarm"] == "3"  # ImuFailure
    assert int(stats["imu_failures"]) > 0
    sysst = [m for m in msgs if m.get_type() == "SYS_STATUS"][-1]
    assert not sysst.onboard_control_sensors_health & mavlink2.MAV_SYS_STATUS_SENSOR_3D_GYRO


def test_fuzz_random_and_corrupted_bytes_keep_the_loop_rate_and_outputs_safe(runner, tmp_path):
    """20 s of noise at ~100 kbit/s: random bytes, valid frames with flipped bits,
    truncated frames, and intact frames in between (which must still be handled)."""
    rng = random.Random(12345)
    s = Schedule()
    g = s.gcs
    intact = 0
    templates = [
        g.param_set_encode(1, 1, b"ATT_R_KP", 1e9, mavlink2.MAV_PARAM_TYPE_REAL32),
        g.command_long_encode(1, 1, mavlink2.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0),
        g.manual_control_encode(1, 1000, 1000, 1000, 1000, 0),
        g.param_request_list_encode(1, 1),
    ]
    for t in range(0, 20000, 5):
        kind = rng.random()
        if kind < 0.5:
            s.raw(t, bytes(rng.getrandbits(8) for _ in range(rng.randint(1, 60))))
        elif kind < 0.8:  # a valid frame with 1-3 flipped bits
            b = bytearray(templates[rng.randrange(len(templates))].pack(g))
            for _ in range(rng.randint(1, 3)):
                b[rng.randrange(len(b))] ^= 1 << rng.randrange(8)
            s.raw(t, bytes(b))
        elif kind < 0.95:  # truncated
            b = bytes(templates[rng.randrange(len(templates))].pack(g))
            s.raw(t, b[: rng.randint(1, len(b) - 1)])
        else:  # intact out-of-range PARAM_SET: must be handled and rejected
            s.msg(t, templates[0])
            intact += 1
        if rng.random() < 0.02:  # corrupted radio payloads as well
            b = bytearray(bytes(rng.getrandbits(8) for _ in range(32)))
            s.raw(t, bytes(b[: rng.choice([32, 31, 5])]), kind=1)
    stats, msgs, _ = run(runner, tmp_path, s, 20.0)
    assert int(stats["ticks"]) == 20 * LOOP_HZ - 1, stats  # the loop kept its rate
    assert int(stats["overruns"]) == 0
    assert int(stats["unsafe_outputs"]) == 0 and int(stats["pwm_max_disarmed"]) == 1000
    assert stats["armed"] == "0"  # no stray arm (it is not calibrated, and corrupted arms fail CRC)
    assert int(stats["rx_parse_errors"]) + int(stats["rx_bad_crc"]) > 1000
    # intact frames still get through: most of them (one that follows a truncated frame
    # is swallowed while the parser resynchronises, as in any MAVLink parser)
    assert intact > 100 and int(stats["param_set_rejected"]) >= intact // 2
    assert float(stats["param_ATT_R_KP"]) == pytest.approx(0.4741151)  # never took 1e9
    assert sum(int(stats[f"radio_reject_{i}"]) for i in range(1, 8)) > 0
    assert int(stats["link_in_dropped"]) == 0  # the parser keeps up with the byte rate
    assert float(stats["max_pass_wall_us"]) < 20000  # no pass stalls (ASan build, generous)
    assert Counter(m.get_type() for m in msgs)["HEARTBEAT"] >= 19  # telemetry kept flowing
