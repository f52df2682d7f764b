"""Physics-informed features of the surrogates, from the user inputs (K, rpm, mm).

The clearance δ(T) (article eq. (20), from ``highfi``) is what really changes with
temperature, so it is a feature of its own; the rotation frequency and the unbalance
force scale carry the speed dependence; the ratio of the radial play δ/2 to the rotor's
unbalance excursion says whether the ring can rattle or is held.
"""
from __future__ import annotations

import math

from typing import TYPE_CHECKING

import numpy as np

from highfi.domain import MODEL_LIMITS
from highfi.params import ModelParams, ParameterError
from highfi.thermal import fit_clearance_m

if TYPE_CHECKING:
    import pandas as pd

#: The inputs a surrogate is queried with.
INPUTS = ["temperature_K", "speed_rpm", "initial_clearance_mm"]
#: Optional inputs: used as features only if they vary in the training data.
OPTIONAL_INPUTS = ["friction", "axial_load_N", "radial_load_N"]
FEATURES = ["temperature_K", "speed_krpm", "initial_clearance_mm", "clearance_mm", "play_over_excursion"]


def validate_inputs(df: pd.DataFrame, columns=INPUTS) -> pd.DataFrame:
    """Check the query columns exist and hold finite numbers in plausible units: rejects
    NaN, non-positive speeds and temperatures (kelvin), clearances beyond ±1 mm."""
    import pandas as pd

    missing = [c for c in columns if c not in df]
    if missing:
        raise ParameterError(f"missing input column(s) {', '.join(missing)}; need {', '.join(columns)}")
    out = df[list(columns)].apply(pd.to_numeric, errors="coerce").astype(float)
    check_point({c: out[c].to_numpy() for c in columns})
    return out


def check_point(q: dict) -> None:
    """The unit checks of :func:`validate_inputs` on arrays (the fast single-query path)."""
    for c, v in q.items():
        v = np.asarray(v, float)
        if not np.all(np.isfinite(v)):
            raise ParameterError(f"{c} must be finite numbers (found NaN or a non-number)")
        r = MODEL_LIMITS.get(c)
        if r is not None and not np.all((v >= r.low if r.low_inclusive else v > r.low) & (v <= r.high)):
            lb = "[" if r.low_inclusive else "("
            raise ParameterError(f"{c} must lie in {lb}{r.low:g}, {r.high:g}] {r.unit} ({r.description})")


def physics_features(inputs: pd.DataFrame, params: ModelParams | None = None,
                     extra: list[str] | None = None) -> np.ndarray:
    """Feature matrix (n × len(FEATURES) + len(extra)) of validated inputs."""
    params = params or ModelParams()
    T = np.asarray(inputs["temperature_K"], float)
    n = np.asarray(inputs["speed_rpm"], float)
    d0 = np.asarray(inputs["initial_clearance_mm"], float)
    delta_mm = fit_clearance_m(T, params, 0.0) * 1e3 + d0  # δ(T) = δ0 + δp − δo, eq. (20)
    omega = n * 2 * math.pi / 60
    dyn = params.dynamics
    k_s = max(0.5 * (dyn.support_stiffness_y_N_m + dyn.support_stiffness_z_N_m), 1e5)
    excursion_mm = dyn.unbalance_kg_m * omega ** 2 / k_s * 1e3 + 1e-4
    ratio = np.log1p(np.clip(0.5 * delta_mm, 0.0, None) / excursion_mm)
    cols = [T, n / 1000.0, d0, delta_mm, ratio]
    for c in extra or []:
        cols.append(np.asarray(inputs[c], float))
    return np.column_stack(cols)
