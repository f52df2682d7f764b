"""The design advice: the ISO 286 fit of the outer ring in the pedestal bore, machined at
the assembly temperature, and the speed window(s) that keep the ring quiet and clear of
the critical speeds over the working temperature range.

    from advisor.advise import AdviceRequest, advise
    advice = advise(AdviceRequest(temperature_range_K=(100, 300)))
    advice.recommendation, advice.speed_window_rpm, advice.to_dict()

How it decides (docs/architecture.md):

1. Candidate fits: every shipped ISO 286 bore class with the ring classes (h5, h6) at the
   ring's outside diameter; their clearance bands at assembly become δ0 bands at T0.
2. Admissible fits over T_min…T_max, for every clearance of the band: the interference
   at the cold end must keep the ceramic ring's (compressive) hoop stress, the pedestal
   bore's von Mises stress and the loss of the bearing's internal clearance under their
   allowables; the clearance at the hot end under the largest admissible clearance.
3. The surrogate's upper bound of the ring vibration on clearance × speed × temperature
   against the vibration criterion (:mod:`advisor.criterion`), and the API 684 margins
   around the critical speeds at each clearance and temperature (:mod:`advisor.critical`).
   A speed bin is usable for a fit only if it is usable for every clearance of its band.
4. The widest contiguous window (MILP, :mod:`advisor.optimize`) over fits × speed bins;
   when no single window serves the whole range, windows per temperature band.

References
----------
.. [1] "Effect of Thermal-Related Fit Clearance between Outer Ring and Pedestal on the
   Vibration of Full Ceramic Ball Bearing", Shock and Vibration 2019, 8357807,
   doi:10.1155/2019/8357807 (δ(T), eqs. (11)–(20); vibration vs T and speed).
.. [2] ISO 286-1/-2:2010 (fits); API 684, 2nd ed., 2005 (separation margins); ISO
   20816-3:2022 (zone boundaries); ISO 5753-1:2009 (radial internal clearance).
"""
from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field

import numpy as np

from highfi.domain import ADVICE_DEFAULTS
from highfi.params import ParameterError, check_range
from highfi.thermal import clearance_table

from .advice import Advice
from .critical import (api684_margin_pct, critical_speeds_at, exclusion_zone_rpm, regime_crossings,
                       vibration_map)
from .criterion import Criterion, resolve_criterion
from .fits import IsoFit, RING_CLASSES, candidate_fits, clearance_at_mm, initial_from_assembly_mm
from .optimize import Solution, solve_brute_force, solve_milp

ARTICLE_INITIAL_CLEARANCE_MM = 0.003
#: Allowable compressive hoop stress in the Si3N4 outer ring (MPa). An outer ring under fit
#: pressure is in compression, so the compressive strength applies, not the flexural one.
#: *Assumed*: 2500 MPa, the low end of vendor compressive strengths of sintered Si3N4
#: (2500–3500 MPa), over a safety factor of 4 for a brittle, Weibull-scattered ceramic.
#: No standard gives an allowable for a ceramic ring (vendor tables give strengths only).
DEFAULT_RING_COMPRESSIVE_ALLOWABLE_MPA = 2500.0 / 4.0
#: Allowable von Mises stress at the pedestal bore (MPa). *Assumed*: a structural steel's
#: yield strength, 355 MPa (S355, EN 10025-2), over a safety factor of 1.5.
DEFAULT_PEDESTAL_STRESS_ALLOWABLE_MPA = 355.0 / 1.5
#: Allowable loss of the bearing's diametral internal clearance from the interference (µm).
#: *Assumed*: 6 µm, the smallest radial internal clearance of ISO 5753-1 group N for a
#: 40–50 mm bore (6–23 µm): the raceway contraction must not consume it. A preloaded
#: angular-contact bearing has none to spare, so this is an upper bound.
DEFAULT_INTERNAL_CLEARANCE_LOSS_ALLOWABLE_UM = 6.0
#: Largest admissible diametral clearance at T_max (mm). *Assumed*: beyond 0.5 mm the ring
#: loses its guidance in a 75 mm bore (≈ the article's 600 K clearance, 0.385 mm, plus margin).
DEFAULT_MAX_FIT_CLEARANCE_MM = 0.5
#: Clearances sampled across each fit's tolerance band (ends included).
BAND_SAMPLES = 5
#: Narrowest window a temperature band may report (rpm): one speed bin is no window.
MIN_BAND_WINDOW_BINS = 2


@dataclass(frozen=True)
class AdviceRequest:
    """What the designer asks (units in the names). ``None`` means the documented default.

    Vibration criterion: at most one of ``vibration_limit_mm_s`` (absolute, the ring),
    ``vibration_ratio`` (relative to a tight ring; the default, 10×) and ``machine_class``
    (ISO 10816-3 zone boundary ``zone_boundary``).
    """

    temperature_range_K: tuple[float, float] = ADVICE_DEFAULTS["temperature_range_K"]
    speed_range_rpm: tuple[float, float] = ADVICE_DEFAULTS["speed_range_rpm"]
    required_speed_rpm: tuple[float, float] | None = None
    vibration_limit_mm_s: float | None = None
    vibration_ratio: float | None = None
    machine_class: str | None = None
    zone_boundary: str = "B/C"
    confidence: float = ADVICE_DEFAULTS["confidence"]
    margin_pct: float | None = None
    assembly_temperature_K: float = ADVICE_DEFAULTS["assembly_temperature_K"]
    ring_classes: tuple[str, ...] = RING_CLASSES
    speed_step_rpm: float = 1000.0
    #: Speed step of the vibration map (rpm); the critical speeds come from the modes, so
    #: the map needs no finer grid than the window's bins.
    detection_step_rpm: float = 1000.0
    temperature_step_K: float = 25.0
    #: Step of the temperatures above T_max checked for "the window holds up to" (K).
    hold_search_step_K: float = 50.0
    max_fit_clearance_mm: float = DEFAULT_MAX_FIT_CLEARANCE_MM
    ring_compressive_allowable_MPa: float = DEFAULT_RING_COMPRESSIVE_ALLOWABLE_MPA
    pedestal_stress_allowable_MPa: float = DEFAULT_PEDESTAL_STRESS_ALLOWABLE_MPA
    internal_clearance_loss_allowable_um: float = DEFAULT_INTERNAL_CLEARANCE_LOSS_ALLOWABLE_UM
    #: Accept a surrogate that has not passed its quality gates — never judged on a
    #: hold-out set, or failed — the sentence and the report then say so.
    allow_ungated: bool = False


def _pair(name, v, lo=None, hi=None, unit=""):
    try:
        a, b = (float(x) for x in v)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be two numbers (low, high)") from None
    check_range(f"{name} low", a, lo, hi, unit=unit)
    check_range(f"{name} high", b, lo, hi, unit=unit)
    if a > b:
        raise ParameterError(f"{name}: low = {a:g} is above high = {b:g}")
    return a, b


@dataclass(frozen=True)
class Resolved:
    """A validated request on the surrogate's domain."""

    temperature_range_K: tuple[float, float]
    speed_range_rpm: tuple[float, float]
    required_speed_rpm: tuple[float, float] | None
    domain_max_temperature_K: float
    clearance_domain_mm: tuple[float, float]


def validate(req: AdviceRequest, domain: dict) -> Resolved:
    """Check the request against itself and the surrogate's domain (one clear line each)."""
    t_lo, t_hi = _pair("temperature_range_K", req.temperature_range_K, 20, 1000, "K")
    n_lo, n_hi = _pair("speed_range_rpm", req.speed_range_rpm, 0, 1e5, "rpm")
    if n_lo <= 0:
        raise ParameterError(f"speed_range_rpm low = {n_lo:g} rpm must be > 0")
    step = check_range("speed_step_rpm", req.speed_step_rpm, 0.0, None, low_inclusive=False, unit="rpm")
    if n_hi - n_lo < 2 * step:
        raise ParameterError(f"speed_range_rpm ({n_lo:g}, {n_hi:g}) must span at least two speed steps "
                             f"({2 * step:g} rpm) to hold a window")
    dT, dN, dC = domain["temperature_K"], domain["speed_rpm"], domain["initial_clearance_mm"]
    if t_lo < dT[0] - 1e-9 or t_hi > dT[1] + 1e-9:
        raise ParameterError(f"temperature_range_K ({t_lo:g}, {t_hi:g}) must lie inside the surrogate's training "
                             f"domain [{dT[0]:.4g}, {dT[1]:.4g}] K")
    if n_lo < dN[0] - 1e-6 or n_hi > dN[1] + 1e-6:
        raise ParameterError(f"speed_range_rpm ({n_lo:g}, {n_hi:g}) must lie inside the surrogate's training "
                             f"domain [{dN[0]:.6g}, {dN[1]:.6g}] rpm")
    check_range("confidence", req.confidence, 0.5, 0.999)
    check_range("assembly_temperature_K", req.assembly_temperature_K, 200.0, 400.0, unit="K")
    for name in ("detection_step_rpm", "temperature_step_K", "hold_search_step_K", "max_fit_clearance_mm",
                 "ring_compressive_allowable_MPa", "pedestal_stress_allowable_MPa",
                 "internal_clearance_loss_allowable_um"):
        check_range(name, getattr(req, name), 0.0, None, low_inclusive=False)
    if req.margin_pct is not None:
        check_range("margin_pct", req.margin_pct, 0.0, 50.0)
    required = None
    if req.required_speed_rpm is not None:
        required = _pair("required_speed_rpm", req.required_speed_rpm, 0, 1e5, "rpm")
        if required[0] < n_lo or required[1] > n_hi:
            raise ParameterError(f"required_speed_rpm {required} must lie inside speed_range_rpm ({n_lo:g}, {n_hi:g})")
    if not req.ring_classes:
        raise ParameterError("ring_classes needs at least one ring tolerance class")
    return Resolved((t_lo, t_hi), (n_lo, n_hi), required, float(dT[1]), (float(dC[0]), float(dC[1])))


def _grid(lo, hi, step, extra=()):
    n = max(int(math.floor((hi - lo) / step + 1e-9)), 0)
    g = lo + step * np.arange(n + 1)
    if hi - g[-1] > 1e-9 * max(abs(hi), 1):
        g = np.append(g, hi)
    for x in extra:
        if lo - 1e-12 <= x <= hi + 1e-12:
            g = np.append(g, x)
    return np.unique(np.round(g, 9))


@dataclass(frozen=True)
class FitCandidate:
    """An ISO fit with its δ0 band (mm at T0) and the clearances sampled across it."""

    fit: IsoFit
    initial_band_mm: tuple[float, float]
    samples_mm: tuple[float, ...]

    @property
    def nominal_initial_mm(self) -> float:
        return 0.5 * (self.initial_band_mm[0] + self.initial_band_mm[1])


def fit_state(params, initial_clearance_mm: float, temps_K) -> dict:
    """Stresses, internal-clearance loss and clearance of one δ0 over ``temps_K`` (worst)."""
    tab = clearance_table(temps_K, params, float(initial_clearance_mm))
    p, b, c = tab.fit.fit_pressure_Pa, params.pedestal.bore_m / 2, params.pedestal.outer_diameter_m / 2
    hoop = p * (c * c + b * b) / (c * c - b * b)
    vm = np.sqrt(hoop ** 2 + hoop * p + p ** 2)  # σθ = hoop, σr = −p at the bore (Lamé)
    return {"max_clearance_mm": float(tab.clearance_m.max() * 1e3),
            "ring_compressive_stress_MPa": float(np.abs(tab.fit.ring_hoop_stress_Pa).max() * 1e-6),
            "pedestal_von_mises_MPa": float(vm.max() * 1e-6),
            "fit_pressure_MPa": float(p.max() * 1e-6),
            "internal_clearance_loss_um": float(tab.fit.internal_clearance_loss_m.max() * 1e6)}


def admissibility(params, cand: FitCandidate, temps_K, req: AdviceRequest) -> tuple[bool, list[str], dict]:
    """Whether every clearance of the band is admissible over ``temps_K``; the reasons and
    the worst state (the tightest end governs the stresses, the loosest the clearance)."""
    tight = fit_state(params, cand.initial_band_mm[0], temps_K)
    loose = fit_state(params, cand.initial_band_mm[1], temps_K)
    worst = {"max_clearance_mm": loose["max_clearance_mm"],
             **{k: tight[k] for k in ("ring_compressive_stress_MPa", "pedestal_von_mises_MPa", "fit_pressure_MPa",
                                      "internal_clearance_loss_um")}}
    why = []
    if worst["max_clearance_mm"] > req.max_fit_clearance_mm:
        why.append("max_fit_clearance")
    if worst["ring_compressive_stress_MPa"] > req.ring_compressive_allowable_MPa:
        why.append("ring_compressive_stress")
    if worst["pedestal_von_mises_MPa"] > req.pedestal_stress_allowable_MPa:
        why.append("pedestal_stress")
    if worst["internal_clearance_loss_um"] > req.internal_clearance_loss_allowable_um:
        why.append("internal_clearance_loss")
    return not why, why, worst


@dataclass
class Problem:
    """Everything the optimisation and its descriptions read: candidates, grids, the map,
    critical speeds and the usability of every (sample clearance, speed, temperature)."""

    params: object
    candidates: list[FitCandidate]
    sample_clearances: np.ndarray
    fine: np.ndarray
    bins: np.ndarray
    temps_all: np.ndarray
    vmap: object
    criterion: Criterion
    crit: list                   # [sample][t] → list[CriticalSpeed]
    margin_pct: float | None
    step: float
    limit_fine: np.ndarray = field(init=False)
    clear_of_criticals: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        self.limit_fine = self.criterion.limits(self.fine)
        self.clear_of_criticals = np.ones(self.vmap.upper_mm_s.shape, bool)
        for i in range(len(self.sample_clearances)):
            for k in range(len(self.temps_all)):
                for cs in self.crit[i][k]:
                    lo, hi = exclusion_zone_rpm(cs, self.margin_pct)
                    self.clear_of_criticals[i, :, k] &= ~((self.fine >= lo) & (self.fine <= hi))

    def sample_index(self, cand: FitCandidate) -> np.ndarray:
        return np.searchsorted(self.sample_clearances, np.round(cand.samples_mm, 6))

    def fine_ok(self, t_mask, criterion: Criterion | None = None, use_limit: bool = True,
                use_margin: bool = True) -> np.ndarray:
        """[fit, fine speed] usable at every temperature of ``t_mask`` for every clearance of the band."""
        limit = self.limit_fine if criterion is None else criterion.limits(self.fine)
        ok_s = np.ones((len(self.sample_clearances), len(self.fine)), bool)
        if use_limit:
            ok_s &= np.all(self.vmap.upper_mm_s[:, :, t_mask] <= limit[None, :, None], axis=2)
        if use_margin:
            ok_s &= np.all(self.clear_of_criticals[:, :, t_mask], axis=2)
        return np.array([ok_s[self.sample_index(c)].all(axis=0) for c in self.candidates]).reshape(
            len(self.candidates), len(self.fine))

    def bin_ok(self, fine_ok: np.ndarray) -> np.ndarray:
        """A bin is usable if every fine speed within ± half a bin step is."""
        out = np.zeros((fine_ok.shape[0], len(self.bins)), bool)
        for s, centre in enumerate(self.bins):
            sel = (self.fine >= centre - self.step / 2 - 1e-9) & (self.fine <= centre + self.step / 2 + 1e-9)
            out[:, s] = fine_ok[:, sel].all(axis=1)
        return out

    def bin_cost(self, t_mask) -> np.ndarray:
        """[fit, bin] worst upper bound over the band and the temperatures (tie-breaker)."""
        idx = np.searchsorted(self.fine, self.bins)
        up = np.max(self.vmap.upper_mm_s[:, idx][:, :, t_mask], axis=2)
        return np.array([up[self.sample_index(c)].max(axis=0) for c in self.candidates])


def _window_rpm(prob: Problem, window) -> list[float]:
    return [float(prob.bins[window[0]]), float(prob.bins[window[1]])]


def _solve(prob: Problem, t_mask, admissible, required, criterion=None) -> Solution:
    ok = prob.bin_ok(prob.fine_ok(t_mask, criterion))
    return solve_milp(ok, admissible, prob.bin_cost(t_mask), required)


def advise(req: AdviceRequest | None = None, model=None, verify: bool = False, params=None) -> Advice:
    """Recommend the fit and the speed window(s); returns an :class:`advisor.advice.Advice`.

    Parameters
    ----------
    req : AdviceRequest, optional
        The question (defaults: 100–300 K, 9000–40000 rpm, relative vibration criterion).
    model : VibrationSurrogate, optional
        The surrogate (default: the shipped reference). Refused unless its card records
        passed quality gates (``req.allow_ungated`` overrides, and the advice says so).
    verify : bool
        Rerun the high-fidelity model at the window's corners and worst point.
    params : ModelParams, optional
        Another bearing or pedestal (``--config``); must be the parameters the surrogate was
        trained with, or the advice would mix two bearings.
    """
    from surrogate.persist import load_reference

    t0 = time.perf_counter()
    req = req or AdviceRequest()
    model = model or load_reference()
    trust = model_trust(model)
    if not trust["gates_passed"] and not req.allow_ungated:
        raise UngatedModelError(f"the surrogate {'was never judged by' if trust['gate_status'] == 'never judged' else 'failed'} "
                             "its quality gates (" + "; ".join(trust["gate_failures"]) + "): refusing to advise from it; "
                             "train it with --holdout or through fitadvisor pipeline, or pass --allow-ungated")
    if params is not None and params.to_dict() != model.params.to_dict():
        raise ParameterError("the --config parameters differ from the ones the surrogate was trained with: "
                             "train a surrogate for this bearing (fitadvisor dataset/train --config ...)")
    params = model.params
    rv = validate(req, model.domain_bounds())
    (t_lo, t_hi), (n_lo, n_hi) = rv.temperature_range_K, rv.speed_range_rpm
    temps_all = _grid(t_lo, t_hi, req.temperature_step_K)
    t_req = np.ones(len(temps_all), bool)
    bins = _grid(n_lo, n_hi, req.speed_step_rpm)
    fine = _grid(n_lo, n_hi, req.detection_step_rpm, extra=tuple(bins))
    criterion = resolve_criterion(model, fine, req.vibration_limit_mm_s, req.vibration_ratio, req.machine_class,
                                  req.zone_boundary)

    # 1–2. candidate fits, their δ0 bands, admissibility over the requested range
    diameter_mm = params.bearing.outer_diameter_m * 1e3
    candidates, rejected = [], []
    for fit in candidate_fits(diameter_mm, req.ring_classes):
        band = tuple(float(x) for x in initial_from_assembly_mm(params, fit.assembly_band_mm, req.assembly_temperature_K))
        samples = tuple(float(x) for x in np.round(np.linspace(band[0], band[1], BAND_SAMPLES), 6))
        cand = FitCandidate(fit, band, samples)
        if band[0] < rv.clearance_domain_mm[0] - 1e-9 or band[1] > rv.clearance_domain_mm[1] + 1e-9:
            rejected.append({"fit": fit.label, "reason": "outside the surrogate's clearance domain "
                             f"[{rv.clearance_domain_mm[0]:g}, {rv.clearance_domain_mm[1]:g}] mm (δ0 at T0)"})
            continue
        candidates.append(cand)
    if not candidates:
        raise ParameterError("no ISO fit's clearance band lies inside the surrogate's domain")
    adm_info = [admissibility(params, c, temps_all[t_req], req) for c in candidates]
    admissible = np.array([a[0] for a in adm_info])

    # 3. vibration map on the sampled clearances of the admissible fits (the rest are only
    # described), critical speeds per sample and temperature
    use = [c for c, ok in zip(candidates, admissible) if ok] or candidates[:1]  # none admissible: no map needed
    samples = np.unique(np.round(np.concatenate([c.samples_mm for c in use]), 6))
    vmap = vibration_map(model, samples, fine, temps_all, req.confidence)
    crossings = regime_crossings(params, (n_lo, n_hi), getattr(model, "critical_speeds_", None))
    crit = [[critical_speeds_at(params, crossings, float(clearance_at_mm(params, c0, T)), fine,
                                vmap.median_mm_s[i, :, k]) for k, T in enumerate(temps_all)]
            for i, c0 in enumerate(samples)]
    listing = [(c, bool(a), info) for c, a, info in zip(candidates, admissible, adm_info)]
    mapped = [i for i, c in enumerate(candidates) if np.isin(np.round(c.samples_mm, 6), samples).all()]
    candidates = [candidates[i] for i in mapped]
    admissible = admissible[mapped]
    adm_info = [adm_info[i] for i in mapped]
    prob = Problem(params, candidates, samples, fine, bins, temps_all, vmap, criterion, crit, req.margin_pct,
                   req.speed_step_rpm)

    required = None
    if rv.required_speed_rpm is not None:
        a = int(np.searchsorted(bins, rv.required_speed_rpm[0] - req.speed_step_rpm / 2 + 1e-9))
        b = int(np.searchsorted(bins, rv.required_speed_rpm[1] + req.speed_step_rpm / 2 - 1e-9) - 1)
        required = (max(a, 0), min(max(b, a), len(bins) - 1))

    # 4. one window over the whole range
    sol = _solve(prob, t_req, admissible, required)
    binding: list[str] = []
    relaxation: dict = {}
    design = sol
    t_design = t_req
    if not sol.feasible:
        binding, relaxation, design, t_design = _diagnose(prob, admissible, [info for _, _, info in listing], t_req,
                                                          required, req)
    bands = temperature_bands(prob, design.clearance_index if design.feasible else _best_partial(prob, admissible, t_req),
                              t_req) if admissible.any() else []
    def holds_up_to(cand, window, t_max):
        return _holds_up_to(model, prob, crossings, cand, window, t_max, req, rv)

    out = _describe(prob, design, t_design, listing, admissible, adm_info, rejected, req, rv, bands, binding,
                    relaxation, sol.feasible, trust, model, holds_up_to)
    out["limit_sensitivity"] = _limit_sensitivity(prob, admissible, t_req, criterion)
    out["solve_seconds"] = round(time.perf_counter() - t0, 3)
    advice = Advice.from_dict(out, _map=prob)
    if verify and design.feasible:
        advice = advice.with_verification(verify_with_highfi(advice, model))
    return advice


class UngatedModelError(ParameterError):
    """The surrogate has not passed its quality gates (never judged, or failed), and the
    request did not say ``allow_ungated``."""


def model_trust(model) -> dict:
    """Whether the surrogate passed its quality gates (its card's ``reference_gates``
    record), and why not: ``gate_status`` is ``passed``, ``failed`` or ``never judged`` (a
    model trained without a hold-out set has no record, and is not advice)."""
    card = getattr(model, "card_", {}) or {}
    gates = (card.get("metrics") or {}).get("reference_gates")
    if not isinstance(gates, dict):
        return {"gates_passed": False, "gate_status": "never judged",
                "gate_failures": ["no quality-gate record in the model card: it was trained without a hold-out set"]}
    ok = gates.get("pass") is True
    return {"gates_passed": ok, "gate_status": "passed" if ok else "failed",
            "gate_failures": [str(f) for f in (gates.get("failures") or [])] if not ok else []}


def _best_partial(prob: Problem, admissible, t_req) -> int:
    """The admissible fit whose single window holds to the highest temperature (when none
    has a window at all: the tightest admissible fit, the least clearance to rattle in)."""
    best, best_k = None, -1
    for f in np.flatnonzero(admissible):
        k_ok = -1
        for k in np.flatnonzero(t_req):
            mask = t_req & (prob.temps_all <= prob.temps_all[k] + 1e-9)
            if prob.bin_ok(prob.fine_ok(mask))[f].any():
                k_ok = k
            else:
                break
        if k_ok > best_k:
            best, best_k = int(f), k_ok
    if best is None:
        adm = np.flatnonzero(admissible)
        return int(adm[np.argmin([prob.candidates[i].initial_band_mm[1] for i in adm])])
    return best


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    out, i = [], 0
    while i < len(mask):
        if mask[i]:
            j = i
            while j + 1 < len(mask) and mask[j + 1]:
                j += 1
            out.append((i, j))
            i = j + 1
        else:
            i += 1
    return out


def _merge(zones: list[tuple[float, float]]) -> list[list[float]]:
    out: list[list[float]] = []
    for lo, hi in sorted(zones):
        if out and lo <= out[-1][1]:
            out[-1][1] = max(out[-1][1], hi)
        else:
            out.append([lo, hi])
    return out


def temperature_bands(prob: Problem, fit_index: int, t_req: np.ndarray) -> list[dict]:
    """Windows per temperature band for one fit: from T_min, each band is extended while
    its temperatures share a window of at least MIN_BAND_WINDOW_BINS bins (consecutive
    temperatures with no such window at all form one band too); for each band the widest
    window and the speed ranges to avoid (API 684 zones of its critical speeds, and where
    the vibration criterion fails), in rpm rounded to 10 rpm."""
    temps = np.flatnonzero(t_req)

    def window(k0, k1):
        mask = np.zeros_like(t_req)
        mask[temps[k0:k1 + 1]] = True
        okb = prob.bin_ok(prob.fine_ok(mask))[fit_index]
        runs = [r for r in _runs(okb) if r[1] - r[0] + 1 >= MIN_BAND_WINDOW_BINS]
        return mask, (max(runs, key=lambda r: r[1] - r[0]) if runs else None)

    bands = []
    k = 0
    while k < len(temps):
        end = k
        mask, run = window(k, k)
        while end + 1 < len(temps):
            m2, r2 = window(k, end + 1)
            alone = window(end + 1, end + 1)[1]
            if (run is None) != (r2 is None) or (run is None and alone is not None):
                break
            end, mask, run = end + 1, m2, r2
        k = end + 1
        idx = prob.sample_index(prob.candidates[fit_index])
        zones = [z for i in idx for kk in np.flatnonzero(mask) for cs in prob.crit[i][kk]
                 for z in [exclusion_zone_rpm(cs, prob.margin_pct)] if z[1] > z[0]]
        vib_bad = ~prob.bin_ok(prob.fine_ok(mask, use_margin=False))[fit_index]
        loud = [(float(prob.bins[i]) - prob.step / 2, float(prob.bins[j]) + prob.step / 2) for i, j in _runs(vib_bad)]
        lo_rpm, hi_rpm = float(prob.bins[0]), float(prob.bins[-1])

        def clip(zs):
            return [[round(max(a, lo_rpm), -1), round(min(b, hi_rpm), -1)] for a, b in _merge(zs)
                    if b > lo_rpm and a < hi_rpm]

        bands.append({
            "T_low_K": float(prob.temps_all[mask][0]), "T_high_K": float(prob.temps_all[mask][-1]),
            "speed_window_rpm": _window_rpm(prob, run) if run else None,
            "avoid_rpm": clip(zones), "too_loud_rpm": clip(loud),
        })
    return bands


def _edge_reason(prob: Problem, fit: int, t_mask, b: int, side: str) -> str:
    """Why bin ``b`` (just outside the window) is not usable."""
    if b < 0 or b >= len(prob.bins):
        return f"speed_range_rpm ({side} end)"
    vib = prob.bin_ok(prob.fine_ok(t_mask, use_margin=False))[fit, b]
    mar = prob.bin_ok(prob.fine_ok(t_mask, use_limit=False))[fit, b]
    reasons = []
    if not mar:
        idx = prob.sample_index(prob.candidates[fit])
        cs = [(c, prob.temps_all[k]) for i in idx for k in np.flatnonzero(t_mask) for c in prob.crit[i][k]
              if exclusion_zone_rpm(c, prob.margin_pct)[0] <= prob.bins[b] <= exclusion_zone_rpm(c, prob.margin_pct)[1]]
        if cs:
            c, T = min(cs, key=lambda x: abs(x[0].speed_rpm - prob.bins[b]))
            reasons.append(f"critical_speed_margin ({c.speed_rpm:.0f} rpm, {c.mode}, AF {c.amplification_factor:.1f}, "
                           f"at {T:g} K)")
        else:
            reasons.append("critical_speed_margin")
    if not vib:
        reasons.append("vibration_limit")
    return " + ".join(reasons) or "none: with a required range the window maximises the smaller margin around it"


def _fit_binding(cand: FitCandidate, listing) -> str | None:
    """What stops a tighter fit than the chosen one: the next candidate whose band reaches
    lower (tighter at the cold end), and why it is not admissible."""
    lo = cand.initial_band_mm[0]
    tighter = [(c, a, info) for c, a, info in listing if c.initial_band_mm[0] < lo - 1e-9]
    if not tighter:
        return "tightest fit offered (ISO classes shipped)"
    c, a, info = max(tighter, key=lambda x: x[0].initial_band_mm[0])
    if not a:
        return f"fit: {', '.join(info[1])} of the next tighter fit ({c.fit.label})"
    return None


def _holds_up_to(model, prob: Problem, crossings, cand: FitCandidate, window, t_max: float, req, rv) -> float:
    """The highest temperature up to which the window still holds for every clearance of
    the fit's band (and the fit stays admissible), searched above ``t_max`` in steps of
    ``hold_search_step_K``: a small map of the fit's own clearances at those temperatures."""
    above = [T for T in _grid(t_max, rv.domain_max_temperature_K, req.hold_search_step_K) if T > t_max + 1e-9]
    if not above:
        return float(t_max)
    samples = np.asarray(cand.samples_mm)
    temps = np.asarray(above)
    vm = vibration_map(model, samples, prob.fine, temps, req.confidence)
    crit = [[critical_speeds_at(prob.params, crossings, float(clearance_at_mm(prob.params, c0, T)), prob.fine,
                                vm.median_mm_s[i, :, k]) for k, T in enumerate(temps)] for i, c0 in enumerate(samples)]
    small = Problem(prob.params, [FitCandidate(cand.fit, cand.initial_band_mm, tuple(samples))], samples, prob.fine,
                    prob.bins, temps, vm, prob.criterion, crit, prob.margin_pct, prob.step)
    i, j = window
    held = float(t_max)
    for k, T in enumerate(temps):
        mask = np.zeros(len(temps), bool)
        mask[k] = True
        if not admissibility(prob.params, cand, np.concatenate([prob.temps_all, temps[:k + 1]]), req)[0]:
            break
        if not small.bin_ok(small.fine_ok(mask))[0, i:j + 1].all():
            break
        held = float(T)
    return held


def _describe(prob: Problem, design: Solution, t_mask, listing, admissible, adm_info, rejected, req, rv, bands,
              binding, relaxation, feasible_full, trust, model, holds_up_to) -> dict:
    t_lo, t_hi = rv.temperature_range_K
    candidates = prob.candidates
    base = {
        "feasible": bool(feasible_full), "temperature_range_K": [t_lo, t_hi], "speed_range_rpm": list(rv.speed_range_rpm),
        "required_speed_rpm": list(rv.required_speed_rpm) if rv.required_speed_rpm else None,
        "assembly_temperature_K": float(req.assembly_temperature_K), "confidence": req.confidence,
        "vibration_criterion": prob.criterion.to_dict(), "request": _jsonable(asdict(req)),
        "temperature_bands": bands, "relaxation": relaxation, "rejected_fits": rejected,
        "model": {"kind": model.kind, "training_rows": int(model.n_train_),
                  "code_version": getattr(model, "card_", {}).get("code_version"), **trust},
        "grid": {"speed_bins_rpm": prob.bins.tolist(), "temperatures_K": prob.temps_all.tolist(),
                 "sample_clearances_mm": prob.sample_clearances.tolist()},
        "candidate_fits": [{"fit": c.fit.label, "bore": c.fit.bore_class, "ring": c.fit.ring_class,
                            "assembly_band_mm": list(c.fit.assembly_band_mm), "initial_band_mm": list(c.initial_band_mm),
                            "admissible": bool(a), "why_not": ", ".join(info[1]), **info[2]}
                           for c, a, info in listing],
    }
    if not design.feasible:
        base.update({"initial_clearance_mm": None, "speed_window_rpm": None, "max_temperature_K": None,
                     "critical_speeds_rpm": [], "predicted_max_vibration_mm_s": None, "iso_fit": None,
                     "clearance_band_mm": None, "binding_constraints": binding})
        if bands and admissible.any():
            f = _best_partial(prob, admissible, t_mask)
            base.update(_fit_keys(prob, candidates[f], req, t_lo, t_hi))
        base["recommendation"] = _sentence(base)
        return base
    f, (i, j) = design.clearance_index, design.window
    cand = candidates[f]
    lo_rpm, hi_rpm = _window_rpm(prob, (i, j))
    idx = prob.sample_index(cand)
    sel = (prob.fine >= lo_rpm) & (prob.fine <= hi_rpm)
    med = prob.vmap.median_mm_s[idx][:, sel][:, :, t_mask]
    up = prob.vmap.upper_mm_s[idx][:, sel][:, :, t_mask]
    # highest temperature the window holds (fit admissible, window usable) from T_min up
    t_hold = holds_up_to(cand, (i, j), float(prob.temps_all[t_mask][-1]))
    crit_rows, margins = [], []
    seen = set()
    for k in np.flatnonzero(t_mask):
        for s in idx:
            for cs in prob.crit[s][k]:
                key = (float(prob.temps_all[k]), round(cs.speed_rpm), cs.mode)
                if key in seen:
                    continue
                seen.add(key)
                below = cs.speed_rpm < lo_rpm
                need = req.margin_pct if req.margin_pct is not None else api684_margin_pct(cs.amplification_factor, below)
                actual = (lo_rpm / cs.speed_rpm - 1) * 100 if below else (1 - hi_rpm / cs.speed_rpm) * 100
                crit_rows.append({"temperature_K": key[0], **cs.to_dict()})
                margins.append({"temperature_K": key[0], "critical_speed_rpm": cs.speed_rpm, "mode": cs.mode,
                                "side": "below window" if below else "above window",
                                "required_margin_pct": round(need, 1), "actual_margin_pct": round(actual, 1)})
    if feasible_full:
        binding = []
        fb = _fit_binding(cand, listing)
        if fb:
            binding.append(fb)
        binding.append("window low edge: " + _edge_reason(prob, f, t_mask, i - 1, "low"))
        binding.append("window high edge: " + _edge_reason(prob, f, t_mask, j + 1, "high"))
    base.update({
        **_fit_keys(prob, cand, req, float(prob.temps_all[t_mask][0]), float(prob.temps_all[t_mask][-1])),
        "speed_window_rpm": [lo_rpm, hi_rpm],
        "design_temperature_range_K": [float(prob.temps_all[t_mask][0]), float(prob.temps_all[t_mask][-1])],
        "max_temperature_K": t_hold,
        "critical_speeds_rpm": crit_rows,
        "separation_margins": margins,
        "predicted_max_vibration_mm_s": float(med.max()),
        "predicted_max_upper_mm_s": float(up.max()),
        "vibration_limit_in_window_mm_s": [float(x) for x in prob.criterion.limits([lo_rpm, hi_rpm])],
        "binding_constraints": binding,
        "in_domain": bool(prob.vmap.in_domain[idx][:, sel][:, :, t_mask].all()),
    })
    base["recommendation"] = _sentence(base)
    return base


def _fit_keys(prob: Problem, cand: FitCandidate, req, t_min, t_max) -> dict:
    """The fit's contract keys: δ0 (mm at T0), the ISO classes, the clearance bands, the
    fit table (stresses and internal-clearance loss at T_min / assembly / T_max)."""
    p = prob.params
    lo, hi = cand.initial_band_mm

    def band(T):
        return {"low": round(float(clearance_at_mm(p, lo, T)), 6), "high": round(float(clearance_at_mm(p, hi, T)), 6)}

    rows = []
    for label, T in (("T_min", t_min), ("assembly", req.assembly_temperature_K), ("T_max", t_max)):
        tight = fit_state(p, lo, [T])
        rows.append({"where": label, "temperature_K": float(T), **{f"clearance_{k}_mm": v for k, v in band(T).items()},
                     "ring_compressive_stress_MPa": tight["ring_compressive_stress_MPa"],
                     "pedestal_von_mises_MPa": tight["pedestal_von_mises_MPa"],
                     "internal_clearance_loss_um": tight["internal_clearance_loss_um"]})
    return {"initial_clearance_mm": round(cand.nominal_initial_mm, 6), "initial_clearance_band_mm": [round(lo, 6),
                                                                                              round(hi, 6)],
            "iso_fit": cand.fit.to_dict(),
            "assembly_clearance_mm": round(cand.fit.nominal_mm, 6),
            "clearance_band_mm": {"assembly": band(req.assembly_temperature_K), "T_min": band(t_min), "T_max": band(t_max)},
            "fit_table": rows}


def _diagnose(prob: Problem, admissible, adm_info, t_req, required, req):
    """Why no single window serves the whole range, and the best relaxed design
    (``adm_info``: the admissibility of every candidate fit, for the reasons)."""
    binding = []
    if not admissible.any():
        binding.append("fit_admissibility (" + "; ".join(sorted({w for a in adm_info for w in a[1]})) + ")")
        return binding, {}, Solution(False, None, None, -np.inf), t_req
    vib_only = prob.bin_ok(prob.fine_ok(t_req, use_margin=False)) & admissible[:, None]
    marg_only = prob.bin_ok(prob.fine_ok(t_req, use_limit=False)) & admissible[:, None]
    both = prob.bin_ok(prob.fine_ok(t_req)) & admissible[:, None]
    if not vib_only.any():
        binding.append("vibration_limit")
    if not marg_only.any():
        binding.append("critical_speed_margin")
    if vib_only.any() and marg_only.any() and not both.any():
        binding.append("vibration_limit + critical_speed_margin together")
    if required is not None and both.any():
        binding.append("required_speed_range")
    relax: dict = {}
    design, t_design = Solution(False, None, None, -np.inf), t_req
    if required is not None and both.any():
        free = solve_milp(prob.bin_ok(prob.fine_ok(t_req)), admissible, prob.bin_cost(t_req), None)
        if free.feasible:
            relax["widest_window_without_required_range_rpm"] = _window_rpm(prob, free.window)
            relax["relaxed_by"] = "required speed range dropped"
            return binding, relax, free, t_req
    # highest T_max with one window (and the fit admissible up to it)
    best_t = None
    for k in np.flatnonzero(t_req):
        mask = t_req & (prob.temps_all <= prob.temps_all[k] + 1e-9)
        adm_k = np.array([admissibility(prob.params, c, prob.temps_all[mask], req)[0] for c in prob.candidates])
        s = solve_brute_force(prob.bin_ok(prob.fine_ok(mask)), adm_k, prob.bin_cost(mask), required)
        if not s.feasible:
            break
        best_t, design, t_design = float(prob.temps_all[k]), s, mask
    relax["highest_feasible_T_max_K"] = best_t
    if best_t is not None:
        relax["relaxed_by"] = f"T_max lowered to {best_t:g} K"
    # the smallest criterion value that admits a window at all (margins kept): the same
    # search as the limit-sensitivity table, so the two always agree
    relax["lowest_workable_criterion"] = _lowest_workable(prob, admissible, t_req)
    return binding, relax, design, t_design


def _lowest_workable(prob: Problem, admissible, t_req) -> float | None:
    """Smallest criterion value (ratio or mm/s) for which a window of ≥ 1 bin exists."""
    marg = prob.bin_ok(prob.fine_ok(t_req, use_limit=False)) & admissible[:, None]
    if not marg.any():
        return None
    idx = np.searchsorted(prob.fine, prob.bins)
    lim = prob.criterion.limits(prob.bins)
    need = np.full(marg.shape, np.inf)
    for f, c in enumerate(prob.candidates):
        if not admissible[f]:
            continue
        s = prob.sample_index(c)
        up = prob.vmap.upper_mm_s[s][:, idx][:, :, t_req].max(axis=(0, 2))
        need[f] = np.where(marg[f], up / lim * prob.criterion.value, np.inf)
    return float(np.min(need))


def _limit_sensitivity(prob: Problem, admissible, t_req, criterion: Criterion, factors=(0.5, 1.0, 2.0, 5.0)) -> list[dict]:
    """The best single window for a few multiples of the criterion (same map, brute force)."""
    rows = []
    for f in factors:
        crit = criterion.with_value(criterion.value * f)
        sol = solve_brute_force(prob.bin_ok(prob.fine_ok(t_req, crit)), admissible, prob.bin_cost(t_req))
        row = {"criterion_value": round(crit.value, 3), "kind": crit.kind, "feasible": sol.feasible}
        if sol.feasible:
            lo, hi = _window_rpm(prob, sol.window)
            row.update(fit=prob.candidates[sol.clearance_index].fit.label, speed_window_rpm=[lo, hi], width_rpm=hi - lo)
        rows.append(row)
    return rows


def _jsonable(d):
    import json

    return json.loads(json.dumps(d, default=lambda o: list(o) if isinstance(o, tuple) else str(o)))


def _fmt_rpm(w) -> str:
    return f"{w[0]:.0f}–{w[1]:.0f} rpm"


def _sentence(out: dict) -> str:
    """The one-sentence recommendation; an ungated surrogate's advice says so first."""
    m = out.get("model") or {}
    if m.get("gates_passed") is False:
        return (f"UNGATED SURROGATE ({m.get('gate_status')}: {'; '.join(m.get('gate_failures') or [])}) — "
                "not a recommendation to sign: " + _sentence_body(out))
    return _sentence_body(out)


def _sentence_body(out: dict) -> str:
    t_lo, t_hi = out["temperature_range_K"]
    crit = out["vibration_criterion"]["description"]
    fit = out.get("iso_fit")
    fit_txt = ""
    if fit:
        b = out["clearance_band_mm"]["assembly"]
        fit_txt = (f"machine the fit as {fit['label']} at {out['assembly_temperature_K']:g} K "
                   f"(clearance {b['low']:.3f}…{b['high']:.3f} mm; δ0 = {out['initial_clearance_mm']:.3f} mm at "
                   f"100 K in the article's convention)")
    if out["feasible"] and out.get("speed_window_rpm"):
        w = out["speed_window_rpm"]
        return (f"For {t_lo:g}–{t_hi:g} K: {fit_txt} and run at {_fmt_rpm(w)}; predicted ring vibration ≤ "
                f"{out['predicted_max_upper_mm_s']:.3g} mm/s ({out['confidence']:.0%} upper bound; criterion {crit}); "
                f"the window holds up to {out['max_temperature_K']:g} K.")
    bands = out.get("temperature_bands") or []
    if fit and bands:
        parts = []
        for b in bands:
            w = b["speed_window_rpm"]
            run = f"run at {_fmt_rpm(w)}" if w else "no window"
            avoid = "; avoid " + " and ".join(_fmt_rpm(a) for a in b["avoid_rpm"]) if b["avoid_rpm"] else ""
            parts.append(f"{b['T_low_K']:g}–{b['T_high_K']:g} K: {run}{avoid}")
        return (f"NOT FEASIBLE as one window for {t_lo:g}–{t_hi:g} K (binding: {', '.join(out['binding_constraints'])}). "
                f"Best fit: {fit_txt}; windows per temperature band — " + "; ".join(parts) + ".")
    return (f"NOT FEASIBLE: no admissible fit and window for {t_lo:g}–{t_hi:g} K "
            f"(binding: {', '.join(out['binding_constraints'])}).")


def verify_with_highfi(advice: Advice, model, workers: int | None = None, sweep_step_rpm: float = 2000.0) -> dict:
    """Rerun the high-fidelity model at the window's corners (both band ends of the fit)
    and its worst point, and sweep it over the speed range at T_max; compare with the
    surrogate."""
    import pandas as pd

    from highfi.peaks import find_critical_speeds
    from highfi.sweep import RunSpec, run_many

    prob = advice.problem
    lo, hi = advice.speed_window_rpm
    t_lo, t_hi = advice.data["design_temperature_range_K"]
    c_lo, c_hi = advice.data["initial_clearance_band_mm"]
    c_mid = advice.initial_clearance_mm
    ci = [int(np.argmin(np.abs(prob.sample_clearances - c))) for c in (c_lo, c_hi)]
    sel = np.flatnonzero((prob.fine >= lo) & (prob.fine <= hi))
    tk = np.flatnonzero((prob.temps_all >= t_lo) & (prob.temps_all <= t_hi))
    sub = np.stack([prob.vmap.upper_mm_s[i][np.ix_(sel, tk)] for i in ci])
    w_c, i_s, i_t = np.unravel_index(int(np.argmax(sub)), sub.shape)
    worst = (float(prob.temps_all[tk[i_t]]), float(prob.fine[sel[i_s]]), float(prob.sample_clearances[ci[w_c]]))
    pts = list(dict.fromkeys([(t, n, c) for t in (t_lo, t_hi) for n in (lo, hi) for c in (c_lo, c_hi)] + [worst]))
    n_lo, n_hi = advice.data["speed_range_rpm"]
    sweep = list(np.arange(n_lo, n_hi + 1e-9, sweep_step_rpm))
    specs = [RunSpec(float(t), float(n), float(c)) for t, n, c in pts] + [RunSpec(float(t_hi), float(n), c_mid) for n in sweep]
    rows = run_many(model.params, specs, workers, progress=False)
    q = pd.DataFrame({"temperature_K": [s.temperature_K for s in specs], "speed_rpm": [s.speed_rpm for s in specs],
                      "initial_clearance_mm": [s.initial_clearance_mm for s in specs]})
    pred = model.predict_frame(q, advice.data["confidence"], warn=False)
    points = []
    for j, (t, n, c) in enumerate(pts):
        hf = rows[j].get("rms_velocity_mm_s", float("nan"))
        p = pred.iloc[j]
        points.append({"temperature_K": t, "speed_rpm": n, "initial_clearance_mm": c,
                       "role": "worst point" if (t, n, c) == worst else "window corner",
                       "highfi_mm_s": hf, "surrogate_mm_s": float(p.vibration_mm_s), "lower_mm_s": float(p.lower_mm_s),
                       "upper_mm_s": float(p.upper_mm_s), "inside_interval": bool(p.lower_mm_s <= hf <= p.upper_mm_s),
                       "limit_mm_s": float(prob.criterion.limits([n])[0]),
                       "within_limit": bool(hf <= prob.criterion.limits([n])[0]), "status": rows[j]["status"]})
    hf_curve = np.array([r.get("rms_velocity_mm_s", np.nan) for r in rows[len(pts):]])
    hf_crit = [cs.speed_rpm for cs in find_critical_speeds(sweep, hf_curve)] if len(sweep) >= 3 else []
    k_hi = int(np.argmin(np.abs(prob.temps_all - t_hi)))
    mid = int(np.argmin(np.abs(prob.sample_clearances - c_mid)))
    return {"points": points,
            "critical_speeds_at_T_max_rpm": {"highfi_sweep_peaks": hf_crit, "modal": [c.speed_rpm for c in prob.crit[mid][k_hi]],
                                             "sweep_step_rpm": sweep_step_rpm},
            "summary": {"points": len(points), "inside_interval": sum(p["inside_interval"] for p in points),
                        "within_limit": sum(p["within_limit"] for p in points)}}
