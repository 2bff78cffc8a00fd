"""Compiled arithmetic of the rigid chain's rhs, between its Pinocchio calls (:mod:`sts_pin.fused`).

Each kernel is the float-by-float restatement of a component method, in the same operations and
order (so the same numbers to rounding; ``tests/test_fused.py`` holds them to the components):

- :func:`cushion` — :meth:`sts_pin.elements.cushion.Cushion.torque_values`, one joint (eq 17-20);
- :func:`model_v_torque` — :meth:`sts_pin.models.ModelV._torque_values`: the COM PD force
  shared by mass (eq 44-45), learned damping (eq 16), the cushions and the seat plan's hip force;
- :func:`pid_torque` — :class:`sts_pin.control.pid.JointPID` (eq 32);
- :func:`model_a_torque` — :meth:`sts_pin.models.ModelA.acceleration`'s torque: the drive minus
  physiological damping plus the cushions (eq 29-31) plus the seat's J_hip,yᵀ F;
- :func:`pid_rate` — :class:`sts_pin.control.pid.JointPIDRate`;
- :func:`pack` — the state derivative in the layout model-V, model-A, PID, muscles.

Parameter vectors (built by :class:`sts_pin.fused.FusedRhs`): a cushion's is
``(lower[3], upper[3], max_deformation[3], C2, R2, r0, f(r0), f'(r0))`` (rad, N m, N m s/rad);
model-V's ``(moving share, foot term x, y, C_P, R_D, learned damping[3])`` (-, m, N/m, N s/m,
N m s/rad); the PID's ``(K_P[3], K_D[3], K_I[3])``; the seat's ``(on, height, stiffness,
damping)`` (-, m, N/m, N s/m).
"""
from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def cushion(theta, omega, j, c):
    """Cushion torque of joint ``j`` (N m) at θ (rad), ω (rad/s); 0 inside the limits."""
    lo, hi = c[j], c[3 + j]
    if theta > hi:
        d = theta - hi
    elif theta < lo:
        d = theta - lo
    else:
        d = theta - theta  # 0, or NaN for NaN, as the component's
        if d == 0.0:
            return 0.0
    r = abs(d) / c[6 + j]
    r0 = c[11]
    if r > r0:
        f = c[12] + c[13] * (r - r0)
    else:
        f = r * r / (1.0 - r * r)
    into = c[10] if d * omega >= 0.0 else 0.0
    sign = 1.0 if d > 0.0 else (-1.0 if d < 0.0 else d)
    return -c[9] * f * sign - into * f * omega


@njit(cache=True)
def model_v_torque(x, J, com, comb, hip_J, hip, plan, p, c, tau):
    """Model-V's joint torques into ``tau``, N m. ``x`` holds model-V's (θ, ω) at 0; ``J``, ``com``: the
    four-link COM Jacobian and position (Pinocchio's, before the moving share); ``comb``: COMB
    (x, y, ẋ, ẏ); ``hip_J``, ``hip``: the hip joint centre's Jacobian and position; ``plan``:
    the seat plan's (y_p, ẏ_p, gain, stiffness, damping), gain 0 when it is off."""
    share = p[0]
    j00, j01, j02 = share * J[0, 0], share * J[0, 1], share * J[0, 2]
    j10, j11, j12 = share * J[1, 0], share * J[1, 1], share * J[1, 2]
    w0, w1, w2 = x[3], x[4], x[5]
    vx = j00 * w0 + j01 * w1 + j02 * w2
    vy = j10 * w0 + j11 * w1 + j12 * w2
    kp, kd = p[3], p[4]
    fx = kp * (comb[0] - (share * com[0] + p[1])) + kd * (comb[2] - vx)
    fy = kp * (comb[1] - (share * com[1] + p[2])) + kd * (comb[3] - vy)
    tau[0] = (j00 * fx + j10 * fy) - p[5] * w0 + cushion(x[0], w0, 0, c)
    tau[1] = (j01 * fx + j11 * fy) - p[6] * w1 + cushion(x[1], w1, 1, c)
    tau[2] = (j02 * fx + j12 * fy) - p[7] * w2 + cushion(x[2], w2, 2, c)
    gain = plan[2]
    if gain != 0.0:
        vh = hip_J[1, 0] * w0 + hip_J[1, 1] * w1 + hip_J[1, 2] * w2
        f = gain * (plan[3] * (plan[0] - hip[1]) + plan[4] * (plan[1] - vh))
        for i in range(3):
            tau[i] += hip_J[1, i] * f


@njit(cache=True)
def pid_torque(x, g, tau):
    """τ_CR = K_P (θ_V − θ_A) + K_D (ω_V − ω_A) + K_I z into ``tau``, N m; ``x`` holds
    model-V's (θ, ω) at 0, model-A's at 6 and the integrals z at 12."""
    for i in range(3):
        tau[i] = g[i] * (x[i] - x[6 + i]) + g[3 + i] * (x[3 + i] - x[9 + i]) + g[6 + i] * x[12 + i]


@njit(cache=True)
def model_a_torque(x, drive, damping, c, hip_J, hip, seat, tau):
    """Model-A's joint torques into ``tau``, N m: ``drive`` − R_phys ω_A + cushion, plus
    J_hip,yᵀ F of the seat (``hip_J``, ``hip``: the hip joint centre's Jacobian and position);
    model-A's (θ, ω) at 6 of ``x``."""
    for i in range(3):
        w = x[9 + i]
        tau[i] = drive[i] - damping[i] * w + cushion(x[6 + i], w, i, c)
    if seat[0] != 0.0:
        compression = seat[1] - hip[1]
        if compression > 0.0:
            vy = hip_J[1, 0] * x[9] + hip_J[1, 1] * x[10] + hip_J[1, 2] * x[11]
            f = seat[2] * compression - seat[3] * vy
            if f > 0.0:
                for i in range(3):
                    tau[i] += hip_J[1, i] * f


@njit(cache=True)
def pid_rate(x, acc_v, acc_a, g):
    """dτ_CR/dt = K_P (ω_V − ω_A) + K_D (α_V − α_A) + K_I (θ_V − θ_A), N m/s."""
    rate = np.empty(3)
    for i in range(3):
        rate[i] = g[i] * (x[3 + i] - x[9 + i]) + g[3 + i] * (acc_v[i] - acc_a[i]) \
            + g[6 + i] * (x[i] - x[6 + i])
    return rate


@njit(cache=True)
def pack(x, acc_v, acc_a, rest):
    """(ω_V, α_V, ω_A, α_A, θ_V − θ_A, ``rest``): the state derivative."""
    dx = np.empty(15 + rest.size)
    for i in range(3):
        dx[i] = x[3 + i]
        dx[3 + i] = acc_v[i]
        dx[6 + i] = x[9 + i]
        dx[9 + i] = acc_a[i]
        dx[12 + i] = x[i] - x[6 + i]
    for k in range(rest.size):
        dx[15 + k] = rest[k]
    return dx
