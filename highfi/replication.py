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
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from .findings import Finding, Readings, evaluate, strict_score
from .io import atomic_write, atomic_write_text
from .params import ModelParams
from .runner import run_tasks
from .series import sample_interval_s
from .thermal import clearance_table
from .version import code_version

#: Samples kept of each track (relative orbit) for the figures.
TRACK_POINTS = 4000
SPECTRUM_MAX_HZ = 2000.0
#: Article critical speeds (rpm): ≈ 20000 and 30000 rpm at both 300 K and 600 K (its
#: Figures 13–15; MODEL.md §3, corrected reading). At 300 K the vibration *dips* there (the
#: track covers the clearance) and peaks between them, at 15000 and 25000 rpm.
ARTICLE_CRITICAL_RPM = (20000.0, 30000.0)
ARTICLE_300K_MAXIMA_RPM = (15000.0, 25000.0)
#: A model critical speed, peak or dip "matches" an article speed within this distance
#: (rpm): the article reads them off curves with 5000 rpm steps, so ± 2000 rpm.
CRITICAL_MATCH_RPM = 2000.0
#: "The track covers the clearance": coverage at the dip at least this (MODEL.md §4 metric).
DIP_COVERAGE = 0.5
#: Uniform speed grid of the speed studies (rpm).
SPEED_GRID_RPM = tuple(float(n) for n in range(10000, 40001, 1000))
#: Ball-set seeds of the trend and speed studies (Figs. 6, 9–10, 13 and 16: findings 2b,
#: 3a, 3b, 4a–4c, 5a, 6a, 6b). A finding read on one realisation flipped with the rounding
#: of another CPU target (4c-600K under NUMBA_CPU_NAME=generic, docs/calibration.md).
#: The rattling ring is chaotic: statistically equivalent runs (another ball-diameter
#: scatter) differ by 0.017–0.027 in log RMS (benchmarks/step_size.py, with and without
#: the bearing damping) and the 200→300 K vs
#: 500→600 K harmonic increases of finding 3b, or the friction gaps of 6b, differ by less
#: than that between neighbouring temperatures. A trend is read on the mean of these runs,
#: not on one draw; the standard error is printed beside it.
ENSEMBLE_SEEDS = (0, 1, 2, 3)
#: Sensitivity study: assumed parameters scaled, findings 4a–4c recomputed.
SENSITIVITY = {"U ×0.5": {"dynamics.balance_grade_mm_s": 0.5}, "U ×2": {"dynamics.balance_grade_mm_s": 2.0},
               "k_support ×0.8": {"dynamics.support_stiffness_y_N_m": 0.8, "dynamics.support_stiffness_z_N_m": 0.8},
               "k_support ×1.25": {"dynamics.support_stiffness_y_N_m": 1.25, "dynamics.support_stiffness_z_N_m": 1.25},
               "c_bearing ×0": {"dynamics.bearing_damping_N_s_m": 0.0},
               "c_bearing ×2": {"dynamics.bearing_damping_N_s_m": 2.0}}


@dataclass(frozen=True)
class Spec:
    """One run of a replication study: operating point, friction, window (s) and ball-set seed."""

    temperature_K: float
    speed_rpm: float
    friction: float = 0.2
    duration_s: float = 0.1
    #: ball-set seed (ball-diameter scatter) of the run
    seed: int = 0

    def key(self, params: ModelParams) -> str:
        """Cache key of the run: the spec, the parameters and the physics code version."""
        blob = json.dumps({"spec": asdict(self), "params": params.to_dict(), "code": code_version()}, sort_keys=True)
        return hashlib.sha256(blob.encode()).hexdigest()[:16]


def studies(quick: bool) -> dict[str, list[Spec]]:
    """The runs of each study (quick: a reduced set for the test suite). Every speed study
    is on the uniform :data:`SPEED_GRID_RPM` (quick: every 5000 rpm)."""
    T6 = (100.0, 200.0, 300.0, 400.0, 500.0, 600.0)
    grid = SPEED_GRID_RPM if not quick else tuple(n for n in SPEED_GRID_RPM if n % 5000 == 0)
    if quick:
        return {
            "speed": [Spec(t, n) for t in (100.0, 600.0) for n in grid],
            "fig8": [Spec(t, 24000.0) for t in (100.0, 300.0)],
            "fig9": [Spec(t, 18000.0) for t in (100.0, 300.0, 600.0)],
            "fig14": [Spec(t, n) for t in (300.0, 600.0) for n in (10000.0, 30000.0)],
            "fig16": [Spec(t, n, f) for t in (300.0, 600.0) for f in (0.2, 0.0) for n in (10000.0, 20000.0, 30000.0)],
        }
    return {
        "speed": [Spec(t, n, seed=k) for t in (100.0, 300.0, 600.0) for n in grid for k in ENSEMBLE_SEEDS],
        "fig8": [Spec(t, 24000.0, seed=k) for t in (100.0, 200.0, 300.0) for k in ENSEMBLE_SEEDS],
        "fig9": [Spec(t, 18000.0, seed=k) for t in T6 for k in ENSEMBLE_SEEDS],
        "fig14": [Spec(t, float(n)) for t in (300.0, 600.0) for n in (10000, 20000, 30000, 40000)],
        "fig16": [Spec(t, n, f, seed=k) for t in (300.0, 450.0, 600.0) for f in (0.2, 0.0) for n in grid[::2]
                  for k in ENSEMBLE_SEEDS],
    }


def run_one(params: ModelParams, spec: Spec) -> dict:
    """Simulate one spec → metrics, per-channel spectrum of the ring velocity (0–2000 Hz)
    and a decimated track."""
    from .metrics import amplitude_spectrum
    from .simulation import simulate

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
    """Run (or load from ``cache``) every distinct spec through :func:`highfi.runner.run_tasks`."""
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
def _rms(results, specs):
    return np.array([results[s]["metrics"]["rms_velocity_mm_s"] for s in specs])


def _harm(results, spec):
    m = results[spec]["metrics"]
    return np.array([m[f"harmonic_{k}x_mm_s"] for k in range(1, 7)])


def _by_point(specs) -> dict[tuple, list]:
    """Specs grouped by operating point (T, speed, friction, duration), the seeds together,
    in a stable order (T, then friction, then speed)."""
    groups: dict[tuple, list] = {}
    for s in specs:
        groups.setdefault((s.temperature_K, s.friction, s.speed_rpm, s.duration_s), []).append(s)
    return {k: sorted(v, key=lambda s: s.seed) for k, v in sorted(groups.items())}


def _mean_curves(results, specs) -> dict[tuple, tuple[np.ndarray, np.ndarray]]:
    """{(T, friction): (speeds, RMS velocity averaged over the seeds)} of a speed study."""
    curves: dict[tuple, list] = {}
    for (t, f, n, _), g in _by_point(specs).items():
        curves.setdefault((t, f), []).append((n, float(np.mean(_rms(results, g)))))
    return {k: (np.array([n for n, _ in v]), np.array([r for _, r in v])) for k, v in curves.items()}


def _ensemble_note(specs) -> str:
    """" (mean of N ball sets)" for a study run on N > 1 seeds per point, else ""."""
    n = len(next(iter(_by_point(specs).values())))
    return f" (mean of {n} ball sets)" if n > 1 else ""


def _ensemble(values) -> tuple[float, float]:
    """Mean and standard error of the mean of one quantity over a point's seeds."""
    v = np.asarray(values, float)
    return float(v.mean()), float(v.std(ddof=1) / np.sqrt(v.size)) if v.size > 1 else 0.0


def _fig9_by_temperature(results, plan):
    """The 18000 rpm study (Figs. 9–10) by temperature: the groups of seeds, the seed-0 run
    of each (its spectrum and track are shown) and the 1…6× amplitudes averaged over the
    seeds (mm/s, one row per temperature)."""
    groups = list(_by_point(plan["fig9"]).values())
    return groups, [g[0] for g in groups], np.array([np.mean([_harm(results, s) for s in g], axis=0)
                                                      for g in groups])


def spectral_peaks_at_harmonics(r: dict, speed_rpm: float, n_peaks: int = 3) -> tuple[bool, list[float]]:
    """Are the ``n_peaks`` largest local maxima of the spectrum within one bin of some k·f_r?"""
    from scipy.signal import find_peaks

    f, a = r["freq_Hz"], r["spectrum_mm_s"]
    idx, _ = find_peaks(a)
    top = idx[np.argsort(a[idx])[::-1][:n_peaks]]
    fr = speed_rpm / 60.0
    bin_hz = f[1] - f[0]
    ok = all(abs(f[i] / fr - round(f[i] / fr)) * fr <= bin_hz and round(f[i] / fr) >= 1 for i in top)
    return ok, [float(f[i]) for i in top]


def findings(results: dict, plan: dict[str, list[Spec]], params: ModelParams,
             modal_critical_speeds_rpm: dict | None = None) -> tuple[list[Finding], dict]:
    """The article's findings (MODEL.md §5), each PASS/FAIL from the runs by its rule in
    :data:`highfi.findings.FINDINGS`; ``modal_…`` are the Campbell crossings (1×) at 300
    and 600 K (:func:`highfi.modes.campbell`). Returns them and the numbers the report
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


def quick_plan(plan: dict) -> bool:
    """Whether ``plan`` is the reduced (``--quick``) set of runs."""
    return len({s.speed_rpm for s in plan["speed"]}) < len(SPEED_GRID_RPM)


def speed_curves(results: dict, plan: dict) -> dict[float, dict]:
    """{T: {"speed", "rms", "coverage"}} of the speed study (runs from rest), each point the
    mean over its ball sets."""
    out: dict[float, dict] = {}
    for (t, _, n, _), group in _by_point(plan["speed"]).items():   # the seeds of a point averaged
        c = out.setdefault(t, {"speed": [], "rms": [], "coverage": []})
        c["speed"].append(n)
        c["rms"].append(float(np.mean(_rms(results, group))))
        c["coverage"].append(float(np.mean([results[s]["metrics"]["track_coverage"] for s in group])))
    return {t: {"speed": c["speed"], "rms": np.array(c["rms"]), "coverage": np.array(c["coverage"])}
            for t, c in sorted(out.items())}


def local_minima(speeds, rms, coverage) -> list[tuple[float, float]]:
    """Interior local minima of an RMS-vs-speed curve whose depth is at least
    ``REL_PROMINENCE`` of the lower neighbouring maximum (the peak rule, upside down), as
    (speed, track coverage there)."""
    from .peaks import REL_PROMINENCE
    from scipy.signal import find_peaks

    r = np.asarray(rms, float)
    idx, props = find_peaks(-r, prominence=0.0)
    return [(float(speeds[i]), float(coverage[i])) for i, pr in zip(idx, props["prominences"])
            if pr >= REL_PROMINENCE * (r[i] + pr)]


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
            ((n, y),) = _mean_curves(results, ss).values()   # one (T, friction) a group; seeds averaged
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
    speed_plot("fig16_friction", "Fig. 16: with and without friction" + _ensemble_note(plan["fig16"]),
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
    _, f9, H = _fig9_by_temperature(results, plan)
    spectra("fig09_spectra_18000rpm", "Fig. 9: spectra at 18000 rpm", f9)
    fig, ax = plt.subplots(figsize=(6, 4))
    for k in range(6):
        ax.plot([s.temperature_K for s in f9], H[:, k], "o-", label=f"{k + 1}×f_r")
        rows.extend({"figure": "fig10_harmonics", "series": f"{k + 1}x", "x": s.temperature_K, "y": float(h)}
                    for s, h in zip(f9, H[:, k]))
    ax.set(xlabel="temperature (K)", ylabel="amplitude (mm/s)",
           title="Fig. 10: harmonic amplitudes vs T" + _ensemble_note(plan["fig9"]))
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
    from .modes import campbell

    cb = campbell(params, temperatures_K=list(temperatures_K), speeds_rpm=list(speeds_rpm))
    return {float(t): [round(c, 1) for c in cb.critical_speeds_rpm(t)] for t in temperatures_K}, cb


def _cached_branches(params: ModelParams, cache: Path, temperatures_K, workers, progress):
    """Run-up and run-down branches (continuation) at ``temperatures_K``, cached as Parquet."""
    from .sweep import SweepResult, continuation_sweep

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
#: runs (:func:`highfi.io.work_folder`).
OUTPUTS = ("report.md", "numbers.csv", "runs.parquet") + FIGURES


def is_replication_report(head: bytes) -> bool:
    """Whether a file's opening is a replication report's (its title, then the command that
    made it): how ``replicate --out`` knows a folder it filled before its outputs were
    recorded (:func:`highfi.io.named_folder`)."""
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
    params = params or ModelParams()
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
        "parameters, defaults of `highfi.ModelParams`)"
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
        "Where: the 1× crossings of the linearised model's modes (Campbell diagram, `highfi.modes`); how strong: "
        f"the response of runs from rest on a {grid[1] - grid[0]:g} rpm grid (peak rule of `highfi.peaks`: "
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
    from .plots import save_campbell, save_figure

    save_campbell(cb, out / "campbell.png")
    save_figure(cb.plot_map, out / "critical_speed_map.png")


def _branch_figure(branches, modal, out: Path) -> None:
    from .plots import save_figure

    def draw(ax):
        branches.plot(ax)
        for t, cs in modal.items():
            for c in cs:
                ax.axvline(c, color="0.6", lw=0.6, ls=":")
        ax.set_title("run-up (solid) and run-down (dashed); dotted: modal critical speeds", fontsize=9)

    save_figure(draw, out / "fig13_branches.png", (7, 4.5))
