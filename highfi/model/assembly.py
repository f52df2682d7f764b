"""Assemble the dynamic model from the parameter objects: the flat parameter vector for
the kernels, the ball set, and the static equilibrium the runs start from."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import root

from . import _kernels as kern
from .geometry import ball_diameters_m, groove_geometry, hertz_constant, mindlin_tangential_ratio
from .domain import MODEL_LIMITS
from .params import RING_SEATS, ModelParams, ParameterError
from .twin import ball_forces
from .thermal import fit_clearance_m, lame_fit, validate_temperature_K


@dataclass(frozen=True)
class OperatingPoint:
    """One operating point in SI, validated (the API speaks K, rpm, mm at its edges)."""

    temperature_K: float
    speed_rad_s: float
    clearance_m: float          # diametral δ(T), eq. (20)
    initial_clearance_m: float  # δ0 at T0
    friction: float
    ring_temperature_K: float

    @property
    def speed_rpm(self) -> float:
        """Shaft speed (rpm)."""
        return self.speed_rad_s * 60.0 / (2.0 * math.pi)

    @property
    def rotation_frequency_Hz(self) -> float:
        """Shaft rotation frequency f_r (Hz)."""
        return self.speed_rad_s / (2.0 * math.pi)


def operating_point(params: ModelParams, temperature_K: float, speed_rpm: float,
                    initial_clearance_mm: float | None = None, friction: float | None = None,
                    ring_temperature_K: float | None = None) -> OperatingPoint:
    """Validate the user's operating point and compute δ(T) (eq. (20))."""
    T = float(validate_temperature_K(temperature_K))
    Tr = T if ring_temperature_K is None else float(validate_temperature_K(ring_temperature_K, "ring_temperature_K"))
    n = MODEL_LIMITS["speed_rpm"].check(speed_rpm)
    d0 = (params.thermal.initial_clearance_m if initial_clearance_mm is None
          else MODEL_LIMITS["initial_clearance_mm"].check(initial_clearance_mm) * 1e-3)
    f = params.loads.friction if friction is None else MODEL_LIMITS["friction"].check(friction)
    delta = float(fit_clearance_m(T, params, d0, Tr))
    return OperatingPoint(T, n * 2.0 * math.pi / 60.0, delta, d0, f, Tr)


def pack(params: ModelParams, op: OperatingPoint, ball_d: np.ndarray) -> np.ndarray:
    """Flat parameter vector ``p`` for :mod:`highfi.model._kernels` (indices ``P_*``).

    The static-equilibrium fields (support bias and neutral position) are filled by
    :func:`static_equilibrium`. An interference (δ ≤ 0) bonds the ring to the bore and
    shrinks the outer raceway by the Lamé contraction.
    """
    b, dyn, loads = params.bearing, params.dynamics, params.loads
    shrink = 0.0
    if op.clearance_m < 0:
        shrink = 0.5 * float(lame_fit(-op.clearance_m, params, op.temperature_K).internal_clearance_loss_m)
    geo = groove_geometry(b, outer_race_shrink_m=shrink)
    p = np.zeros(kern.N_PARAMS)
    p[kern.P_MI] = dyn.rotor_mass_kg
    p[kern.P_MO] = b.outer_ring_mass_kg(params.ring_material)
    p[kern.P_MB] = b.ball_mass_kg(params.ball_material)
    p[kern.P_KI] = hertz_constant(b, "inner", params.ball_material, params.ring_material)
    p[kern.P_KO] = hertz_constant(b, "outer", params.ball_material, params.ring_material)
    p[kern.P_ZETA] = dyn.contact_damping_ratio
    p[kern.P_AIC] = geo.inner_centre_axial_m
    p[kern.P_RIC] = geo.inner_centre_radial_m
    p[kern.P_AOC] = geo.outer_centre_axial_m
    p[kern.P_ROC] = geo.outer_centre_radial_m
    p[kern.P_RI] = geo.inner_groove_radius_m
    p[kern.P_RO] = geo.outer_groove_radius_m
    p[kern.P_KSY] = dyn.support_stiffness_y_N_m
    p[kern.P_KSZ] = dyn.support_stiffness_z_N_m
    p[kern.P_CS] = dyn.support_damping_N_s_m
    p[kern.P_CB] = dyn.bearing_damping_N_s_m
    p[kern.P_FSZ] = dyn.static_load_share * (loads.radial_load_N + dyn.rotor_mass_kg * loads.gravity_m_s2)
    p[kern.P_DELTA] = op.clearance_m
    p[kern.P_KP] = dyn.pedestal_stiffness_N_m
    p[kern.P_CP] = dyn.pedestal_damping_N_s_m
    p[kern.P_DPEN] = dyn.pedestal_damping_full_penetration_m
    p[kern.P_CXI] = dyn.rotor_axial_damping_N_s_m
    p[kern.P_F] = op.friction
    # the seat's sticking contacts: Mindlin's k_t = κ_M·k_n, damped in proportion (kernel docs)
    kappa = mindlin_tangential_ratio(params.ring_material, params.pedestal_material)
    p[kern.P_KT] = kappa * dyn.tangential_stiffness_scale * dyn.pedestal_stiffness_N_m
    p[kern.P_CT] = kappa * dyn.pedestal_damping_N_s_m
    seat = RING_SEATS.index(dyn.ring_seat)
    p[kern.P_SEAT] = seat
    if seat != kern.SEAT_FLOATING and dyn.shoulder_friction > 0.0:
        p[kern.P_MUS] = dyn.shoulder_friction
        p[kern.P_KTS] = kappa * dyn.tangential_stiffness_scale * dyn.axial_shoulder_stiffness_N_m
        p[kern.P_CTS] = kappa * dyn.axial_shoulder_damping_N_s_m
    p[kern.P_NCLAMP] = dyn.cover_clamp_force_N if seat == kern.SEAT_CLAMPED else 0.0
    p[kern.P_BONDED] = 1.0 if op.clearance_m <= 0.0 else 0.0
    p[kern.P_KAX] = dyn.axial_shoulder_stiffness_N_m
    p[kern.P_CAX] = dyn.axial_shoulder_damping_N_s_m
    p[kern.P_FA] = loads.axial_load_N
    p[kern.P_FR] = loads.radial_load_N
    p[kern.P_G] = loads.gravity_m_s2
    p[kern.P_U] = dyn.unbalance_kg_m
    p[kern.P_OMEGA] = op.speed_rad_s
    p[kern.P_OMEGAC] = cage_speed_rad_s(params, op.speed_rad_s)
    return p


def dof_masses_kg(p: np.ndarray, Z: int) -> np.ndarray:
    """Mass of each degree of freedom in the kernel layout (kg): rotor + inner ring (x, y,
    z), outer ring (x, y, z), then the ``Z`` balls' axial and radial coordinates."""
    return np.concatenate([[p[kern.P_MI]] * 3, [p[kern.P_MO]] * 3, [p[kern.P_MB]] * (2 * Z)])


def cage_speed_rad_s(params: ModelParams, speed_rad_s: float) -> float:
    """Kinematic cage speed ωc = ω/2·(1 − D·cos α0/dm) (rad/s), outer ring still."""
    b = params.bearing
    return 0.5 * speed_rad_s * (1.0 - b.ball_diameter_m * math.cos(b.contact_angle_rad) / b.pitch_diameter_m)


def ball_azimuths_rad(Z: int) -> np.ndarray:
    """Initial orbit angles ψj = 2π(j−1)/Z (rad)."""
    return 2.0 * math.pi * np.arange(Z) / Z


@dataclass(frozen=True)
class Equilibrium:
    """The static equilibrium a run starts from: positions in the kernel layout (m), each
    ball's inner and outer contact force (N) and contact angle (rad)."""

    q: np.ndarray                 # positions (m), kernel layout
    inner_ball_force_N: np.ndarray
    outer_ball_force_N: np.ndarray
    inner_contact_angle_rad: np.ndarray
    outer_contact_angle_rad: np.ndarray


def static_equilibrium(p: np.ndarray, ball_d: np.ndarray, psi0: np.ndarray,
                       neutral_offset_m: tuple[float, float] = (0.0, 0.0)) -> Equilibrium:
    """Static equilibrium of all DOF at t = 0 with the cage's centrifugal forces and no
    unbalance (scipy ``root``), with the rotor support carrying only its static share
    (``P_FSZ``); the support spring's neutral position is then set to this equilibrium, so
    the dynamic run starts at rest in it, shifted by ``neutral_offset_m`` (y, z; the
    parameters ``Dynamics.support_neutral_offset_*_m``). ``p`` is updated in place
    (``P_YREF``, ``P_ZREF``).

    The residual is the compiled kernel's (:func:`highfi.model._kernels.rhs`); the
    numpy twin agrees with it to rounding (tests/highfi/test_highfi_dynamics.py).
    """
    Z = ball_d.shape[0]
    n = 6 + 2 * Z
    work = p.copy()
    work[kern.P_U] = 0.0
    work[kern.P_KSY] = 0.0
    work[kern.P_KSZ] = 0.0
    scale = 1e-6  # solve in micrometres
    zero_v = np.zeros(n)
    masses = dof_masses_kg(work, Z)

    acc = np.empty(n)
    diag = np.empty(kern.N_DIAG)

    def residual(x):
        # the compiled right-hand side (the one integrated), at t = 0 and at rest: the run
        # starts exactly at its equilibrium; the twin (highfi.model.twin) is 300x slower here
        kern.rhs(0.0, x * scale, zero_v, acc, work, ball_d, psi0, diag)
        return acc * masses

    # guess: every contact loaded under the axial preload, ring resting on the bore bottom
    Q_guess = work[kern.P_FA] / (Z * math.sin(max(math.atan2(work[kern.P_AIC] - work[kern.P_AOC],
                                                            work[kern.P_RIC] - work[kern.P_ROC]), 0.05)))
    d_i = (Q_guess / work[kern.P_KI]) ** (2 / 3)
    d_o = (Q_guess / work[kern.P_KO]) ** (2 / 3)
    n_a = math.sin(math.atan2(work[kern.P_AIC] - work[kern.P_AOC], work[kern.P_RIC] - work[kern.P_ROC]))
    ball_centre_radial_m = work[kern.P_RIC] - (work[kern.P_RI] - 0.5 * ball_d.mean()) * math.cos(math.asin(n_a))
    x0 = np.zeros(n)
    sag = -(0.5 * max(work[kern.P_DELTA], 0.0) + 1e-8)
    x0[0] = (d_i + d_o) / max(n_a, 0.05) * 1.2
    x0[2] = sag
    x0[5] = sag
    x0[6:6 + Z] = x0[0] * 0.5
    # unloaded ball centre: on the line of the groove centres, at dm/2 (a = 0 before the shift)
    x0[6 + Z:] = ball_centre_radial_m + sag * np.sin(psi0)
    sol = None
    for method in ("hybr", "lm"):
        sol = root(residual, x0 / scale, method=method, options={"xtol": 1e-12} if method == "hybr" else {})
        if sol.success and np.max(np.abs(residual(sol.x))) < 1e-6 * max(work[kern.P_FA], 1.0):
            break
    else:
        raise RuntimeError(f"static equilibrium not found: {sol.message if sol else 'no attempt'}")
    q = sol.x * scale
    p[kern.P_YREF] = q[kern.Q_YI] + neutral_offset_m[0]
    p[kern.P_ZREF] = q[kern.Q_ZI] + neutral_offset_m[1]
    Qi, Qo, ui, uo, _, _ = ball_forces(0.0, q, zero_v, work, ball_d, psi0)
    return Equilibrium(q, Qi, Qo, np.arctan2(ui[0], ui[1]), np.arctan2(-uo[0], -uo[1]))


@dataclass(frozen=True)
class Assembly:
    """One operating point assembled for the kernels: the parameter set, the operating
    point, the flat parameter vector ``p``, the ball diameters (m), their initial azimuths
    (rad) and the static equilibrium."""

    params: ModelParams
    op: OperatingPoint
    p: np.ndarray
    ball_d: np.ndarray
    psi0: np.ndarray
    equilibrium: Equilibrium


def assemble(params: ModelParams, op: OperatingPoint, seed: int | None = 0, given_ball_diameters_m=None) -> Assembly:
    """Parameter vector, ball set and static equilibrium for one operating point."""
    if not isinstance(params, ModelParams):
        raise ParameterError(f"params must be a highfi.ModelParams, got {type(params).__name__}")
    ball_d = ball_diameters_m(params.bearing, seed, given_ball_diameters_m)
    psi0 = ball_azimuths_rad(params.bearing.ball_count)
    p = pack(params, op, ball_d)
    dyn = params.dynamics
    eq = static_equilibrium(p, ball_d, psi0, (dyn.support_neutral_offset_y_m, dyn.support_neutral_offset_z_m))
    return Assembly(params, op, p, ball_d, psi0, eq)
