"""The one-sentence recommendation, from the advice's JSON keys."""
from __future__ import annotations


def fmt_rpm(w) -> str:
    """A speed window as "9000–14000 rpm"."""
    return f"{w[0]:.0f}–{w[1]:.0f} rpm"


def sentence(out: dict) -> str:
    """The one-sentence recommendation; an ungated surrogate's advice says so first."""
    m = out.get("model") or {}
    if m.get("gates_passed") is False:
        return (f"UNGATED SURROGATE ({m.get('gate_status')}: {'; '.join(m.get('gate_failures') or [])}) — "
                "not a recommendation to sign: " + sentence_body(out))
    return sentence_body(out)


def sentence_body(out: dict) -> str:
    """The recommendation proper: the fit, the window (or the bands), the criterion."""
    t_lo, t_hi = out["temperature_range_K"]
    crit = out["vibration_criterion"]["description"]
    fit = out.get("iso_fit")
    fit_txt = ""
    if fit:
        b = out["clearance_band_mm"]["assembly"]
        fit_txt = (f"machine the fit as {fit['label']} at {out['assembly_temperature_K']:g} K "
                   f"(clearance {b['low']:.3f}…{b['high']:.3f} mm; δ0 = {out['initial_clearance_mm']:.3f} mm at "
                   f"{out.get('initial_temperature_K', 100.0):g} K in the article's convention)")
    if out["feasible"] and out.get("speed_window_rpm"):
        w = out["speed_window_rpm"]
        return (f"For {t_lo:g}–{t_hi:g} K: {fit_txt} and run at {fmt_rpm(w)}; predicted ring vibration ≤ "
                f"{out['predicted_max_upper_mm_s']:.3g} mm/s ({out['confidence']:.0%} upper bound; criterion {crit}); "
                f"the window holds up to {out['max_temperature_K']:g} K.")
    bands = out.get("temperature_bands") or []
    if fit and bands:
        parts = []
        for b in bands:
            w = b["speed_window_rpm"]
            run = f"run at {fmt_rpm(w)}" if w else "no window"
            avoid = "; avoid " + " and ".join(fmt_rpm(a) for a in b["avoid_rpm"]) if b["avoid_rpm"] else ""
            parts.append(f"{b['T_low_K']:g}–{b['T_high_K']:g} K: {run}{avoid}")
        return (f"NOT FEASIBLE as one window for {t_lo:g}–{t_hi:g} K (binding: {', '.join(out['binding_constraints'])}). "
                f"Best fit: {fit_txt}; windows per temperature band — " + "; ".join(parts) + ".")
    return (f"NOT FEASIBLE: no admissible fit and window for {t_lo:g}–{t_hi:g} K "
            f"(binding: {', '.join(out['binding_constraints'])}).")
