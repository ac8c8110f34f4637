"""Exoskeleton torque, biological hip moment and joint power.

Sign conventions
----------------
OpenSim reports the hip moment of coordinate ``hip_flexion_r`` (``hip_flexion_r_moment``) as
positive in flexion, like the coordinate itself. The paper reports hip *extension* moments as
positive (its Fig. 6), and the exoskeleton assists extension. hipexo therefore works in
extension-positive hip moments:

    M_ext,total = -M_flex,ID          (inverse dynamics: the net moment of all actuators)
    tau_exo     = F_load-cell x r      (r = 0.10 m, the paper's assumed lever arm; extension)
    M_ext,bio   = M_ext,total - tau_exo

Inverse dynamics gives the net joint moment the body *and* the exoskeleton produce (the exo's
cable acts across the hip between pelvis belt and thigh cuff, an internal moment pair that the
model does not contain), so the biological part is the total minus the exo's (paper §2.4). The
passive flexion springs are not measured by the load cell and, as in the paper, not subtracted.

Joint power = moment x angular velocity in one convention (extension moment x extension
velocity, or flexion x flexion): positive when the joint's actuators do positive work.
"""

from __future__ import annotations

import numpy as np

from hipexo.config.defaults import LEVER_ARM_M
from hipexo.errors import InputError


def exo_torque_nm(force_n: np.ndarray, lever_arm_m: float = LEVER_ARM_M) -> np.ndarray:
    """Extension torque of the exoskeleton, Nm = load-cell cable force (N) x lever arm (m)."""
    return np.asarray(force_n, dtype=float) * lever_arm_m


def total_extension_moment_nm(hip_flexion_moment_nm: np.ndarray) -> np.ndarray:
    """OpenSim's flexion-positive hip moment turned extension-positive, Nm."""
    return -np.asarray(hip_flexion_moment_nm, dtype=float)


def biological_hip_moment(
    hip_flexion_moment_nm: np.ndarray,
    exo_force_n: np.ndarray | None = None,
    *,
    lever_arm_m: float = LEVER_ARM_M,
) -> np.ndarray:
    """Biological hip extension moment, Nm (extension positive).

    hip_flexion_moment_nm : inverse-dynamics ``hip_flexion_*_moment`` (flexion positive), Nm.
    exo_force_n : load-cell force on the same samples, N (None: no exoskeleton torque).

    Example
    -------
    >>> biological_hip_moment(np.array([-50.0]), np.array([100.0]))   # 50 Nm ext., 10 Nm from exo
    array([40.])
    """
    total = total_extension_moment_nm(hip_flexion_moment_nm)
    if exo_force_n is None:
        return total
    exo = exo_torque_nm(exo_force_n, lever_arm_m)
    if exo.shape != total.shape:
        raise InputError(f"exo force shape {exo.shape} differs from hip moment shape {total.shape}")
    return total - exo


def angular_velocity_rad_per_s(t_s: np.ndarray, angle_rad: np.ndarray) -> np.ndarray:
    """d(angle)/dt by second-order central differences (one-sided at the ends), rad/s."""
    t = np.asarray(t_s, dtype=float)
    q = np.asarray(angle_rad, dtype=float)
    if q.shape[0] != t.shape[0]:
        raise InputError(f"angle has {q.shape[0]} samples but time has {t.shape[0]}")
    return np.gradient(q, t, axis=0, edge_order=2)


def joint_power_w(t_s: np.ndarray, moment_nm: np.ndarray, angle_rad: np.ndarray) -> np.ndarray:
    """Joint power, W = moment (Nm) x angular velocity (rad/s), both in the same convention."""
    m = np.asarray(moment_nm, dtype=float)
    omega = angular_velocity_rad_per_s(t_s, angle_rad)
    if m.shape != omega.shape:
        raise InputError(f"moment shape {m.shape} differs from angle shape {omega.shape}")
    return m * omega


def mean_positive(curves: np.ndarray, axis: int = -1) -> np.ndarray:
    """Mean of the positive samples along `axis` (0 where none is positive).

    hipexo's "mean biological hip extension moment" of a stride is this over the stride's
    extension-positive moment curve: the mean over the part of the stride where the moment is
    extension (paper §3.2, Fig. 6b, "mean positive biological hip extension moment").
    """
    x = np.asarray(curves, dtype=float)
    pos = x > 0
    count = pos.sum(axis=axis)
    total = np.where(pos, x, 0.0).sum(axis=axis)
    return np.divide(total, count, out=np.zeros_like(total, dtype=float), where=count > 0)
