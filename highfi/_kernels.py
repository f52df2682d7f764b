"""Compiled (numba) kernels of the high-fidelity model: flat arrays and scalars only.

Every kernel here mirrors a plain-numpy function in :mod:`highfi.reference`; the tests
(`tests/test_kernel_vs_reference.py`) hold the two together. The friendly API packs the
parameter objects into the flat vector ``p`` once (:func:`highfi.model.pack`), outside the
hot loop.

State layout (N = 6 + 2Z positions, the same for velocities):
    q[0:3]  inner ring + rotor x_i, y_i, z_i     (axial, horizontal, vertical; m)
    q[3:6]  outer ring x_o, y_o, z_o
    q[6:6+Z]      ball axial positions a_j in their azimuth planes
    q[6+Z:6+2Z]   ball radial positions r_j (from the bore axis)
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

# --- indices into the flat parameter vector p -----------------------------------------
P_MI = 0        # rotor + inner ring mass (kg)
P_MO = 1        # outer ring mass (kg)
P_MB = 2        # ball mass (kg)
P_KI = 3        # Hertz constant, inner contact (N/m^1.5)
P_KO = 4        # Hertz constant, outer contact
P_ZETA = 5      # contact damping ratio
P_AIC = 6       # inner groove centre, axial (m)
P_RIC = 7       # inner groove centre, radial (m)
P_AOC = 8       # outer groove centre, axial
P_ROC = 9       # outer groove centre, radial
P_RI = 10       # inner groove radius ri (m)
P_RO = 11       # outer groove radius ro (m)
P_KSY = 12      # rotor support stiffness y (N/m)
P_KSZ = 13      # rotor support stiffness z
P_CS = 14       # rotor support damping (N s/m)
P_FSY = 15      # static support force, y (N)
P_FSZ = 16      # static support force, z (N)
P_YREF = 17     # support neutral position y (m): the static equilibrium
P_ZREF = 18     # support neutral position z
P_DELTA = 19    # diametral fit clearance δ (m)
P_KP = 20       # pedestal contact stiffness (N/m)
P_CP = 21       # pedestal contact damping (N s/m)
P_F = 22        # friction coefficient
P_VEPS = 23     # friction regularisation velocity (m/s)
P_BONDED = 24   # 1.0: interference fit, ring bonded to the bore (δ ≤ 0)
P_KAX = 25      # axial shoulder stiffness (N/m)
P_CAX = 26      # axial shoulder damping
P_FA = 27       # axial load on inner ring (+x, N)
P_FR = 28       # radial load on inner ring (−z, N)
P_G = 29        # gravity (m/s²)
P_U = 30        # unbalance (kg m)
P_OMEGA = 31    # shaft speed (rad/s)
P_OMEGAC = 32   # cage speed (rad/s)
N_PARAMS = 33

# --- diagnostics written by rhs ---------------------------------------------------------
D_QP = 0        # pedestal normal force (N)
D_FP = 1        # pedestal friction force (N)
D_QBALL = 2     # largest ball-race contact force (N)
D_CONTACT = 3   # 1.0 while the ring touches the bore
D_EDOT = 4      # radial velocity of the ring centre (m/s)
N_DIAG = 5

# --- columns of the recorded time series ------------------------------------------------
REC_COLUMNS = ("t_s", "y_o_m", "z_o_m", "vy_o_m_s", "vz_o_m_s", "pedestal_force_N",
               "friction_force_N", "max_ball_force_N", "y_i_m", "z_i_m")
N_REC = len(REC_COLUMNS)

# --- accumulators over the analysis window ----------------------------------------------
A_CONTACT_STEPS = 0
A_IMPACTS = 1
A_MAX_QP = 2
A_MAX_QBALL = 3
A_MAX_IMPACT_SPEED = 4
A_STEPS = 5
N_ACC = 6

#: fastmath without 'nnan'/'ninf': the blow-up checks must still see NaN and inf.
_FASTMATH = {"nsz", "arcp", "contract", "afn", "reassoc"}

STATUS_OK = 0
STATUS_NONFINITE = 1
#: A ring or rotor speed above this (m/s) means the integration has blown up.
EXPLODE_SPEED_M_S = 50.0


@njit(cache=True, fastmath=_FASTMATH)
def rhs(t, q, v, acc, p, ball_d, psi0, diag):
    """Accelerations of all DOF (m/s²) at time t; mirrors :func:`highfi.reference.accelerations`.

    Ball–race contacts: Q = K·δ^1.5 + c(δ)·δ̇ (≥ 0), c = 2ζ·sqrt(1.5·K·δ^0.5·m_b), along the
    line of groove centre and ball centre (eqs. (1)–(3)). Pedestal: eqs. (4)–(7) with the
    sign of the slip velocity regularised as tanh(v_t/v_ε). Rings: eqs. (8)–(10).
    Balls feel the centrifugal force m_b·r·ωc² and the radial part of their weight; the
    tangential part (with the Coriolis force) is taken by the kinematic cage and not passed
    on (half the balls' weight, 0.2 % of the static radial load).
    """
    Z = ball_d.shape[0]
    mi = p[P_MI]
    mo = p[P_MO]
    mb = p[P_MB]
    zeta = p[P_ZETA]
    wc = p[P_OMEGAC]
    w = p[P_OMEGA]
    g = p[P_G]
    xi = q[0]
    yi = q[1]
    zi = q[2]
    xo = q[3]
    yo = q[4]
    zo = q[5]
    vxi = v[0]
    vyi = v[1]
    vzi = v[2]
    vxo = v[3]
    vyo = v[4]
    vzo = v[5]
    fxi = 0.0
    fyi = 0.0
    fzi = 0.0
    fxo = 0.0
    fyo = 0.0
    fzo = 0.0
    qmax = 0.0
    psic = wc * t
    for j in range(Z):
        psi = psic + psi0[j]
        c = math.cos(psi)
        s = math.sin(psi)
        ab = q[6 + j]
        rb = q[6 + Z + j]
        vab = v[6 + j]
        vrb = v[6 + Z + j]
        half_d = 0.5 * ball_d[j]
        fab = 0.0
        frb = 0.0
        # inner race: groove centre moves with the inner ring (incl. the orbit term)
        da = p[P_AIC] + xi - ab
        dr = p[P_RIC] + yi * c + zi * s - rb
        l = math.sqrt(da * da + dr * dr)
        pen = l - (p[P_RI] - half_d)
        if pen > 0.0:
            ua = da / l
            ur = dr / l
            vr_c = vyi * c + vzi * s + wc * (zi * c - yi * s)
            rate = ua * (vxi - vab) + ur * (vr_c - vrb)
            sq = math.sqrt(pen)
            Q = p[P_KI] * pen * sq + 2.0 * zeta * math.sqrt(1.5 * p[P_KI] * sq * mb) * rate
            if Q < 0.0:
                Q = 0.0
            if Q > qmax:
                qmax = Q
            fab += Q * ua
            frb += Q * ur
            fxi -= Q * ua
            fyi -= Q * ur * c
            fzi -= Q * ur * s
        # outer race
        da = p[P_AOC] + xo - ab
        dr = p[P_ROC] + yo * c + zo * s - rb
        l = math.sqrt(da * da + dr * dr)
        pen = l - (p[P_RO] - half_d)
        if pen > 0.0:
            ua = da / l
            ur = dr / l
            vr_c = vyo * c + vzo * s + wc * (zo * c - yo * s)
            rate = ua * (vxo - vab) + ur * (vr_c - vrb)
            sq = math.sqrt(pen)
            Q = p[P_KO] * pen * sq + 2.0 * zeta * math.sqrt(1.5 * p[P_KO] * sq * mb) * rate
            if Q < 0.0:
                Q = 0.0
            if Q > qmax:
                qmax = Q
            fab += Q * ua
            frb += Q * ur
            fxo -= Q * ua
            fyo -= Q * ur * c
            fzo -= Q * ur * s
        acc[6 + j] = fab / mb
        acc[6 + Z + j] = frb / mb + rb * wc * wc - g * s
    # pedestal contact, eqs. (4)-(7)
    qp = 0.0
    fp = 0.0
    py = 0.0
    pz = 0.0
    contact = 0.0
    edot = 0.0
    if p[P_BONDED] > 0.5:
        py = -p[P_KP] * yo - p[P_CP] * vyo
        pz = -p[P_KP] * zo - p[P_CP] * vzo
        qp = math.sqrt(py * py + pz * pz)
        contact = 1.0
    else:
        e = math.sqrt(yo * yo + zo * zo)
        half = 0.5 * p[P_DELTA]
        if e > half and e > 0.0:
            cphi = yo / e
            sphi = zo / e
            edot = cphi * vyo + sphi * vzo
            qp = p[P_KP] * (e - half) + p[P_CP] * edot
            if qp < 0.0:
                qp = 0.0
            vt = vyo * sphi - vzo * cphi
            fp = p[P_F] * qp * math.tanh(vt / p[P_VEPS])
            py = -qp * cphi - fp * sphi
            pz = -qp * sphi + fp * cphi
            contact = 1.0
    unb = p[P_U] * w * w
    acc[0] = (p[P_FA] + fxi) / mi
    acc[1] = (fyi + p[P_FSY] - p[P_KSY] * (yi - p[P_YREF]) - p[P_CS] * vyi + unb * math.cos(w * t)) / mi
    acc[2] = (fzi + p[P_FSZ] - p[P_KSZ] * (zi - p[P_ZREF]) - p[P_CS] * vzi + unb * math.sin(w * t)
              - p[P_FR]) / mi - g
    acc[3] = (fxo - p[P_KAX] * xo - p[P_CAX] * vxo) / mo
    acc[4] = (fyo + py) / mo
    acc[5] = (fzo + pz) / mo - g
    diag[D_QP] = qp
    diag[D_FP] = fp
    diag[D_QBALL] = qmax
    diag[D_CONTACT] = contact
    diag[D_EDOT] = edot


@njit(cache=True, fastmath=_FASTMATH)
def integrate_rk4(q, v, p, ball_d, psi0, t0, dt, n_steps, n_skip, rec_every, rec, accum):
    """Classical fixed-step RK4 from (q, v) at t0 for ``n_steps`` steps of ``dt`` (s).

    Mirrors :func:`highfi.reference.integrate_reference` (which uses solve_ivp). ``q`` and
    ``v`` are updated in place. From step ``n_skip`` on, every ``rec_every``-th state is
    written to ``rec`` (columns REC_COLUMNS) and ``accum`` gathers contact time, impacts
    (contact onsets), the largest forces and the largest impact speed. Returns
    (status, steps_done): STATUS_NONFINITE when the state goes non-finite or a ring
    exceeds EXPLODE_SPEED_M_S.
    """
    n = q.shape[0]
    k1v = np.empty(n)
    k2v = np.empty(n)
    k3v = np.empty(n)
    k4v = np.empty(n)
    k1a = np.empty(n)
    k2a = np.empty(n)
    k3a = np.empty(n)
    k4a = np.empty(n)
    qt = np.empty(n)
    vt = np.empty(n)
    diag = np.empty(N_DIAG)
    dummy = np.empty(N_DIAG)
    prev_contact = -1.0
    irec = 0
    h2 = 0.5 * dt
    for step in range(n_steps):
        t = t0 + step * dt
        rhs(t, q, v, k1a, p, ball_d, psi0, diag)
        # diagnostics of the state at t (stage 1 is evaluated there anyway)
        if step >= n_skip:
            if diag[D_CONTACT] > 0.5:
                accum[A_CONTACT_STEPS] += 1.0
                if prev_contact == 0.0 and p[P_BONDED] < 0.5:
                    accum[A_IMPACTS] += 1.0
                    if diag[D_EDOT] > accum[A_MAX_IMPACT_SPEED]:
                        accum[A_MAX_IMPACT_SPEED] = diag[D_EDOT]
            if diag[D_QP] > accum[A_MAX_QP]:
                accum[A_MAX_QP] = diag[D_QP]
            if diag[D_QBALL] > accum[A_MAX_QBALL]:
                accum[A_MAX_QBALL] = diag[D_QBALL]
            accum[A_STEPS] += 1.0
            prev_contact = diag[D_CONTACT]
            if (step - n_skip) % rec_every == 0 and irec < rec.shape[0]:
                rec[irec, 0] = t
                rec[irec, 1] = q[4]
                rec[irec, 2] = q[5]
                rec[irec, 3] = v[4]
                rec[irec, 4] = v[5]
                rec[irec, 5] = diag[D_QP]
                rec[irec, 6] = diag[D_FP]
                rec[irec, 7] = diag[D_QBALL]
                rec[irec, 8] = q[1]
                rec[irec, 9] = q[2]
                irec += 1
        for i in range(n):
            k1v[i] = v[i]
            qt[i] = q[i] + h2 * k1v[i]
            vt[i] = v[i] + h2 * k1a[i]
        rhs(t + h2, qt, vt, k2a, p, ball_d, psi0, dummy)
        for i in range(n):
            k2v[i] = vt[i]
            qt[i] = q[i] + h2 * k2v[i]
            vt[i] = v[i] + h2 * k2a[i]
        rhs(t + h2, qt, vt, k3a, p, ball_d, psi0, dummy)
        for i in range(n):
            k3v[i] = vt[i]
            qt[i] = q[i] + dt * k3v[i]
            vt[i] = v[i] + dt * k3a[i]
        rhs(t + dt, qt, vt, k4a, p, ball_d, psi0, dummy)
        for i in range(n):
            k4v[i] = vt[i]
            q[i] += dt / 6.0 * (k1v[i] + 2.0 * k2v[i] + 2.0 * k3v[i] + k4v[i])
            v[i] += dt / 6.0 * (k1a[i] + 2.0 * k2a[i] + 2.0 * k3a[i] + k4a[i])
        if not (abs(v[4]) < EXPLODE_SPEED_M_S and abs(v[5]) < EXPLODE_SPEED_M_S
                and abs(v[1]) < EXPLODE_SPEED_M_S and abs(v[2]) < EXPLODE_SPEED_M_S):
            return STATUS_NONFINITE, step + 1
        if step % 256 == 0:
            for i in range(n):
                if not math.isfinite(q[i] + v[i]):
                    return STATUS_NONFINITE, step + 1
    return STATUS_OK, n_steps
