import pytest

from hipexo.control.force import desired_force, flexion_spring_torque, net_torque


def test_torque_to_force_by_hand():
    # 7.183 Nm desired at 0.1 rad; springs 3 Nm/rad slack at 0.7 rad: 3 x 0.6 = 1.8 Nm
    assert flexion_spring_torque(0.1, 3.0, 0.7) == pytest.approx(1.8)
    assert desired_force(7.183, 0.1, 0.10, 3.0, 0.7, 5.0) == pytest.approx(89.83)
    # and back: 89.83 N x 0.1 m - 1.8 Nm = 7.183 Nm
    assert net_torque(89.83, 0.1, 0.10, 3.0, 0.7) == pytest.approx(7.183)


def test_pretension_floor_and_slack_springs():
    assert desired_force(-3.0, 0.1, 0.10, 3.0, 0.7, 5.0) == 5.0  # never below pretension
    assert flexion_spring_torque(0.8, 3.0, 0.7) == 0.0  # springs slack beyond 0.7 rad
    assert desired_force(2.0, 0.8, 0.10, 3.0, 0.7, 5.0) == pytest.approx(20.0)
    # zero net torque at -15 deg: the cable just balances the springs
    th = -0.2618
    assert net_torque(desired_force(0.0, th, 0.1, 3.0, 0.7, 5.0), th, 0.1, 3.0, 0.7) == pytest.approx(0.0)
