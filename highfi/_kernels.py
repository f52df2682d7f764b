"""Compiled (numba) kernels of the high-fidelity model: flat arrays and scalars only.

Every kernel here mirrors a plain-numpy function in :mod:`highfi.twin`; the tests
(`tests/test_highfi_dynamics.py`) hold the two together. The friendly API packs the
parameter objects into the flat vector ``p`` once (:func:`highfi.assembly.pack`), outside the
hot loop.

State layout (N = 6 + 2Z positions, the same for velocities; indices ``Q_*``):
    q[0:3]  inner ring + rotor x_i, y_i, z_i     (axial, horizontal, vertical; m)
    q[3:6]  outer ring x_o, y_o, z_o
    q[6:6+Z]      ball axial positions a_j in their azimuth planes
    q[6+Z:6+2Z]   ball radial positions r_j (from the bore axis)

Equation numbers (n) are those of the article "Effect of Thermal-Related Fit Clearance
between Outer Ring and Pedestal on the Vibration of Full Ceramic Ball Bearing", Shock and
Vibration 2019, article 8357807, doi:10.1155/2019/8357807 (docs/references.md).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

# --- indices into the state vectors q (positions) and v (velocities) -----------------
Q_XI = 0        # inner ring + rotor, axial (m)
Q_YI = 1        # inner ring + rotor, horizontal
Q_ZI = 2        # inner ring + rotor, vertical (up)
Q_XO = 3        # outer ring, axial
Q_YO = 4        # outer ring, horizontal (in the pedestal frame)
Q_ZO = 5        # outer ring, vertical
Q_BALLS = 6     # first ball DOF: q[6:6+Z] axial a_j, q[6+Z:6+2Z] radial r_j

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
P_YREF = 17     # support neutral position y (m)
P_ZREF = 18     # support neutral position z
P_DELTA = 19    # diametral fit clearance δ (m)
P_KP = 20       # pedestal contact stiffness (N/m)
P_CP = 21       # pedestal contact damping, full value (N s/m)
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
P_CXI = 33      # axial damping of the rotor to ground (N s/m)
P_DPEN = 34     # penetration over which the pedestal damping ramps up from 0 to P_CP (m)
P_CAGE_PHASE = 35  # cage angle at t = 0 (rad): ψj = ωc·t + P_CAGE_PHASE + ψ0j
P_UNB_PHASE = 36   # phase of the unbalance force at t = 0 (rad)
N_PARAMS = 37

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


@njit(cache=True, fastmath=_FASTMATH, inline="always")
def race_contact(centre_a, centre_r, rate_a, rate_r, groove_radius, half_d, k_hertz, zeta, mb):
    """Normal force of one ball–race contact (N) and its direction (ua, ur), ball → groove
    centre; mirrors the per-race block of :func:`highfi.twin.ball_forces`.

    ``centre_a``, ``centre_r``: groove centre minus ball centre (m); ``rate_*`` their rates.
    Contact when δ = l − (r_groove − D/2) > 0 (eqs. (1)–(3)); Q = K·δ^1.5 + c(δ)·δ̇ ≥ 0 with
    c = 2ζ·sqrt(1.5·K·δ^0.5·m_b) (viscous with a stated damping ratio, vanishing at onset).
    """
    l = math.sqrt(centre_a * centre_a + centre_r * centre_r)
    pen = l - (groove_radius - half_d)
    if pen <= 0.0:
        return 0.0, 0.0, 0.0
    ua = centre_a / l
    ur = centre_r / l
    sq = math.sqrt(pen)
    Q = k_hertz * pen * sq + 2.0 * zeta * math.sqrt(1.5 * k_hertz * sq * mb) * (ua * rate_a + ur * rate_r)
    if Q < 0.0:
        Q = 0.0
    return Q, ua, ur


@njit(cache=True, fastmath=_FASTMATH, inline="always")
def damping_ramp(pen, full_pen):
    """Cubic step 0 → 1 over penetrations 0…``full_pen`` (3s² − 2s³, as MSC Adams' IMPACT):
    the pedestal contact damping vanishes at onset, so the force does not jump."""
    if pen >= full_pen:
        return 1.0
    s = pen / full_pen
    return s * s * (3.0 - 2.0 * s)


@njit(cache=True, fastmath=_FASTMATH)
def rhs(t, q, v, acc, p, ball_d, psi0, diag):
    """Accelerations of all DOF (m/s²) at time t; mirrors :func:`highfi.twin.accelerations`.

    Ball–race contacts, eqs. (1)–(3), through :func:`race_contact` for both races; the
    groove-centre velocity includes the orbit term ωc·(z·cos ψ − y·sin ψ). Pedestal,
    eqs. (4)–(7): Q_p = k_p·(e − δ/2) + c_p·ramp(e − δ/2)·ė, friction f·Q_p·tanh(v_t/v_ε).
    Rings, eqs. (8)–(10). Balls feel the centrifugal force m_b·r·ωc² and the radial part of
    their weight; the tangential part (with the Coriolis force) is taken by the kinematic
    cage and not passed on (half the balls' weight, 0.2 % of the static radial load).
    """
    Z = ball_d.shape[0]
    mi = p[P_MI]
    mo = p[P_MO]
    mb = p[P_MB]
    zeta = p[P_ZETA]
    wc = p[P_OMEGAC]
    w = p[P_OMEGA]
    g = p[P_G]
    xi = q[Q_XI]
    yi = q[Q_YI]
    zi = q[Q_ZI]
    xo = q[Q_XO]
    yo = q[Q_YO]
    zo = q[Q_ZO]
    vxi = v[Q_XI]
    vyi = v[Q_YI]
    vzi = v[Q_ZI]
    vxo = v[Q_XO]
    vyo = v[Q_YO]
    vzo = v[Q_ZO]
    fxi = 0.0
    fyi = 0.0
    fzi = 0.0
    fxo = 0.0
    fyo = 0.0
    fzo = 0.0
    qmax = 0.0
    psic = wc * t + p[P_CAGE_PHASE]
    for j in range(Z):
        psi = psic + psi0[j]
        c = math.cos(psi)
        s = math.sin(psi)
        ia = Q_BALLS + j
        ir = Q_BALLS + Z + j
        half_d = 0.5 * ball_d[j]
        # inner race: groove centre moves with the inner ring (incl. the orbit term)
        Qi, uai, uri = race_contact(p[P_AIC] + xi - q[ia], p[P_RIC] + yi * c + zi * s - q[ir],
                                    vxi - v[ia], vyi * c + vzi * s + wc * (zi * c - yi * s) - v[ir],
                                    p[P_RI], half_d, p[P_KI], zeta, mb)
        # outer race: groove centre moves with the outer ring
        Qo, uao, uro = race_contact(p[P_AOC] + xo - q[ia], p[P_ROC] + yo * c + zo * s - q[ir],
                                    vxo - v[ia], vyo * c + vzo * s + wc * (zo * c - yo * s) - v[ir],
                                    p[P_RO], half_d, p[P_KO], zeta, mb)
        qmax = max(qmax, Qi, Qo)
        fxi -= Qi * uai
        fyi -= Qi * uri * c
        fzi -= Qi * uri * s
        fxo -= Qo * uao
        fyo -= Qo * uro * c
        fzo -= Qo * uro * s
        acc[ia] = (Qi * uai + Qo * uao) / mb
        acc[ir] = (Qi * uri + Qo * uro) / mb + q[ir] * wc * wc - g * s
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
        e = math.sqrt(yo * yo + zo * zo)                      # eq. (4): e_o
        pen = e - 0.5 * p[P_DELTA]                             # eq. (6): contact when e_o ≥ δ/2
        if pen > 0.0 and e > 0.0:
            cphi = yo / e
            sphi = zo / e
            edot = cphi * vyo + sphi * vzo
            qp = p[P_KP] * pen + p[P_CP] * damping_ramp(pen, p[P_DPEN]) * edot   # eq. (5)
            if qp < 0.0:
                qp = 0.0
            vt = vyo * sphi - vzo * cphi                       # eq. (7): slip velocity
            fp = p[P_F] * qp * math.tanh(vt / p[P_VEPS])       # eq. (7), sign() regularised
            py = -qp * cphi - fp * sphi
            pz = -qp * sphi + fp * cphi
            contact = 1.0
    unb = p[P_U] * w * w
    wt = w * t + p[P_UNB_PHASE]
    acc[Q_XI] = (p[P_FA] + fxi - p[P_CXI] * vxi) / mi
    acc[Q_YI] = (fyi + p[P_FSY] - p[P_KSY] * (yi - p[P_YREF]) - p[P_CS] * vyi + unb * math.cos(wt)) / mi
    acc[Q_ZI] = (fzi + p[P_FSZ] - p[P_KSZ] * (zi - p[P_ZREF]) - p[P_CS] * vzi + unb * math.sin(wt)
                 - p[P_FR]) / mi - g
    acc[Q_XO] = (fxo - p[P_KAX] * xo - p[P_CAX] * vxo) / mo            # eq. (8)
    acc[Q_YO] = (fyo + py) / mo                                         # eq. (9)
    acc[Q_ZO] = (fzo + pz) / mo - g                                     # eq. (10)
    diag[D_QP] = qp
    diag[D_FP] = fp
    diag[D_QBALL] = qmax
    diag[D_CONTACT] = contact
    diag[D_EDOT] = edot


@njit(cache=True, fastmath=_FASTMATH)
def integrate_rk4(q, v, p, ball_d, psi0, t0, dt, n_steps, n_skip, rec_every, rec, accum):
    """Classical fixed-step RK4 from (q, v) at t0 for ``n_steps`` steps of ``dt`` (s).

    Mirrors :func:`highfi.twin.integrate_reference` (which uses solve_ivp). ``q`` and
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
                rec[irec, 1] = q[Q_YO]
                rec[irec, 2] = q[Q_ZO]
                rec[irec, 3] = v[Q_YO]
                rec[irec, 4] = v[Q_ZO]
                rec[irec, 5] = diag[D_QP]
                rec[irec, 6] = diag[D_FP]
                rec[irec, 7] = diag[D_QBALL]
                rec[irec, 8] = q[Q_YI]
                rec[irec, 9] = q[Q_ZI]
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
        if not (abs(v[Q_YO]) < EXPLODE_SPEED_M_S and abs(v[Q_ZO]) < EXPLODE_SPEED_M_S
                and abs(v[Q_YI]) < EXPLODE_SPEED_M_S and abs(v[Q_ZI]) < EXPLODE_SPEED_M_S):
            return STATUS_NONFINITE, step + 1
        if step % 256 == 0:
            for i in range(n):
                if not math.isfinite(q[i] + v[i]):
                    return STATUS_NONFINITE, step + 1
    return STATUS_OK, n_steps
