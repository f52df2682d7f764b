"""``--verify``: the high-fidelity model rerun at the window's corners and its worst point,
and swept over the speed range at T_max, against the surrogate's intervals — each rerun on
the worst of its branches (from rest, two large-orbit starts and a step-up,
:mod:`highfi.model.branches`) — and the bore targets the advice limited against their limits;
and every critical speed the window keeps a margin from, swept through in both directions
(run-up and run-down, :func:`highfi.analysis.sweep.continuation_sweep`), with the peak each
direction found (issue #37.4)."""
from __future__ import annotations

import numpy as np


def worst_point(advice) -> tuple[float, float, float]:
    """(T in K, speed in rpm, δ0 in mm) of the window where the surrogate's upper bound of
    the vibration is largest: over the window's speeds, the design temperatures and both
    ends of the fit's clearance band — the point ``--verify`` reruns as "worst point"."""
    prob = advice.problem
    lo, hi = advice.speed_window_rpm
    t_lo, t_hi = advice.data["design_temperature_range_K"]
    c_lo, c_hi = advice.data["initial_clearance_band_mm"]
    ci = [int(np.argmin(np.abs(prob.sample_clearances - c))) for c in (c_lo, c_hi)]
    sel = np.flatnonzero((prob.fine >= lo) & (prob.fine <= hi))
    tk = np.flatnonzero((prob.temps_all >= t_lo) & (prob.temps_all <= t_hi))
    sub = np.stack([prob.vmap.upper_mm_s[i][np.ix_(sel, tk)] for i in ci])
    w_c, i_s, i_t = np.unravel_index(int(np.argmax(sub)), sub.shape)
    return float(prob.temps_all[tk[i_t]]), float(prob.fine[sel[i_s]]), float(prob.sample_clearances[ci[w_c]])


#: The speeds a binding critical speed is swept through: this span around its crossing, in
#: this many steps (a peak of the sliding ring sits 7–20 % above its crossing).
CRITICAL_SWEEP_SPAN = (0.8, 1.3)
CRITICAL_SWEEP_POINTS = 11


def sweep_through_critical_speeds(advice, model, workers: int | None = None) -> list[dict]:
    """Run-up and run-down high-fidelity sweeps through each critical speed the window
    keeps a margin from (its ``separation_margins``), at its temperature and the fit's
    initial clearance: the peak speed, amplitude and half-power AF each direction found,
    beside the crossing the margin was kept from (``null`` where a direction shows none)."""
    from highfi.analysis.sweep import continuation_sweep

    c0 = advice.initial_clearance_mm
    n_lo, n_hi = advice.data["speed_range_rpm"]
    out = []
    for m in advice.data.get("separation_margins") or []:
        n_c, T = float(m["critical_speed_rpm"]), float(m["temperature_K"])
        speeds = np.linspace(max(CRITICAL_SWEEP_SPAN[0] * n_c, 0.5 * n_lo), CRITICAL_SWEEP_SPAN[1] * n_c,
                             CRITICAL_SWEEP_POINTS)
        sw = continuation_sweep(model.params, [T], [float(x) for x in speeds], direction="both",
                                initial_clearance_mm=c0, workers=workers, progress=False)
        peaks = sw.critical_speeds()
        row = {"temperature_K": T, "crossing_rpm": n_c, "mode": m["mode"], "regime": m["regime"],
               "swept_rpm": [float(speeds[0]), float(speeds[-1])]}
        for (_, _, direction), rows in sw.branches().items():
            found = [p for p in peaks if p["direction"] == direction]
            rms = np.array([r.get("rms_velocity_mm_s", np.nan) for r in rows])
            k = int(np.nanargmax(rms)) if np.isfinite(rms).any() else None
            best = min(found, key=lambda p: abs(p["speed_rpm"] - n_c)) if found else None
            row[direction] = {"largest_mm_s": None if k is None else float(rms[k]),
                              "at_rpm": None if k is None else float(rows[k]["speed_rpm"]),
                              "peak_rpm": None if best is None else float(best["speed_rpm"]),
                              "amplification_factor": None if best is None else best.get("amplification_factor")}
        out.append(row)
    return out


def verify_with_highfi(advice, model, workers: int | None = None, sweep_step_rpm: float = 2000.0) -> dict:
    """Rerun the high-fidelity model at the window's corners (both band ends of the fit)
    and its worst point, and sweep it over the speed range at T_max; compare with the
    surrogate."""
    import pandas as pd

    from highfi.analysis.peaks import find_critical_speeds
    from highfi.analysis.sweep import RunSpec, run_many

    lo, hi = advice.speed_window_rpm
    t_lo, t_hi = advice.data["design_temperature_range_K"]
    c_lo, c_hi = advice.data["initial_clearance_band_mm"]
    c_mid = advice.initial_clearance_mm
    prob = advice.problem
    worst = worst_point(advice)
    pts = list(dict.fromkeys([(t, n, c) for t in (t_lo, t_hi) for n in (lo, hi) for c in (c_lo, c_hi)] + [worst]))
    n_lo, n_hi = advice.data["speed_range_rpm"]
    sweep = list(np.arange(n_lo, n_hi + 1e-9, sweep_step_rpm))
    # every rerun takes the worst branch (from rest and from a large orbit, highfi.model.branches):
    # a machine that accelerates through the window may sit on the upper one
    specs = ([RunSpec(float(t), float(n), float(c), branches="worst") for t, n, c in pts]
             + [RunSpec(float(t_hi), float(n), c_mid, branches="worst") for n in sweep])
    rows = run_many(model.params, specs, workers, progress=True,
                    desc=f"verify: {len(pts)} points + a {len(sweep)}-speed sweep (high-fidelity runs)")
    q = pd.DataFrame({"temperature_K": [s.temperature_K for s in specs], "speed_rpm": [s.speed_rpm for s in specs],
                      "initial_clearance_mm": [s.initial_clearance_mm for s in specs]})
    pred = model.predict_frame(q, advice.data["confidence"], warn=False, outside="extrapolate")
    limits = {k: v["limit"] for k, v in (advice.data.get("bore") or {}).items()
              if isinstance(v, dict) and v.get("limit") is not None}
    points = []
    for j, (t, n, c) in enumerate(pts):
        hf = rows[j].get("rms_velocity_mm_s", float("nan"))
        p = pred.iloc[j]
        points.append({"temperature_K": t, "speed_rpm": n, "initial_clearance_mm": c,
                       "role": "worst point" if (t, n, c) == worst else "window corner",
                       "highfi_mm_s": hf, "surrogate_mm_s": float(p.vibration_mm_s), "lower_mm_s": float(p.lower_mm_s),
                       "upper_mm_s": float(p.upper_mm_s), "inside_interval": bool(p.lower_mm_s <= hf <= p.upper_mm_s),
                       "limit_mm_s": float(prob.criterion.limits([n])[0]),
                       "within_limit": bool(hf <= prob.criterion.limits([n])[0]), "status": rows[j]["status"],
                       "branch": rows[j].get("branch", ""), "multivalued": bool(rows[j].get("multivalued", False)),
                       # the bore targets the advice limited, rerun: within their limits too?
                       "bore": {k: {"highfi": rows[j].get(k, float("nan")), "limit": lim,
                                    "within_limit": bool(rows[j].get(k, float("nan")) <= lim)}
                                for k, lim in limits.items()}})
    hf_curve = np.array([r.get("rms_velocity_mm_s", np.nan) for r in rows[len(pts):]])
    hf_crit = [cs.speed_rpm for cs in find_critical_speeds(sweep, hf_curve)] if len(sweep) >= 3 else []
    k_hi = int(np.argmin(np.abs(prob.temps_all - t_hi)))
    mid = int(np.argmin(np.abs(prob.sample_clearances - c_mid)))
    return {"points": points,
            "critical_speed_sweeps": sweep_through_critical_speeds(advice, model, workers),
            "critical_speeds_at_T_max_rpm": {"highfi_sweep_peaks": hf_crit, "modal": [c.speed_rpm for c in prob.crit[mid][k_hi]],
                                             "sweep_step_rpm": sweep_step_rpm},
            "summary": {"points": len(points), "inside_interval": sum(p["inside_interval"] for p in points),
                        "within_limit": sum(p["within_limit"] for p in points),
                        "bore_within_limits": sum(all(b["within_limit"] for b in p["bore"].values()) for p in points)}}
