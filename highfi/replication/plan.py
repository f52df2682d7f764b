"""The replication's plan of runs and how its results are read: the article's speeds and
the match tolerance, the uniform speed grid, the ball-set seeds of an ensemble, one run's
:class:`Spec` and the studies' runs (:func:`studies`), and the readers the findings and the
report share (a point's ensemble, mean curves, the 18000 rpm study by temperature, spectral
peaks at harmonics, the speed curves and their local minima).

References
----------
.. [1] "Effect of Thermal-Related Fit Clearance between Outer Ring and Pedestal on the
   Vibration of Full Ceramic Ball Bearing", Shock and Vibration 2019, 8357807,
   doi:10.1155/2019/8357807 (Figures 4, 6, 8–16); MODEL.md §3–§5.
"""
from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass

import numpy as np

from highfi.model.params import ModelParams
from highfi.version import code_version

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
#: The article's seat of the outer ring: eqs. (8)–(10) hold the ring axially by a spring and
#: give its faces no friction, so the replication floats it axially
#: (``Dynamics.ring_seat``); the toolkit's default seats a preloaded ring on its shoulder.
ARTICLE_SEAT = "floating"


def article_params() -> ModelParams:
    """The article's model: the defaults of :class:`highfi.ModelParams` (its Table 1 and the
    calibrated assumptions) with the ring's seat the article's, :data:`ARTICLE_SEAT`.

    References
    ----------
    .. [1] Shock and Vibration 2019, 8357807, eqs. (8)–(10); MODEL.md §3.
    """
    return ModelParams().replace(**{"dynamics.ring_seat": ARTICLE_SEAT})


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


def rms_of(results, specs):
    """The RMS ring velocity (mm/s) of each run of ``specs``, in their order."""
    return np.array([results[s]["metrics"]["rms_velocity_mm_s"] for s in specs])


def harmonics_of(results, spec):
    """The 1×…6× harmonic amplitudes (mm/s) of one run."""
    m = results[spec]["metrics"]
    return np.array([m[f"harmonic_{k}x_mm_s"] for k in range(1, 7)])


def by_point(specs) -> dict[tuple, list]:
    """Specs grouped by operating point (T, speed, friction, duration), the seeds together,
    in a stable order (T, then friction, then speed)."""
    groups: dict[tuple, list] = {}
    for s in specs:
        groups.setdefault((s.temperature_K, s.friction, s.speed_rpm, s.duration_s), []).append(s)
    return {k: sorted(v, key=lambda s: s.seed) for k, v in sorted(groups.items())}


def mean_curves(results, specs) -> dict[tuple, tuple[np.ndarray, np.ndarray]]:
    """{(T, friction): (speeds, RMS velocity averaged over the seeds)} of a speed study."""
    curves: dict[tuple, list] = {}
    for (t, f, n, _), g in by_point(specs).items():
        curves.setdefault((t, f), []).append((n, float(np.mean(rms_of(results, g)))))
    return {k: (np.array([n for n, _ in v]), np.array([r for _, r in v])) for k, v in curves.items()}


def ensemble_note(specs) -> str:
    """" (mean of N ball sets)" for a study run on N > 1 seeds per point, else ""."""
    n = len(next(iter(by_point(specs).values())))
    return f" (mean of {n} ball sets)" if n > 1 else ""


def ensemble_mean(values) -> tuple[float, float]:
    """Mean and standard error of the mean of one quantity over a point's seeds."""
    v = np.asarray(values, float)
    return float(v.mean()), float(v.std(ddof=1) / np.sqrt(v.size)) if v.size > 1 else 0.0


def fig9_by_temperature(results, plan):
    """The 18000 rpm study (Figs. 9–10) by temperature: the groups of seeds, the seed-0 run
    of each (its spectrum and track are shown) and the 1…6× amplitudes averaged over the
    seeds (mm/s, one row per temperature)."""
    groups = list(by_point(plan["fig9"]).values())
    return groups, [g[0] for g in groups], np.array([np.mean([harmonics_of(results, s) for s in g], axis=0)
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


def quick_plan(plan: dict) -> bool:
    """Whether ``plan`` is the reduced (``--quick``) set of runs."""
    return len({s.speed_rpm for s in plan["speed"]}) < len(SPEED_GRID_RPM)


def speed_curves(results: dict, plan: dict) -> dict[float, dict]:
    """{T: {"speed", "rms", "coverage"}} of the speed study (runs from rest), each point the
    mean over its ball sets."""
    out: dict[float, dict] = {}
    for (t, _, n, _), group in by_point(plan["speed"]).items():   # the seeds of a point averaged
        c = out.setdefault(t, {"speed": [], "rms": [], "coverage": []})
        c["speed"].append(n)
        c["rms"].append(float(np.mean(rms_of(results, group))))
        c["coverage"].append(float(np.mean([results[s]["metrics"]["track_coverage"] for s in group])))
    return {t: {"speed": c["speed"], "rms": np.array(c["rms"]), "coverage": np.array(c["coverage"])}
            for t, c in sorted(out.items())}


def local_minima(speeds, rms, coverage) -> list[tuple[float, float]]:
    """Interior local minima of an RMS-vs-speed curve whose depth is at least
    ``REL_PROMINENCE`` of the lower neighbouring maximum (the peak rule, upside down), as
    (speed, track coverage there)."""
    from highfi.analysis.peaks import REL_PROMINENCE
    from scipy.signal import find_peaks

    r = np.asarray(rms, float)
    idx, props = find_peaks(-r, prominence=0.0)
    return [(float(speeds[i]), float(coverage[i])) for i, pr in zip(idx, props["prominences"])
            if pr >= REL_PROMINENCE * (r[i] + pr)]
