"""The design advice: initial clearance δ0 and operating speed window over a temperature
range, from the surrogate, δ(T), the Lamé stresses, critical speeds and the MILP.

    from advisor.advise import AdviceRequest, advise
    advice = advise(AdviceRequest(temperature_range_K=(100, 300)))
    advice["recommendation"]
"""
from __future__ import annotations

import json
import math
import time
from dataclasses import asdict, dataclass
from importlib.resources import files

import numpy as np

from highfi.params import ParameterError, check_range
from highfi.thermal import clearance_table

from .critical import critical_speeds_by_cell, exclusion_zone_rpm, api684_margin_pct, vibration_map
from .optimize import solve_brute_force, solve_milp

ARTICLE_INITIAL_CLEARANCE_MM = 0.003
#: Allowable |hoop stress| in the Si3N4 ring (MPa). *Assumed*: the lowest vendor flexural
#: strength, 689 MPa, over a safety factor of 4 for a brittle, Weibull-scattered ceramic.
#: No standard gives an allowable tensile stress for a ceramic ring (MODEL.md §6).
DEFAULT_HOOP_ALLOWABLE_MPA = 689.0 / 4.0
#: Allowable fit pressure on the pedestal bore (MPa). *Assumed*: a quarter of a typical
#: structural steel's yield strength (≈ 400 MPa).
DEFAULT_FIT_PRESSURE_ALLOWABLE_MPA = 100.0
#: Largest admissible diametral clearance at T_max (mm). *Assumed*: beyond 0.5 mm the ring
#: loses its guidance in a 75 mm bore (≈ the article's 600 K clearance, 0.385 mm, plus margin).
DEFAULT_MAX_FIT_CLEARANCE_MM = 0.5


def vibration_limits() -> dict:
    """The ISO 10816-3 / 20816-3 zone table shipped with the advisor (with its source)."""
    return json.loads((files("advisor") / "limits.json").read_text(encoding="utf-8"))


@dataclass(frozen=True)
class AdviceRequest:
    """What the designer asks (units in the names). ``None`` means the documented default."""

    temperature_range_K: tuple[float, float] = (100.0, 300.0)
    speed_range_rpm: tuple[float, float] = (9000.0, 40000.0)
    required_speed_rpm: tuple[float, float] | None = None
    vibration_limit_mm_s: float | None = None
    machine_class: str = "group1-flexible"
    zone_boundary: str = "B/C"
    confidence: float = 0.95
    margin_pct: float | None = None
    clearance_range_mm: tuple[float, float] | None = None
    clearance_step_mm: float = 0.01
    speed_step_rpm: float = 1000.0
    detection_step_rpm: float = 500.0
    temperature_step_K: float = 25.0
    #: Step of the temperatures above T_max checked for "the window holds up to" (K).
    hold_search_step_K: float = 50.0
    max_fit_clearance_mm: float = DEFAULT_MAX_FIT_CLEARANCE_MM
    hoop_stress_allowable_MPa: float = DEFAULT_HOOP_ALLOWABLE_MPA
    fit_pressure_allowable_MPa: float = DEFAULT_FIT_PRESSURE_ALLOWABLE_MPA

    def limit(self) -> tuple[float, str]:
        """The vibration limit (mm/s) and where it comes from."""
        if self.vibration_limit_mm_s is not None:
            return check_range("vibration_limit_mm_s", self.vibration_limit_mm_s, 0.0, 1e4, low_inclusive=False,
                               unit="mm/s"), "user"
        table = vibration_limits()
        if self.machine_class not in table["classes"]:
            raise ParameterError(f"machine_class {self.machine_class!r} unknown; allowed: {', '.join(table['classes'])}")
        cls = table["classes"][self.machine_class]
        if self.zone_boundary not in ("A/B", "B/C", "C/D"):
            raise ParameterError(f"zone_boundary {self.zone_boundary!r}; allowed: A/B, B/C, C/D")
        return float(cls[self.zone_boundary]), f"ISO 10816-3 {self.machine_class} zone {self.zone_boundary}"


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


def validate(req: AdviceRequest, domain: dict) -> dict:
    """Check the request against itself and the surrogate's domain; return the resolved grid."""
    t_lo, t_hi = _pair("temperature_range_K", req.temperature_range_K, 20, 1000, "K")
    n_lo, n_hi = _pair("speed_range_rpm", req.speed_range_rpm, 0, 1e5, "rpm")
    if n_lo <= 0:
        raise ParameterError(f"speed_range_rpm low = {n_lo:g} rpm must be > 0")
    dT, dN, dC = domain["temperature_K"], domain["speed_rpm"], domain["initial_clearance_mm"]
    if t_lo < dT[0] - 1e-9 or t_hi > dT[1] + 1e-9:
        raise ParameterError(f"temperature_range_K ({t_lo:g}, {t_hi:g}) must lie inside the surrogate's training "
                             f"domain [{dT[0]:.4g}, {dT[1]:.4g}] K")
    if n_lo < dN[0] - 1e-6 or n_hi > dN[1] + 1e-6:
        raise ParameterError(f"speed_range_rpm ({n_lo:g}, {n_hi:g}) must lie inside the surrogate's training "
                             f"domain [{dN[0]:.6g}, {dN[1]:.6g}] rpm")
    c_lo, c_hi = (dC if req.clearance_range_mm is None else _pair("clearance_range_mm", req.clearance_range_mm, -1, 2, "mm"))
    if c_lo < dC[0] - 1e-9 or c_hi > dC[1] + 1e-9:
        raise ParameterError(f"clearance_range_mm ({c_lo:g}, {c_hi:g}) must lie inside the surrogate's domain "
                             f"[{dC[0]:.4g}, {dC[1]:.4g}] mm")
    check_range("confidence", req.confidence, 0.5, 0.999)
    for name in ("clearance_step_mm", "speed_step_rpm", "detection_step_rpm", "temperature_step_K", "hold_search_step_K",
                 "max_fit_clearance_mm",
                 "hoop_stress_allowable_MPa", "fit_pressure_allowable_MPa"):
        check_range(name, getattr(req, name), 0.0, None, low_inclusive=False)
    if req.margin_pct is not None:
        check_range("margin_pct", req.margin_pct, 0.0, 50.0)
    required = None
    if req.required_speed_rpm is not None:
        required = _pair("required_speed_rpm", req.required_speed_rpm, 0, 1e5, "rpm")
        if required[0] < n_lo or required[1] > n_hi:
            raise ParameterError(f"required_speed_rpm {required} must lie inside speed_range_rpm ({n_lo:g}, {n_hi:g})")
    limit, source = req.limit()
    return {"T": (t_lo, t_hi), "N": (n_lo, n_hi), "C": (c_lo, c_hi), "T_domain_max": dT[1], "required": required,
            "limit": limit, "limit_source": source}


def _grid(lo, hi, step, extra=()):
    n = max(int(math.floor((hi - lo) / step + 1e-9)), 0)
    g = lo + step * np.arange(n + 1)
    if hi - g[-1] > 1e-9 * max(abs(hi), 1):
        g = np.append(g, hi)
    for x in extra:
        if lo - 1e-12 <= x <= hi + 1e-12:
            g = np.append(g, x)
    return np.unique(np.round(g, 9))


def admissible_clearances(params, clearances_mm, temps_K, req: AdviceRequest) -> tuple[np.ndarray, list[str]]:
    """Per initial clearance: whether the fit is admissible at every temperature, and why not."""
    ok, why = [], []
    for c in clearances_mm:
        tab = clearance_table(temps_K, params, c)
        reasons = []
        if tab.clearance_m.max() * 1e3 > req.max_fit_clearance_mm:
            reasons.append("max_fit_clearance")
        if np.abs(tab.fit.ring_hoop_stress_Pa).max() * 1e-6 > req.hoop_stress_allowable_MPa:
            reasons.append("ring_hoop_stress")
        if tab.fit.fit_pressure_Pa.max() * 1e-6 > req.fit_pressure_allowable_MPa:
            reasons.append("fit_pressure")
        ok.append(not reasons)
        why.append(",".join(reasons))
    return np.array(ok), why


@dataclass
class _Problem:
    clearances: np.ndarray
    fine: np.ndarray
    bins: np.ndarray
    temps_all: np.ndarray
    vmap: object
    crit: list
    limit: float
    margin_pct: float | None
    step: float

    def __post_init__(self) -> None:
        # [c, f, t]: outside every critical speed's exclusion zone at that temperature;
        # computed once, every temperature range below is an AND over its slice
        self.clear_of_criticals = np.ones(self.vmap.upper_mm_s.shape, bool)
        for i in range(len(self.clearances)):
            for k in range(len(self.temps_all)):
                for cs in self.crit[i][k]:
                    lo, hi = exclusion_zone_rpm(cs, self.margin_pct)
                    self.clear_of_criticals[i, :, k] &= ~((self.fine >= lo) & (self.fine <= hi))

    def fine_ok(self, t_mask: np.ndarray, use_limit: bool = True, use_margin: bool = True) -> np.ndarray:
        """[c, f] usable at every temperature selected by ``t_mask``."""
        ok = np.ones((len(self.clearances), len(self.fine)), bool)
        if use_limit:
            ok &= np.all(self.vmap.upper_mm_s[:, :, t_mask] <= self.limit, axis=2)
        if use_margin:
            ok &= np.all(self.clear_of_criticals[:, :, t_mask], axis=2)
        return ok

    def bin_ok(self, fine_ok: np.ndarray) -> np.ndarray:
        """A bin is usable if every fine speed within ± half a bin step is."""
        out = np.zeros((len(self.clearances), len(self.bins)), bool)
        for s, centre in enumerate(self.bins):
            sel = (self.fine >= centre - self.step / 2 - 1e-9) & (self.fine <= centre + self.step / 2 + 1e-9)
            out[:, s] = fine_ok[:, sel].all(axis=1)
        return out

    def bin_cost(self, t_mask) -> np.ndarray:
        idx = np.searchsorted(self.fine, self.bins)
        return np.max(self.vmap.upper_mm_s[:, idx][:, :, t_mask], axis=2)


def advise(req: AdviceRequest | None = None, model=None, verify: bool = False) -> dict:
    """Recommend δ0 and a speed window (JSON-ready dict; keys of DESIGN.md + details)."""
    from surrogate.persist import load_reference

    t0 = time.perf_counter()
    req = req or AdviceRequest()
    model = model or load_reference()
    g = validate(req, model.domain_bounds())
    (t_lo, t_hi), (n_lo, n_hi), (c_lo, c_hi) = g["T"], g["N"], g["C"]
    clearances = _grid(c_lo, c_hi, req.clearance_step_mm, extra=(ARTICLE_INITIAL_CLEARANCE_MM,))
    temps_all = np.unique(np.concatenate([_grid(t_lo, t_hi, req.temperature_step_K),
                                          _grid(t_hi, g["T_domain_max"], req.hold_search_step_K)]))
    t_req = temps_all <= t_hi + 1e-9
    bins = _grid(n_lo, n_hi, req.speed_step_rpm)
    fine = _grid(n_lo, n_hi, req.detection_step_rpm, extra=tuple(bins))
    vmap = vibration_map(model, clearances, fine, temps_all, req.confidence)
    crit = critical_speeds_by_cell(vmap)
    prob = _Problem(clearances, fine, bins, temps_all, vmap, crit, g["limit"], req.margin_pct, req.speed_step_rpm)
    admissible, adm_why = admissible_clearances(model.params, clearances, temps_all[t_req], req)
    ok = prob.bin_ok(prob.fine_ok(t_req))
    cost = prob.bin_cost(t_req)
    required = None
    if g["required"] is not None:
        a = int(np.searchsorted(bins, g["required"][0] - req.speed_step_rpm / 2 + 1e-9))
        b = int(np.searchsorted(bins, g["required"][1] + req.speed_step_rpm / 2 - 1e-9) - 1)
        required = (max(a, 0), min(max(b, a), len(bins) - 1))
    sol = solve_milp(ok, admissible, cost, required)
    out = {
        "feasible": sol.feasible, "vibration_limit_mm_s": g["limit"], "limit_source": g["limit_source"],
        "confidence": req.confidence, "temperature_range_K": [t_lo, t_hi], "speed_range_rpm": [n_lo, n_hi],
        "required_speed_rpm": list(g["required"]) if g["required"] else None, "request": _jsonable(asdict(req)),
        "grid": {"clearances_mm": clearances.tolist(), "speed_bins_rpm": bins.tolist(),
                 "detection_step_rpm": req.detection_step_rpm, "temperatures_K": temps_all.tolist()},
        "model": {"kind": model.kind, "training_rows": int(model.n_train_),
                  "code_version": getattr(model, "card_", {}).get("code_version")},
    }
    design = sol
    if not sol.feasible:
        out["binding_constraints"], out["relaxation"] = _diagnose(prob, ok, admissible, adm_why, t_req, required, g,
                                                                  model.params, req)
        relaxed_t = out["relaxation"].get("highest_feasible_T_max_K")
        t_req_design, adm_design = t_req, admissible
        if required is not None and "widest_window_without_required_range_rpm" in out["relaxation"]:
            design = solve_milp(ok, admissible, cost, None)  # the required range binds: drop it
            out["relaxed_by"] = "required speed range dropped"
        elif relaxed_t is not None:
            mask = temps_all <= relaxed_t + 1e-9
            adm_design = admissible_clearances(model.params, clearances, temps_all[mask], req)[0]
            design = solve_milp(prob.bin_ok(prob.fine_ok(mask)), adm_design, prob.bin_cost(mask), required)
            t_req_design = mask
            out["relaxed_by"] = f"T_max lowered to {relaxed_t:g} K"
    else:
        out["binding_constraints"] = []
        t_req_design, adm_design = t_req, admissible
    if design.feasible:
        out.update(_describe(prob, design, t_req_design, adm_design, model, req))
    else:
        out.update({"initial_clearance_mm": None, "speed_window_rpm": None, "max_temperature_K": None,
                    "critical_speeds_rpm": [], "predicted_max_vibration_mm_s": None})
    out["article_design"] = _article_design(prob, ok, admissible, t_req, clearances)
    out["limit_sensitivity"] = _limit_sensitivity(prob, admissible, t_req, g["limit"])
    out["recommendation"] = _sentence(out, t_hi)
    out["solve_seconds"] = round(time.perf_counter() - t0, 3)
    out["_plot"] = {"vmap": vmap, "prob": prob}
    if verify and design.feasible:
        out["verification"] = verify_with_highfi(out, model)
    return out


def _jsonable(d):
    return json.loads(json.dumps(d, default=lambda o: list(o) if isinstance(o, tuple) else str(o)))


def _window_holds(prob: _Problem, c: int, window, t_index: int) -> bool:
    mask = np.zeros(len(prob.temps_all), bool)
    mask[t_index] = True
    ok = prob.bin_ok(prob.fine_ok(mask))
    return bool(ok[c, window[0]:window[1] + 1].all())


def _describe(prob: _Problem, sol, t_mask, admissible, model, req) -> dict:
    c, (i, j) = sol.clearance_index, sol.window
    v = prob.vmap
    ok_req = prob.bin_ok(prob.fine_ok(t_mask))
    # manufacturing band: neighbouring clearances that keep the same window feasible
    lo_c = hi_c = c
    while lo_c - 1 >= 0 and admissible[lo_c - 1] and ok_req[lo_c - 1, i:j + 1].all():
        lo_c -= 1
    while hi_c + 1 < len(prob.clearances) and admissible[hi_c + 1] and ok_req[hi_c + 1, i:j + 1].all():
        hi_c += 1
    # highest temperature the window holds: every temperature from T_min up to it keeps
    # the window usable and the fit admissible
    t_hold = None
    for k, T in enumerate(prob.temps_all):
        fit_ok = admissible_clearances(model.params, prob.clearances[c:c + 1], prob.temps_all[:k + 1], req)[0][0]
        if not (fit_ok and _window_holds(prob, c, (i, j), k)):
            break
        t_hold = float(T)
    lo_rpm, hi_rpm = float(prob.bins[i]), float(prob.bins[j])
    sel = (prob.fine >= lo_rpm) & (prob.fine <= hi_rpm)
    med = v.median_mm_s[c][np.ix_(sel, t_mask)]
    up = v.upper_mm_s[c][np.ix_(sel, t_mask)]
    crit_rows, margins = [], []
    for k in np.flatnonzero(t_mask):
        for cs in prob.crit[c][k]:
            below = cs.speed_rpm < lo_rpm
            need = req.margin_pct if req.margin_pct is not None else api684_margin_pct(cs.amplification_factor, below)
            actual = (lo_rpm / cs.speed_rpm - 1) * 100 if below else (1 - hi_rpm / cs.speed_rpm) * 100
            crit_rows.append({"temperature_K": float(prob.temps_all[k]), "speed_rpm": cs.speed_rpm,
                              "amplification_factor": round(cs.amplification_factor, 2),
                              "amplitude_mm_s": round(cs.amplitude_mm_s, 2)})
            margins.append({"temperature_K": float(prob.temps_all[k]), "critical_speed_rpm": cs.speed_rpm,
                            "side": "below window" if below else "above window",
                            "required_margin_pct": round(need, 1), "actual_margin_pct": round(actual, 1)})
    tab = clearance_table(prob.temps_all[t_mask], model.params, float(prob.clearances[c])).to_records()
    return {
        "initial_clearance_mm": float(prob.clearances[c]),
        "initial_clearance_band_mm": [float(prob.clearances[lo_c]), float(prob.clearances[hi_c])],
        "speed_window_rpm": [lo_rpm, hi_rpm],
        "design_temperature_range_K": [float(prob.temps_all[t_mask][0]), float(prob.temps_all[t_mask][-1])],
        "max_temperature_K": t_hold,
        "critical_speeds_rpm": crit_rows,
        "separation_margins": margins,
        "predicted_max_vibration_mm_s": float(med.max()),
        "predicted_max_upper_mm_s": float(up.max()),
        "fit_clearance_table": tab,
    }


def _diagnose(prob, ok, admissible, adm_why, t_req, required, g, params, req) -> tuple[list[str], dict]:
    binding = []
    if not admissible.any():
        binding.append("fit_admissibility (" + "; ".join(sorted({w for w in adm_why if w})) + ")")
    vib_only = prob.bin_ok(prob.fine_ok(t_req, use_margin=False)) & admissible[:, None]
    marg_only = prob.bin_ok(prob.fine_ok(t_req, use_limit=False)) & admissible[:, None]
    if admissible.any() and not vib_only.any():
        binding.append("vibration_limit")
    if admissible.any() and not marg_only.any():
        binding.append("critical_speed_margin")
    if admissible.any() and vib_only.any() and marg_only.any() and not (ok & admissible[:, None]).any():
        binding.append("vibration_limit + critical_speed_margin together")
    if required is not None and (ok & admissible[:, None]).any():
        binding.append("required_speed_range")
    relax: dict = {}
    # highest T_max that works (brute force: exact, fast on these grids)
    # (with the required range, if any, and the admissibility of each shorter range)
    best_t = None
    for k in range(len(prob.temps_all)):
        mask = prob.temps_all <= prob.temps_all[k] + 1e-9
        adm_k = admissible_clearances(params, prob.clearances, prob.temps_all[mask], req)[0]
        if solve_brute_force(prob.bin_ok(prob.fine_ok(mask)), adm_k, prob.bin_cost(mask), required).feasible:
            best_t = float(prob.temps_all[k])
        else:
            break
    relax["highest_feasible_T_max_K"] = best_t
    # the vibration limit that would admit at least one bin (margins kept)
    if marg_only.any():
        cost = prob.bin_cost(t_req)
        relax["lowest_workable_vibration_limit_mm_s"] = float(np.min(np.where(marg_only, cost, np.inf)))
    if required is not None:
        free = solve_brute_force(ok, admissible, prob.bin_cost(t_req))
        if free.feasible:
            relax["widest_window_without_required_range_rpm"] = [float(prob.bins[free.window[0]]),
                                                                float(prob.bins[free.window[1]])]
    return binding, relax


def _article_design(prob, ok, admissible, t_req, clearances) -> dict:
    c = int(np.argmin(np.abs(clearances - ARTICLE_INITIAL_CLEARANCE_MM)))
    only = np.zeros_like(admissible)
    only[c] = admissible[c]
    sol = solve_brute_force(ok, only, prob.bin_cost(t_req))
    res = {"initial_clearance_mm": float(clearances[c]), "feasible": sol.feasible}
    if sol.feasible:
        res["speed_window_rpm"] = [float(prob.bins[sol.window[0]]), float(prob.bins[sol.window[1]])]
        res["width_rpm"] = res["speed_window_rpm"][1] - res["speed_window_rpm"][0]
    return res


def _limit_sensitivity(prob: _Problem, admissible, t_req, limit: float, factors=(1.0, 2.0, 5.0, 10.0)) -> list[dict]:
    """The best design for a few multiples of the vibration limit (same map, brute force):
    how much window a looser limit buys."""
    rows = []
    saved = prob.limit
    try:
        for f in factors:
            prob.limit = limit * f
            sol = solve_brute_force(prob.bin_ok(prob.fine_ok(t_req)), admissible, prob.bin_cost(t_req))
            row = {"vibration_limit_mm_s": round(limit * f, 3), "feasible": sol.feasible}
            if sol.feasible:
                lo, hi = float(prob.bins[sol.window[0]]), float(prob.bins[sol.window[1]])
                row.update(initial_clearance_mm=float(prob.clearances[sol.clearance_index]), speed_window_rpm=[lo, hi],
                           width_rpm=hi - lo)
            rows.append(row)
    finally:
        prob.limit = saved
    return rows


def _sentence(out: dict, t_hi: float) -> str:
    lim = out["vibration_limit_mm_s"]
    if out.get("speed_window_rpm") is None:
        return (f"No initial clearance keeps the outer ring under {lim:g} mm/s anywhere in "
                f"{out['speed_range_rpm'][0]:g}–{out['speed_range_rpm'][1]:g} rpm from {out['temperature_range_K'][0]:g} K: "
                f"binding: {', '.join(out['binding_constraints'])}.")
    w = out["speed_window_rpm"]
    run = (f"run between {w[0]:.0f} and {w[1]:.0f} rpm" if w[1] > w[0]
           else f"run only near {w[0]:.0f} rpm (a single {out['grid']['speed_bins_rpm'][1] - out['grid']['speed_bins_rpm'][0]:.0f}"
                f" rpm bin: the limit leaves no wider window)")
    core = (f"give the outer ring an initial fit clearance of {out['initial_clearance_mm']:.3f} mm "
            f"(band {out['initial_clearance_band_mm'][0]:.3f}…{out['initial_clearance_band_mm'][1]:.3f} mm) and {run}")
    holds = out["max_temperature_K"]
    if out["feasible"]:
        return (f"For {out['temperature_range_K'][0]:g}–{t_hi:g} K: {core}; predicted vibration ≤ "
                f"{out['predicted_max_upper_mm_s']:.3g} mm/s ({out['confidence']:.0%} upper bound, limit {lim:g} mm/s); "
                f"the window holds up to {holds:g} K.")
    how = out.get("relaxed_by", "relaxed")
    return (f"No design meets {lim:g} mm/s up to {t_hi:g} K (binding: {', '.join(out['binding_constraints'])}). "
            f"Best relaxed design ({how}), valid up to {holds:g} K: {core}.")


def verify_with_highfi(out: dict, model, workers: int | None = None, sweep_step_rpm: float = 2000.0) -> dict:
    """Rerun the high-fidelity model at the window's corners and its worst point, and sweep
    it over the speed range at T_max to confirm the critical speeds; compare with the surrogate."""
    import pandas as pd

    from highfi.peaks import find_critical_speeds
    from highfi.sweep import RunSpec, run_many

    c = out["initial_clearance_mm"]
    lo, hi = out["speed_window_rpm"]
    t_lo, t_hi = out["design_temperature_range_K"]
    prob, vmap = out["_plot"]["prob"], out["_plot"]["vmap"]
    ci = int(np.argmin(np.abs(prob.clearances - c)))
    sel = np.flatnonzero((prob.fine >= lo) & (prob.fine <= hi))
    tk = np.flatnonzero((prob.temps_all >= t_lo) & (prob.temps_all <= t_hi))
    sub = vmap.upper_mm_s[ci][np.ix_(sel, tk)]
    i, k = np.unravel_index(int(np.argmax(sub)), sub.shape)
    worst = (float(prob.temps_all[tk[k]]), float(prob.fine[sel[i]]))
    pts = list(dict.fromkeys([(t_lo, lo), (t_lo, hi), (t_hi, lo), (t_hi, hi), worst]))
    n_lo, n_hi = out["speed_range_rpm"]
    sweep = list(np.arange(n_lo, n_hi + 1e-9, sweep_step_rpm))
    specs = [RunSpec(float(t), float(n), c) for t, n in pts] + [RunSpec(float(t_hi), float(n), c) for n in sweep]
    rows = run_many(model.params, specs, workers, progress=False)
    q = pd.DataFrame({"temperature_K": [s.temperature_K for s in specs], "speed_rpm": [s.speed_rpm for s in specs],
                      "initial_clearance_mm": [c] * len(specs)})
    pred = model.predict_frame(q, out["confidence"], warn=False)
    points = []
    for j, (t, n) in enumerate(pts):
        hf = rows[j].get("rms_velocity_mm_s", float("nan"))
        p = pred.iloc[j]
        points.append({"temperature_K": t, "speed_rpm": n, "role": "worst point" if (t, n) == worst else "window corner",
                       "highfi_mm_s": hf, "surrogate_mm_s": float(p.vibration_mm_s), "lower_mm_s": float(p.lower_mm_s),
                       "upper_mm_s": float(p.upper_mm_s), "inside_interval": bool(p.lower_mm_s <= hf <= p.upper_mm_s),
                       "status": rows[j]["status"]})
    hf_curve = np.array([r.get("rms_velocity_mm_s", np.nan) for r in rows[len(pts):]])
    hf_crit = [cs.speed_rpm for cs in find_critical_speeds(sweep, hf_curve)] if len(sweep) >= 3 else []
    k_hi = int(np.argmin(np.abs(prob.temps_all - t_hi)))
    return {"points": points, "critical_speeds_at_T_max_rpm": {"highfi_sweep": hf_crit,
            "surrogate": [cs.speed_rpm for cs in prob.crit[ci][k_hi]], "sweep_step_rpm": sweep_step_rpm}}


def public(out: dict) -> dict:
    """The advice without the plotting internals (for JSON)."""
    return {k: v for k, v in out.items() if not k.startswith("_")}
