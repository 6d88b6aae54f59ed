"""The ground-station side (firmware/tools/gcs_link.py, pymavlink) against the firmware's own
loop in SITL over UDP on 127.0.0.1, in real time: list the parameters, set one (accepted),
set one out of range (rejected with the firmware's reason), arm (refused before the IMU
calibration, with the reason; accepted after), watch telemetry, disarm."""

from __future__ import annotations

import io
import socket
import threading
import time

import fwbuild as fw  # firmware/tools, on sys.path from conftest.py
import pytest

pytestmark = [
    pytest.mark.firmware,
    pytest.mark.skipif(bool(fw.have("g++", "make")), reason="needs g++ and make"),
]


def _free_udp_port() -> int:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def test_link_tool_against_the_sitl(tmp_path):
    pytest.importorskip("pymavlink")
    import gcs_link as link
    import sitl
    from pymavlink.dialects.v20 import common as mav

    from quadlab.params import load_airframe

    n_params = fw.load_shim().ql_param_count()  # build and JIT-compile before the clock starts
    sitl.fly(load_airframe("f450"), sitl.Script(), 0.01)
    port = _free_udp_port()
    calibrate_at = [None]

    def flags(t):  # the radio keeps the link alive; IMU calibration when the test asks
        c = calibrate_at[0]
        return (1 << 4) if c is not None and c <= t < c + 0.1 else 0

    script = sitl.Script(throttle=lambda t: 0.0, flags=flags)
    result = {}
    started = time.monotonic()

    def on_tick(t, info):
        if calibrate_at[0] is None and "calibrate" in result:
            calibrate_at[0] = t

    def fly():
        result["run"] = sitl.fly(
            load_airframe("f450"),
            script,
            9.0,
            truth_attitude=True,
            mavlink_udp=(0, port),
            realtime=True,
            on_tick=on_tick,
        )

    th = threading.Thread(target=fly, daemon=True)
    th.start()
    conn = link.connect(f"udpin:127.0.0.1:{port}", timeout=10.0)
    params = link.read_params(conn)
    assert len(params) == n_params and params["ATT_R_KP"] == pytest.approx(0.4741151)
    ok, now, reason = link.set_param(conn, "ATT_R_KP", 0.6)
    assert ok and now == pytest.approx(0.6)
    ok, now, reason = link.set_param(conn, "ATT_R_KP", 99.0)
    assert not ok and now == pytest.approx(0.6) and "above maximum" in reason
    res, text = link.arm(conn)
    assert res == mav.MAV_RESULT_DENIED and "IMU not calibrated" in text
    result["calibrate"] = True  # the transmitter's IMU-calibration flag (1 s of samples)
    time.sleep(1.6)
    res, text = link.arm(conn)
    assert res == mav.MAV_RESULT_ACCEPTED, text
    buf = io.StringIO()
    seen = link.watch(conn, 1.0, out=buf)
    assert "HEARTBEAT armed=True" in buf.getvalue()
    assert any(m.get_type() == "ATTITUDE" for m in seen)
    res, _ = link.arm(conn, on=False)
    assert res == mav.MAV_RESULT_ACCEPTED
    conn.close()
    th.join(timeout=20)
    assert not th.is_alive() and time.monotonic() - started < 30
    r = result["run"]
    assert r.armed.any() and not r.armed[-1]
