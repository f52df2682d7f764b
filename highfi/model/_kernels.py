"""Compiled (numba) kernels of the high-fidelity model: flat arrays and scalars only.

Every kernel here mirrors a plain-numpy function in :mod:`highfi.model.twin`; the tests
(`tests/highfi/test_highfi_dynamics.py`) hold the two together. The friendly API packs the
parameter objects into the flat vector ``p`` once (:func:`highfi.model.assembly.pack`), outside the
hot loop.

State layout (N = 6 + 2Z positions, the same for velocities; indices ``Q_*``):
    q[0:3]  inner ring + rotor x_i, y_i, z_i     (axial, horizontal, vertical; m)
    q[3:6]  outer ring x_o, y_o, z_o
    q[6:6+Z]      ball axial positions a_j in their azimuth planes
    q[6+Z:6+2Z]   ball radial positions r_j (from the bore axis)
and the seat's friction state, the stretches of its sticking springs (m; indices ``S_*``):
    s[0]    along the bore's tangent at the contact (ring–bore contact)
    s[1:3]  in y and z on the shoulder face (ring–shoulder contact)

Friction (eq. (7)'s sign() as Coulomb's set-valued law, no regularisation velocity): each
contact is a tangential spring of Mindlin's no-slip stiffness k_t = κ_M·k_n with a damper,
whose force is capped at f·Q (Cundall & Strack 1979). While the spring's elastic force is
under the cap f·k_n·pen (the elastic part of the normal force) its stretch follows the
contact's tangential velocity (the contact sticks); at the cap the stretch follows the cap
(the contact slips). At the end of each step the stretch is returned to the cap (the
return mapping; 0 off contact), which only corrects the integrator's drift.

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
P_KT = 23       # tangential (sticking) stiffness of the bore contact, κ_M·k_p (N/m)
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
P_CB = 37       # bearing damping between the rotor and the outer ring, y and z (N s/m)
P_CT = 38       # tangential damping of the bore contact, full value (N s/m; ramped as P_CP)
P_MUS = 39      # friction coefficient of the ring on its shoulder face(s)
P_KTS = 40      # tangential (sticking) stiffness of the shoulder contact, κ_M·k_ax (N/m)
P_CTS = 41      # tangential damping of the shoulder contact (N s/m)
P_SEAT = 42     # axial seat: 0 floating (no shoulder friction), 1 one shoulder, 2 clamped
P_NCLAMP = 43   # clamping force of a cover on each face of a clamped ring (N)
N_PARAMS = 44

# --- the seat's friction state s ---------------------------------------------------------
S_BORE = 0      # stretch of the bore contact's tangential spring (m)
S_SHY = 1       # stretch of the shoulder contact's spring, y (m)
S_SHZ = 2       # ... z
N_STRETCH = 3
SEAT_FLOATING = 0
SEAT_SHOULDER = 1
SEAT_CLAMPED = 2

# --- diagnostics written by rhs ---------------------------------------------------------
D_QP = 0        # pedestal normal force (N)
D_FP = 1        # pedestal friction force (N)
D_QBALL = 2     # largest ball-race contact force (N)
D_CONTACT = 3   # 1.0 while the ring touches the bore
D_EDOT = 4      # radial velocity of the ring centre (m/s)
D_FSH = 5       # shoulder friction force on the ring, magnitude (N)
D_STICK = 6     # 1.0 while the ring's contacts all stick (its friction forces under their caps)
D_HELD = 7      # 1.0 while the seat's face holds the ring (loaded, its friction under the cap)
N_DIAG = 8

# --- columns of the recorded time series ------------------------------------------------
REC_COLUMNS = ("t_s", "y_o_m", "z_o_m", "vy_o_m_s", "vz_o_m_s", "pedestal_force_N",
               "friction_force_N", "max_ball_force_N", "y_i_m", "z_i_m")
N_REC = len(REC_COLUMNS)
#: Column index of each recorded series, by name (``rec[:, REC_INDEX["vy_o_m_s"]]``).
REC_INDEX = {name: i for i, name in enumerate(REC_COLUMNS)}

# --- accumulators over the analysis window ----------------------------------------------
A_CONTACT_STEPS = 0
A_IMPACTS = 1
A_MAX_QP = 2
A_MAX_QBALL = 3
A_MAX_IMPACT_SPEED = 4
A_STEPS = 5
A_STICK_STEPS = 6   # steps with the ring on the bore and every seat contact sticking
# (A_IMPACTS counts the bore contact's onsets of a ring its seat does not hold: a ring held
# by its shoulder that lifts off the bore within the face's elastic stretch and touches down
# again — sub-mm/s, once a revolution where U·Ω² passes W — has not crossed its clearance)
N_ACC = 7

#: fastmath without 'nnan'/'ninf': the blow-up checks must still see NaN and inf.
_FASTMATH = {"nsz", "arcp", "contract", "afn", "reassoc"}

STATUS_OK = 0
STATUS_NONFINITE = 1
#: A ring or rotor speed above this (m/s) means the integration has blown up.
EXPLODE_SPEED_M_S = 50.0


@njit(cache=True, error_model="numpy", fastmath=_FASTMATH, inline="always")
def race_contact(centre_a, centre_r, rate_a, rate_r, groove_radius, half_d, k_hertz, damping_coef):
    """Normal force of one ball–race contact (N) and its direction (ua, ur), ball → groove
    centre; mirrors the per-race block of :func:`highfi.model.twin.ball_forces`.

    ``centre_a``, ``centre_r``: groove centre minus ball centre (m); ``rate_*`` their rates.
    Contact when δ = l − (r_groove − D/2) > 0 (eqs. (1)–(3)); Q = K·δ^1.5 + c(δ)·δ̇ ≥ 0 with
    c = 2ζ·sqrt(1.5·K·δ^0.5·m_b) = ``damping_coef``·δ^0.25, ``damping_coef`` = 2ζ·sqrt(1.5·K·m_b)
    (viscous with a stated damping ratio, vanishing at onset).

    Branch-free (δ clipped at 0 gives Q = 0), so the loop over the balls that inlines it is
    vectorised by LLVM (4 balls per AVX2 instruction).
    """
    l = math.sqrt(centre_a * centre_a + centre_r * centre_r)
    pen = l - (groove_radius - half_d)
    pen = pen if pen > 0.0 else 0.0
    inv = 1.0 / l
    ua = centre_a * inv
    ur = centre_r * inv
    sq = math.sqrt(pen)
    Q = k_hertz * pen * sq + damping_coef * math.sqrt(sq) * (ua * rate_a + ur * rate_r)
    Q = Q if Q > 0.0 else 0.0
    return Q, ua, ur


@njit(cache=True, error_model="numpy", fastmath=_FASTMATH, inline="always")
def damping_ramp(pen, full_pen):
    """Cubic step 0 → 1 over penetrations 0…``full_pen`` (3s² − 2s³, as MSC Adams' IMPACT):
    the pedestal contact damping vanishes at onset, so the force does not jump."""
    if pen >= full_pen:
        return 1.0
    s = pen / full_pen
    return s * s * (3.0 - 2.0 * s)


@njit(cache=True, error_model="numpy", fastmath=_FASTMATH, inline="always")
def stick_rate_1d(stretch, velocity, elastic_cap, cap_rate):
    """Rate of a tangential spring's stretch (m/s) on one axis: the contact's velocity while
    the stretch is inside its elastic cap (sticking), else the cap's own rate, unless the
    contact moves back in faster (slip at the cap, Cundall–Strack in rate form)."""
    if abs(stretch) < elastic_cap:
        return velocity
    if stretch == 0.0:
        return 0.0                 # no cap (f = 0, or the contact just closing): no spring
    sg = 1.0 if stretch >= 0.0 else -1.0
    out = velocity * sg
    return sg * (out if out < cap_rate else cap_rate)


@njit(cache=True, error_model="numpy", fastmath=_FASTMATH, inline="always")
def shoulder_normal_N(fax, nclamp, seat):
    """Normal force of the ring on its shoulder face(s) (N), from the shoulder spring's axial
    force ``fax`` (+: the ring pushed onto the shoulder): one shoulder carries max(fax, 0);
    a ring clamped by a cover carries the clamp on both faces, the axial force adding to one
    and taking from the other, max(N_c + fax, 0) + max(N_c − fax, 0); a floating ring none."""
    if seat < 0.5:
        return 0.0
    if seat < 1.5:
        return fax if fax > 0.0 else 0.0
    a = nclamp + fax
    b = nclamp - fax
    return (a if a > 0.0 else 0.0) + (b if b > 0.0 else 0.0)


@njit(cache=True, error_model="numpy", fastmath=_FASTMATH, inline="always")
def shoulder_normal_slope(fax, nclamp, seat):
    """d(:func:`shoulder_normal_N`)/d``fax``: 1 on one loaded shoulder, ±1 on a clamped
    ring whose lighter face has opened, 0 where the clamp carries both faces or none."""
    if seat < 0.5:
        return 0.0
    if seat < 1.5:
        return 1.0 if fax > 0.0 else 0.0
    return (1.0 if nclamp + fax > 0.0 else 0.0) - (1.0 if nclamp - fax > 0.0 else 0.0)

@njit(cache=True, error_model="numpy", fastmath=_FASTMATH)
def return_map(q, s, p):
    """The seat's stretches returned to their caps after a step (Cundall–Strack): |s| is at
    most the elastic cap, and 0 where the contact is open. Corrects the drift of the
    integrated stretch only; the rate law keeps it at the cap in exact arithmetic."""
    kt = p[P_KT]
    if p[P_BONDED] > 0.5 or kt <= 0.0:
        s[S_BORE] = 0.0
    else:
        pen = math.sqrt(q[Q_YO] * q[Q_YO] + q[Q_ZO] * q[Q_ZO]) - 0.5 * p[P_DELTA]
        cap = p[P_F] * p[P_KP] * pen / kt if pen > 0.0 else 0.0
        if s[S_BORE] > cap:
            s[S_BORE] = cap
        elif s[S_BORE] < -cap:
            s[S_BORE] = -cap
    kts = p[P_KTS]
    if kts <= 0.0:
        s[S_SHY] = 0.0
        s[S_SHZ] = 0.0
        return
    cap = p[P_MUS] * shoulder_normal_N(p[P_KAX] * q[Q_XO], p[P_NCLAMP], p[P_SEAT]) / kts
    norm = math.sqrt(s[S_SHY] * s[S_SHY] + s[S_SHZ] * s[S_SHZ])
    if norm > cap:
        f = cap / norm
        s[S_SHY] *= f
        s[S_SHZ] *= f


@njit(cache=True, error_model="numpy", fastmath=_FASTMATH)
def rhs(t, q, v, acc, p, ball_d, psi0, diag):
    """Accelerations of all DOF (m/s²) at time t with the seat's springs unstretched (the
    static equilibrium, the linearisation); mirrors :func:`highfi.model.twin.accelerations`.
    :func:`rhs_stretched` takes the stretches and returns their rates."""
    s = np.zeros(N_STRETCH)
    ds = np.empty(N_STRETCH)
    rhs_stretched(t, q, v, s, acc, ds, p, ball_d, psi0, diag)


@njit(cache=True, error_model="numpy", fastmath=_FASTMATH)
def rhs_stretched(t, q, v, s, acc, ds, p, ball_d, psi0, diag):
    """Accelerations (m/s²) and the rates of the seat's stretches ``ds`` (m/s) at time t.

    The friendly entry for a single evaluation (linearisation, tests): it prepares the
    per-ball constants and calls :func:`rhs_prepared`, which the integrator calls directly.
    """
    work = prepare_balls(ball_d, psi0)
    psic = p[P_OMEGAC] * t + p[P_CAGE_PHASE]
    wt = p[P_OMEGA] * t + p[P_UNB_PHASE]
    rhs_prepared(math.cos(psic), math.sin(psic), math.cos(wt), math.sin(wt), q, v, s, acc, ds, p, work, diag)


@njit(cache=True, error_model="numpy", fastmath=_FASTMATH)
def prepare_balls(ball_d, psi0):
    """Per-ball constants of :func:`rhs_prepared`, one (4, Z) array: rows cos ψ0_j, sin ψ0_j,
    D_j/2 (m), and a scratch row for the largest contact force of each ball (N)."""
    Z = ball_d.shape[0]
    work = np.empty((4, Z))
    for j in range(Z):
        work[0, j] = math.cos(psi0[j])
        work[1, j] = math.sin(psi0[j])
        work[2, j] = 0.5 * ball_d[j]
        work[3, j] = 0.0
    return work


@njit(cache=True, error_model="numpy", fastmath=_FASTMATH, inline="always")
def rhs_prepared(cos_cage, sin_cage, cos_unb, sin_unb, q, v, stretch, acc, dstretch, p, work, diag):
    """Accelerations of all DOF (m/s²) with the per-ball constants of :func:`prepare_balls`
    (``work``); mirrors :func:`highfi.model.twin.accelerations`. Time enters through the cosine
    and sine of the cage angle ψc = ωc·t + P_CAGE_PHASE and of the unbalance angle
    ω·t + P_UNB_PHASE, which the integrator advances by rotation (no trig per stage).

    Ball–race contacts, eqs. (1)–(3), through :func:`race_contact` for both races; the
    groove-centre velocity includes the orbit term ωc·(z·cos ψ − y·sin ψ). Pedestal,
    eqs. (4)–(7): Q_p = k_p·(e − δ/2) + c_p·ramp(e − δ/2)·ė; eq. (7)'s friction is the
    sticking spring of the module docs, F = clip(k_t·s + c_t·ramp·v_t, ±f·Q_p), and the
    shoulder face holds the ring the same way, |F_s| ≤ μ_s·N_s (``stretch`` the stretches,
    ``dstretch`` their rates). Rings, eqs. (8)–(10). Balls feel the centrifugal force m_b·r·ωc² and the radial part of
    their weight; the tangential part (with the Coriolis force) is taken by the kinematic
    cage and not passed on (half the balls' weight, 0.2 % of the static radial load).

    Speed (benchmarks/highfi_speed.py): the ball azimuths ψ_j = ψc + ψ0_j come from one
    cos/sin pair per call by the angle-sum formulas (was 2Z trig calls), and the ball loop
    is branch-free with no reduction LLVM cannot vectorise (the largest ball force goes
    through the scratch row, reduced after the loop); ``error_model="numpy"`` removes the
    division-by-zero branch that made the loop an early-exit loop. Inlined into the
    integrator (numba IR), which saves the call with its ~40 exploded array arguments four
    times a step (−7 % run time).
    """
    Z = work.shape[1]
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
    aic = p[P_AIC]
    ric = p[P_RIC]
    aoc = p[P_AOC]
    roc = p[P_ROC]
    gri = p[P_RI]
    gro = p[P_RO]
    ki = p[P_KI]
    ko = p[P_KO]
    ci = 2.0 * zeta * math.sqrt(1.5 * ki * mb)      # c(δ) = ci·δ^0.25, eq. (3) damping
    co = 2.0 * zeta * math.sqrt(1.5 * ko * mb)
    wc2 = wc * wc
    inv_mb = 1.0 / mb
    fxi = 0.0
    fyi = 0.0
    fzi = 0.0
    fxo = 0.0
    fyo = 0.0
    fzo = 0.0
    c0 = cos_cage
    s0 = sin_cage
    for j in range(Z):
        c = c0 * work[0, j] - s0 * work[1, j]              # cos(ψc + ψ0_j)
        s = s0 * work[0, j] + c0 * work[1, j]              # sin(ψc + ψ0_j)
        half_d = work[2, j]
        a = q[Q_BALLS + j]
        r = q[Q_BALLS + Z + j]
        va = v[Q_BALLS + j]
        vr = v[Q_BALLS + Z + j]
        # inner race: groove centre moves with the inner ring (incl. the orbit term)
        Qi, uai, uri = race_contact(aic + xi - a, ric + yi * c + zi * s - r,
                                    vxi - va, vyi * c + vzi * s + wc * (zi * c - yi * s) - vr,
                                    gri, half_d, ki, ci)
        # outer race: groove centre moves with the outer ring
        Qo, uao, uro = race_contact(aoc + xo - a, roc + yo * c + zo * s - r,
                                    vxo - va, vyo * c + vzo * s + wc * (zo * c - yo * s) - vr,
                                    gro, half_d, ko, co)
        work[3, j] = Qi if Qi > Qo else Qo
        fxi -= Qi * uai
        fyi -= Qi * uri * c
        fzi -= Qi * uri * s
        fxo -= Qo * uao
        fyo -= Qo * uro * c
        fzo -= Qo * uro * s
        acc[Q_BALLS + j] = (Qi * uai + Qo * uao) * inv_mb
        acc[Q_BALLS + Z + j] = (Qi * uri + Qo * uro) * inv_mb + r * wc2 - g * s
    qmax = 0.0
    for j in range(Z):
        if work[3, j] > qmax:
            qmax = work[3, j]
    # pedestal contact, eqs. (4)-(7)
    qp = 0.0
    fp = 0.0
    py = 0.0
    pz = 0.0
    contact = 0.0
    edot = 0.0
    stick = 1.0
    dstretch[S_BORE] = 0.0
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
            ramp = damping_ramp(pen, p[P_DPEN])
            qp = p[P_KP] * pen + p[P_CP] * ramp * edot         # eq. (5)
            if qp < 0.0:
                qp = 0.0
            vt = vyo * sphi - vzo * cphi                       # eq. (7): slip velocity
            # eq. (7) with sign() set-valued: the sticking spring, capped at f·Q_p
            cap = p[P_F] * qp
            fp = p[P_KT] * stretch[S_BORE] + p[P_CT] * ramp * vt
            if fp > cap:
                fp = cap
                stick = 0.0
            elif fp < -cap:
                fp = -cap
                stick = 0.0
            kt = p[P_KT]
            elastic = p[P_F] * p[P_KP] / kt if kt > 0.0 else 0.0   # stretch per m of penetration at the cap
            dstretch[S_BORE] = stick_rate_1d(stretch[S_BORE], vt, elastic * pen, elastic * edot)
            py = -qp * cphi - fp * sphi
            pz = -qp * sphi + fp * cphi
            contact = 1.0
    # the shoulder face(s): normal force from the shoulder spring's axial force, friction
    # a sticking spring in y, z capped at μ_s·N_s (the ring held radially by its seat)
    sy = 0.0
    sz = 0.0
    dstretch[S_SHY] = 0.0
    dstretch[S_SHZ] = 0.0
    kts = p[P_KTS]
    held = 0.0
    if kts > 0.0:
        fax = p[P_KAX] * xo + p[P_CAX] * vxo
        cap = p[P_MUS] * shoulder_normal_N(fax, p[P_NCLAMP], p[P_SEAT])
        sy = kts * stretch[S_SHY] + p[P_CTS] * vyo
        sz = kts * stretch[S_SHZ] + p[P_CTS] * vzo
        mag = math.sqrt(sy * sy + sz * sz)
        if mag > cap:
            f = cap / mag
            sy *= f
            sz *= f
            stick = 0.0
        elif cap > 0.0:
            held = 1.0
        # elastic cap and its rate, from the spring part of the axial force
        fel = p[P_KAX] * xo
        ecap = p[P_MUS] * shoulder_normal_N(fel, p[P_NCLAMP], p[P_SEAT]) / kts
        ecap_rate = p[P_MUS] * shoulder_normal_slope(fel, p[P_NCLAMP], p[P_SEAT]) * p[P_KAX] * vxo / kts
        norm = math.sqrt(stretch[S_SHY] * stretch[S_SHY] + stretch[S_SHZ] * stretch[S_SHZ])
        if norm < ecap:
            dstretch[S_SHY] = vyo
            dstretch[S_SHZ] = vzo
        elif norm > 0.0:
            uy = stretch[S_SHY] / norm
            uz = stretch[S_SHZ] / norm
            vn = vyo * uy + vzo * uz
            excess = vn - ecap_rate
            excess = excess if excess > 0.0 else 0.0
            dstretch[S_SHY] = vyo - uy * excess
            dstretch[S_SHZ] = vzo - uz * excess
    unb = p[P_U] * w * w
    # the bearing's own damping (lubricant films, cage) on the rotor-to-ring velocity
    fby = p[P_CB] * (vyi - vyo)
    fbz = p[P_CB] * (vzi - vzo)
    acc[Q_XI] = (p[P_FA] + fxi - p[P_CXI] * vxi) / mi
    acc[Q_YI] = (fyi + p[P_FSY] - p[P_KSY] * (yi - p[P_YREF]) - p[P_CS] * vyi + unb * cos_unb - fby) / mi
    acc[Q_ZI] = (fzi + p[P_FSZ] - p[P_KSZ] * (zi - p[P_ZREF]) - p[P_CS] * vzi + unb * sin_unb
                 - p[P_FR] - fbz) / mi - g
    acc[Q_XO] = (fxo - p[P_KAX] * xo - p[P_CAX] * vxo) / mo            # eq. (8)
    acc[Q_YO] = (fyo + py + fby - sy) / mo                              # eq. (9) + shoulder
    acc[Q_ZO] = (fzo + pz + fbz - sz) / mo - g                          # eq. (10) + shoulder
    diag[D_QP] = qp
    diag[D_FP] = fp
    diag[D_QBALL] = qmax
    diag[D_CONTACT] = contact
    diag[D_EDOT] = edot
    diag[D_FSH] = math.sqrt(sy * sy + sz * sz)
    diag[D_STICK] = stick
    diag[D_HELD] = held


@njit(cache=True, error_model="numpy", fastmath=_FASTMATH)
def integrate_rk4(q, v, s, p, ball_d, psi0, t0, dt, n_steps, n_skip, rec_every, rec, accum):
    """Classical fixed-step RK4 from (q, v, s) at t0 for ``n_steps`` steps of ``dt`` (s),
    the seat's stretches ``s`` returned to their caps after each step (:func:`return_map`).

    Mirrors :func:`highfi.model.twin.integrate_reference` (which uses solve_ivp). ``q``,
    ``v`` and ``s`` are updated in place. From step ``n_skip`` on, every ``rec_every``-th state is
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
    ns = s.shape[0]
    k1s = np.empty(ns)
    k2s = np.empty(ns)
    k3s = np.empty(ns)
    k4s = np.empty(ns)
    st = np.empty(ns)
    diag = np.empty(N_DIAG)
    dummy = np.empty(N_DIAG)
    work = prepare_balls(ball_d, psi0)
    prev_contact = -1.0
    prev_held = 0.0
    irec = 0
    h2 = 0.5 * dt
    # rotations by half a step of the cage and the unbalance angles (angle-sum formulas)
    wc = p[P_OMEGAC]
    w = p[P_OMEGA]
    cch = math.cos(wc * h2)
    sch = math.sin(wc * h2)
    cuh = math.cos(w * h2)
    suh = math.sin(w * h2)
    for step in range(n_steps):
        t = t0 + step * dt
        # cage and unbalance angles at t (exact), t + dt/2 and t + dt (rotated)
        psic = wc * t + p[P_CAGE_PHASE]
        wt = w * t + p[P_UNB_PHASE]
        cc0 = math.cos(psic)
        sc0 = math.sin(psic)
        cu0 = math.cos(wt)
        su0 = math.sin(wt)
        cc1 = cc0 * cch - sc0 * sch
        sc1 = sc0 * cch + cc0 * sch
        cu1 = cu0 * cuh - su0 * suh
        su1 = su0 * cuh + cu0 * suh
        cc2 = cc1 * cch - sc1 * sch
        sc2 = sc1 * cch + cc1 * sch
        cu2 = cu1 * cuh - su1 * suh
        su2 = su1 * cuh + cu1 * suh
        rhs_prepared(cc0, sc0, cu0, su0, q, v, s, k1a, k1s, p, work, diag)
        # diagnostics of the state at t (stage 1 is evaluated there anyway)
        if step >= n_skip:
            if diag[D_CONTACT] > 0.5:
                accum[A_CONTACT_STEPS] += 1.0
                accum[A_STICK_STEPS] += diag[D_STICK]
                if prev_contact == 0.0 and p[P_BONDED] < 0.5 and prev_held < 0.5:
                    accum[A_IMPACTS] += 1.0
                    if diag[D_EDOT] > accum[A_MAX_IMPACT_SPEED]:
                        accum[A_MAX_IMPACT_SPEED] = diag[D_EDOT]
            if diag[D_QP] > accum[A_MAX_QP]:
                accum[A_MAX_QP] = diag[D_QP]
            if diag[D_QBALL] > accum[A_MAX_QBALL]:
                accum[A_MAX_QBALL] = diag[D_QBALL]
            accum[A_STEPS] += 1.0
            prev_contact = diag[D_CONTACT]
            prev_held = diag[D_HELD]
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
        for i in range(ns):
            st[i] = s[i] + h2 * k1s[i]
        rhs_prepared(cc1, sc1, cu1, su1, qt, vt, st, k2a, k2s, p, work, dummy)
        for i in range(n):
            k2v[i] = vt[i]
            qt[i] = q[i] + h2 * k2v[i]
            vt[i] = v[i] + h2 * k2a[i]
        for i in range(ns):
            st[i] = s[i] + h2 * k2s[i]
        rhs_prepared(cc1, sc1, cu1, su1, qt, vt, st, k3a, k3s, p, work, dummy)
        for i in range(n):
            k3v[i] = vt[i]
            qt[i] = q[i] + dt * k3v[i]
            vt[i] = v[i] + dt * k3a[i]
        for i in range(ns):
            st[i] = s[i] + dt * k3s[i]
        rhs_prepared(cc2, sc2, cu2, su2, qt, vt, st, k4a, k4s, p, work, dummy)
        for i in range(n):
            k4v[i] = vt[i]
            q[i] += dt / 6.0 * (k1v[i] + 2.0 * k2v[i] + 2.0 * k3v[i] + k4v[i])
            v[i] += dt / 6.0 * (k1a[i] + 2.0 * k2a[i] + 2.0 * k3a[i] + k4a[i])
        for i in range(ns):
            s[i] += dt / 6.0 * (k1s[i] + 2.0 * k2s[i] + 2.0 * k3s[i] + k4s[i])
        return_map(q, s, p)
        if not (abs(v[Q_YO]) < EXPLODE_SPEED_M_S and abs(v[Q_ZO]) < EXPLODE_SPEED_M_S
                and abs(v[Q_YI]) < EXPLODE_SPEED_M_S and abs(v[Q_ZI]) < EXPLODE_SPEED_M_S):
            return STATUS_NONFINITE, step + 1
        if step % 256 == 0:
            for i in range(n):
                if not math.isfinite(q[i] + v[i]):
                    return STATUS_NONFINITE, step + 1
    return STATUS_OK, n_steps
