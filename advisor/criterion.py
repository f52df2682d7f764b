"""The vibration criterion of the advice: a limit on the quantity the model predicts, the
RMS velocity of the bearing's outer ring (article eq. (21)).

Three ways to state it:

* ``relative`` (default): at most ``ratio`` times the ring velocity of the same bearing
  with a tight ring at the same speed. The tight reference is the article's own fit at its
  cold end, δ = 0.003 mm at 100 K: a ring held by the bore (δ/2 far below the rotor's mass
  eccentricity, so it cannot float; `highfi.modes` calls it *resting*), which the article
  presents as the quiet state ("vibration varies little with speed"). Not the bonded
  interference fit: there the model's ring only moves by its elastic deflection on the
  1e9 N/m bore (0.1–6 mm/s), a denominator that says nothing about rattle. The reference
  grows with speed as the unbalance force does, so the criterion judges what the *fit*
  adds (rattle, impacts, resonance), not what the balance grade does anyway. Default
  ratio 10 (+20 dB): *assumed*, the rule of thumb of vibration monitoring for a change
  that needs action (+6 dB is the usual alert); a designer chooses with
  ``--vibration-ratio``.
* ``absolute``: a number in mm/s (``--vibration-limit-mm-s``) for the ring itself.
* ``iso``: an ISO 10816-3 / 20816-3 zone boundary (``--machine-class``). The standard
  judges a machine *casing*; the ring's own velocity is far larger, so this is a
  conservative stand-in, not a compliance statement (said in the report).

References
----------
.. [1] ISO 20816-3:2022 (formerly ISO 10816-3:2009), Mechanical vibration — Measurement
   and evaluation of machine vibration — Part 3, Table A.1 (zone boundaries).
.. [2] ISO 13373-1:2002, Condition monitoring and diagnostics of machines — Vibration
   condition monitoring — Part 1 (baselines and changes relative to them).
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from importlib.resources import files

import numpy as np

from highfi.params import ParameterError, check_range

#: Default ratio of the relative criterion (+20 dB). *Assumed* (module docs).
DEFAULT_VIBRATION_RATIO = 10.0
#: The tight-ring reference state: the article's δ0 = 0.003 mm at T0 = 100 K (module docs).
REFERENCE_CLEARANCE_MM = 0.003
ZONES = ("A/B", "B/C", "C/D")


def vibration_limits() -> dict:
    """The ISO 10816-3 / 20816-3 zone table shipped with the advisor (with its source)."""
    return json.loads((files("advisor") / "limits.json").read_text(encoding="utf-8"))


@dataclass(frozen=True)
class Criterion:
    """A resolved vibration criterion: ``limits(speeds)`` gives the limit (mm/s) per speed."""

    kind: str                     # relative | absolute | iso
    value: float                  # the ratio (relative) or the limit in mm/s
    source: str
    reference_mm_s: tuple[float, ...] | None = None   # tight-ring reference per speed (relative)
    speeds_rpm: tuple[float, ...] | None = None

    def limits(self, speeds_rpm) -> np.ndarray:
        """The limit (mm/s) at each speed of ``speeds_rpm``."""
        s = np.asarray(speeds_rpm, float)
        if self.kind != "relative":
            return np.full(s.shape, self.value)
        return self.value * np.interp(s, self.speeds_rpm, self.reference_mm_s)

    def describe(self) -> str:
        """The criterion in words, as the sentence prints it."""
        if self.kind == "relative":
            return (f"≤ {self.value:g}× the ring velocity of a tight ring at the same speed "
                    f"({20 * np.log10(self.value):+.0f} dB; {self.source})")
        return f"≤ {self.value:g} mm/s ({self.source})"

    def to_dict(self) -> dict:
        """JSON-ready criterion (kind, value, description, source)."""
        d = {"kind": self.kind, "value": self.value, "source": self.source, "description": self.describe()}
        if self.kind == "relative":
            d["reference"] = {"initial_clearance_mm": REFERENCE_CLEARANCE_MM,
                              "speeds_rpm": list(self.speeds_rpm), "reference_mm_s": list(self.reference_mm_s)}
        return d

    def with_value(self, value: float) -> "Criterion":
        """The same criterion with another ratio or limit (for the sensitivity table)."""
        return Criterion(self.kind, float(value), self.source, self.reference_mm_s, self.speeds_rpm)


def resolve_criterion(model, speeds_rpm, vibration_limit_mm_s: float | None = None,
                      vibration_ratio: float | None = None, machine_class: str | None = None,
                      zone_boundary: str = "B/C") -> Criterion:
    """The criterion a request asks for (at most one of limit, ratio, machine class)."""
    given = [x is not None for x in (vibration_limit_mm_s, vibration_ratio, machine_class)]
    if sum(given) > 1:
        raise ParameterError("give at most one of vibration_limit_mm_s, vibration_ratio and machine_class")
    if vibration_limit_mm_s is not None:
        v = check_range("vibration_limit_mm_s", vibration_limit_mm_s, 0.0, 1e4, low_inclusive=False, unit="mm/s")
        return Criterion("absolute", v, "user limit on the ring's RMS velocity")
    if machine_class is not None:
        table = vibration_limits()
        if machine_class not in table["classes"]:
            raise ParameterError(f"machine_class {machine_class!r} unknown; allowed: {', '.join(table['classes'])}")
        if zone_boundary not in ZONES:
            raise ParameterError(f"zone_boundary {zone_boundary!r}; allowed: {', '.join(ZONES)}")
        return Criterion("iso", float(table["classes"][machine_class][zone_boundary]),
                         f"ISO 10816-3 {machine_class} zone {zone_boundary} (a casing limit)")
    ratio = DEFAULT_VIBRATION_RATIO if vibration_ratio is None else check_range(
        "vibration_ratio", vibration_ratio, 1.0, 1000.0)
    s = np.asarray(sorted(set(float(x) for x in speeds_rpm)))
    T0 = model.params.thermal.initial_temperature_K
    t_lo = max(T0, model.domain_bounds()["temperature_K"][0])
    pts = {"temperature_K": np.full(s.shape, t_lo), "speed_rpm": s,
           "initial_clearance_mm": np.full(s.shape, REFERENCE_CLEARANCE_MM)}
    import pandas as pd

    ref = model.predict_frame(pd.DataFrame(pts), 0.95, warn=False).vibration_mm_s.to_numpy()
    src = "default, assumed" if vibration_ratio is None else "user ratio"
    return Criterion("relative", float(ratio), src, tuple(float(x) for x in ref), tuple(float(x) for x in s))
