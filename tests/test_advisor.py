"""Advisor: MILP vs brute force, critical speeds, constraints, monotonicity, bad input."""
import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings, strategies as st

from advisor.advise import AdviceRequest, advise, public
from advisor.critical import api684_margin_pct, exclusion_zone_rpm
from advisor.optimize import solve_brute_force, solve_milp
from highfi import ModelParams
from highfi.params import ParameterError
from highfi.peaks import find_critical_speeds


@st.composite
def problems(draw):
    n_c = draw(st.integers(1, 4))
    n_s = draw(st.integers(1, 10))
    ok = np.array(draw(st.lists(st.booleans(), min_size=n_c * n_s, max_size=n_c * n_s))).reshape(n_c, n_s)
    adm = np.array(draw(st.lists(st.booleans(), min_size=n_c, max_size=n_c)))
    cost = np.array(draw(st.lists(st.floats(0, 100), min_size=n_c * n_s, max_size=n_c * n_s))).reshape(n_c, n_s)
    req = None
    if draw(st.booleans()):
        a = draw(st.integers(0, n_s - 1))
        req = (a, draw(st.integers(a, n_s - 1)))
    return ok, adm, cost, req


@settings(max_examples=60, deadline=None)
@given(problems())
def test_milp_equals_brute_force(prob):
    ok, adm, cost, req = prob
    m, b = solve_milp(ok, adm, cost, req), solve_brute_force(ok, adm, cost, req)
    assert m.feasible == b.feasible
    if m.feasible:
        assert m.objective == pytest.approx(b.objective, abs=1e-6)
        i, j = m.window
        assert adm[m.clearance_index] and ok[m.clearance_index, i:j + 1].all()
        if req:
            assert i <= req[0] and j >= req[1]


def test_api684_margins():
    assert api684_margin_pct(2.0, True) == 0.0
    assert api684_margin_pct(10.0, True) == pytest.approx(min(16, 17 * (1 - 1 / 8.5)))
    assert api684_margin_pct(100.0, False) == 26.0


class SyntheticSurrogate:
    """Known resonances: peaks at 20000 and 30000 rpm whose height grows with T and with the
    clearance δ0; the fit is otherwise quiet. Implements what the advisor uses."""

    kind, n_train_ = "synthetic", 0

    def __init__(self, peaks=(20000.0, 30000.0), width=800.0):
        self.params = ModelParams()
        self.peaks, self.width = peaks, width

    def domain_bounds(self):
        return {"temperature_K": [100.0, 600.0], "speed_rpm": [9000.0, 40000.0], "initial_clearance_mm": [-0.02, 0.05]}

    def predict_frame(self, q, confidence=0.95, warn=True):
        T, n, c = q.temperature_K.to_numpy(), q.speed_rpm.to_numpy(), q.initial_clearance_mm.to_numpy()
        amp = 2.0 + (T - 100) / 20 + 200 * np.clip(c, 0, None)
        v = 1.0 + sum(amp / (1 + ((n - p) / self.width) ** 2) for p in self.peaks)
        out = q.copy()
        out["vibration_mm_s"], out["lower_mm_s"], out["upper_mm_s"] = v, 0.9 * v, 1.1 * v
        out["in_domain"] = True
        return out


def test_synthetic_peaks_detected_and_avoided():
    s = SyntheticSurrogate()
    req = AdviceRequest(temperature_range_K=(300, 500), vibration_limit_mm_s=50.0)
    a = advise(req, s)
    assert a["feasible"]
    found = sorted({round(c["speed_rpm"]) for c in a["critical_speeds_rpm"]})
    for p in s.peaks:
        assert any(abs(f - p) <= req.detection_step_rpm for f in found)
    lo, hi = a["speed_window_rpm"]
    prob = a["_plot"]["prob"]
    k = list(prob.clearances).index(a["initial_clearance_mm"])
    for t_idx, T in enumerate(prob.temps_all):
        if T > 500:
            continue
        for cs in prob.crit[k][t_idx]:
            z_lo, z_hi = exclusion_zone_rpm(cs)
            assert hi < z_lo or lo > z_hi  # the window stays out of every peak's margin zone


def test_peak_finder_on_known_curve():
    n = np.arange(9000, 40001, 250.0)
    v = 1 + 50 / (1 + ((n - 21000) / 600) ** 2) + 30 / (1 + ((n - 33000) / 900) ** 2)
    cs = find_critical_speeds(n, v)
    assert [c.speed_rpm for c in cs] == [21000.0, 33000.0]
    # amplitude Lorentzian 1/(1+x²) falls to 1/√2 at x = √(√2 − 1) = 0.6436: AF = N/(2·0.6436·600)
    assert cs[0].amplification_factor == pytest.approx(21000 / (2 * 0.6436 * 600), rel=0.1)


def test_interference_beyond_allowable_never_recommended():
    s = SyntheticSurrogate()
    strict = AdviceRequest(temperature_range_K=(100, 300), vibration_limit_mm_s=80.0, hoop_stress_allowable_MPa=10.0)
    a = advise(strict, s)
    # the synthetic model prefers small δ0; an interference stressing the ring above 10 MPa is excluded
    for row in a["fit_clearance_table"]:
        assert abs(row["ring_hoop_stress_MPa"]) <= 10.0
    free = advise(AdviceRequest(temperature_range_K=(100, 300), vibration_limit_mm_s=80.0), s)
    assert free["initial_clearance_mm"] <= a["initial_clearance_mm"]


@pytest.mark.parametrize("limits", [(20.0, 40.0, 80.0)])
def test_raising_the_limit_never_narrows_the_window(limits):
    s = SyntheticSurrogate()
    widths = []
    for lim in limits:
        a = advise(AdviceRequest(temperature_range_K=(300, 600), vibration_limit_mm_s=lim), s)
        widths.append(0 if not a["feasible"] else a["speed_window_rpm"][1] - a["speed_window_rpm"][0])
    assert widths == sorted(widths)


def test_infeasible_reports_binding_and_relaxation():
    s = SyntheticSurrogate()
    a = advise(AdviceRequest(temperature_range_K=(100, 600), vibration_limit_mm_s=0.5), s)
    assert not a["feasible"] and "vibration_limit" in a["binding_constraints"]
    assert a["relaxation"]["lowest_workable_vibration_limit_mm_s"] > 0.5
    assert "No" in a["recommendation"]


@pytest.mark.parametrize("kw,match", [
    ({"temperature_range_K": (500, 300)}, "above"),
    ({"speed_range_rpm": (0, 30000)}, "speed_range_rpm"),
    ({"vibration_limit_mm_s": 0.0}, "vibration_limit_mm_s"),
    ({"vibration_limit_mm_s": -3.0}, "vibration_limit_mm_s"),
    ({"temperature_range_K": (100, 900)}, "domain"),
    ({"machine_class": "group9"}, "machine_class"),
])
def test_bad_requests(kw, match):
    with pytest.raises(ParameterError, match=match):
        advise(AdviceRequest(**kw), SyntheticSurrogate())


@pytest.mark.parametrize("args,needle", [
    (["advise", "--temperature-range-K", "500", "300"], "above"),
    (["advise", "--speed-range-rpm", "-1", "30000"], "speed_range_rpm"),
    (["advise", "--vibration-limit-mm-s", "0"], "vibration_limit_mm_s"),
    (["advise", "--model", "/no/such/model"], "not found"),
    (["query", "--temperature-K", "450", "--speed-rpm", "-27000", "--initial-clearance-mm", "0.005"], "speed_rpm"),
])
def test_cli_bad_input_exit_2(args, needle, capsys, tmp_path):
    from advisor.cli import main

    assert main(args + ["--report", str(tmp_path / "r.html")] if args[0] == "advise" else args) == 2
    err = capsys.readouterr().err
    assert needle in err and err.count("\n") == 1


def test_required_range_over_a_critical_speed_is_refused_and_relaxed():
    s = SyntheticSurrogate()
    a = advise(AdviceRequest(temperature_range_K=(300, 500), vibration_limit_mm_s=50.0,
                             required_speed_rpm=(18000, 22000)), s)
    assert not a["feasible"] and "required_speed_range" in a["binding_constraints"]
    assert a["relaxed_by"] == "required speed range dropped"
    lo, hi = a["speed_window_rpm"]
    assert not (lo <= 20000 <= hi)
    ok = advise(AdviceRequest(temperature_range_K=(300, 500), vibration_limit_mm_s=50.0,
                              required_speed_rpm=(10000, 14000)), s)
    assert ok["feasible"] and ok["speed_window_rpm"][0] <= 10000 and ok["speed_window_rpm"][1] >= 14000


def test_window_hold_temperature_respects_the_maximum_fit_clearance():
    s = SyntheticSurrogate()
    a = advise(AdviceRequest(temperature_range_K=(100, 200), vibration_limit_mm_s=80.0, max_fit_clearance_mm=0.2), s)
    assert a["feasible"]
    from highfi.thermal import clearance_table

    tab = clearance_table([a["max_temperature_K"]], ModelParams(), a["initial_clearance_mm"])
    assert tab.clearance_m[0] * 1e3 <= 0.2  # the window is never said to hold where the fit is too loose
