"""Quality of the reference surrogate on the held-out high-fidelity runs (another design,
never trained on) against a plain baseline (scikit-learn's default GP on the raw inputs)
trained on the same data: R², RMSE (log), error in mm/s, 95 % coverage, calibration, and
the error by region. Targets (issue #6): R² ≥ 0.95, coverage in [0.90, 0.98], RMSE better
than the baseline.

    python benchmarks/surrogate_quality.py
"""
from __future__ import annotations

import sys

from surrogate import load_reference
from surrogate.campaign import read_dataset
from surrogate.evaluate import baseline_scores, evaluate, passes_gates
from surrogate.persist import holdout_dataset_path, reference_dataset_path


def main() -> int:
    m = load_reference()
    hold, _ = read_dataset(holdout_dataset_path())
    train, _ = read_dataset(reference_dataset_path())
    s = evaluate(m, hold)
    b = baseline_scores(train, hold)
    print(f"held-out: {s['n']} runs; reference surrogate kind {m.kind}")
    print(f"{'model':<28}{'R² log':>8}{'RMSE log':>10}{'MAE mm/s':>10}{'cov 95%':>9}")
    for name, r in (("reference surrogate", s), ("baseline GP (raw inputs)", b)):
        print(f"{name:<28}{r['r2_log']:>8.4f}{r['rmse_log']:>10.4f}{r['mae_mm_s']:>10.2f}{r['coverage_95']:>9.3f}")
    print("calibration (nominal → observed): " + ", ".join(f"{k}→{v:.2f}" for k, v in s["calibration"].items()))
    print(f"{'T band (K)':>12}{'speed band (rpm)':>18}{'n':>5}{'RMSE log':>10}{'MAE mm/s':>10}{'cov':>6}")
    for r in s["by_region"]:
        print(f"{r['temperature_band_K']:>12}{r['speed_band_rpm']:>18}{r['n']:>5}{r['rmse_log']:>10.3f}"
              f"{r['mae_mm_s']:>10.2f}{r['coverage_95']:>6.2f}")
    ok, why = passes_gates(s)
    better = s["rmse_log"] < b["rmse_log"]
    print(f"gates: {'PASS' if ok else 'FAIL ' + '; '.join(why)}; better RMSE than baseline: {'PASS' if better else 'FAIL'}")
    return 0 if ok and better else 1


if __name__ == "__main__":
    sys.exit(main())
