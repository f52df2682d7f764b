"""The report a designer forwards: a self-contained HTML page (figures embedded as base64
PNG) — the one-sentence answer first, then the fit table, the critical-speed map with the
window(s), the clearance band, vibration vs speed, the trade-off and the checks.
"""
from __future__ import annotations

import base64
import html
import io
from pathlib import Path

from highfi.io import atomic_write_text

REFERENCES = [
    "\"Effect of Thermal-Related Fit Clearance between Outer Ring and Pedestal on the Vibration of Full Ceramic "
    "Ball Bearing\", Shock and Vibration, vol. 2019, article 8357807, doi:10.1155/2019/8357807 — δ(T), eqs. (11)–(20); "
    "the dynamic model, eqs. (1)–(10); vibration vs temperature and speed.",
    "ISO 286-1:2010 and ISO 286-2:2010, Geometrical product specifications (GPS) — ISO code system for tolerances "
    "on linear sizes (limit deviations of the bore and ring classes).",
    "ISO 492:2014, Rolling bearings — Radial bearings — Geometrical product specifications and tolerance values.",
    "API Standard 684, Rotordynamic Tutorial, 2nd ed., 2005, and API Standard 617, 8th ed., 2014 "
    "(amplification factor, separation margins).",
    "ISO 20816-3:2022 (formerly ISO 10816-3:2009), Mechanical vibration — evaluation of machine vibration by "
    "measurements on non-rotating parts (zone boundaries; a casing criterion).",
    "ISO 5753-1:2009, Rolling bearings — Internal clearance — Part 1: Radial internal clearance for radial bearings.",
    "ISO 21940-11:2016, Mechanical vibration — Rotor balancing — Part 11: Procedures and tolerances for rotors "
    "with rigid behaviour (balance quality grade of the assumed unbalance).",
]


def _png(draw, size=(6.5, 4)) -> str:
    # a bare Figure (Agg canvas), not pyplot: no global figure registry, no GUI backend
    # selection, thread-safe for the service — and ≈ 0.3 s less to import
    from matplotlib.figure import Figure

    fig = Figure(figsize=size)
    draw(fig.subplots())
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode()


def _fmt(v) -> str:
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.0f}" if abs(v) >= 1e4 else f"{v:.4g}"
    if isinstance(v, (list, tuple)):
        return " … ".join(_fmt(x) for x in v)
    if isinstance(v, dict):
        return "; ".join(f"{k}: {_fmt(x)}" for k, x in v.items())
    return "" if v is None else str(v)


def _table(rows: list[dict], cols: list[str] | None = None) -> str:
    if not rows:
        return "<p><em>none</em></p>"
    cols = cols or list(rows[0])
    head = "".join(f"<th>{html.escape(c.replace('_', ' '))}</th>" for c in cols)  # wraps in narrow columns
    body = "".join("<tr>" + "".join(f"<td>{html.escape(_fmt(r.get(c)))}</td>" for c in cols) + "</tr>" for r in rows)
    return f"<table><tr>{head}</tr>{body}</table>"


def _refinement_section(ref: dict) -> list[str]:
    """What an active-learning refinement did (``advise --refine``): runs, gates, changes."""
    c, r = ref["scores"]["candidate"], ref["scores"]["current"]
    camp = ref["campaign"]
    return ["<h2>Refinement (active learning)</h2>",
            f"<p>{ref['budget']} high-fidelity runs chosen where the previous model's interval straddled the "
            f"vibration limit near the decision ({camp['done']} made, {camp['failed']} failed, {camp['skipped']} "
            f"already there); retrained and promoted to {html.escape(ref['model_out'])} after the gates.</p>",
            _table([{"model": "before", "held-out R² (log)": r["r2_log"], "RMSE (log)": r["rmse_log"],
                     "95 % coverage": r["coverage_95"]},
                    {"model": "after", "held-out R² (log)": c["r2_log"], "RMSE (log)": c["rmse_log"],
                     "95 % coverage": c["coverage_95"]}]),
            _table([{"what changed": x} for x in ref.get("changes") or []])]


def render(advice, refinement: dict | None = None) -> str:
    """The report as one HTML string (with ``refinement``: what ``advise --refine`` did)."""
    from .criterion import vibration_limits

    a = advice.data
    ok = a["feasible"]
    banner = "rec ok" if ok else "rec bad"
    status = "FEASIBLE. " if ok else ""  # an infeasible sentence starts with NOT FEASIBLE itself
    crit = a["vibration_criterion"]
    ver = a.get("verification")
    figs = {"map": _png(advice.plot_critical_speed_map, (7, 4.5)), "band": _png(advice.plot_clearance_band),
            "speed": _png(advice.plot_vibration_vs_speed), "trade": _png(advice.plot_tradeoff, (5.5, 3.5)),
            "vmap": _png(advice.plot_vibration_map, (7.5, 4.5))}
    fit_rows = a.get("fit_table") or []
    parts = [
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>fitadvisor recommendation</title>",
        "<style>body{font-family:system-ui,sans-serif;max-width:1000px;margin:2em auto;padding:0 1em;color:#222}"
        "table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;padding:3px 8px;font-size:14px}"
        "th{background:#f2f2f2}img{max-width:100%;border:1px solid #ddd;margin:.5em 0}.rec{font-size:1.15em;"
        "padding:.8em;border-left:6px solid}.ok{background:#eef6ee;border-color:#3a3}.bad{background:#fdecea;"
        "border-color:#c33}.warn{background:#fff4e0;padding:.6em}.status{font-weight:bold}</style></head><body>",
        "<h1>Fit and speed-window recommendation</h1>",
        f"<p class='{banner}'><span class='status'>{status}</span>{html.escape(a['recommendation'])}</p>",
    ]
    if not a["model"].get("gates_passed", True):
        status = a["model"].get("gate_status", "failed")
        parts.append("<p class='warn'><b>Warning:</b> this surrogate has not passed its quality gates ("
                     + html.escape(f"{status}: " + "; ".join(a["model"].get("gate_failures") or []))
                     + "); the advice was forced with --allow-ungated and is not a recommendation to sign.</p>")
    if a.get("in_domain") is False:
        parts.append("<p class='warn'>Part of the window relies on the surrogate outside its training domain.</p>")
    parts += [
        "<h2>The fit</h2>",
        _table([{"ISO fit": (a.get("iso_fit") or {}).get("label"),
                 "machined at (K)": a["assembly_temperature_K"],
                 "clearance at assembly (mm)": ((a.get("clearance_band_mm") or {}).get("assembly")),
                 "δ0 at 100 K (mm, article convention)": a.get("initial_clearance_band_mm")}]),
        _table(fit_rows, ["where", "temperature_K", "clearance_low_mm", "clearance_high_mm",
                          "ring_compressive_stress_MPa", "pedestal_von_mises_MPa", "internal_clearance_loss_um"]),
        "<p>Stresses and the loss of internal clearance are those of the tightest end of the band (Lamé's "
        "thick-walled cylinders); a negative clearance is an interference.</p>",
        "<h2>Binding constraints</h2>", _table([{"constraint": b} for b in a.get("binding_constraints") or []]),
        "<h2>Critical-speed map and speed window</h2>", f"<img alt='critical-speed map' src='{figs['map']}'>",
        "<p>Critical speeds are the 1× crossings of the linearised model's modes in the contact regime the ring is "
        "in (floating, held by the bore, or bonded); their amplification factor comes from the modal damping "
        "(AF = 1/2ζ) unless the predicted response peaks there. Margins follow API 684"
        + ("" if a["request"].get("margin_pct") is None else f" (user override: {a['request']['margin_pct']} %)")
        + ".</p>",
        _table(a.get("separation_margins") or []),
        "<h2>Windows per temperature band</h2>",
        _table(a.get("temperature_bands") or [], ["T_low_K", "T_high_K", "speed_window_rpm", "avoid_rpm", "too_loud_rpm"]),
        "<h2>Clearance vs temperature</h2>", f"<img alt='clearance band' src='{figs['band']}'>",
        "<h2>Vibration vs speed at the band edges</h2>", f"<img alt='vibration vs speed' src='{figs['speed']}'>",
        f"<p>Criterion: {html.escape(crit['description'])}.</p>",
        "<h2>Window width vs vibration criterion</h2>", f"<img alt='trade-off' src='{figs['trade']}'>",
        _table(a.get("limit_sensitivity") or [], ["criterion_value", "feasible", "fit", "speed_window_rpm", "width_rpm"]),
        "<h2>Vibration map</h2>", f"<img alt='vibration map' src='{figs['vmap']}'>",
    ]
    relax = a.get("relaxation") or {}
    if relax:
        parts += ["<h2>What would make it feasible</h2>", _table([{"relaxation": k, "value": v} for k, v in relax.items()])]
    if ver:
        s = ver["summary"]
        parts += ["<h2>High-fidelity check</h2>",
                  f"<p>{s['inside_interval']} of {s['points']} reruns inside the surrogate's interval, "
                  f"{s['within_limit']} of {s['points']} within the criterion.</p>", _table(ver["points"]),
                  "<p>Critical speeds at T_max: peaks of a high-fidelity sweep "
                  f"{ver['critical_speeds_at_T_max_rpm']['highfi_sweep_peaks']} rpm; modal "
                  f"{[round(x) for x in ver['critical_speeds_at_T_max_rpm']['modal']]} rpm.</p>"]
    lim = vibration_limits()
    parts += [
        "<h2>Candidate fits</h2>",
        _table(a.get("candidate_fits") or [], ["fit", "assembly_band_mm", "initial_band_mm", "admissible", "why_not",
                                               "max_clearance_mm", "ring_compressive_stress_MPa",
                                               "internal_clearance_loss_um"]),
        "<h2>Inputs and assumptions</h2>",
        _table([{"input": k, "value": "(default)" if v is None else v} for k, v in a["request"].items()]),
        "<p class='warn'>The vibration is that of the bearing's outer ring (the article's eq. (21)), not of a "
        f"machine casing. {html.escape(lim['note'])}</p>",
        "<p>Assumed allowables (no standard gives them for a ceramic ring in a steel bore): ring compressive stress "
        f"{a['request']['ring_compressive_allowable_MPa']:.0f} MPa (Si3N4 compressive strength 2500 MPa / 4), pedestal "
        f"von Mises stress {a['request']['pedestal_stress_allowable_MPa']:.0f} MPa (S355 yield / 1.5), internal "
        f"clearance loss {a['request']['internal_clearance_loss_allowable_um']:g} µm (smallest ISO 5753-1 group N "
        f"clearance for a 45 mm bore), largest clearance {a['request']['max_fit_clearance_mm']:g} mm.</p>",
        f"<p>Surrogate: {html.escape(a['model']['kind'])} trained on {a['model']['training_rows']} high-fidelity runs, "
        f"code {html.escape(str(a['model']['code_version']))}. Solved in {a.get('solve_seconds', 0)} s.</p>",
        "<h2>References</h2><ol>" + "".join(f"<li>{html.escape(r)}</li>" for r in REFERENCES) + "</ol>",
        "</body></html>",
    ]
    if refinement:
        parts[-2:-2] = _refinement_section(refinement)
    return "\n".join(parts)


def write_report(advice, path: str | Path, refinement: dict | None = None) -> Path:
    """Write the report of ``advice`` to ``path`` (atomically; the folder must exist or be creatable)."""
    return atomic_write_text(path, render(advice, refinement))
