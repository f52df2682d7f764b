"""Evaluation of a surrogate on held-out high-fidelity runs (a separate design: no leakage).

Main target, log RMS velocity: R², RMSE (log), mean absolute error in mm/s, 95 % interval
coverage, a calibration curve (observed vs nominal coverage), error by region
(temperature band × speed band), and a plain baseline (scikit-learn's default GP on the
raw inputs) for comparison.
"""
from __future__ import annotations

import numpy as np
import pandas as pd
from scipy.stats import norm

from .campaign import store
from .features import validate_inputs
from .model import MAIN_TARGET, from_latent, to_latent

NOMINAL_LEVELS = (0.5, 0.68, 0.8, 0.9, 0.95, 0.99)
T_BANDS = (100.0, 300.0, 450.0, 600.0)
SPEED_BANDS = (9000.0, 20000.0, 30000.0, 40000.0)
#: Quality gates of a reference surrogate (issue #6), log RMS velocity, held out.
R2_MIN = 0.95
COVERAGE_RANGE = (0.90, 0.98)


def _scores(y, mu, sd) -> dict:
    e = y - mu
    out = {"n": int(len(y)), "r2_log": float(1 - np.sum(e ** 2) / np.sum((y - y.mean()) ** 2)),
           "rmse_log": float(np.sqrt(np.mean(e ** 2))),
           "mae_mm_s": float(np.mean(np.abs(from_latent(MAIN_TARGET, y) - from_latent(MAIN_TARGET, mu))))}
    if sd is not None:
        out["coverage_95"] = float(np.mean(np.abs(e) <= norm.ppf(0.975) * sd))
        out["calibration"] = {f"{p:g}": float(np.mean(np.abs(e) <= norm.ppf(0.5 + p / 2) * sd)) for p in NOMINAL_LEVELS}
        out["mean_interval_width_log"] = float(np.mean(2 * norm.ppf(0.975) * sd))
    return out


def evaluate(model, holdout: pd.DataFrame) -> dict:
    """Scores of ``model`` on the successful runs of ``holdout``."""
    ok = store.successful(holdout)
    q = model.query_frame(ok)
    y = to_latent(MAIN_TARGET, ok[MAIN_TARGET].to_numpy(float))
    mu, sd = model.predict_latent(q)
    res = _scores(y, mu, sd)
    regions = []
    t_lab = [f"{a:g}–{b:g}" for a, b in zip(T_BANDS, T_BANDS[1:])]
    s_lab = [f"{a:g}–{b:g}" for a, b in zip(SPEED_BANDS, SPEED_BANDS[1:])]
    tb = pd.cut(ok["temperature_K"], T_BANDS, labels=t_lab, include_lowest=True)
    sb = pd.cut(ok["speed_rpm"], SPEED_BANDS, labels=s_lab, include_lowest=True)
    for (t, s), idx in ok.groupby([tb, sb], observed=True).groups.items():
        m = ok.index.get_indexer(idx)
        if len(m) >= 3:
            r = _scores(y[m], mu[m], sd[m])
            regions.append({"temperature_band_K": str(t), "speed_band_rpm": str(s),
                            "n": r["n"], "rmse_log": round(r["rmse_log"], 3), "mae_mm_s": round(r["mae_mm_s"], 2),
                            "coverage_95": round(r["coverage_95"], 2)})
    res["by_region"] = regions
    res["in_domain_fraction"] = float(model.in_domain(q).mean())
    # every other target's held-out accuracy in its latent space (log, or logit for fractions)
    res["other_targets"] = {}
    for target in model.targets:
        if target == MAIN_TARGET or target not in ok:
            continue
        yt = to_latent(target, ok[target].to_numpy(float))
        mt, st = model.estimators_[target].predict(model.features(q), return_std=True)
        e = yt - mt
        res["other_targets"][target] = {"rmse_latent": round(float(np.sqrt(np.mean(e ** 2))), 4),
                                        "r2_latent": round(float(1 - np.mean(e ** 2) / max(np.var(yt), 1e-12)), 4),
                                        "coverage_95": round(float(np.mean(np.abs(e) <= 1.959964 * st)), 3)}
    return res


def baseline_scores(train: pd.DataFrame, holdout: pd.DataFrame) -> dict:
    """scikit-learn's default ``GaussianProcessRegressor()`` on the raw inputs (log target)."""
    from sklearn.gaussian_process import GaussianProcessRegressor

    tr, te = store.successful(train), store.successful(holdout)
    Xtr, Xte = validate_inputs(tr).to_numpy(float), validate_inputs(te).to_numpy(float)
    ytr = to_latent(MAIN_TARGET, tr[MAIN_TARGET].to_numpy(float))
    yte = to_latent(MAIN_TARGET, te[MAIN_TARGET].to_numpy(float))
    gp = GaussianProcessRegressor(normalize_y=True).fit(Xtr, ytr)
    mu, sd = gp.predict(Xte, return_std=True)
    return _scores(yte, mu, sd)


def passes_gates(scores: dict) -> tuple[bool, list[str]]:
    """Reference-quality gates: R² ≥ R2_MIN and 95 % coverage within COVERAGE_RANGE."""
    fails = []
    if scores["r2_log"] < R2_MIN:
        fails.append(f"held-out R² {scores['r2_log']:.3f} < {R2_MIN}")
    lo, hi = COVERAGE_RANGE
    if not lo <= scores["coverage_95"] <= hi:
        fails.append(f"95 % coverage {scores['coverage_95']:.3f} outside [{lo}, {hi}]")
    return not fails, fails
