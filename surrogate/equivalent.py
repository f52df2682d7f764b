"""A surrogate trained with one pedestal material answering for another, through the fit
clearance: the equivalent operating point.

The high-fidelity model reads the temperature only through the fit clearance δ(T) of
eq. (20) — and, for an interference (δ ≤ 0), through the Lamé contraction of the outer
raceway (``highfi.model.assembly.pack``). So for a loose ring (δ > 0) a point (T, δ0) with
another pedestal *is* the trained pedestal's point (T′, δ0′) with the same clearance:

    δ = δ0 + g_given(T),   δ0′ = δ − g_trained(T′),   g(T) = δ(T) − δ0 (eq. (20))

with T′ = T where δ0′ lies inside the training box, else the nearest temperature of the
training range where it does (the trained pedestal opens with temperature, so every
clearance it covered at some temperature is reachable). ``tests/advisor/test_pedestal.py`` checks
it: the kernel's parameter vector of the two points is the same but for rounding — and for
the seat's sticking stiffness (issue #37), Mindlin's κ_M·k, whose ratio κ_M reads the
pedestal's E and ν (3.0 % off for Ti-6Al-4V, 2.1 % for Invar 36): to that, the mapped point
is an approximation too. For a bonded ring (δ ≤ 0) the raceway's Lamé contraction depends on the
pedestal's modulus and Poisson ratio and on T: the mapped point is then an
approximation, measured in ``docs/pedestal_materials.md`` (a bonded ring's vibration is
the model's smallest; the mapped point keeps the interference, not the contraction).

References
----------
.. [1] "Effect of Thermal-Related Fit Clearance between Outer Ring and Pedestal on the
   Vibration of Full Ceramic Ball Bearing", Shock and Vibration 2019, 8357807,
   doi:10.1155/2019/8357807, eqs. (11)–(20).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from highfi.model.params import ModelParams
from highfi.model.thermal import fit_clearance_m

#: Temperatures of the table that inverts g_trained(T) (K); g is linear in T to within
#: the self-weight term, so 401 nodes over 100–600 K resolve it to nm.
_NODES = 401


def thermal_opening_mm(temperature_K, params: ModelParams) -> np.ndarray:
    """g(T) = δ(T) − δ0 (mm), the thermal part of eq. (20), at the pedestal's temperature."""
    return np.asarray(fit_clearance_m(np.asarray(temperature_K, float), params, 0.0), float) * 1e3


@dataclass(frozen=True)
class EquivalentClearance:
    """Maps (T, δ0) of the ``given`` parameters (another pedestal) onto the ``trained``
    parameters' box ``temperature_K`` × ``initial_clearance_mm`` (module docs), and says
    where the given material's constant α holds (``material_temperature_K``)."""

    trained: ModelParams
    given: ModelParams
    temperature_K: tuple[float, float]
    initial_clearance_mm: tuple[float, float]
    #: Where the given material's constant expansion coefficient holds (K); None: not known
    #: (a user's own material), every temperature of the box.
    material_temperature_K: tuple[float, float] | None = None

    def within_material_range(self, temperature_K) -> np.ndarray:
        """Per row: the given temperature lies where the material's α holds."""
        T = np.asarray(temperature_K, float)
        if self.material_temperature_K is None:
            return np.ones(T.shape, bool)
        lo, hi = self.material_temperature_K
        return (T >= lo - 1e-9) & (T <= hi + 1e-9)

    def clearance_mm(self, temperature_K, initial_clearance_mm) -> np.ndarray:
        """δ(T) (mm) of the given pedestal."""
        return np.asarray(initial_clearance_mm, float) + thermal_opening_mm(temperature_K, self.given)

    def map(self, temperature_K, initial_clearance_mm) -> tuple[np.ndarray, np.ndarray]:
        """(T′, δ0′) of the trained pedestal with the same clearance δ (module docs)."""
        T = np.asarray(temperature_K, float)
        delta = self.clearance_mm(T, initial_clearance_mm)
        d0 = delta - thermal_opening_mm(T, self.trained)
        lo, hi = self.initial_clearance_mm
        out = (d0 < lo) | (d0 > hi)
        if out.any():
            nodes, g = self._table()
            target = delta[out] - np.clip(d0[out], lo, hi)  # g(T′) that puts δ0′ on the box's edge
            T_new = T.copy()
            T_new[out] = np.interp(target, g, nodes)         # clipped to the range at its ends
            T = T_new
            d0 = delta - thermal_opening_mm(T, self.trained)
            # the table's interpolation misses the edge by ~1e-8 mm: put the remapped rows that
            # reached it on it (δ changes by as much, far below any effect)
            d0[out] = np.where(np.abs(np.clip(d0[out], lo, hi) - d0[out]) < 1e-6, np.clip(d0[out], lo, hi), d0[out])
        return T, d0

    def _table(self) -> tuple[np.ndarray, np.ndarray]:
        """Nodes T (K) and g_trained(T) (mm), ordered by g for the inversion; refuses a
        trained pedestal whose opening is not monotone in T (there is no nearest T′ then)."""
        nodes = np.linspace(*self.temperature_K, _NODES)
        g = thermal_opening_mm(nodes, self.trained)
        d = np.diff(g)
        if not (np.all(d > 0) or np.all(d < 0)):
            raise ValueError("the trained pedestal's thermal opening g(T) is not monotone: no equivalent point")
        return (nodes, g) if d[0] > 0 else (nodes[::-1], g[::-1])

    def initial_clearance_domain_mm(self, temperature_range_K=None) -> tuple[float, float]:
        """The δ0 (mm, given pedestal) every temperature of ``temperature_range_K`` (default
        the training range) maps into the box: δ = δ0 + g_given(T) must lie within the
        clearances the trained pedestal covered, [δ0_lo + min g, δ0_hi + max g]."""
        t = np.linspace(*(temperature_range_K or self.temperature_K), _NODES)
        g_given = thermal_opening_mm(t, self.given)
        _, g_tr = self._table()
        lo, hi = self.initial_clearance_mm
        return float(lo + g_tr.min() - g_given.min()), float(hi + g_tr.max() - g_given.max())
