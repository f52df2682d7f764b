"""The article's findings as data: one table (:data:`FINDINGS`) — id, the article's words,
the rule that decides PASS, the study it reads, the figure that shows it — evaluated by one
function (:func:`evaluate`) on the numbers of a replication (:class:`Readings`).

To change how a finding is judged, change its row: its ``check`` is a small named function
of the readings that returns the evidence (the numbers it read, in words) and the verdict.
The report's table and the JSON of ``fitadvisor replicate`` are rendered from the result.

References
----------
.. [1] "Effect of Thermal-Related Fit Clearance between Outer Ring and Pedestal on the
   Vibration of Full Ceramic Ball Bearing", Shock and Vibration 2019, 8357807,
   doi:10.1155/2019/8357807 — Figures 4, 6, 8–16; MODEL.md §5 lists the findings.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Callable

import numpy as np


@dataclass
class Finding:
    """One of the article's findings: its words, the evidence computed from the runs, PASS or FAIL."""

    id: str
    article: str
    evidence: str
    passed: bool

    def row(self) -> str:
        """The finding as a row of the report's Markdown table."""
        return f"| {self.id} | {self.article} | {self.evidence} | **{'PASS' if self.passed else 'FAIL'}** |"


class Readings:
    """The numbers the findings read, computed once on first use from a replication's runs.

    Parameters
    ----------
    results : dict
        Spec → run (metrics, spectrum, track) of :func:`highfi.replication.run_all`.
    plan : dict
        Study name → specs (:func:`highfi.replication.studies`); a plan may hold only some
        studies (the sensitivity study has only ``speed``).
    params : ModelParams
        The parameters of the runs.
    modal : dict
        Temperature (K) → modal critical speeds (rpm), the Campbell crossings.
    """

    def __init__(self, results: dict, plan: dict, params, modal: dict | None = None):
        self.results, self.plan, self.params, self.modal = results, plan, params, modal or {}

    # -- δ(T) (Figure 4) --------------------------------------------------------------
    @cached_property
    def clearance_mm(self) -> np.ndarray:
        """δ at 100 / 300 / 600 K (mm, eq. (20))."""
        from .thermal import clearance_table

        return clearance_table([100.0, 300.0, 600.0], self.params).clearance_m * 1e3

    # -- the 18000 rpm study (Figures 9–12) ------------------------------------------
    @cached_property
    def fig9(self):
        """(groups of seeds, the seed-0 spec of each, seed-mean 1…6× amplitudes) by temperature."""
        from .replication import _fig9_by_temperature

        return _fig9_by_temperature(self.results, self.plan)

    @cached_property
    def fig9_note(self) -> str:
        """" (mean of N ball sets)" of the 18000 rpm study."""
        from .replication import _ensemble_note

        return _ensemble_note(self.plan["fig9"])

    @cached_property
    def peaks_at_harmonics(self) -> list[bool]:
        """Per temperature: the three largest spectral peaks of the seed-0 run sit on k·f_r."""
        from .replication import spectral_peaks_at_harmonics

        return [spectral_peaks_at_harmonics(self.results[s], s.speed_rpm)[0] for s in self.fig9[1]]

    @cached_property
    def harmonic_sums(self) -> list[tuple[float, float]]:
        """Per temperature: the sum of the 1…6× amplitudes, mean and standard error over the seeds."""
        from .replication import _ensemble, _harm

        return [_ensemble([_harm(self.results, s).sum() for s in g]) for g in self.fig9[0]]

    @cached_property
    def coverage(self) -> dict[float, float]:
        """Track coverage at 18000 rpm by temperature, mean over the seeds."""
        return {g[0].temperature_K: float(np.mean([self.results[s]["metrics"]["track_coverage"] for s in g]))
                for g in self.fig9[0]}

    # -- the speed study (Figures 6, 13) ----------------------------------------------
    @cached_property
    def curves(self) -> dict[float, dict]:
        """The speed curves by temperature (mean over the seeds)."""
        from .replication import speed_curves

        return speed_curves(self.results, self.plan)

    @cached_property
    def response_peaks(self) -> dict[float, list[float]]:
        """Peaks of each speed curve (the prominence rule of :mod:`highfi.peaks`), rpm."""
        from .peaks import find_critical_speeds

        return {t: [c.speed_rpm for c in find_critical_speeds(c_["speed"], c_["rms"])] for t, c_ in self.curves.items()}

    @cached_property
    def full_speed_grid(self) -> bool:
        """Whether the speed study is on the full 1000 rpm grid (not ``--quick``)."""
        from .replication import quick_plan

        return not quick_plan(self.plan)

    # -- friction (Figure 16) -----------------------------------------------------------
    @cached_property
    def friction(self) -> tuple[dict, dict, str]:
        """(mean |gap| % with/without friction, correlation of the two curves, ensemble note) by T."""
        from .replication import _ensemble_note, _mean_curves

        curves16 = _mean_curves(self.results, self.plan["fig16"])
        gaps, corr = {}, {}
        for t in sorted({t for t, _ in curves16}):
            (_, ra), (_, rb) = curves16[(t, 0.2)], curves16[(t, 0.0)]
            gaps[t] = float(np.mean(np.abs(ra - rb) / rb) * 100)
            corr[t] = float(np.corrcoef(ra, rb)[0, 1]) if len(ra) > 2 else 1.0
        return gaps, corr, _ensemble_note(self.plan["fig16"])


# ------------------------------------------------------------------------ the checks
def _near(xs, a: float) -> bool:
    from .replication import CRITICAL_MATCH_RPM

    return any(abs(x - a) <= CRITICAL_MATCH_RPM for x in xs)


def check_1(r: Readings) -> tuple[str, bool]:
    """δ within 0.2 µm of 0.003 / 0.1515 mm at 100 / 300 K and within 1 µm of 0.385 mm at 600 K."""
    d = r.clearance_mm
    return (f"{d[0]:.4f} / {d[1]:.4f} / {d[2]:.4f} mm",
            abs(d[0] - 0.003) < 2e-4 and abs(d[1] - 0.1515) < 2e-4 and abs(d[2] - 0.385) < 1e-3)


def check_2a(r: Readings) -> tuple[str, bool]:
    """The three largest spectral peaks within one bin of k·f_r at every temperature."""
    f9 = r.fig9[1]
    return ("three largest peaks within one bin of k·f_r at " +
            ", ".join(f"{s.temperature_K:g} K: {'yes' if o else 'no'}" for s, o in zip(f9, r.peaks_at_harmonics)),
            all(r.peaks_at_harmonics))


def check_2b(r: Readings) -> tuple[str, bool]:
    """The largest harmonic order (seed mean) is 1 or 2 at every temperature."""
    f9, H9 = r.fig9[1], r.fig9[2]
    largest = [int(np.argmax(h)) + 1 for h in H9]
    return (f"largest harmonic order by T{r.fig9_note}: " + ", ".join(f"{s.temperature_K:g} K: {k}×"
                                                                   for s, k in zip(f9, largest)),
            all(k in (1, 2) for k in largest))


def check_3a(r: Readings) -> tuple[str, bool]:
    """The sum of the 1…6× amplitudes (seed mean) rises at every temperature step."""
    sums, f9 = r.harmonic_sums, r.fig9[1]
    tot = np.array([m for m, _ in sums])
    return (f"sum of 1…6× amplitudes{r.fig9_note}: " +
            ", ".join(f"{s.temperature_K:g} K {m:.1f} ± {e:.1f}" for s, (m, e) in zip(f9, sums)) + " mm/s",
            bool(np.all(np.diff(tot) > 0)))


def _has_3b_temperatures(r: Readings) -> bool:
    return {200.0, 300.0, 500.0, 600.0} <= {s.temperature_K for s in r.fig9[1]}


def check_3b(r: Readings) -> tuple[str, bool]:
    """The 200→300 K increase of the harmonic sum is ≥ 0 and below the 500→600 K one."""
    sums = r.harmonic_sums
    tot = np.array([m for m, _ in sums])
    i = {s.temperature_K: k for k, s in enumerate(r.fig9[1])}
    slow, fast = tot[i[300.0]] - tot[i[200.0]], tot[i[600.0]] - tot[i[500.0]]

    def se(a, b):
        return float(np.hypot(sums[i[a]][1], sums[i[b]][1]))

    return (f"increase{r.fig9_note} 200→300 K {slow:.1f} ± {se(200.0, 300.0):.1f}, "
            f"500→600 K {fast:.1f} ± {se(500.0, 600.0):.1f} mm/s", bool(0 <= slow < fast))


def check_4a(r: Readings) -> tuple[str, bool]:
    """The RMS spread over speed at 600 K is at least 5× the 100 K spread ("varies little"
    vs "pronounced changes": an order-of-magnitude reading of Figure 6)."""
    lo, hi = r.curves[100.0]["rms"], r.curves[600.0]["rms"]
    return (f"RMS spread over speed: 100 K {np.ptp(lo):.1f} mm/s, 600 K {np.ptp(hi):.1f} mm/s",
            bool(np.ptp(hi) >= 5 * np.ptp(lo)))


def check_4b(r: Readings) -> tuple[str, bool]:
    """At least one modal critical speed at 600 K has a response peak within ±2000 rpm."""
    from .replication import CRITICAL_MATCH_RPM

    m600, peaks = r.modal.get(600.0, []), r.response_peaks[600.0]
    shown = [c for c in m600 if _near(peaks, c)]
    return (f"modal critical speeds {np.round(m600).tolist()} rpm; response peaks (prominence rule) "
            f"{peaks} rpm; critical speeds with a peak within ±{CRITICAL_MATCH_RPM:g}: {np.round(shown).tolist()}",
            bool(shown))


def check_4c_600(r: Readings) -> tuple[str, bool]:
    """A modal critical speed and a response peak within ±2000 rpm of both 20000 and 30000 rpm."""
    from .replication import ARTICLE_CRITICAL_RPM, CRITICAL_MATCH_RPM

    m600, peaks = r.modal.get(600.0, []), r.response_peaks[600.0]
    ok = [_near(m600, a) and _near(peaks, a) for a in ARTICLE_CRITICAL_RPM]
    return (f"modal critical speeds {np.round(m600).tolist()}, response peaks {peaks} rpm; "
            f"both within ±{CRITICAL_MATCH_RPM:g} of 20000 / 30000: {ok}", all(ok))


def check_4c_300(r: Readings) -> tuple[str, bool]:
    """Dips (track coverage ≥ 0.5) at the modal critical speeds near 20000 and 30000 rpm,
    and response peaks near 15000 and 25000 rpm."""
    from .replication import (ARTICLE_300K_MAXIMA_RPM, ARTICLE_CRITICAL_RPM, CRITICAL_MATCH_RPM, DIP_COVERAGE,
                              local_minima)

    c3, m300, peaks = r.curves[300.0], r.modal.get(300.0, []), r.response_peaks[300.0]
    dips = local_minima(c3["speed"], c3["rms"], c3["coverage"])
    dip_ok = [_near(m300, a) and any(abs(d - a) <= CRITICAL_MATCH_RPM and cov >= DIP_COVERAGE for d, cov in dips)
              for a in ARTICLE_CRITICAL_RPM]
    max_ok = [_near(peaks, a) for a in ARTICLE_300K_MAXIMA_RPM]
    return (f"modal critical speeds {np.round(m300).tolist()} rpm; dips (speed, coverage) "
            f"{[(d, round(c, 2)) for d, c in dips]}; peaks {peaks}; dips at 20000/30000 with "
            f"coverage ≥ {DIP_COVERAGE:g}: {dip_ok}; peaks at 15000/25000: {max_ok}", all(dip_ok) and all(max_ok))


def check_5a(r: Readings) -> tuple[str, bool]:
    """The track covers more of the bore at the smallest clearance (coldest) than at the largest."""
    cov = r.coverage
    return (f"track coverage at 18000 rpm{r.fig9_note}: " + ", ".join(f"{t:g} K {c:.2f}" for t, c in sorted(cov.items())),
            bool(cov[min(cov)] > cov[max(cov)]))


def check_5b(r: Readings) -> tuple[str, bool]:
    """At the hottest temperature the track's highest point stays below 0.9·δ/2."""
    big = r.results[max(r.fig9[1], key=lambda s: s.temperature_K)]
    reach = float(np.max(big["track_z_um"])) / (0.5 * big["clearance_mm"] * 1e3)
    return f"at {max(r.coverage):g} K the highest point of the track is at {reach:.2f}·δ/2", bool(reach < 0.9)


def check_6a(r: Readings) -> tuple[str, bool]:
    """The speed curves with f = 0.2 and f = 0 correlate above 0.8 at every temperature."""
    _, corr, note = r.friction
    return (f"correlation of the two speed curves{note}: " + ", ".join(f"{t:g} K {c:.2f}" for t, c in corr.items()),
            all(c > 0.8 for c in corr.values()))


def check_6b(r: Readings) -> tuple[str, bool]:
    """The mean |gap| between the two curves falls at every temperature step."""
    gaps, _, note = r.friction
    return (f"mean |gap|{note}: " + ", ".join(f"{t:g} K {v:.1f} %" for t, v in gaps.items()),
            bool(np.all(np.diff(list(gaps.values())) < 0)))


def check_8(r: Readings) -> tuple[str, bool]:
    """Each of the 1…3× amplitudes at 24000 rpm is larger at 300 K than at 100 K."""
    from .replication import _harm

    f8 = sorted(r.plan["fig8"], key=lambda s: s.temperature_K)
    h100, h300 = _harm(r.results, f8[0]), _harm(r.results, f8[1])
    return (f"1…3× amplitudes 100 K {np.round(h100[:3], 2).tolist()} → 300 K {np.round(h300[:3], 2).tolist()} mm/s",
            bool(np.all(h300[:3] > h100[:3])))


@dataclass(frozen=True)
class FindingRule:
    """One row of :data:`FINDINGS`.

    Attributes
    ----------
    id : str
        The finding's number in MODEL.md §5.
    article : str
        What the article reports, in its words.
    reads : str
        The study (``studies()`` key) whose runs it reads.
    figure : str
        The report figure that shows it.
    check : callable
        ``check(readings) → (evidence, passed)``; its docstring is the rule.
    applies : callable, optional
        ``applies(readings) → bool``: the rule needs runs a plan may lack (quick plans).
    """

    id: str
    article: str
    reads: str
    figure: str
    check: Callable[[Readings], tuple[str, bool]]
    applies: Callable[[Readings], bool] | None = None

    @property
    def rule(self) -> str:
        """What PASS means, in words (the check's docstring)."""
        return " ".join((self.check.__doc__ or "").split())


#: The article's findings, in the report's order (MODEL.md §5).
FINDINGS: tuple[FindingRule, ...] = (
    FindingRule("1", "δ(T) = 0.003 mm at 100 K, 0.1515 mm at 300 K, ≈ 0.385 mm at 600 K", "—", "fig04_clearance.png",
                check_1),
    FindingRule("2a", "At 18000 rpm the spectrum peaks at f_r = 300 Hz and its harmonics; frequencies stay put", "fig9",
                "fig09_spectra_18000rpm.png", check_2a),
    FindingRule("2b", "f_r and 2f_r dominate", "fig9", "fig10_harmonics.png", check_2b),
    FindingRule("3a", "Harmonic amplitudes grow monotonically with T", "fig9", "fig10_harmonics.png", check_3a),
    FindingRule("3b", "… slowly up to 300 K, faster at 500–600 K", "fig9", "fig10_harmonics.png", check_3b,
                _has_3b_temperatures),
    FindingRule("4a", "At 100 K vibration varies little with speed; at 600 K it changes strongly", "speed",
                "fig06_speed.png", check_4a),
    FindingRule("4b", "At 600 K pronounced peaks at critical speeds", "speed", "fig13_speed.png", check_4b,
                lambda r: r.full_speed_grid),
    FindingRule("4c-600K", "At 600 K the peaks sit at the critical speeds ≈ 20000 and 30000 rpm", "speed",
                "fig13_speed.png", check_4c_600, lambda r: r.full_speed_grid),
    FindingRule("4c-300K", "At 300 K the same critical speeds (≈ 20000/30000 rpm) show as dips where the track covers "
                "the clearance; the vibration peaks between them, at 15000 and 25000 rpm", "speed", "fig13_speed.png",
                check_4c_300, lambda r: r.full_speed_grid),
    FindingRule("5a", "Small clearance: the track follows the bore (near a circle); large clearance: irregular, the ring "
                "covers less of the bore", "fig9", "fig11_12_tracks_by_temperature.png", check_5a),
    FindingRule("5b", "Large clearance: the ring does not reach the top of the bore", "fig9",
                "fig11_12_tracks_by_temperature.png", check_5b),
    FindingRule("6a", "With f = 0 instead of 0.2 the trends stay similar", "fig16", "fig16_friction.png", check_6a),
    FindingRule("6b", "… and the gap between the two shrinks as T rises", "fig16", "fig16_friction.png", check_6b),
    FindingRule("8", "24000 rpm: peaks near 400, 800, 1200 Hz; amplitudes rise from 100 K to 300 K", "fig8",
                "fig08_spectrum_24000rpm.png", check_8),
)


def evaluate(readings: Readings, ids: set[str] | None = None) -> list[Finding]:
    """The findings of :data:`FINDINGS` (those in ``ids``, default all) that apply to the
    readings' plan, each judged by its rule."""
    out = []
    for rule in FINDINGS:
        if (ids is not None and rule.id not in ids) or (rule.applies is not None and not rule.applies(readings)):
            continue
        evidence, passed = rule.check(readings)
        out.append(Finding(rule.id, rule.article, evidence, bool(passed)))
    return out
