"""Torque to cable force through the lever arm and the passive flexion springs (DESIGN §4).

The cable pulls the thigh into extension with torque F r (lever r = 0.10 m, paper §2.2); the
passive springs on the front of the hip pull it into flexion with tau_spring(theta). The net
extension torque is F r - tau_spring(theta), so the force for a desired net torque is

    F_des = max(pretension, (tau_des + tau_spring(theta)) / r)

The flexion springs are modelled as linear torsional springs that are stretched whenever the
hip is less flexed than their slack angle (choice: the paper gives no spring data):
tau_spring = k (theta_slack - theta) for theta < theta_slack, else 0 (theta flexion positive, rad).
With the default slack angle above the walking range the springs stay taut all stride, so the
cable is taut too and zero net torque needs no slack cable.

Example: 7.183 Nm desired at theta = 0.1 rad with k = 3 Nm/rad, slack 0.7 rad:
tau_spring = 3 x 0.6 = 1.8 Nm, F_des = (7.183 + 1.8) / 0.10 = 89.83 N.
"""

from __future__ import annotations

from numba import njit


@njit(cache=True, error_model="numpy")
def flexion_spring_torque(theta_rad: float, k_nm_per_rad: float, slack_rad: float) -> float:
    """Flexion torque of the passive springs at hip angle `theta_rad`, Nm (>= 0)."""
    return k_nm_per_rad * max(0.0, slack_rad - theta_rad)


@njit(cache=True, error_model="numpy")
def desired_force(
    tau_des_nm: float,
    theta_rad: float,
    lever_m: float,
    k_nm_per_rad: float,
    slack_rad: float,
    pretension_n: float,
) -> float:
    """Cable force (N) giving net extension torque `tau_des_nm`, floored at the pretension."""
    f = (tau_des_nm + flexion_spring_torque(theta_rad, k_nm_per_rad, slack_rad)) / lever_m
    return max(pretension_n, f)


@njit(cache=True, error_model="numpy")
def net_torque(force_n: float, theta_rad: float, lever_m: float, k_nm_per_rad: float, slack_rad: float) -> float:
    """Net extension torque (Nm) of cable force `force_n` and the flexion springs."""
    return force_n * lever_m - flexion_spring_torque(theta_rad, k_nm_per_rad, slack_rad)
