"""Critical speeds as peaks of vibration vs speed, with the half-power amplification factor.

The rule (used by the calibration, the replication and the advisor alike): a critical
speed is a local maximum of RMS velocity vs speed whose topographic prominence is at least
``rel_prominence`` of its height and at least ``min_prominence_mm_s``. Its amplification
factor AF = N_c/(N₂ − N₁) comes from the half-power points (amplitude/√2) on either side,
linearly interpolated; where a side never falls to half power inside the range, the
range end is used and the AF is a lower bound (API 684 convention: conservative margin).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.signal import find_peaks

#: Default prominence rule.
REL_PROMINENCE = 0.2
MIN_PROMINENCE_MM_S = 1.0


@dataclass(frozen=True)
class CriticalSpeed:
    speed_rpm: float
    amplitude_mm_s: float
    prominence_mm_s: float
    half_power_low_rpm: float
    half_power_high_rpm: float
    amplification_factor: float

    def to_dict(self) -> dict:
        return {k: float(v) for k, v in self.__dict__.items()}


def _half_power_crossing(speeds, amps, i_peak, level, step):
    j = i_peak
    while 0 <= j + step < len(speeds):
        if amps[j + step] <= level:
            a0, a1 = amps[j], amps[j + step]
            s0, s1 = speeds[j], speeds[j + step]
            return s0 + (a0 - level) / (a0 - a1) * (s1 - s0)
        j += step
    return speeds[j]


def find_critical_speeds(speed_rpm, amplitude_mm_s, rel_prominence: float = REL_PROMINENCE,
                         min_prominence_mm_s: float = MIN_PROMINENCE_MM_S) -> list[CriticalSpeed]:
    """Critical speeds (rpm) of one vibration-vs-speed curve, by the module's prominence rule.

    ``speed_rpm`` must be increasing; NaN amplitudes (failed runs) are interpolated over.
    """
    s = np.asarray(speed_rpm, dtype=float)
    a = np.asarray(amplitude_mm_s, dtype=float)
    if s.ndim != 1 or s.shape != a.shape or s.size < 3:
        raise ValueError("need matching 1-D arrays of at least 3 speeds and amplitudes")
    if np.any(np.diff(s) <= 0):
        raise ValueError("speeds must be strictly increasing")
    good = np.isfinite(a)
    if good.sum() < 3:
        return []
    a = np.interp(s, s[good], a[good])
    idx, props = find_peaks(a, prominence=0.0)
    out = []
    for i, prom in zip(idx, props["prominences"]):
        if prom < max(min_prominence_mm_s, rel_prominence * a[i]):
            continue
        level = a[i] / np.sqrt(2.0)
        lo = _half_power_crossing(s, a, i, level, -1)
        hi = _half_power_crossing(s, a, i, level, +1)
        af = s[i] / max(hi - lo, 1e-9)
        out.append(CriticalSpeed(float(s[i]), float(a[i]), float(prom), float(lo), float(hi), float(af)))
    return out
