"""Replication of the article's studies (Figures 4, 6, 8–16) with the article's parameters.

``replicate(out_dir, quick=False)`` runs every study in parallel (cached per run), writes
PNG figures, ``numbers.csv`` (every number plotted), ``runs.parquet`` (metrics of every
run) and ``report.md``, which sets each of the article's findings (MODEL.md §5) beside the
measured evidence with a PASS/FAIL computed from the data.
"""
from __future__ import annotations

import datetime as dt
import hashlib
import json
from dataclasses import asdict
from pathlib import Path

import numpy as np
import pandas as pd

from .findings import Finding, Readings, evaluate, strict_score
from .plan import (ENSEMBLE_SEEDS, SPEED_GRID_RPM, Spec, article_params, ensemble_note, fig9_by_temperature, mean_curves, quick_plan, studies)
from highfi.files.io import atomic_write, atomic_write_text
from highfi.model.params import ModelParams
from highfi.analysis.runner import run_tasks
from highfi.model.series import sample_interval_s
from highfi.model.thermal import clearance_table
from highfi.version import code_version

#: Samples kept of each track (relative orbit) for the figures.
TRACK_POINTS = 4000
SPECTRUM_MAX_HZ = 2000.0
#: Sensitivity study: assumed parameters scaled, findings 4a–4c recomputed.
SENSITIVITY = {"U ×0.5": {"dynamics.balance_grade_mm_s": 0.5}, "U ×2": {"dynamics.balance_grade_mm_s": 2.0},
               "k_support ×0.8": {"dynamics.support_stiffness_y_N_m": 0.8, "dynamics.support_stiffness_z_N_m": 0.8},
               "k_support ×1.25": {"dynamics.support_stiffness_y_N_m": 1.25, "dynamics.support_stiffness_z_N_m": 1.25},
               "c_bearing ×0": {"dynamics.bearing_damping_N_s_m": 0.0},
               "c_bearing ×2": {"dynamics.bearing_damping_N_s_m": 2.0}}


def run_one(params: ModelParams, spec: Spec) -> dict:
    """Simulate one spec → metrics, per-channel spectrum of the ring velocity (0–2000 Hz)
    and a decimated track."""
    from highfi.model.metrics import amplitude_spectrum
    from highfi.model.simulation import simulate

    res = simulate(params, temperature_K=spec.temperature_K, speed_rpm=spec.speed_rpm, friction=spec.friction,
                   duration_s=spec.duration_s, seed=spec.seed)
    s = res.series
    dt_s = sample_interval_s(res)
    # per channel (MODEL.md §4): the vector amplitude sqrt(|Ẏ|² + |Ż|²) at each frequency
    f, ay = amplitude_spectrum(s["vy_o_m_s"] * 1e3, dt_s, SPECTRUM_MAX_HZ)
    _, az = amplitude_spectrum(s["vz_o_m_s"] * 1e3, dt_s, SPECTRUM_MAX_HZ)
    a = np.hypot(ay, az)
    step = max(1, len(s["t_s"]) // TRACK_POINTS)
    return {"metrics": res.metrics.to_flat_dict(), "freq_Hz": f, "spectrum_mm_s": a,
            "track_y_um": s["y_o_m"][::step] * 1e6, "track_z_um": s["z_o_m"][::step] * 1e6,
            "clearance_mm": res.op.clearance_m * 1e3}


def _cache_path(cache: Path, key: str) -> Path:
    return cache / f"{key}.npz"


def _save(cache: Path, key: str, r: dict) -> None:
    arrays = {k: np.asarray(v) for k, v in r.items() if k != "metrics"}
    arrays["metrics_json"] = np.frombuffer(json.dumps(r["metrics"]).encode(), dtype=np.uint8)
    atomic_write(_cache_path(cache, key), lambda p: np.savez_compressed(open(p, "wb"), **arrays))


def _load(cache: Path, key: str) -> dict | None:
    p = _cache_path(cache, key)
    if not p.is_file():
        return None
    try:
        with np.load(p, allow_pickle=False) as z:
            r = {k: z[k] for k in z.files if k != "metrics_json"}
            r["metrics"] = json.loads(bytes(z["metrics_json"]).decode())
        r["clearance_mm"] = float(r["clearance_mm"])
        return r
    except Exception:  # a corrupt cache entry is recomputed
        return None


def run_all(params: ModelParams, specs: list[Spec], cache: Path, workers: int | None = None,
            progress: bool = True) -> dict[Spec, dict]:
    """Run (or load from ``cache``) every distinct spec through :func:`highfi.analysis.runner.run_tasks`."""
    cache.mkdir(parents=True, exist_ok=True)
    todo, done = [], {}
    for s in dict.fromkeys(specs):
        r = _load(cache, s.key(params))
        if r is None:
            todo.append(s)
        else:
            done[s] = r
    for i, r in run_tasks(run_one, todo, (params,), workers=workers, progress=progress and bool(todo),
                          desc="replication"):
        done[todo[i]] = r
        _save(cache, todo[i].key(params), r)
    return done


# ----------------------------------------------------------------------------- findings
def findings(results: dict, plan: dict[str, list[Spec]], params: ModelParams,
             modal_critical_speeds_rpm: dict | None = None) -> tuple[list[Finding], dict]:
    """The article's findings (MODEL.md §5), each PASS/FAIL from the runs by its rule in
    :data:`highfi.replication.findings.FINDINGS`; ``modal_…`` are the Campbell crossings (1×) at 300
    and 600 K (:func:`highfi.analysis.modes.campbell`). Returns them and the numbers the report
    shows beside them."""
    readings = Readings(results, plan, params, modal_critical_speeds_rpm)
    found = evaluate(readings)
    extra = {"modal_critical_speeds_rpm": readings.modal,
             "peaks_at_harmonics_by_T": {s.temperature_K: bool(o) for s, o in zip(readings.fig9[1],
                                                                                   readings.peaks_at_harmonics)},
             "response_peaks_rpm": readings.response_peaks, "gaps_pct": readings.friction[0]}
    return found, extra


def speed_findings(results: dict, plan: dict, modal: dict) -> tuple[list[Finding], dict]:
    """Findings 4a–4c from the speed study (runs from rest) and the modal critical speeds;
    returns them and the response peaks {T: [rpm]} (the sensitivity study's reading)."""
    readings = Readings(results, plan, None, modal)
    return evaluate(readings, {"4a", "4b", "4c-600K", "4c-300K"}), readings.response_peaks


# ----------------------------------------------------------------------------- figures
def figures(results, plan, params, out: Path) -> pd.DataFrame:
    """Write the PNG figures; return the long table of every number plotted."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = []

    def save(fig, name):
        fig.tight_layout()
        atomic_write(out / name, lambda p: fig.savefig(p, dpi=100, format="png"))
        plt.close(fig)

    T = np.linspace(100, 600, 51)
    tab = clearance_table(T, params)
    fig, ax = plt.subplots(figsize=(6, 4))
    for lab, y in (("pedestal δp", tab.pedestal_growth_m), ("ring δo", tab.ring_growth_m), ("fit clearance δ", tab.clearance_m)):
        ax.plot(T, y * 1e3, label=lab)
        rows += [{"figure": "fig4", "series": lab, "x": float(t), "y": float(v * 1e3)} for t, v in zip(T, y)]
    ax.set(xlabel="temperature (K)", ylabel="mm", title="Fig. 4: fit clearance vs temperature")
    ax.legend()
    save(fig, "fig04_clearance.png")

    def speed_plot(name, title, groups):
        fig, ax = plt.subplots(figsize=(6, 4))
        for lab, ss in groups:
            if not ss:
                continue
            ((n, y),) = mean_curves(results, ss).values()   # one (T, friction) a group; seeds averaged
            ax.plot(n, y, "o-", label=lab)
            rows.extend({"figure": name, "series": lab, "x": float(x), "y": float(v)} for x, v in zip(n, y))
        ax.set(xlabel="speed (rpm)", ylabel="RMS outer-ring velocity (mm/s)", title=title)
        ax.legend(fontsize=8)
        save(fig, f"{name}.png")

    speed_plot("fig06_speed", "Fig. 6: vibration vs speed", [(f"{t:g} K", [s for s in plan["speed"] if s.temperature_K == t])
                                                            for t in (100.0, 600.0)])
    if not quick_plan(plan):
        speed_plot("fig13_speed", "Fig. 13: vibration vs speed (runs from rest)",
                   [(f"{t:g} K", [s for s in plan["speed"] if s.temperature_K == t]) for t in (300.0, 600.0)])
    temps16 = sorted({s.temperature_K for s in plan["fig16"]})
    speed_plot("fig16_friction", "Fig. 16: with and without friction" + ensemble_note(plan["fig16"]),
               [(f"{t:g} K, f = {f:g}", [s for s in plan["fig16"] if s.temperature_K == t and s.friction == f])
                for t in temps16 for f in (0.2, 0.0)])

    def spectra(name, title, ss):
        fig, ax = plt.subplots(figsize=(6.5, 4))
        for s in ss:
            r = results[s]
            ax.plot(r["freq_Hz"], r["spectrum_mm_s"], lw=0.8, label=f"{s.temperature_K:g} K")
            step = 4
            rows.extend({"figure": name, "series": f"{s.temperature_K:g} K", "x": float(f), "y": float(a)}
                        for f, a in zip(r["freq_Hz"][::step], r["spectrum_mm_s"][::step]))
        fr = ss[0].speed_rpm / 60
        for k in range(1, 7):
            if k * fr <= SPECTRUM_MAX_HZ:
                ax.axvline(k * fr, color="0.8", lw=0.5, ls="--")
        ax.set(xlabel="frequency (Hz)", ylabel="sqrt(|Ẏ|²+|Ż|²) (mm/s)", title=title, xlim=(0, SPECTRUM_MAX_HZ))
        ax.legend(fontsize=8)
        save(fig, f"{name}.png")

    spectra("fig08_spectrum_24000rpm", "Fig. 8: spectrum at 24000 rpm", sorted(plan["fig8"], key=lambda s: s.temperature_K))
    _, f9, H = fig9_by_temperature(results, plan)
    spectra("fig09_spectra_18000rpm", "Fig. 9: spectra at 18000 rpm", f9)
    fig, ax = plt.subplots(figsize=(6, 4))
    for k in range(6):
        ax.plot([s.temperature_K for s in f9], H[:, k], "o-", label=f"{k + 1}×f_r")
        rows.extend({"figure": "fig10_harmonics", "series": f"{k + 1}x", "x": s.temperature_K, "y": float(h)}
                    for s, h in zip(f9, H[:, k]))
    ax.set(xlabel="temperature (K)", ylabel="amplitude (mm/s)",
           title="Fig. 10: harmonic amplitudes vs T" + ensemble_note(plan["fig9"]))
    ax.legend(fontsize=8)
    save(fig, "fig10_harmonics.png")

    def tracks(name, title, ss):
        n = len(ss)
        cols = min(n, 3)
        fig, axes = plt.subplots((n + cols - 1) // cols, cols, figsize=(3.3 * cols, 3.2 * ((n + cols - 1) // cols)),
                                 squeeze=False)
        for ax, s in zip(axes.ravel(), ss):
            r = results[s]
            ax.plot(r["track_y_um"], r["track_z_um"], lw=0.4)
            rad = 0.5 * r["clearance_mm"] * 1e3
            th = np.linspace(0, 2 * np.pi, 200)
            ax.plot(rad * np.cos(th), rad * np.sin(th), "k--", lw=0.6)
            ax.set_aspect("equal", adjustable="datalim")
            ax.set_title(f"{s.temperature_K:g} K, {s.speed_rpm:g} rpm", fontsize=8)
            ax.tick_params(labelsize=6)
        for ax in axes.ravel()[n:]:
            ax.axis("off")
        fig.suptitle(title + " (µm; dashed: clearance circle δ/2)", fontsize=9)
        save(fig, f"{name}.png")

    tracks("fig11_12_tracks_by_temperature", "Figs. 11–12: tracks at 18000 rpm", f9)
    for t in (300.0, 600.0):
        ss = sorted([s for s in plan["fig14"] if s.temperature_K == t], key=lambda s: s.speed_rpm)
        if ss:
            tracks(f"fig14_15_tracks_{t:g}K", f"Figs. 14–15: tracks at {t:g} K", ss)
    return pd.DataFrame(rows)


def modal_critical_speeds(params: ModelParams, temperatures_K, speeds_rpm) -> tuple[dict, object]:
    """1× Campbell crossings {T: [rpm]} of the linearised model, and the Campbell result."""
    from highfi.analysis.modes import campbell

    cb = campbell(params, temperatures_K=list(temperatures_K), speeds_rpm=list(speeds_rpm))
    return {float(t): [round(c, 1) for c in cb.critical_speeds_rpm(t)] for t in temperatures_K}, cb


def _cached_branches(params: ModelParams, cache: Path, temperatures_K, workers, progress):
    """Run-up and run-down branches (continuation) at ``temperatures_K``, cached as Parquet."""
    from highfi.analysis.sweep import SweepResult, continuation_sweep

    blob = json.dumps({"branches": list(temperatures_K), "grid": SPEED_GRID_RPM, "params": params.to_dict(),
                       "code": code_version()}, sort_keys=True)
    path = cache / f"branches-{hashlib.sha256(blob.encode()).hexdigest()[:16]}.parquet"
    if path.is_file():
        return SweepResult(tuple(pd.read_parquet(path).to_dict("records")))
    res = continuation_sweep(params, temperatures_K, SPEED_GRID_RPM, "both", workers=workers, progress=progress)
    atomic_write(path, lambda p: res.to_frame().to_parquet(p, index=False))
    return res


def sensitivity(params: ModelParams, cache: Path, workers, progress) -> list[dict]:
    """Findings 4a–4c with the most influential assumed parameters scaled (:data:`SENSITIVITY`)."""
    rows = []
    for label, scales in SENSITIVITY.items():
        var = params.replace(**{k: getattr(getattr(params, k.split(".")[0]), k.split(".")[1]) * f
                                for k, f in scales.items()})
        plan = {"speed": [Spec(t, n, seed=k) for t in (100.0, 300.0, 600.0) for n in SPEED_GRID_RPM
                          for k in ENSEMBLE_SEEDS]}
        res = run_all(var, plan["speed"], cache, workers, progress)
        modal, _ = modal_critical_speeds(var, (300.0, 600.0), SPEED_GRID_RPM)
        found, extra = speed_findings(res, plan, modal)
        rows.append({"variant": label, "modal_critical_speeds_rpm": modal, "response_peaks_rpm": extra,
                     **{f.id: f.passed for f in found}})
    return rows


#: How every replication report begins (its title).
REPORT_TITLE = "# Replication of the article's studies".encode()
#: The figures a replication draws (the quick one all but the branches).
FIGURES = ("campbell.png", "critical_speed_map.png", "fig04_clearance.png", "fig06_speed.png",
           "fig08_spectrum_24000rpm.png", "fig09_spectra_18000rpm.png", "fig10_harmonics.png",
           "fig11_12_tracks_by_temperature.png", "fig13_branches.png", "fig13_speed.png", "fig14_15_tracks_300K.png",
           "fig14_15_tracks_600K.png", "fig16_friction.png")
#: Every file a replication writes into its folder (besides ``cache/``), checked before the
#: runs (:func:`highfi.files.io.work_folder`).
OUTPUTS = ("report.md", "numbers.csv", "runs.parquet") + FIGURES


def is_replication_report(head: bytes) -> bool:
    """Whether a file's opening is a replication report's (its title, then the command that
    made it): how ``replicate --out`` knows a folder it filled before its outputs were
    recorded (:func:`highfi.files.io.named_folder`)."""
    return head.startswith(REPORT_TITLE) and b"Generated by `fitadvisor replicate" in head[:4096]


def replicate(out_dir: str | Path, quick: bool = False, workers: int | None = None, progress: bool = True,
              params: ModelParams | None = None, extras: bool = True) -> dict:
    """Run the replication into ``out_dir``; returns {"findings": [...], "critical_speeds_rpm": ...}.

    Speed studies on a uniform 1000 rpm grid (quick: 5000), runs from rest scored;
    run-up/run-down branches at 300 and 600 K (full only) shown with their jumps; modal
    critical speeds from the Campbell diagram; a sensitivity study to U and the support
    stiffness (full only). ``extras=False`` skips the branches and the sensitivity study
    (the scored findings are the same).
    """
    params = params or article_params()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    plan = studies(quick)
    specs = [s for ss in plan.values() for s in ss]
    results = run_all(params, specs, out / "cache", workers, progress)
    grid = sorted({s.speed_rpm for s in plan["speed"]})
    modal, cb = modal_critical_speeds(params, (100.0, 300.0, 600.0), SPEED_GRID_RPM)
    found, extra = findings(results, plan, params, modal)
    numbers = figures(results, plan, params, out)
    _campbell_figures(cb, out)
    branches = sens = None
    if not quick and extras:
        branches = _cached_branches(params, out / "cache", (300.0, 600.0), workers, progress)
        _branch_figure(branches, modal, out)
        extra["jumps"] = branches.jumps()
        sens = sensitivity(params, out / "cache", workers, progress)
        extra["sensitivity"] = sens
    atomic_write_text(out / "numbers.csv", numbers.to_csv(index=False))
    runs = pd.DataFrame([{**asdict(s), **results[s]["metrics"]} for s in dict.fromkeys(specs)])
    atomic_write(out / "runs.parquet", lambda p: runs.to_parquet(p, index=False))
    n_pass, n_scored, n_calibrated = strict_score(found)
    lines = [
        f"{REPORT_TITLE.decode()} — {n_pass} of {n_scored} findings reproduced under the strict rules",
        "",
        f"Generated by `fitadvisor replicate{' --quick' if quick else ''} --out {out}` — code `{code_version()}`, "
        f"{dt.datetime.now(dt.timezone.utc):%Y-%m-%d %H:%M} UTC, {len(runs)} high-fidelity runs from rest (article "
        "parameters: the defaults of `highfi.ModelParams` with the ring floating axially, "
        "`dynamics.ring_seat = \"floating\"`, as the article's eqs. (8)–(10) have no shoulder friction)"
        + (f", {len(branches.rows)} continuation runs and {len(SENSITIVITY) * 3 * len(SPEED_GRID_RPM) * len(ENSEMBLE_SEEDS)} sensitivity runs"
           if branches is not None else "")
        + ". Every PASS/FAIL below is computed from `runs.parquet`; every plotted number is in `numbers.csv`.", "",
        f"**{n_pass} of {n_scored} findings reproduced under the strict rules** (each harmonic, each temperature "
        f"step, each temperature the article names)" + (f"; {n_calibrated} finding{'s' if n_calibrated > 1 else ''} "
                                                        "put in place by the calibration, shown as CALIBRATED INPUT and "
                                                        "not counted." if n_calibrated else "."), "",
        "| # | the article reports | measured here | result |", "|---|---|---|---|",
        *[f.row() for f in found], "",
        "## Critical speeds", "",
        "Where: the 1× crossings of the linearised model's modes (Campbell diagram, `highfi.analysis.modes`); how strong: "
        f"the response of runs from rest on a {grid[1] - grid[0]:g} rpm grid (peak rule of `highfi.analysis.peaks`: "
        "prominence ≥ 20 % of the peak and ≥ 1 mm/s). Article: ≈ 20000 and 30000 rpm at 300 K and 600 K.", "",
        *[f"- {t:g} K: modal {modal.get(t, [])} rpm; response peaks {extra['response_peaks_rpm'].get(t, [])} rpm"
          for t in sorted(extra["response_peaks_rpm"])], "",
        *(_branch_lines(extra.get("jumps")) if branches is not None else []),
        *(_sensitivity_lines(sens) if sens is not None else []),
        "## Figures", "",
        *[f"![{Path(n).stem}]({n})" for n in sorted(FIGURES) if (out / n).is_file() and n != "fig13_branches.png"], "",
    ]
    if (out / "discussion.md").exists():
        lines += ["Where and why the model departs from the article: [discussion.md](discussion.md).", ""]
    atomic_write_text(out / "report.md", "\n".join(lines))
    return {"findings": [asdict(f) for f in found], **extra, "runs": len(runs), "out": str(out)}


def _branch_lines(jumps) -> list[str]:
    lines = ["## Run-up and run-down (continuation, 300 K and 600 K)", "",
             "Each branch carries the state from one speed to the next (`fitadvisor sweep --direction both`); "
             "a jump is a change of more than 1.6× between neighbouring speeds. Not scored: the article's runs "
             "start from rest.", ""]
    lines += [f"- {j['temperature_K']:g} K, {j['direction']}: {j['kind']} {j['from_rpm']:g} → {j['to_rpm']:g} rpm "
              f"({j['from_mm_s']:.0f} → {j['to_mm_s']:.0f} mm/s)" for j in jumps] or ["- no jumps"]
    return lines + ["", "![branches](fig13_branches.png)", ""]


def _sensitivity_lines(rows) -> list[str]:
    ids = ["4a", "4b", "4c-600K", "4c-300K"]
    lines = ["## Sensitivity of the speed findings to the assumed parameters", "",
             "| variant | modal critical speeds 300 K / 600 K (rpm) | " + " | ".join(ids) + " |",
             "|---|---|" + "---|" * len(ids)]
    for r in rows:
        m = r["modal_critical_speeds_rpm"]
        lines.append(f"| {r['variant']} | {m.get(300.0)} / {m.get(600.0)} | "
                     + " | ".join("PASS" if r.get(i) else "FAIL" for i in ids) + " |")
    return lines + [""]


def _campbell_figures(cb, out: Path) -> None:
    from highfi.model.plots import save_campbell, save_figure

    save_campbell(cb, out / "campbell.png")
    save_figure(cb.plot_map, out / "critical_speed_map.png")


def _branch_figure(branches, modal, out: Path) -> None:
    from highfi.model.plots import save_figure

    def draw(ax):
        branches.plot(ax)
        for t, cs in modal.items():
            for c in cs:
                ax.axvline(c, color="0.6", lw=0.6, ls=":")
        ax.set_title("run-up (solid) and run-down (dashed); dotted: modal critical speeds", fontsize=9)

    save_figure(draw, out / "fig13_branches.png", (7, 4.5))
