"""Parameter model: frozen dataclasses for the bearing, materials, pedestal, loads and the
assumed dynamic parameters.

Everything is SI inside (m, kg, s, N, Pa, K). Defaults are the article's values (7009C
bearing, Table 1; pedestal D0/d0/L0; steel and Si3N4 properties, MODEL.md §1–§2); values
the article does not give are marked *assumed* in the field's comment, with their source
or calibration (docs/calibration.md).

A parameter set can be written to and read from TOML or JSON with unit-free SI keys that
match the field names (`ModelParams.to_dict` / `from_dict`, `load_params`, `save_params`).
Unknown keys and impossible values raise :class:`ParameterError` naming the field and
the allowed range.
"""
from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, Mapping

try:  # Python 3.11+
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as tomllib

from highfi.validation import ParameterError, _short, check_range  # noqa: F401 (re-exported)

from .domain import MODEL_LIMITS

GRAVITY_M_S2 = 9.80665
#: The temperature range over which the thermal model is trusted (K), from
#: :data:`highfi.model.domain.MODEL_LIMITS`.
TEMPERATURE_RANGE_K = MODEL_LIMITS["temperature_K"].bounds


#: Upper bound of any positive parameter (SI): far above every physical value (the largest,
#: a contact stiffness, is ~1e10 N/m), low enough that 1e300 is refused with a clear line.
MAX_PARAMETER_SI = 1e15


def _positive(obj: Any, *names: str) -> None:
    for n in names:
        check_range(f"{type(obj).__name__}.{n}", getattr(obj, n), 0.0, MAX_PARAMETER_SI, low_inclusive=False)


def _non_negative(obj: Any, *names: str) -> None:
    for n in names:
        check_range(f"{type(obj).__name__}.{n}", getattr(obj, n), 0.0, MAX_PARAMETER_SI)


@dataclass(frozen=True)
class Material:
    """Isotropic elastic material with linear thermal expansion."""

    name: str
    youngs_modulus_Pa: float
    poisson_ratio: float
    density_kg_m3: float
    thermal_expansion_1_K: float
    #: dE/dT / E0 (1/K), article eq. (12); only used for the pedestal.
    modulus_temperature_coefficient_1_K: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.name, str):
            raise ParameterError(f"Material.name must be a string, got {_short(self.name)}")
        _positive(self, "youngs_modulus_Pa", "density_kg_m3")
        check_range(f"{self.name}.poisson_ratio", self.poisson_ratio, 0.0, 0.5, high_inclusive=False)
        check_range(f"{self.name}.thermal_expansion_1_K", self.thermal_expansion_1_K, 0.0, 1e-4)
        check_range(f"{self.name}.modulus_temperature_coefficient_1_K",
                    self.modulus_temperature_coefficient_1_K, -1e-2, 1e-2)


def silicon_nitride() -> Material:
    """Si3N4 of the rings and balls: E = 310 GPa, ν = 0.27, ρ = 3200 kg/m³ (MODEL.md §2,
    vendor tables), α = 2.8e-6 /K (article)."""
    return Material("Si3N4", 310e9, 0.27, 3200.0, 2.8e-6)


def pedestal_steel() -> Material:
    """Steel of the pedestal: E0 = 216 GPa, αE = −2e-4 /K, ρ = 7850 kg/m³, α = 1.25e-5 /K
    (article); ν = 0.3 *assumed* (typical steel, only used in the Lamé fit equations)."""
    return Material("steel", 2.16e11, 0.30, 7850.0, 1.25e-5, -2e-4)


@dataclass(frozen=True)
class BearingGeometry:
    """Angular-contact ball bearing geometry (SI). Default: 7009C, article Table 1."""

    outer_diameter_m: float = 0.075
    bore_m: float = 0.045
    width_m: float = 0.016
    ball_count: int = 17
    ball_diameter_m: float = 0.0095
    contact_angle_deg: float = 15.0
    pitch_diameter_m: float = 0.060
    inner_ring_outer_diameter_m: float = 0.0542
    outer_ring_max_thickness_m: float = 0.00455
    #: ri / D, *assumed* 0.52 (typical for angular-contact bearings, MODEL.md §2).
    inner_groove_curvature: float = 0.52
    #: ro / D, *assumed* 0.53.
    outer_groove_curvature: float = 0.53
    #: Standard deviation of the ball diameters about the nominal (m). *Assumed* 0.25 µm,
    #: the lot diameter variation of a grade-G5 ball set (ISO 3290-2); 0 gives equal balls.
    ball_diameter_scatter_m: float = 0.25e-6

    def __post_init__(self) -> None:
        _positive(self, "outer_diameter_m", "bore_m", "width_m", "ball_diameter_m",
                  "pitch_diameter_m", "inner_ring_outer_diameter_m",
                  "outer_ring_max_thickness_m")
        _non_negative(self, "ball_diameter_scatter_m")
        import numbers

        bc = self.ball_count
        if isinstance(bc, bool) or not isinstance(bc, numbers.Real) or not math.isfinite(bc) or int(bc) != bc \
                or not 3 <= bc <= 100:
            raise ParameterError(f"BearingGeometry.ball_count = {_short(bc)} must be an integer in [3, 100]")
        object.__setattr__(self, "ball_count", int(bc))  # 17.0 from a JSON file is 17
        check_range("BearingGeometry.contact_angle_deg", self.contact_angle_deg, 0.0, 60.0)
        check_range("BearingGeometry.inner_groove_curvature", self.inner_groove_curvature, 0.5, 0.6,
                    low_inclusive=False)
        check_range("BearingGeometry.outer_groove_curvature", self.outer_groove_curvature, 0.5, 0.6,
                    low_inclusive=False)
        if self.bore_m >= self.outer_diameter_m:
            raise ParameterError(
                f"BearingGeometry.bore_m = {self.bore_m:g} m must be smaller than outer_diameter_m = {self.outer_diameter_m:g} m")
        if not self.bore_m < self.pitch_diameter_m < self.outer_diameter_m:
            raise ParameterError(
                f"BearingGeometry.pitch_diameter_m = {self.pitch_diameter_m:g} m must lie between bore_m and outer_diameter_m")
        # The ball must fit between the inner-ring land and the outer ring's bore.
        outer_land_d = self.outer_diameter_m - 2 * self.outer_ring_max_thickness_m
        gap = 0.5 * (outer_land_d - self.inner_ring_outer_diameter_m)
        if not self.bore_m < self.inner_ring_outer_diameter_m < outer_land_d:
            raise ParameterError(
                "BearingGeometry: inner_ring_outer_diameter_m must lie between bore_m and the outer-ring land "
                f"diameter outer_diameter_m - 2*outer_ring_max_thickness_m = {outer_land_d:g} m")
        if self.ball_diameter_m <= gap:
            raise ParameterError(
                f"BearingGeometry.ball_diameter_m = {self.ball_diameter_m:g} m must exceed the radial gap between "
                f"the ring lands ({gap:g} m), or the balls fall out")
        groove_bottom_o = 0.5 * (self.pitch_diameter_m + self.ball_diameter_m)
        groove_bottom_i = 0.5 * (self.pitch_diameter_m - self.ball_diameter_m)
        if groove_bottom_o >= 0.5 * self.outer_diameter_m or groove_bottom_i <= 0.5 * self.bore_m:
            raise ParameterError(
                f"BearingGeometry.ball_diameter_m = {self.ball_diameter_m:g} m is too large for the rings: the "
                "raceway grooves would cut through the ring (need bore < dm - D and dm + D < outer diameter)")
        if self.ball_count * self.ball_diameter_m >= math.pi * self.pitch_diameter_m:
            raise ParameterError(
                f"BearingGeometry: {self.ball_count} balls of {self.ball_diameter_m:g} m do not fit on the pitch "
                f"circle (need Z*D < pi*dm = {math.pi * self.pitch_diameter_m:g} m)")

    @property
    def contact_angle_rad(self) -> float:
        """Nominal contact angle α0 (rad)."""
        return math.radians(self.contact_angle_deg)

    @property
    def outer_raceway_diameter_m(self) -> float:
        """Groove-bottom diameter of the outer race, dm + D (m)."""
        return self.pitch_diameter_m + self.ball_diameter_m

    def ball_mass_kg(self, material: Material) -> float:
        """Mass of one ball of the nominal diameter (kg)."""
        return material.density_kg_m3 * math.pi / 6.0 * self.ball_diameter_m ** 3

    def outer_ring_mass_kg(self, material: Material) -> float:
        """Mass of the outer ring (kg): a hollow cylinder from the outside diameter to the
        land diameter, less the groove (a torus sector of the ball's size, approximated as
        half a ball's volume per unit pitch circumference)."""
        d_land = self.outer_diameter_m - 2 * self.outer_ring_max_thickness_m
        v_ring = math.pi / 4 * (self.outer_diameter_m ** 2 - d_land ** 2) * self.width_m
        depth = 0.5 * (self.outer_raceway_diameter_m - d_land)
        r = 0.5 * self.ball_diameter_m * self.outer_groove_curvature * 2
        # circular-segment area of the groove of radius ro and depth `depth`
        h = max(depth, 0.0)
        seg = r * r * math.acos(max(-1.0, min(1.0, (r - h) / r))) - (r - h) * math.sqrt(max(2 * r * h - h * h, 0.0))
        v_groove = seg * math.pi * d_land
        return material.density_kg_m3 * max(v_ring - v_groove, 0.2 * v_ring)


@dataclass(frozen=True)
class Pedestal:
    """Steel pedestal (bearing housing) as a hollow cylinder at the initial temperature T0.
    Article values: D0 = 170 mm, d0 = 75 mm (equal to the ring's outside diameter at T0),
    L0 = 50 mm."""

    outer_diameter_m: float = 0.170
    bore_m: float = 0.075
    length_m: float = 0.050

    def __post_init__(self) -> None:
        _positive(self, "outer_diameter_m", "bore_m", "length_m")
        if self.bore_m >= self.outer_diameter_m:
            raise ParameterError(
                f"Pedestal.bore_m = {self.bore_m:g} m must be smaller than Pedestal.outer_diameter_m = {self.outer_diameter_m:g} m")


@dataclass(frozen=True)
class Thermal:
    """Thermal state of the fit (article §3)."""

    #: Temperature at which the fit is made and δ0 is measured (K); article T0 = 100 K.
    initial_temperature_K: float = 100.0
    #: Initial diametral fit clearance δ0 at T0 (m); article 0.003 mm. Negative = interference.
    initial_clearance_m: float = 0.003e-3

    def __post_init__(self) -> None:
        check_range("Thermal.initial_temperature_K", self.initial_temperature_K, *TEMPERATURE_RANGE_K, unit="K")
        lim = MODEL_LIMITS["initial_clearance_mm"]
        check_range("Thermal.initial_clearance_m", self.initial_clearance_m, lim.low * 1e-3, lim.high * 1e-3, unit="m")


@dataclass(frozen=True)
class Loads:
    """External loads on the inner ring + rotor (article: Fa = 1000 N, Fr = 100 N, f = 0.2)."""

    axial_load_N: float = 1000.0
    #: Radial load on the inner ring, acting downwards (−z, with gravity).
    radial_load_N: float = 100.0
    #: Friction coefficient between outer ring and pedestal bore (article f = 0.2).
    friction: float = 0.2
    gravity_m_s2: float = GRAVITY_M_S2

    def __post_init__(self) -> None:
        check_range("Loads.axial_load_N", self.axial_load_N, 0.0, 1e5, low_inclusive=False, unit="N")
        check_range("Loads.radial_load_N", self.radial_load_N, 0.0, 1e5, unit="N")
        check_range("Loads.friction", self.friction, 0.0, 1.0)
        check_range("Loads.gravity_m_s2", self.gravity_m_s2, 0.0, 100.0)


#: The axial seats of the outer ring (:attr:`Dynamics.ring_seat`), in the kernel's order
#: (``highfi.model._kernels.SEAT_*``).
RING_SEATS = ("floating", "shoulder", "clamped")


@dataclass(frozen=True)
class Dynamics:
    """Assumed dynamic parameters: none of these is given by the article.

    Starting values are the feasibility study's (MODEL.md §3); the calibration that fixed
    them is `benchmarks/../docs/calibration.md` (script `docs/calibration.py`).
    """

    #: Mass of the inner ring + the share of the rotor it carries (kg). *Assumed* 3 kg
    #: (a spindle rotor of ~6 kg on two bearings).
    rotor_mass_kg: float = 3.0
    #: Rotor support to ground (shaft + the other bearing) in y and z (N/m). *Assumed*:
    #: sized so that the free-ring critical speeds fall near 20000 and 30000 rpm (MODEL.md §3).
    #: Zero reproduces the article's equations literally (no critical speeds at high T).
    support_stiffness_y_N_m: float = 1.2e7
    support_stiffness_z_N_m: float = 3.0e7
    #: Viscous damping of the rotor support (N·s/m). *Assumed* 400 (ζ ≈ 3 % on the support modes).
    support_damping_N_s_m: float = 400.0
    #: Damping of the bearing itself between the rotor and the outer ring, y and z (N·s/m):
    #: the lubricant films and the cage, lumped as in rotor-dynamics practice (Krämer,
    #: *Dynamics of Rotors and Foundations*, 1993: c ≈ (0.25…2.5)·10⁻⁵ s × the bearing's
    #: radial stiffness). The Hertz contact damping below gives the bearing only ≈ 170 N·s/m
    #: (rotor mode on the ring held by the bore: 1586 Hz, ζ 0.003 without support damping),
    #: under that range. The bearing's stiffness, from that mode, is ≈ 3.7e8 N/m, so the
    #: range is 920–9200 N·s/m. *Assumed* 1000, the low end of the range: the least damping
    #: it allows. It raises that mode's ζ from 0.010 to 0.019: at 100 K and 18000 rpm this
    #: stops a friction-sustained 1360 Hz oscillation of the ring on the bore (at 24000 rpm
    #: it weakens it, 4.6 → 4.3 mm/s); a floating ring moves with the rotor, so the free-ring
    #: modes keep their ζ (0.033, 0.021). 0 (the model until issue #11's last round), 1500,
    #: 2000 and 3000 were measured too (docs/calibration.md).
    bearing_damping_N_s_m: float = 1000.0
    #: Axial damping of the rotor to ground (N·s/m): the shaft's other bearing and seals.
    #: *Assumed* 400, as the radial support: ζ ≈ 1.4 % on the 785 Hz axial mode, so it
    #: decays (τ = 2m/c = 15 ms) within the settle time instead of outlasting it.
    rotor_axial_damping_N_s_m: float = 400.0
    #: Neutral position of the rotor support springs relative to the static equilibrium (m).
    #: 0 (the default, *assumed*): the springs are relaxed where the rotor rests when the
    #: support carries exactly its static share, so at rest it carries that share and no more.
    support_neutral_offset_y_m: float = 0.0
    support_neutral_offset_z_m: float = 0.0
    #: Fraction of the static radial load (Fr + rotor weight) carried by the rotor support;
    #: the rest passes through this bearing's ring onto the bore bottom. *Assumed* 0.5.
    static_load_share: float = 0.5
    #: Radial contact stiffness of the pedestal bore (N/m). *Assumed* 1e9: must be stiff, or
    #: the penetration swamps the µm-sized play at low temperature (MODEL.md §3).
    pedestal_stiffness_N_m: float = 1.0e9
    #: Viscous damping of the pedestal contact, acting only while in contact (N·s/m). *Assumed* 2000.
    pedestal_damping_N_s_m: float = 2000.0
    #: Penetration over which the pedestal damping ramps from 0 at contact onset to its full
    #: value (m), a cubic step as in MSC Adams' IMPACT contact, so the contact force does not
    #: jump at onset (a Hunt–Crossley-style law). *Assumed* 0.1 µm, about the static rest
    #: penetration of the ring on the bore bottom (≈ 66 N / k_p).
    pedestal_damping_full_penetration_m: float = 0.1e-6
    #: Axial stiffness and damping of the pedestal shoulder holding the outer ring.
    axial_shoulder_stiffness_N_m: float = 1.0e9
    axial_shoulder_damping_N_s_m: float = 2000.0
    #: Balance quality grade G (mm/s) of the rotor, ISO 21940-11:2016: the permissible
    #: residual unbalance is U = G·m/Ω at the reference speed Ω. *Assumed* G 40 (a coarse
    #: grade: a precision spindle would be G 2.5 or better) because the calibration needs a
    #: 1× excitation of this size to reach the article's amplitudes (docs/calibration.md);
    #: U is the most influential assumed parameter (replication sensitivity study).
    balance_grade_mm_s: float = 40.0
    #: Reference speed of the balance grade (rpm). *Assumed* 15000 rpm, the middle of the
    #: article's 10000–20000 rpm spectra; with G 40 and 3 kg this gives U = 7.64e-5 kg·m.
    balance_reference_speed_rpm: float = 15000.0
    #: How the outer ring sits axially (issue #37): ``"shoulder"`` — a preloaded
    #: angular-contact ring bears on one housing shoulder with the axial force, and friction
    #: there holds it radially (*assumed* default: the bearing locates the rotor axially);
    #: ``"clamped"`` — a cover clamps the ring on both faces with ``cover_clamp_force_N``
    #: each, the axial force adding to one face; ``"floating"`` — a non-locating ring, no
    #: friction on its faces: the article's model (eqs. (8)–(10) have no shoulder friction),
    #: which the replication uses (``highfi.replication.plan.ARTICLE_SEAT``).
    ring_seat: str = "shoulder"
    #: Friction coefficient of the ring's face on the shoulder or cover. *Assumed* 0.2, the
    #: article's ring–bore value (the same pair: Si3N4 on the housing's steel).
    shoulder_friction: float = 0.2
    #: Clamping force of the cover on each face of a ``"clamped"`` ring (N): the bolts'
    #: preload shared by the ring's faces. *Assumed* 0 (the designer's number; unused otherwise).
    cover_clamp_force_N: float = 0.0
    #: Multiplier of the contacts' sticking stiffness, Mindlin's no-slip k_t = κ_M·k_n
    #: (κ_M = 0.83 for Si3N4 on steel; R. D. Mindlin, J. Appl. Mech. 16 (1949) 259–268).
    #: 1 is the physics; the convergence tests set 2 to show that the answer does not
    #: depend on this stiffness (the friction law has no numerical parameter left).
    tangential_stiffness_scale: float = 1.0
    #: Damping ratio of each ball–race Hertz contact, applied as c = 2ζ·sqrt(k_lin·m_ball)
    #: with k_lin = 1.5·K·δ^0.5 (vanishes with δ, so the force stays continuous). *Assumed* 0.05.
    contact_damping_ratio: float = 0.05

    def __post_init__(self) -> None:
        _positive(self, "rotor_mass_kg", "pedestal_stiffness_N_m", "axial_shoulder_stiffness_N_m",
                  "tangential_stiffness_scale")
        if self.ring_seat not in RING_SEATS:
            raise ParameterError(f"Dynamics.ring_seat must be one of {', '.join(RING_SEATS)}, got {_short(self.ring_seat)}")
        check_range("Dynamics.shoulder_friction", self.shoulder_friction, 0.0, 1.0)
        check_range("Dynamics.cover_clamp_force_N", self.cover_clamp_force_N, 0.0, 1e6, unit="N")
        _non_negative(self, "support_stiffness_y_N_m", "support_stiffness_z_N_m", "support_damping_N_s_m",
                      "bearing_damping_N_s_m",
                      "pedestal_damping_N_s_m", "axial_shoulder_damping_N_s_m", "rotor_axial_damping_N_s_m",
                      "balance_grade_mm_s")
        _positive(self, "pedestal_damping_full_penetration_m", "balance_reference_speed_rpm")
        check_range("Dynamics.support_neutral_offset_y_m", self.support_neutral_offset_y_m, -1e-3, 1e-3, unit="m")
        check_range("Dynamics.support_neutral_offset_z_m", self.support_neutral_offset_z_m, -1e-3, 1e-3, unit="m")
        check_range("Dynamics.static_load_share", self.static_load_share, 0.0, 1.0)
        check_range("Dynamics.contact_damping_ratio", self.contact_damping_ratio, 0.0, 1.0)

    @property
    def unbalance_kg_m(self) -> float:
        """Residual unbalance U = G·m/Ω (kg·m) of ISO 21940-11 for the grade and reference speed."""
        omega = self.balance_reference_speed_rpm * 2.0 * math.pi / 60.0
        return self.balance_grade_mm_s * 1e-3 * self.rotor_mass_kg / omega


@dataclass(frozen=True)
class ModelParams:
    """The complete parameter set of the high-fidelity model."""

    bearing: BearingGeometry = field(default_factory=BearingGeometry)
    ring_material: Material = field(default_factory=silicon_nitride)
    ball_material: Material = field(default_factory=silicon_nitride)
    pedestal_material: Material = field(default_factory=pedestal_steel)
    pedestal: Pedestal = field(default_factory=Pedestal)
    thermal: Thermal = field(default_factory=Thermal)
    loads: Loads = field(default_factory=Loads)
    dynamics: Dynamics = field(default_factory=Dynamics)

    def __post_init__(self) -> None:
        if abs(self.pedestal.bore_m - self.bearing.outer_diameter_m) > 0.01 * self.bearing.outer_diameter_m:
            raise ParameterError(
                f"Pedestal.bore_m = {self.pedestal.bore_m:g} m must equal the bearing's outer_diameter_m = "
                f"{self.bearing.outer_diameter_m:g} m (within 1 %): the fit clearance is set by Thermal.initial_clearance_m")

    def replace(self, **sections: Any) -> "ModelParams":
        """Copy with whole sections or dotted fields replaced, e.g.
        ``p.replace(**{"dynamics.rotor_mass_kg": 4.0})``."""
        out = self
        for key, value in sections.items():
            if "." in key:
                sec, name = key.split(".", 1)
                out = dataclasses.replace(out, **{sec: dataclasses.replace(getattr(out, sec), **{name: value})})
            else:
                out = dataclasses.replace(out, **{key: value})
        return out

    def to_dict(self) -> dict[str, dict[str, Any]]:
        """Nested {section: {field: value}} with the SI keys of the field names (the TOML/JSON layout)."""
        return {f.name: dataclasses.asdict(getattr(self, f.name)) for f in fields(self)}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "ModelParams":
        """Build from a nested mapping; sections and keys not given keep their defaults.
        Unknown sections or keys raise :class:`ParameterError`."""
        if not isinstance(data, Mapping):
            raise ParameterError("parameter file must contain a table/object of sections")
        default = cls()
        kwargs: dict[str, Any] = {}
        known = {f.name: f for f in fields(cls)}
        for sec, values in data.items():
            if sec not in known:
                raise ParameterError(f"unknown parameter section {sec!r}; allowed: {', '.join(known)}")
            if not isinstance(values, Mapping):
                raise ParameterError(f"parameter section {sec!r} must be a table/object, got {_short(values)}")
            base = getattr(default, sec)
            allowed = {f.name for f in fields(base)}
            retired = sorted(set(values) & set(RETIRED_KEYS.get(sec, {})))
            if retired:
                raise ParameterError(f"{sec}.{retired[0]} is no longer a parameter: {RETIRED_KEYS[sec][retired[0]]}")
            unknown = set(values) - allowed
            if unknown:
                raise ParameterError(
                    f"unknown key(s) {', '.join(sorted(unknown))} in section {sec!r}; allowed: {', '.join(sorted(allowed))}")
            for k, v in values.items():
                if isinstance(v, (Mapping, list)):
                    raise ParameterError(f"{sec}.{k} must be a single value, got {_short(v)}")
            try:
                kwargs[sec] = dataclasses.replace(base, **dict(values))
            except TypeError as exc:  # pragma: no cover - defensive
                raise ParameterError(f"section {sec!r}: {str(exc)[:200]}") from None
        return cls(**kwargs)


#: Keys of earlier versions that are gone, with why (a file, dataset or model that has one
#: was made by a model whose physics changed: it is refused with this line, not read).
RETIRED_KEYS = {"dynamics": {
    "friction_regularisation_m_s": "the bore contact sticks since issue #37 (Coulomb friction with "
                                   "Mindlin's sticking stiffness, no regularisation velocity); what was made "
                                   "with it is stale: remove the key, and regenerate data made by that model"}}

#: Largest parameter file read (bytes): a parameter set is a few kB.
MAX_PARAMS_FILE_BYTES = 1_000_000
#: Deepest nesting accepted in a parameter file (sections → keys → scalar is 2).
MAX_PARAMS_DEPTH = 3


def _depth(x: Any, limit: int) -> int:
    """Nesting depth of dicts/lists, stopping as soon as it exceeds ``limit``."""
    stack = [(x, 0)]
    deepest = 0
    while stack:
        v, d = stack.pop()
        deepest = max(deepest, d)
        if deepest > limit:
            return deepest
        if isinstance(v, Mapping):
            stack.extend((w, d + 1) for w in v.values())
        elif isinstance(v, list):
            stack.extend((w, d + 1) for w in v)
    return deepest


def load_params(path: str | Path) -> ModelParams:
    """Read a parameter file (``.toml`` or ``.json``); missing keys keep the defaults.

    Refused with one line (:class:`ParameterError`): a missing or oversized file (over
    MAX_PARAMS_FILE_BYTES), invalid UTF-8, a syntax error, nesting deeper than
    MAX_PARAMS_DEPTH, unknown keys, wrong types and out-of-range values.
    """
    p = Path(path)
    if not p.is_file():
        raise ParameterError(f"parameter file not found: {p}")
    if p.suffix.lower() not in (".json", ".toml"):
        raise ParameterError(f"parameter file {p} must end in .toml or .json")
    size = p.stat().st_size
    if size > MAX_PARAMS_FILE_BYTES:
        raise ParameterError(f"parameter file {p} is {size} bytes; a parameter set is at most "
                             f"{MAX_PARAMS_FILE_BYTES} bytes")
    try:
        text = p.read_bytes().decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ParameterError(f"parameter file {p} is not valid UTF-8 (byte {exc.start})") from None
    try:
        data = json.loads(text) if p.suffix.lower() == ".json" else tomllib.loads(text)
    except RecursionError:
        raise ParameterError(f"parameter file {p} is nested too deeply") from None
    except (json.JSONDecodeError, tomllib.TOMLDecodeError) as exc:
        raise ParameterError(f"cannot parse parameter file {p}: {str(exc)[:200]}") from None
    if _depth(data, MAX_PARAMS_DEPTH) > MAX_PARAMS_DEPTH:
        raise ParameterError(f"parameter file {p} is nested deeper than sections → keys → values")
    return ModelParams.from_dict(data)


def save_params(params: ModelParams, path: str | Path) -> Path:
    """Write a parameter set to ``.toml`` or ``.json`` (atomically)."""
    from highfi.files.io import atomic_write_text

    p = Path(path)
    d = params.to_dict()
    if p.suffix.lower() == ".json":
        text = json.dumps(d, indent=2)
    elif p.suffix.lower() == ".toml":
        import tomli_w

        text = tomli_w.dumps(d)
    else:
        raise ParameterError(f"parameter file {p} must end in .toml or .json")
    atomic_write_text(p, text)
    return p
