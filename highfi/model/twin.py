"""Reference path: the same equations as :mod:`highfi.model._kernels`, written independently in
plain numpy (vectorised over the balls) and integrated with ``scipy.integrate.solve_ivp``.

Slow (hundreds of times the compiled kernel) but simple to read; it validates the fast
kernel (tests) and the static equilibrium's reported contact forces and angles.
"""
from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from . import _kernels as kern


def ball_forces(t, q, v, p, ball_d, psi0):
    """Ball–race contact forces, vectorised over the Z balls.

    Returns (Qi, Qo, ui, uo, cos ψ, sin ψ): normal forces (N) and unit vectors (axial,
    radial) from each ball centre to its inner/outer groove centre. Mirrors the contact
    part of :func:`highfi.model._kernels.rhs`.
    """
    Z = ball_d.shape[0]
    wc = p[kern.P_OMEGAC]
    psi = wc * t + p[kern.P_CAGE_PHASE] + psi0
    c, s = np.cos(psi), np.sin(psi)
    ab, rb = q[6:6 + Z], q[6 + Z:6 + 2 * Z]
    vab, vrb = v[6:6 + Z], v[6 + Z:6 + 2 * Z]
    out = []
    for ring, (kk, ac, rc, rr) in enumerate(((kern.P_KI, kern.P_AIC, kern.P_RIC, kern.P_RI),
                                              (kern.P_KO, kern.P_AOC, kern.P_ROC, kern.P_RO))):
        x, y, z = q[3 * ring:3 * ring + 3]
        vx, vy, vz = v[3 * ring:3 * ring + 3]
        centre = np.stack([p[ac] + x - ab, p[rc] + y * c + z * s - rb])
        centre_rate = np.stack([vx - vab, vy * c + vz * s + wc * (z * c - y * s) - vrb])
        length = np.hypot(centre[0], centre[1])
        u = centre / length
        pen = length - (p[rr] - 0.5 * ball_d)
        pos = np.clip(pen, 0.0, None)
        rate = (u * centre_rate).sum(axis=0)
        damping = 2.0 * p[kern.P_ZETA] * np.sqrt(1.5 * p[kk] * np.sqrt(pos) * p[kern.P_MB])
        Q = np.where(pen > 0, np.clip(p[kk] * pos ** 1.5 + damping * rate, 0.0, None), 0.0)
        out.append((Q, u))
    (Qi, ui), (Qo, uo) = out
    return Qi, Qo, ui, uo, c, s


def _unstretched(s):
    return np.zeros(kern.N_STRETCH) if s is None else np.asarray(s, float)


def _follow_or_slip(stretch, velocity, elastic_cap, cap_rate):
    """Rate of a sticking spring's stretch (vector, m/s): the contact's velocity while the
    stretch lies inside the elastic cap; on the cap, the velocity less its outward part
    beyond the cap's own rate (the contact slips). Twin of the kernel's stick rates."""
    norm = float(np.linalg.norm(stretch))
    if norm < elastic_cap:
        return velocity
    if norm == 0.0:
        return np.zeros_like(velocity)
    u = stretch / norm
    return velocity - u * max(float(velocity @ u) - cap_rate, 0.0)


def _capped(trial, cap):
    """``trial`` force (vector, N) scaled down to the friction cap ``cap`` (N)."""
    mag = float(np.linalg.norm(trial))
    return trial * (cap / mag) if mag > cap else trial


def pedestal_force(q, v, p, s=None):
    """Pedestal force on the outer ring (N) and the bore spring's stretch rate (m/s):
    (F_y, F_z, Q_p, F_p, ds), eqs. (4)–(7) with eq. (7)'s friction the sticking spring
    F_p = clip(k_t·s + c_t·ramp·v_t, ±f·Q_p) (kernel module docs); with a bonded
    (interference) fit a linear spring-damper. Mirrors :func:`highfi.model._kernels.rhs`."""
    s = _unstretched(s)
    yo, zo, vyo, vzo = q[4], q[5], v[4], v[5]
    if p[kern.P_BONDED] > 0.5:
        fy = -p[kern.P_KP] * yo - p[kern.P_CP] * vyo
        fz = -p[kern.P_KP] * zo - p[kern.P_CP] * vzo
        return fy, fz, float(np.hypot(fy, fz)), 0.0, 0.0
    e = np.hypot(yo, zo)
    half = 0.5 * p[kern.P_DELTA]
    if e <= half or e == 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0
    normal = np.array([yo, zo]) / e
    tangent = np.array([normal[1], -normal[0]])
    pen = e - half
    x = min(pen / p[kern.P_DPEN], 1.0)
    ramp = x * x * (3.0 - 2.0 * x)  # damping grows from 0 at onset (cubic step)
    edot = float(normal @ v[4:6])
    qp = max(p[kern.P_KP] * pen + p[kern.P_CP] * ramp * edot, 0.0)
    vt = float(tangent @ v[4:6])
    fp = float(_capped(np.array([p[kern.P_KT] * s[kern.S_BORE] + p[kern.P_CT] * ramp * vt]), p[kern.P_F] * qp)[0])
    per_pen = p[kern.P_F] * p[kern.P_KP] / p[kern.P_KT] if p[kern.P_KT] > 0 else 0.0
    ds = float(_follow_or_slip(np.array([s[kern.S_BORE]]), np.array([vt]), per_pen * pen, per_pen * edot)[0])
    force = -qp * normal - fp * tangent
    return float(force[0]), float(force[1]), qp, fp, ds


def shoulder_normal_N(axial_force_N, p):
    """Normal force of the ring on its shoulder face(s) (N) for the seat ``P_SEAT``: none
    floating; one shoulder max(F, 0); clamped max(N_c + F, 0) + max(N_c − F, 0)."""
    seat = round(p[kern.P_SEAT])
    if seat == kern.SEAT_FLOATING:
        return 0.0
    if seat == kern.SEAT_SHOULDER:
        return max(axial_force_N, 0.0)
    return max(p[kern.P_NCLAMP] + axial_force_N, 0.0) + max(p[kern.P_NCLAMP] - axial_force_N, 0.0)


def shoulder_force(q, v, p, s=None):
    """Friction of the shoulder face(s) on the outer ring (N) and its spring's stretch
    rates (m/s): (F_y, F_z, ds_y, ds_z). The face holds the ring in y, z with a sticking
    spring k_ts = κ_M·k_ax capped at μ_s·N_s. Mirrors :func:`highfi.model._kernels.rhs`."""
    s = _unstretched(s)
    if p[kern.P_KTS] <= 0:
        return 0.0, 0.0, 0.0, 0.0
    vel = v[4:6]
    stretch = s[kern.S_SHY:kern.S_SHZ + 1]
    normal = shoulder_normal_N(p[kern.P_KAX] * q[3] + p[kern.P_CAX] * v[3], p)
    force = _capped(p[kern.P_KTS] * stretch + p[kern.P_CTS] * vel, p[kern.P_MUS] * normal)
    elastic = shoulder_normal_N(p[kern.P_KAX] * q[3], p)
    h = 1e-3   # N: the slope of the piecewise-linear normal law, by a difference on one piece
    slope = (shoulder_normal_N(p[kern.P_KAX] * q[3] + h, p) - elastic) / h
    ds = _follow_or_slip(stretch, vel, p[kern.P_MUS] * elastic / p[kern.P_KTS],
                         p[kern.P_MUS] * slope * p[kern.P_KAX] * v[3] / p[kern.P_KTS])
    return -float(force[0]), -float(force[1]), float(ds[0]), float(ds[1])


def seat_holds(q, v, p, s=None) -> bool:
    """Whether the seat's face holds the ring (loaded, its friction under the cap μ_s·N_s):
    a bore contact's onset then is not an impact (kernel ``D_HELD``)."""
    s = _unstretched(s)
    if p[kern.P_KTS] <= 0:
        return False
    cap = p[kern.P_MUS] * shoulder_normal_N(p[kern.P_KAX] * q[3] + p[kern.P_CAX] * v[3], p)
    trial = p[kern.P_KTS] * s[kern.S_SHY:kern.S_SHZ + 1] + p[kern.P_CTS] * v[4:6]
    return bool(cap > 0 and np.linalg.norm(trial) <= cap)


def stretch_rates(q, v, p, s=None):
    """Rates of the seat's spring stretches (m/s), kernel layout ``S_*``."""
    ds = np.zeros(kern.N_STRETCH)
    ds[kern.S_BORE] = pedestal_force(q, v, p, s)[4]
    ds[kern.S_SHY:kern.S_SHZ + 1] = shoulder_force(q, v, p, s)[2:]
    return ds


def accelerations(t, q, v, p, ball_d, psi0, stretch=None):
    """All accelerations (m/s²) with the seat's springs at ``stretch`` (m; ``None``
    unstretched); the numpy twin of :func:`highfi.model._kernels.rhs_stretched`."""
    Z = ball_d.shape[0]
    Qi, Qo, ui, uo, c, s = ball_forces(t, q, v, p, ball_d, psi0)
    fy, fz, _, _, _ = pedestal_force(q, v, p, stretch)
    shy, shz, _, _ = shoulder_force(q, v, p, stretch)
    fy, fz = fy + shy, fz + shz
    acc = np.empty_like(q)
    g, w, wc = p[kern.P_G], p[kern.P_OMEGA], p[kern.P_OMEGAC]
    unb = p[kern.P_U] * w * w
    wt = w * t + p[kern.P_UNB_PHASE]
    ring_i_radial = -Qi * ui[1]
    ring_o_radial = -Qo * uo[1]
    acc[0] = (p[kern.P_FA] - (Qi * ui[0]).sum() - p[kern.P_CXI] * v[0]) / p[kern.P_MI]
    fb = p[kern.P_CB] * (v[1:3] - v[4:6])   # bearing damping, rotor-to-ring velocity (y, z)
    acc[1] = ((ring_i_radial * c).sum() + p[kern.P_FSY] - p[kern.P_KSY] * (q[1] - p[kern.P_YREF])
              - p[kern.P_CS] * v[1] + unb * np.cos(wt) - fb[0]) / p[kern.P_MI]
    acc[2] = ((ring_i_radial * s).sum() + p[kern.P_FSZ] - p[kern.P_KSZ] * (q[2] - p[kern.P_ZREF])
              - p[kern.P_CS] * v[2] + unb * np.sin(wt) - p[kern.P_FR] - fb[1]) / p[kern.P_MI] - g
    acc[3] = (-(Qo * uo[0]).sum() - p[kern.P_KAX] * q[3] - p[kern.P_CAX] * v[3]) / p[kern.P_MO]
    acc[4] = ((ring_o_radial * c).sum() + fy + fb[0]) / p[kern.P_MO]
    acc[5] = ((ring_o_radial * s).sum() + fz + fb[1]) / p[kern.P_MO] - g
    acc[6:6 + Z] = (Qi * ui[0] + Qo * uo[0]) / p[kern.P_MB]
    acc[6 + Z:] = (Qi * ui[1] + Qo * uo[1]) / p[kern.P_MB] + q[6 + Z:] * wc * wc - g * s
    return acc


def mechanical_energy_J(q, v, p, ball_d, psi0):
    """Kinetic + potential energy (J) of the conservative system (t = 0 geometry; meant
    for runs with zero damping, friction, unbalance and rotation, where it is conserved).

    Potentials: Hertz 2/5·K·δ^2.5 per contact, ½·k·x² springs (support, shoulder,
    pedestal penetration), work of the constant loads and gravity.
    """
    Z = ball_d.shape[0]
    mi, mo, mb, g = p[kern.P_MI], p[kern.P_MO], p[kern.P_MB], p[kern.P_G]
    kin = 0.5 * (mi * (v[0:3] ** 2).sum() + mo * (v[3:6] ** 2).sum() + mb * (v[6:] ** 2).sum())
    pot = 0.0
    c, s = np.cos(psi0), np.sin(psi0)
    ab, rb = q[6:6 + Z], q[6 + Z:]
    for ring, (kk, ac, rc, rr) in enumerate(((kern.P_KI, kern.P_AIC, kern.P_RIC, kern.P_RI),
                                              (kern.P_KO, kern.P_AOC, kern.P_ROC, kern.P_RO))):
        x, y, z = q[3 * ring:3 * ring + 3]
        length = np.hypot(p[ac] + x - ab, p[rc] + y * c + z * s - rb)
        pen = np.clip(length - (p[rr] - 0.5 * ball_d), 0.0, None)
        pot += (0.4 * p[kk] * pen ** 2.5).sum()
    pot += 0.5 * p[kern.P_KSY] * (q[1] - p[kern.P_YREF]) ** 2 + 0.5 * p[kern.P_KSZ] * (q[2] - p[kern.P_ZREF]) ** 2
    pot -= p[kern.P_FSY] * q[1] + p[kern.P_FSZ] * q[2]
    pot += 0.5 * p[kern.P_KAX] * q[3] ** 2
    if p[kern.P_BONDED] > 0.5:
        pot += 0.5 * p[kern.P_KP] * (q[4] ** 2 + q[5] ** 2)
    else:
        pen = max(np.hypot(q[4], q[5]) - 0.5 * p[kern.P_DELTA], 0.0)
        pot += 0.5 * p[kern.P_KP] * pen ** 2
    pot -= p[kern.P_FA] * q[0]
    pot += p[kern.P_FR] * q[2]
    pot += g * (mi * q[2] + mo * q[5] + mb * (rb * s).sum())
    return kin + pot


def integrate_reference(q0, v0, p, ball_d, psi0, t0, t_end, t_eval=None, method="RK45",
                        rtol=1e-8, atol=None, max_step=np.inf, s0=None):
    """Integrate the numpy equations with ``scipy.integrate.solve_ivp`` (``method``).

    Returns the ``OdeResult``; ``y`` stacks positions, velocities, then the seat's spring
    stretches (from ``s0``, m; ``None`` unstretched), integrated by their rate law alone
    (no return mapping: the adaptive step resolves the cap). ``atol`` defaults to 1e-12 m
    on positions and stretches and 1e-8 m/s on velocities.
    """
    n = q0.shape[0]

    def f(t, y):
        q, v, st = y[:n], y[n:2 * n], y[2 * n:]
        return np.concatenate([v, accelerations(t, q, v, p, ball_d, psi0, st), stretch_rates(q, v, p, st)])

    if atol is None:
        atol = np.concatenate([np.full(n, 1e-12), np.full(n, 1e-8), np.full(kern.N_STRETCH, 1e-12)])
    sol = solve_ivp(f, (t0, t_end), np.concatenate([q0, v0, _unstretched(s0)]), method=method, t_eval=t_eval,
                    rtol=rtol, atol=atol, max_step=max_step)
    if not sol.success:
        raise RuntimeError(f"reference integration failed: {sol.message}")
    return sol
