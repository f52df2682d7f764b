"""Critical speeds for the advice: where from the modal analysis, how strong from its
damping (and the surrogate's response), with the API 684 separation margins.

Where: the 1× crossings of the linearised model's modes (:mod:`highfi.analysis.modes`) in each
contact regime of the ring — ``floating`` (δ/2 above the rotor's mass eccentricity U/m and
the unbalance lifting the ring), ``sliding`` (on the bore bottom, the unbalance slipping
the contact), ``resting`` (held by the bore) and ``bonded`` (interference). The floating
modes do not depend on δ, the resting and bonded ones barely, so one Campbell diagram per
regime serves every clearance and temperature of the advice; the sliding ones do (the
bore's pendulum stiffness), so they come from a map over δ, interpolated.

How strong: read from the response it binds (API 684 takes the AF from the unbalance
response's half-power points, issue #37.4). Where the surrogate's predicted response vs
speed (the median at that clearance and temperature) shows a peak within ±10 % of the
crossing, the crossing carries that peak's speed and half-power AF; where the response
spans the crossing and shows no peak there, the crossing is listed as such (``response:
"no peak"``) and is not used as a margin — the vibration limit still holds at every speed
of a window, so a window passes it only where the response stays under the limit. Only
where no response is read (outside its speeds) does the AF of the linear damped response,
1/(2ζ) (API 684 §2.5), stand. A crossing whose AF < 2.5 needs no margin (API 684).

References
----------
.. [1] API Standard 684, *Rotordynamic Tutorial: Lateral Critical Speeds, Unbalance
   Response, Stability, Train Torsionals and Rotor Balancing*, 2nd ed., 2005.
.. [2] API Standard 617, 8th ed., 2014, §2.6.2 (separation margins).
.. [3] "Effect of Thermal-Related Fit Clearance between Outer Ring and Pedestal on the
   Vibration of Full Ceramic Ball Bearing", Shock and Vibration 2019, 8357807,
   doi:10.1155/2019/8357807.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from highfi.standards.api684 import CRITICAL_AF, api684_margin_pct, exclusion_zone_rpm as api684_zone  # noqa: F401
from highfi.analysis.peaks import find_critical_speeds

#: A surrogate response peak within this fraction of a modal crossing gives its AF.
RESPONSE_PEAK_MATCH = 0.10


#: What the predicted response says of a crossing (:attr:`CriticalSpeed.response`).
RESPONSE_PEAK, RESPONSE_NO_PEAK, RESPONSE_NOT_READ = "peak", "no peak", "not read"


@dataclass(frozen=True)
class CriticalSpeed:
    """One critical speed of the advice: the modal crossing's speed (rpm), its AF, the mode
    and regime it comes from, where the AF comes from (``linear`` or ``response``), and what
    the predicted response shows there (``response``: peak / no peak / not read) with the
    response peak's speed (rpm) and the linear AF 1/(2ζ) beside the one used."""

    speed_rpm: float
    amplification_factor: float
    mode: str = ""
    regime: str = ""
    af_source: str = "linear"
    bore_limited: bool = False
    response: str = RESPONSE_NOT_READ
    response_peak_rpm: float | None = None
    linear_amplification_factor: float | None = None

    def to_dict(self) -> dict:
        """JSON-ready fields of the critical speed: ``speed_rpm`` (the crossing, also as
        ``crossing_rpm``), the AF in use and its source, the response's reading."""
        lin = self.amplification_factor if self.linear_amplification_factor is None else self.linear_amplification_factor
        return {"speed_rpm": float(self.speed_rpm), "crossing_rpm": float(self.speed_rpm),
                "amplification_factor": round(float(self.amplification_factor), 2),
                "mode": self.mode, "regime": self.regime, "af_source": self.af_source,
                "bore_limited": bool(self.bore_limited), "response": self.response,
                "response_peak_rpm": None if self.response_peak_rpm is None else float(self.response_peak_rpm),
                "linear_amplification_factor": round(float(lin), 2)}


def is_critical(c: CriticalSpeed) -> bool:
    """Whether a crossing is a critical speed in API 684's sense (AF ≥ 2.5) that the
    predicted response does not deny: a crossing it spans without a peak is not one."""
    return c.response != RESPONSE_NO_PEAK and c.amplification_factor >= CRITICAL_AF


def keeps_margin(c: CriticalSpeed, margin_pct: float | None) -> bool:
    """Whether a window keeps a separation margin from ``c``: API 684's critical speeds, or
    with a user's ``margin_pct`` every crossing but one the response spans without a peak."""
    return is_critical(c) or (margin_pct is not None and c.response != RESPONSE_NO_PEAK)


#: How far above its linear crossing a sliding ring's simulated resonance peaks: 7–20 %
#: measured (G 2.5, 100 and 300 K, δ0 0.004–0.036 mm; docs/calibration.md, "The seated ring
#: that slides") — the friction holds part of each cycle and stiffens the mode. A window
#: *above* a sliding critical speed keeps its margin from the crossing raised by this much
#: (a window below it keeps the margin from the crossing itself: the safe side).
SLIDING_PEAK_OFFSET = 0.20


def reference_speeds_rpm(c: CriticalSpeed) -> tuple[float, float]:
    """The critical speed a window keeps its margin from: (for a window above it, for a
    window below it) — the crossing, and for a sliding ring's the crossing raised by
    :data:`SLIDING_PEAK_OFFSET` on the window-above side."""
    return (c.speed_rpm * (1 + SLIDING_PEAK_OFFSET) if c.regime == "sliding" else c.speed_rpm), c.speed_rpm


def exclusion_zone_rpm(c: CriticalSpeed, margin_pct: float | None = None) -> tuple[float, float]:
    """Speeds the window must avoid around critical speed ``c`` (API 617 §2.6.2.10, on the
    operating speed: :func:`highfi.standards.api684.exclusion_zone_rpm`; for a sliding ring's, from
    :func:`reference_speeds_rpm`); ``margin_pct`` overrides the margins."""
    if not keeps_margin(c, margin_pct):
        return c.speed_rpm, c.speed_rpm   # AF < 2.5 (API 684), or the response shows no peak
    above_ref, below_ref = reference_speeds_rpm(c)
    return (api684_zone(below_ref, c.amplification_factor, margin_pct)[0],
            api684_zone(above_ref, c.amplification_factor, margin_pct)[1])


def actual_margin_pct(c: CriticalSpeed, window_rpm) -> float:
    """The separation margin a window keeps from ``c``, in % of the operating speed the
    standard refers it to: (N_min − N_c)/N_min for a critical speed below the window,
    (N_c − N_mc)/N_mc above it (N_c from :func:`reference_speeds_rpm`)."""
    lo, hi = float(window_rpm[0]), float(window_rpm[1])
    above_ref, below_ref = reference_speeds_rpm(c)
    return (lo - above_ref) / lo * 100 if c.speed_rpm < lo else (below_ref - hi) / hi * 100


#: The contact regimes whose crossings do not depend on δ (one Campbell diagram each).
FIXED_REGIMES = ("floating", "resting", "bonded")


def _critical(r: dict, regime: str) -> CriticalSpeed:
    return CriticalSpeed(r["speed_rpm"], r["amplification_factor"], r["mode"], regime, "linear", bool(r["bore_limited"]))


@dataclass(frozen=True)
class RegimeCrossings:
    """1× crossings of each regime's modes (rpm, AF, mode), from one Campbell diagram each,
    and the sliding ring's map over δ (:func:`highfi.analysis.modes.sliding_crossings`), read at a
    clearance by :meth:`at`."""

    floating: tuple[CriticalSpeed, ...]
    resting: tuple[CriticalSpeed, ...]
    bonded: tuple[CriticalSpeed, ...]
    sliding: tuple = ()
    #: The speeds (rpm) the crossings are kept within.
    speed_span_rpm: tuple[float, float] = (0.0, float("inf"))

    def at(self, regime: str, clearance_mm: float) -> tuple[CriticalSpeed, ...]:
        """The crossings of ``regime`` at a diametral clearance δ (mm)."""
        if regime != "sliding":
            return getattr(self, regime)
        from highfi.analysis.modes import sliding_crossings_at

        lo, hi = self.speed_span_rpm
        return tuple(_critical(r, regime) for r in sliding_crossings_at(list(self.sliding), clearance_mm)
                     if lo <= r["speed_rpm"] <= hi)

    def to_dict(self) -> dict:
        """JSON-ready crossings of each contact regime (the sliding map as stored)."""
        return {**{k: [c.to_dict() for c in getattr(self, k)] for k in FIXED_REGIMES}, "sliding": list(self.sliding)}


def crossings_from_dict(d: dict, sliding=None, speed_span_rpm=(0.0, float("inf"))) -> RegimeCrossings:
    """:class:`RegimeCrossings` from :func:`highfi.analysis.modes.regime_crossings` output (``sliding``
    replaces its sliding map, for a stored output that predates it), the fixed regimes'
    crossings kept within ``speed_span_rpm``."""
    lo, hi = speed_span_rpm
    fixed = {regime: tuple(_critical(r, regime) for r in d[regime] if lo <= r["speed_rpm"] <= hi)
             for regime in FIXED_REGIMES}
    return RegimeCrossings(**fixed, sliding=tuple(d.get("sliding", ()) if sliding is None else sliding),
                           speed_span_rpm=(float(lo), float(hi)))


def regime_crossings(params, speed_range_rpm: tuple[float, float], stored: dict | None = None) -> RegimeCrossings:
    """The crossings of every regime over ``speed_range_rpm`` (±10 %): from ``stored`` (a
    surrogate's ``critical_speeds_``, made at training for its own parameters) when it
    covers the range, else computed (memoised per parameter set by
    :func:`highfi.analysis.modes.regime_crossings_cached`). A stored set made before the sliding
    regime existed gets its sliding map computed (≈ 1 s, memoised)."""
    from highfi.analysis.modes import campbell_speeds_rpm, regime_crossings_cached, sliding_crossings_cached

    grid = campbell_speeds_rpm(speed_range_rpm)
    lo, hi = float(grid[0]), float(grid[-1])
    if stored and stored.get("speeds_rpm") and min(stored["speeds_rpm"]) <= lo + 1e-6 \
            and max(stored["speeds_rpm"]) >= hi - 1e-6:
        sliding = None if "sliding" in stored else sliding_crossings_cached(params)
        return crossings_from_dict(stored, sliding, (lo, hi))
    return crossings_from_dict(regime_crossings_cached(params, grid), None, (lo, hi))


def regime_of(params, clearance_mm: float, speed_rpm: float) -> str:
    """The contact regime at a diametral clearance δ(T) (mm) and speed (highfi.analysis.modes rule)."""
    from highfi.analysis.modes import resolve_regime

    return resolve_regime(params, clearance_mm * 1e-3, speed_rpm, "auto")


def critical_speeds_at(params, crossings: RegimeCrossings, clearance_mm: float,
                       response_speeds_rpm=None, response_mm_s=None) -> list[CriticalSpeed]:
    """Critical speeds at one diametral clearance δ(T) (mm): the crossings of the regime the
    ring is in at each crossing speed, with the AF of the response where it peaks there."""
    out = []
    peaks = []
    span = None
    if response_speeds_rpm is not None and len(response_speeds_rpm) >= 3:
        peaks = find_critical_speeds(response_speeds_rpm, response_mm_s)
        sp = np.sort(np.asarray(response_speeds_rpm, float))
        span = (sp[1], sp[-2])        # a peak needs a point of the response on each side
    for regime in ("floating", "sliding", "resting", "bonded"):
        for c in crossings.at(regime, clearance_mm):
            if regime_of(params, clearance_mm, c.speed_rpm) != regime:
                continue
            match = [p for p in peaks if abs(p.speed_rpm - c.speed_rpm) <= RESPONSE_PEAK_MATCH * c.speed_rpm]
            lin = c.amplification_factor
            if match:
                p = max(match, key=lambda p: p.amplitude_mm_s)
                c = CriticalSpeed(c.speed_rpm, p.amplification_factor, c.mode, regime, "response", c.bore_limited,
                                  RESPONSE_PEAK, float(p.speed_rpm), lin)
            elif span is not None and span[0] <= c.speed_rpm <= span[1]:
                c = CriticalSpeed(c.speed_rpm, lin, c.mode, regime, "linear", c.bore_limited, RESPONSE_NO_PEAK, None, lin)
            else:
                c = CriticalSpeed(c.speed_rpm, lin, c.mode, regime, "linear", c.bore_limited, RESPONSE_NOT_READ, None, lin)
            out.append(c)
    return out


@dataclass(frozen=True)
class VibrationMap:
    """Surrogate predictions over clearance × speed × temperature (arrays [c, s, t])."""

    clearances_mm: np.ndarray
    speeds_rpm: np.ndarray
    temperatures_K: np.ndarray
    median_mm_s: np.ndarray
    upper_mm_s: np.ndarray
    lower_mm_s: np.ndarray
    in_domain: np.ndarray


def vibration_map(model, clearances_mm, speeds_rpm, temperatures_K, confidence: float = 0.95) -> VibrationMap:
    """Evaluate the surrogate on the full grid in one batch (intervals at ``confidence``)."""
    import warnings

    c, s, t = (np.asarray(x, float) for x in (clearances_mm, speeds_rpm, temperatures_K))
    C, S, T = np.meshgrid(c, s, t, indexing="ij")
    q = pd.DataFrame({"temperature_K": T.ravel(), "speed_rpm": S.ravel(), "initial_clearance_mm": C.ravel()})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        pred = model.predict_frame(q, confidence, warn=False, outside="extrapolate")
    shape = C.shape
    return VibrationMap(c, s, t, pred.vibration_mm_s.to_numpy().reshape(shape), pred.upper_mm_s.to_numpy().reshape(shape),
                        pred.lower_mm_s.to_numpy().reshape(shape), pred.in_domain.to_numpy().reshape(shape))


from .limits import BORE_TARGETS  # noqa: E402  (the surrogate targets a BoreMap reads)


@dataclass(frozen=True)
class BoreMap:
    """What the loose ring does to the bore on the map's grid: for each of the surrogate's
    bore targets (:data:`BORE_TARGETS`; a surrogate trained before some existed has only
    the others) the median and the upper bound, arrays [c, s, t] in the target's unit."""

    median: dict
    upper: dict

    def worst(self, other: "BoreMap") -> "BoreMap":
        """The pointwise larger of two maps on the same grid (the targets both have)."""
        keys = [k for k in self.median if k in other.median]
        return BoreMap({k: np.maximum(self.median[k], other.median[k]) for k in keys},
                       {k: np.maximum(self.upper[k], other.upper[k]) for k in keys})


#: The most impacts per second the metric can count: an impact's onset needs one recorded
#: sample out of contact before it, at the 100 kHz record of ``highfi.model.simulation``
#: (``RECORD_INTERVAL_S`` = 10 µs; not imported: it would load numba on the advice's path,
#: ``tests/advisor/test_advisor.py`` checks they agree). The impact-rate target is zero-inflated (most
#: runs never touch), so its log-space interval can pass any physical rate: clipped here.
IMPACT_RATE_CEILING_PER_S = 50_000.0   # = 0.5 / 10 µs


def bore_map(model, vmap: VibrationMap, confidence: float = 0.95) -> BoreMap | None:
    """The bore targets the surrogate has on the vibration map's grid (the impact rate
    clipped at what the metric can count, :data:`IMPACT_RATE_CEILING_PER_S`), or None for a
    surrogate with none of them."""
    have = [t for t in BORE_TARGETS if t in getattr(model, "estimators_", {})]
    if not have:
        return None
    C, S, T = np.meshgrid(vmap.clearances_mm, vmap.speeds_rpm, vmap.temperatures_K, indexing="ij")
    q = {"temperature_K": T.ravel(), "speed_rpm": S.ravel(), "initial_clearance_mm": C.ravel()}
    med, up = {}, {}
    for target in have:
        m, u = model.predict_interval(q, target, confidence)
        top = IMPACT_RATE_CEILING_PER_S if target == "impacts_per_s" else None
        med[target], up[target] = np.clip(m, 0.0, top).reshape(C.shape), np.clip(u, 0.0, top).reshape(C.shape)
    return BoreMap(med, up)
