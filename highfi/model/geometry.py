"""Bearing internal geometry (Jones groove-curvature centres) and Hertz point contacts
(Hamrock–Brewe approximations), MODEL.md §2, article equations (1)–(3).

Coordinates in the plane through the bearing axis and a ball: axial ``a`` and radial
``r`` (m). n = (sin α0, cos α0) points from the ball centre to its outer-race contact.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .params import BearingGeometry, Material, ParameterError


def effective_modulus_Pa(m1: Material, m2: Material) -> float:
    """Hertz effective modulus E' = 2 / ((1−ν1²)/E1 + (1−ν2²)/E2) (Pa), Hamrock & Brewe."""
    return 2.0 / ((1 - m1.poisson_ratio ** 2) / m1.youngs_modulus_Pa
                  + (1 - m2.poisson_ratio ** 2) / m2.youngs_modulus_Pa)


def curvature_sum_1_m(bearing: BearingGeometry, race: str, contact_angle_rad: float | None = None):
    """Curvatures (1/Rx, 1/Ry) and curvature sum Σρ of the ball–race contact (1/m).

    γ = D·cos α / dm. Inner: Σρ = (4 − 1/fi + 2γ/(1−γ))/D; outer: Σρ = (4 − 1/fo − 2γ/(1+γ))/D
    (Harris & Kotzalas). x is the rolling direction, y the transverse (groove) direction.
    """
    D = bearing.ball_diameter_m
    alpha = bearing.contact_angle_rad if contact_angle_rad is None else contact_angle_rad
    g = D * math.cos(alpha) / bearing.pitch_diameter_m
    if race == "inner":
        inv_rx = 2.0 / D + 2.0 / D * g / (1.0 - g)
        inv_ry = 2.0 / D - 1.0 / (bearing.inner_groove_curvature * D)
    elif race == "outer":
        inv_rx = 2.0 / D - 2.0 / D * g / (1.0 + g)
        inv_ry = 2.0 / D - 1.0 / (bearing.outer_groove_curvature * D)
    else:
        raise ValueError(f"race must be 'inner' or 'outer', got {race!r}")
    return inv_rx, inv_ry, inv_rx + inv_ry


def hertz_constant(bearing: BearingGeometry, race: str, ball: Material, ring: Material,
                   contact_angle_rad: float | None = None) -> float:
    """Hertz load–deflection constant K in Q = K·δ^1.5 (N/m^1.5) of one ball–race contact.

    Hamrock–Brewe approximations: α_r = Ry/Rx, k = α_r^(2/π), ℰ = 1 + (π/2 − 1)/α_r,
    ℱ = π/2 + (π/2 − 1)·ln α_r, δ = ℱ·[9/(2ℰR)·(Q/(π k E'))²]^(1/3) with 1/R = Σρ, hence
    K = π·k·E'·sqrt(2ℰR / (9ℱ³)).
    """
    inv_rx, inv_ry, sigma = curvature_sum_1_m(bearing, race, contact_angle_rad)
    alpha_r = inv_rx / inv_ry  # Ry / Rx
    k = alpha_r ** (2.0 / math.pi)
    ell_e = 1.0 + (math.pi / 2 - 1.0) / alpha_r
    ell_f = math.pi / 2 + (math.pi / 2 - 1.0) * math.log(alpha_r)
    R = 1.0 / sigma
    E_eff = effective_modulus_Pa(ball, ring)
    return math.pi * k * E_eff * math.sqrt(2.0 * ell_e * R / (9.0 * ell_f ** 3))


def ball_diameters_m(bearing: BearingGeometry, seed: int | None = 0, given_m=None) -> np.ndarray:
    """Diameters of the Z balls (m): ``given_m`` if supplied, else D + ΔD with ΔD drawn
    from N(0, ball_diameter_scatter_m) by ``numpy.random.default_rng(seed)``."""
    Z = bearing.ball_count
    if given_m is not None:
        d = np.asarray(given_m, dtype=float)
        if d.shape != (Z,) or not np.all(np.isfinite(d)) or np.any(d <= 0):
            raise ParameterError(f"ball diameters must be {Z} positive finite values in m")
        if np.any(np.abs(d - bearing.ball_diameter_m) > 0.01 * bearing.ball_diameter_m):
            raise ParameterError("ball diameters must lie within 1 % of BearingGeometry.ball_diameter_m")
        return d
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0):
        raise ParameterError(f"seed = {seed!r}: must be a non-negative integer (or None)")
    rng = np.random.default_rng(seed)
    return bearing.ball_diameter_m + bearing.ball_diameter_scatter_m * rng.standard_normal(Z)


@dataclass(frozen=True)
class GrooveGeometry:
    """Unloaded positions of the groove-curvature centres in a ball's azimuth plane (m)."""

    inner_centre_axial_m: float
    inner_centre_radial_m: float
    outer_centre_axial_m: float
    outer_centre_radial_m: float
    inner_groove_radius_m: float
    outer_groove_radius_m: float

    @property
    def centre_distance_m(self) -> float:
        """A = (fi + fo − 1)·D, the distance between the two groove centres."""
        return math.hypot(self.inner_centre_axial_m - self.outer_centre_axial_m,
                          self.inner_centre_radial_m - self.outer_centre_radial_m)


def groove_geometry(bearing: BearingGeometry, outer_race_shrink_m: float = 0.0) -> GrooveGeometry:
    """Groove-curvature centres (Jones): with the ball centre B0 = (0, dm/2),
    Ic = B0 + (ri − D/2)·n and Oc = B0 − (ro − D/2)·n, n = (sin α0, cos α0).

    ``outer_race_shrink_m`` moves the outer groove centre radially inwards (the raceway
    contraction of an interference fit, :func:`highfi.model.thermal.lame_fit`, radial).
    """
    D = bearing.ball_diameter_m
    ri = bearing.inner_groove_curvature * D
    ro = bearing.outer_groove_curvature * D
    s, c = math.sin(bearing.contact_angle_rad), math.cos(bearing.contact_angle_rad)
    r0 = 0.5 * bearing.pitch_diameter_m
    return GrooveGeometry(
        inner_centre_axial_m=(ri - D / 2) * s,
        inner_centre_radial_m=r0 + (ri - D / 2) * c,
        outer_centre_axial_m=-(ro - D / 2) * s,
        outer_centre_radial_m=r0 - (ro - D / 2) * c - outer_race_shrink_m,
        inner_groove_radius_m=ri,
        outer_groove_radius_m=ro,
    )


@dataclass(frozen=True)
class BearingFrequencies:
    """Kinematic bearing frequencies (Hz) at shaft frequency f_r with the outer ring still:
    cage FTF, ball-pass outer BPFO, ball-pass inner BPFI and ball spin BSF."""

    shaft_Hz: float
    ftf_Hz: float
    bpfo_Hz: float
    bpfi_Hz: float
    bsf_Hz: float
    contact_angle_deg: float

    def to_dict(self) -> dict:
        """JSON-ready fields (Hz)."""
        return {k: float(v) for k, v in self.__dict__.items()}


def bearing_frequencies(bearing: BearingGeometry, speed_rpm: float,
                        contact_angle_rad: float | None = None) -> BearingFrequencies:
    """FTF = f_r/2·(1 − γ), BPFO = Z·FTF, BPFI = Z·f_r/2·(1 + γ), BSF = dm/(2D)·f_r·(1 − γ²),
    γ = D·cos α/dm, at the operating contact angle ``contact_angle_rad`` (default α0).

    References
    ----------
    .. [1] T. A. Harris, M. N. Kotzalas, *Rolling Bearing Analysis*, 5th ed., 2007, ch. 8
       (kinematic speeds); ISO 15243 / SKF defect-frequency formulas.
    """
    fr = float(speed_rpm) / 60.0
    alpha = bearing.contact_angle_rad if contact_angle_rad is None else float(contact_angle_rad)
    D, dm, Z = bearing.ball_diameter_m, bearing.pitch_diameter_m, bearing.ball_count
    g = D * math.cos(alpha) / dm
    ftf = 0.5 * fr * (1 - g)
    return BearingFrequencies(fr, ftf, Z * ftf, 0.5 * Z * fr * (1 + g), dm / (2 * D) * fr * (1 - g * g),
                              math.degrees(alpha))


def mindlin_tangential_ratio(a: Material, b: Material) -> float:
    """κ_M = k_t/k_n of an elastic contact between materials ``a`` and ``b`` that sticks:
    Mindlin's initial tangential stiffness k_t = 8a / ((2−ν1)/G1 + (2−ν2)/G2) over the Hertz
    normal stiffness k_n = 2a·E*, 1/E* = (1−ν1²)/E1 + (1−ν2²)/E2; the contact radius a
    cancels, so the ratio holds whatever the normal contact law. Si3N4 on steel: 0.83.

    References
    ----------
    .. [1] R. D. Mindlin, "Compliance of elastic bodies in contact", J. Appl. Mech. 16
       (1949) 259–268.
    .. [2] K. L. Johnson, *Contact Mechanics*, Cambridge University Press, 1985, §7.2,
       eqs. (7.39)–(7.42) (tangential compliance of a circular contact at Q = 0), §3.8
       (normal stiffness).
    """
    def shear(m):
        return m.youngs_modulus_Pa / (2.0 * (1.0 + m.poisson_ratio))

    e_star = 1.0 / ((1 - a.poisson_ratio ** 2) / a.youngs_modulus_Pa + (1 - b.poisson_ratio ** 2) / b.youngs_modulus_Pa)
    tangential = (2 - a.poisson_ratio) / shear(a) + (2 - b.poisson_ratio) / shear(b)
    return 4.0 / (e_star * tangential)
