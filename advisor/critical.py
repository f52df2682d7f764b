"""Critical speeds from the surrogate, the API 684 separation margins, and the vibration map.

Critical speeds are peaks of the surrogate's predicted RMS velocity vs speed on a fine
grid, at each temperature and initial clearance, by the prominence rule of
:mod:`highfi.peaks` (prominence ≥ 20 % of the peak and ≥ 1 mm/s).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from highfi.peaks import CriticalSpeed, find_critical_speeds


def api684_margin_pct(af: float, below_window: bool) -> float:
    """Required separation margin (%) of a critical speed with amplification factor ``af``
    (API 684 / API 617): none for AF < 2.5; below the minimum operating speed
    SM = min(16, 17·(1 − 1/(AF − 1.5))); above the maximum continuous speed
    SM = min(26, 10 + 17·(1 − 1/(AF − 1.5)))."""
    if af < 2.5:
        return 0.0
    base = 17.0 * (1.0 - 1.0 / (af - 1.5))
    return min(16.0, base) if below_window else min(26.0, 10.0 + base)


def exclusion_zone_rpm(c: CriticalSpeed, margin_pct: float | None = None) -> tuple[float, float]:
    """Speeds the window must avoid around critical speed ``c``: a window above it must start
    at N_c·(1 + SM_below); a window below it must end at N_c·(1 − SM_above). ``margin_pct``
    overrides both with a fixed percentage."""
    below = api684_margin_pct(c.amplification_factor, True) if margin_pct is None else margin_pct
    above = api684_margin_pct(c.amplification_factor, False) if margin_pct is None else margin_pct
    return c.speed_rpm * (1 - above / 100.0), c.speed_rpm * (1 + below / 100.0)


@dataclass(frozen=True)
class VibrationMap:
    """Surrogate predictions over clearance × speed × temperature (arrays [c, s, t])."""

    clearances_mm: np.ndarray
    speeds_rpm: np.ndarray
    temperatures_K: np.ndarray
    median_mm_s: np.ndarray
    upper_mm_s: np.ndarray
    lower_mm_s: np.ndarray
    in_domain: np.ndarray


def vibration_map(model, clearances_mm, speeds_rpm, temperatures_K, confidence: float = 0.95) -> VibrationMap:
    """Evaluate the surrogate on the full grid in one batch (intervals at ``confidence``)."""
    import warnings

    c, s, t = (np.asarray(x, float) for x in (clearances_mm, speeds_rpm, temperatures_K))
    C, S, T = np.meshgrid(c, s, t, indexing="ij")
    q = pd.DataFrame({"temperature_K": T.ravel(), "speed_rpm": S.ravel(), "initial_clearance_mm": C.ravel()})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        pred = model.predict_frame(q, confidence, warn=False)
    shape = C.shape
    return VibrationMap(c, s, t, pred.vibration_mm_s.to_numpy().reshape(shape), pred.upper_mm_s.to_numpy().reshape(shape),
                        pred.lower_mm_s.to_numpy().reshape(shape), pred.in_domain.to_numpy().reshape(shape))


def critical_speeds_by_cell(vmap: VibrationMap) -> list[list[list[CriticalSpeed]]]:
    """[c][t] → critical speeds of the median curve vs speed."""
    return [[find_critical_speeds(vmap.speeds_rpm, vmap.median_mm_s[i, :, k]) for k in range(len(vmap.temperatures_K))]
            for i in range(len(vmap.clearances_mm))]
