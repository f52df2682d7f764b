"""Self-contained HTML recommendation report (figures embedded as base64 PNG)."""
from __future__ import annotations

import base64
import html
import io
from pathlib import Path

import numpy as np

from highfi.io import atomic_write_text


def _png(fig) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode()


def figures(advice: dict, model) -> dict[str, str]:
    """The report's figures as data URIs."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from highfi.thermal import clearance_table

    prob, vmap = advice["_plot"]["prob"], advice["_plot"]["vmap"]
    c_idx = 0
    if advice.get("initial_clearance_mm") is not None:
        c_idx = int(np.argmin(np.abs(prob.clearances - advice["initial_clearance_mm"])))
    out = {}
    # 1. vibration map (Campbell-style) with critical speeds and the window
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    Z = np.log10(np.clip(vmap.median_mm_s[c_idx].T, 1e-2, None))
    mesh = ax.pcolormesh(prob.fine, prob.temps_all, Z, shading="nearest", cmap="viridis")
    cb = fig.colorbar(mesh, ax=ax)
    cb.set_label("log10 RMS ring velocity (mm/s)")
    ax.contour(prob.fine, prob.temps_all, vmap.upper_mm_s[c_idx].T, levels=[advice["vibration_limit_mm_s"]],
               colors="w", linewidths=1.2, linestyles="--")
    for k, T in enumerate(prob.temps_all):
        for cs in prob.crit[c_idx][k]:
            ax.plot(cs.speed_rpm, T, "rx", ms=7, mew=2)
    if advice.get("speed_window_rpm"):
        lo, hi = advice["speed_window_rpm"]
        t_lo, t_hi = advice["design_temperature_range_K"]
        ax.add_patch(plt.Rectangle((lo, t_lo), max(hi - lo, 100), t_hi - t_lo, fill=False, ec="orange", lw=2.5))
    ax.set_xlabel("speed (rpm)")
    ax.set_ylabel("temperature (K)")
    ax.set_title(f"Vibration map at δ0 = {prob.clearances[c_idx]:.3f} mm (× critical speeds, -- limit, □ window)",
                 fontsize=9)
    fig.tight_layout()
    out["map"] = _png(fig)
    # 2. δ(T) for the recommendation and the article's design
    T = np.linspace(prob.temps_all[0], prob.temps_all[-1], 101)
    fig, ax = plt.subplots(figsize=(6, 3.8))
    for d0, lab in ((advice.get("initial_clearance_mm"), "recommended"), (0.003, "article (0.003 mm)")):
        if d0 is None:
            continue
        tab = clearance_table(T, model.params, d0)
        ax.plot(T, tab.clearance_m * 1e3, label=f"{lab}: δ0 = {d0:.3f} mm")
    ax.axhline(0, color="0.5", lw=0.6)
    ax.set_xlabel("temperature (K)")
    ax.set_ylabel("fit clearance δ(T) (mm)  (< 0: interference)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    out["clearance"] = _png(fig)
    # 3. vibration vs speed at T_min and T_max with intervals
    fig, ax = plt.subplots(figsize=(6.5, 4))
    t_range = advice.get("design_temperature_range_K") or advice["temperature_range_K"]
    for Tq in t_range:
        k = int(np.argmin(np.abs(prob.temps_all - Tq)))
        ax.plot(prob.fine, vmap.median_mm_s[c_idx, :, k], label=f"{prob.temps_all[k]:g} K")
        ax.fill_between(prob.fine, vmap.lower_mm_s[c_idx, :, k], vmap.upper_mm_s[c_idx, :, k], alpha=0.2)
    ax.axhline(advice["vibration_limit_mm_s"], color="r", ls="--", lw=1, label="limit")
    if advice.get("speed_window_rpm"):
        lo, hi = advice["speed_window_rpm"]
        ax.axvspan(lo, max(hi, lo + 100), color="orange", alpha=0.2, label="window")
    ax.set_yscale("log")
    ax.set_xlabel("speed (rpm)")
    ax.set_ylabel("RMS ring velocity (mm/s)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    out["speed"] = _png(fig)
    return out


def _table(rows: list[dict], cols: list[str] | None = None) -> str:
    if not rows:
        return "<p><em>none</em></p>"
    cols = cols or list(rows[0])
    head = "".join(f"<th>{html.escape(c)}</th>" for c in cols)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(_fmt(r.get(c)))}</td>" for c in cols) + "</tr>" for r in rows)
    return f"<table><tr>{head}</tr>{body}</table>"


def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.0f}" if abs(v) >= 1e4 else f"{v:.4g}"
    if isinstance(v, list):
        return " … ".join(_fmt(x) for x in v)
    return "" if v is None else str(v)


def render(advice: dict, model) -> str:
    """The report as one HTML string."""
    from .advise import vibration_limits

    figs = figures(advice, model)
    a = advice
    summary = [
        {"item": "initial fit clearance δ0", "value": _fmt(a.get("initial_clearance_mm")) + " mm",
         "note": "band " + _fmt(a.get("initial_clearance_band_mm")) + " mm keeps the same window (manufacturing tolerance)"},
        {"item": "speed window", "value": _fmt(a.get("speed_window_rpm")) + " rpm", "note": "contiguous, on a "
         f"{a['grid']['speed_bins_rpm'][1] - a['grid']['speed_bins_rpm'][0]:g} rpm grid" if len(a['grid']['speed_bins_rpm']) > 1 else ""},
        {"item": "window holds up to", "value": _fmt(a.get("max_temperature_K")) + " K", "note": "every temperature from T_min up to it"},
        {"item": "predicted max vibration", "value": _fmt(a.get("predicted_max_vibration_mm_s")) + " mm/s",
         "note": f"{a['confidence']:.0%} upper bound {_fmt(a.get('predicted_max_upper_mm_s'))} mm/s; limit "
                 f"{a['vibration_limit_mm_s']:g} mm/s ({a['limit_source']})"},
        {"item": "feasible over the requested range", "value": str(a["feasible"]),
         "note": "; ".join(a.get("binding_constraints") or []) or "all constraints met"},
    ]
    lim = vibration_limits()
    relax = a.get("relaxation") or {}
    ver = a.get("verification")
    art = a.get("article_design", {})
    parts = [
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>fitadvisor recommendation</title>",
        "<style>body{font-family:system-ui,sans-serif;max-width:980px;margin:2em auto;padding:0 1em;color:#222}"
        "table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;padding:3px 8px;font-size:14px}"
        "th{background:#f2f2f2}img{max-width:100%;border:1px solid #ddd;margin:.5em 0}.rec{font-size:1.15em;"
        "background:#eef6ee;padding:.8em;border-left:5px solid #4a4}.warn{background:#fff4e0;padding:.6em}</style></head><body>",
        "<h1>Fit clearance and speed window recommendation</h1>",
        f"<p class='rec'>{html.escape(a['recommendation'])}</p>",
        "<h2>Recommendation</h2>", _table(summary, ["item", "value", "note"]),
        "<h2>Critical speeds and separation margins</h2>",
        "<p>Critical speeds are peaks of the surrogate's median vibration vs speed (prominence ≥ 20 % of the peak "
        "and ≥ 1 mm/s); margins follow API 684 from the half-power amplification factor"
        + ("" if a["request"].get("margin_pct") is None else f" (user override: {a['request']['margin_pct']} %)") + ".</p>",
        _table(a.get("separation_margins") or []),
        "<h2>Vibration map</h2>", f"<img alt='vibration map' src='{figs['map']}'>",
        "<h2>Vibration vs speed at the ends of the temperature range</h2>", f"<img alt='vibration vs speed' src='{figs['speed']}'>",
        "<h2>Fit clearance δ(T)</h2>", f"<img alt='fit clearance' src='{figs['clearance']}'>",
        _table(a.get("fit_clearance_table") or [], ["temperature_K", "clearance_mm", "interference", "fit_pressure_MPa",
                                                   "ring_hoop_stress_MPa"]),
        "<h2>Comparison with the article's design (δ0 = 0.003 mm)</h2>",
        f"<p>With the same limits, δ0 = {art.get('initial_clearance_mm', 0.003):.3f} mm is "
        + (f"feasible with the widest window {_fmt(art.get('speed_window_rpm'))} rpm." if art.get("feasible")
           else "not feasible over the requested temperature range.") + "</p>",
    ]
    parts += ["<h2>What a looser vibration limit buys</h2>",
              "<p>The best design on the same map for multiples of the limit (the ISO zones judge a casing; the "
              "ring's own velocity is far larger, so a limit for the ring is the designer's call).</p>",
              _table(a.get("limit_sensitivity") or [], ["vibration_limit_mm_s", "feasible", "initial_clearance_mm",
                                                       "speed_window_rpm", "width_rpm"])]
    if relax:
        parts += ["<h2>What would make it feasible</h2>", _table([{"relaxation": k, "value": v} for k, v in relax.items()])]
    if ver:
        parts += ["<h2>High-fidelity check</h2>", _table(ver["points"]),
                  "<p>Critical speeds at T_max: high-fidelity sweep "
                  f"{ver['critical_speeds_at_T_max_rpm']['highfi_sweep']} rpm (step "
                  f"{ver['critical_speeds_at_T_max_rpm']['sweep_step_rpm']:g} rpm) vs surrogate "
                  f"{ver['critical_speeds_at_T_max_rpm']['surrogate']} rpm.</p>"]
    parts += [
        "<h2>Inputs and assumptions</h2>",
        _table([{"input": k, "value": "(default)" if v is None else v} for k, v in a["request"].items()]),
        f"<p class='warn'>{html.escape(lim['note'])} Source of the limit table: {html.escape(lim['source'])}</p>",
        "<p>The ring hoop-stress allowable is an <em>assumed</em> value (lowest vendor flexural strength of Si3N4, "
        "689 MPa, over a safety factor of 4): no standard gives one for a ceramic ring. The dynamic parameters the "
        "article does not publish are documented in docs/calibration.md.</p>",
        f"<p>Surrogate: {html.escape(a['model']['kind'])} trained on {a['model']['training_rows']} high-fidelity runs, "
        f"code {html.escape(str(a['model']['code_version']))}. Solved in {a['solve_seconds']} s.</p>",
        "</body></html>",
    ]
    return "\n".join(parts)


def write_report(advice: dict, model, path: str | Path) -> Path:
    return atomic_write_text(path, render(advice, model))
