import numpy as np
import pytest

from hipexo.control import safety
from hipexo.control.controller import Controller
from hipexo.device.base import Device
from hipexo.device.simulated import SimulatedDevice


def _loop(dev, c, ticks, inject_at=None, kind=None):
    rec = []
    for k in range(ticks):
        if k == inject_at:
            dev.inject(kind)
        frame = dev.read()
        v = c.tick_frame(frame)
        dev.command_velocity(v)
        rec.append((frame.t_s, c.desired_torque_nm[0], c.actual_torque_nm[0], v[0], c.fault[0]))
    return np.array(rec)


def test_closed_loop_on_the_device_tracks_the_profile():
    dev, c = SimulatedDevice(seed=2), Controller()
    assert isinstance(dev, Device) and dev.simulated
    rec = _loop(dev, c, 9000)
    t, des, act = rec[:, 0], rec[:, 1], rec[:, 2]
    assert np.all(np.diff(t) == pytest.approx(1e-3))
    late = t > 6.0
    assert des[late].max() == pytest.approx(0.11 * 65.3, rel=0.01)
    assert np.sqrt(np.mean((act[late] - des[late]) ** 2)) < 1.0
    assert not c.fault.any()


@pytest.mark.parametrize("kind", ["force-spike", "sensor-stale", "remote-stop", "no-heel-strike"])
def test_device_faults_stop_the_controller(kind):
    dev, c = SimulatedDevice(seed=1), Controller()
    rec = _loop(dev, c, 9000, inject_at=6000, kind=kind)
    code = {"force-spike": safety.FORCE_MEASURED, "sensor-stale": safety.SENSOR_STALE,
            "remote-stop": safety.REMOTE_STOP, "no-heel-strike": safety.NO_HEEL_STRIKE}[kind]
    assert c.fault[0] == code
    first = int(np.argmax(rec[:, 4] != 0))
    assert np.all(rec[first:, 3] == 0.0)


def test_stop_holds_zero_velocity_and_the_walker_keeps_walking():
    dev = SimulatedDevice(seed=0)
    dev.stop()
    dev.stop()  # idempotent
    f0 = dev.read()
    for _ in range(700):
        dev.command_velocity(np.array([0.5, 0.5]))
    f1 = dev.read()
    assert f1.t_s == pytest.approx(0.7) and not np.allclose(f1.hip_angle_rad, f0.hip_angle_rad)
    assert np.all(dev.motor_velocity_m_per_s == 0.0)
