"""Dynamics: energy, kernel vs reference, step convergence, metrics, bad input."""
import json
import math
from pathlib import Path

import numpy as np
import pytest

import highfi.model.simulation as hs
from highfi import ModelParams, ParameterError, SimulationError, simulate
from highfi.model import _kernels as K
from highfi.model.metrics import harmonic_amplitudes, track_coverage
from highfi.model.assembly import assemble, operating_point
from highfi.model.assembly import dof_masses_kg as _masses
from highfi.model.twin import accelerations, mechanical_energy_J


def _conservative(asm):
    p = asm.p.copy()
    for i in (K.P_ZETA, K.P_CS, K.P_CB, K.P_CP, K.P_CAX, K.P_CXI, K.P_F, K.P_MUS, K.P_U, K.P_OMEGA, K.P_OMEGAC):
        p[i] = 0.0
    return p


def _energy_drift(asm, p, dt):
    q = asm.equilibrium.q.copy()
    v = np.zeros_like(q)
    v[2] = 0.05   # rotor kicked downwards
    v[4] = 0.03   # ring kicked sideways across the 150 µm clearance, into the bore
    e0 = mechanical_energy_J(q, v, p, asm.ball_d, asm.psi0)
    n = int(round(0.02 / dt))  # 20 ms: ~800 periods of the ball contact modes
    status, _ = K.integrate_rk4(q, v, np.zeros(K.N_STRETCH), p, asm.ball_d, asm.psi0, 0.0, dt, n, n, 1, np.zeros((1, K.N_REC)),
                                np.zeros(K.N_ACC))
    assert status == K.STATUS_OK
    return mechanical_energy_J(q, v, p, asm.ball_d, asm.psi0) - e0


def test_energy_conserved_without_damping(params):
    """With damping, friction, unbalance and rotation off the equations conserve energy:
    the RK4 drift is small and falls at the integrator's order as the step halves."""
    asm = assemble(params, operating_point(params, 300.0, 18000.0))
    p = _conservative(asm)
    kin0 = 0.5 * (p[K.P_MI] * 0.05 ** 2 + p[K.P_MO] * 0.03 ** 2)
    d_half = _energy_drift(asm, p, 0.5e-6)
    d_quarter = _energy_drift(asm, p, 0.25e-6)
    assert abs(d_quarter) < 1e-4 * kin0
    assert abs(d_quarter) < abs(d_half) / 8  # ≥ 3rd order convergence to zero drift


def test_energy_check_detects_damping(params):
    """The same check fails when damping is on (so it can fail)."""
    asm = assemble(params, operating_point(params, 300.0, 18000.0))
    p = _conservative(asm)
    p[K.P_CS] = 400.0
    q = asm.equilibrium.q.copy()
    v = np.zeros_like(q)
    v[2] = 0.05
    kin0 = 0.5 * p[K.P_MI] * 0.05 ** 2
    e0 = mechanical_energy_J(q, v, p, asm.ball_d, asm.psi0)
    K.integrate_rk4(q, v, np.zeros(K.N_STRETCH), p, asm.ball_d, asm.psi0, 0.0, 0.5e-6, 20000, 20000, 1, np.zeros((1, K.N_REC)),
                    np.zeros(K.N_ACC))
    assert e0 - mechanical_energy_J(q, v, p, asm.ball_d, asm.psi0) > 1e-2 * kin0


def test_kernel_rhs_matches_reference(params):
    asm = assemble(params, operating_point(params, 600.0, 27000.0))
    rng = np.random.default_rng(3)
    for _ in range(5):
        q = asm.equilibrium.q + rng.normal(0, 2e-7, asm.equilibrium.q.size)
        q[4:6] = rng.normal(0, 2e-4, 2)  # ring anywhere in and beyond the clearance
        v = rng.normal(0, 0.05, q.size)
        t = rng.uniform(0, 0.01)
        a_k = np.empty_like(q)
        K.rhs(t, q, v, a_k, asm.p, asm.ball_d, asm.psi0, np.empty(K.N_DIAG))
        a_r = accelerations(t, q, v, asm.p, asm.ball_d, asm.psi0)
        assert np.allclose(a_k, a_r, rtol=1e-9, atol=1e-9 * np.abs(a_r).max())


@pytest.mark.parametrize("seat", ["shoulder", "clamped", "floating"])
def test_kernel_rhs_with_stretched_seat_springs_matches_reference(seat):
    """The seat's sticking springs (issue #37): with random stretches — inside and beyond
    their caps — the kernel's accelerations and stretch rates are the twin's, for each seat."""
    from highfi.model.twin import stretch_rates

    p0 = ModelParams().replace(**{"dynamics.ring_seat": seat, "dynamics.cover_clamp_force_N": 300.0})
    asm = assemble(p0, operating_point(p0, 300.0, 18000.0))
    rng = np.random.default_rng(7)
    half = 0.5 * asm.p[K.P_DELTA]
    hits = {"stick": 0, "slip": 0}
    for k in range(40):
        q = asm.equilibrium.q + rng.normal(0, 2e-7, asm.equilibrium.q.size)
        ang = rng.uniform(0, 2 * np.pi)
        q[K.Q_YO], q[K.Q_ZO] = (half + rng.uniform(-2e-8, 3e-7)) * np.array([np.cos(ang), np.sin(ang)])
        v = rng.normal(0, 0.01, q.size)
        s = rng.normal(0, 10.0 ** rng.uniform(-10, -7), K.N_STRETCH)
        a_k, ds_k, diag = np.empty_like(q), np.empty(K.N_STRETCH), np.empty(K.N_DIAG)
        K.rhs_stretched(0.001, q, v, s, a_k, ds_k, asm.p, asm.ball_d, asm.psi0, diag)
        a_r = accelerations(0.001, q, v, asm.p, asm.ball_d, asm.psi0, s)
        assert np.allclose(a_k, a_r, rtol=1e-9, atol=1e-9 * np.abs(a_r).max())
        assert np.allclose(ds_k, stretch_rates(q, v, asm.p, s), rtol=1e-9, atol=1e-12)
        hits["stick" if diag[K.D_STICK] > 0.5 else "slip"] += 1
    assert min(hits.values()) >= 5, hits     # both branches of the law were compared


def test_bearing_damping_acts_on_the_rotor_to_ring_velocity_only(params):
    """Dynamics.bearing_damping_N_s_m: a common velocity of rotor and ring feels none of it;
    a relative one gets -c·Δv on the rotor and +c·Δv on the ring, in kernel and twin alike."""
    asm = assemble(params, operating_point(params, 300.0, 18000.0))
    q = asm.equilibrium.q.copy()
    diag = np.empty(K.N_DIAG)

    def acc(p, v):
        a_k = np.empty_like(q)
        K.rhs(0.0, q, v, a_k, p, asm.ball_d, asm.psi0, diag)
        assert np.allclose(a_k, accelerations(0.0, q, v, p, asm.ball_d, asm.psi0), rtol=1e-9, atol=1e-6)
        return a_k

    p0, p1 = asm.p.copy(), asm.p.copy()
    p0[K.P_CB], p1[K.P_CB] = 0.0, 1500.0
    common = np.zeros_like(q)
    common[[K.Q_YI, K.Q_YO]] = 0.02
    common[[K.Q_ZI, K.Q_ZO]] = -0.01
    # the balls ride along, so the Hertz contacts see the same motion in both runs
    assert np.allclose(acc(p1, common), acc(p0, common), rtol=0, atol=1e-9)
    rel = np.zeros_like(q)
    rel[K.Q_YI], rel[K.Q_ZO] = 0.02, 0.01            # Δv = v_rotor − v_ring = (0.02, −0.01) m/s
    d = acc(p1, rel) - acc(p0, rel)
    dv = np.array([0.02, -0.01])
    assert np.allclose(d[[K.Q_YI, K.Q_ZI]], -1500.0 * dv / p1[K.P_MI], rtol=1e-9)
    assert np.allclose(d[[K.Q_YO, K.Q_ZO]], 1500.0 * dv / p1[K.P_MO], rtol=1e-9)
    assert np.allclose(np.delete(d, [K.Q_YI, K.Q_ZI, K.Q_YO, K.Q_ZO]), 0.0, atol=1e-9)
    assert params.dynamics.bearing_damping_N_s_m == pytest.approx(asm.p[K.P_CB])


def _reference_trajectory(kw: dict) -> dict:
    """The reference twin's first 5 ms of track and its metrics for ``kw``: recorded in
    tests/highfi/reference_trajectory.json under the key it was made for (the physics code
    version and the inputs; the command in the file), else run now (≈ 10–17 s)."""
    from highfi.version import code_version

    key = "fitadvisor/reference_trajectory/" + code_version() + "/" + "-".join(f"{k}={v}" for k, v in sorted(kw.items()))
    rec = json.loads(Path(__file__).with_name("reference_trajectory.json").read_text(encoding="utf-8"))["runs"]
    r = rec.get(str(kw["temperature_K"]))
    if r is not None and r["key"] == key:
        return {"y_o_m": np.array(r["y_o_m"]), "z_o_m": np.array(r["z_o_m"]),
                "rms_velocity_mm_s": r["rms_velocity_mm_s"], "harmonic_1x_mm_s": r["harmonic_1x_mm_s"]}
    ref = simulate(**kw, method="reference")
    return {"y_o_m": ref.series["y_o_m"][:500], "z_o_m": ref.series["z_o_m"][:500],
            "rms_velocity_mm_s": ref.metrics.rms_velocity_mm_s, "harmonic_1x_mm_s": ref.metrics.harmonics_mm_s[0]}


@pytest.mark.parametrize("temperature_K", [100.0, 600.0])
def test_kernel_trajectory_matches_reference(temperature_K):
    kw = dict(temperature_K=temperature_K, speed_rpm=18000, settle_s=0.0, duration_s=0.02, dt_s=1e-6)
    fast = simulate(**kw)
    ref = _reference_trajectory(kw)
    scale = max(0.5 * fast.op.clearance_m, 1e-6)
    # first 5 ms: the same trajectory
    first = slice(0, 500)
    # 5e-4 of the play: the seat's stick–slip switches make both integrators first order
    # there (measured at 100 K: kernel − reference 3.5e-10 m on a 1.5 µm track; the
    # reference's own rtol 1e-7 against 1e-9 differs by 2.2e-10 m)
    for key in ("y_o_m", "z_o_m"):
        assert np.abs(fast.series[key][first] - ref[key][first]).max() < 5e-4 * scale
    assert fast.metrics.rms_velocity_mm_s == pytest.approx(ref["rms_velocity_mm_s"], rel=0.01)
    assert fast.metrics.harmonics_mm_s[0] == pytest.approx(ref["harmonic_1x_mm_s"], rel=0.03, abs=0.05)



@pytest.mark.slow
def test_kernel_metrics_match_reference_longer_run(request):
    """Over 50 ms the rattling ring is chaotic: kernel and reference part ways within a few
    ms (the first 5 ms agree: the test above), so one reference run is compared with the
    *distribution* of the kernel's runs over 16 ball sets — it must lie in their 99.9 %
    prediction interval (highfi.analysis.ensembles; docs/calibration.md, "Reproducibility"). Measured
    here (AVX-512): kernel RMS 115.2 ± 2.9 mm/s over seeds 0–7, the reference 109.4 (one
    run, ≈ 3 min); contact fraction 0.338 ± 0.011 vs 0.326; peak 276 ± 10 vs 274 mm/s."""
    from highfi.analysis.ensembles import prediction_interval

    kw = dict(temperature_K=300.0, speed_rpm=24000, settle_s=0.02, duration_s=0.05, dt_s=2e-6)
    from highfi.version import code_version

    kernel = [simulate(**kw, seed=s).metrics for s in range(16)]
    # the reference twin is numpy and solve_ivp, the same on every numba target. Its run is
    # recorded with the key it was made for (tests/highfi/reference_longer_run.json: the
    # physics code version and the run's inputs; made by the block below on a fresh key, the
    # command in the file): a test of the kernel against it need not pay its ≈ 90 s on each
    # pass; a changed model or input makes a new key, and the run is made again (and kept in
    # pytest's cache for CI's second pass, NUMBA_CPU_NAME=generic, .ci/run)
    key = "fitadvisor/reference_longer_run/" + code_version() + "/" + "-".join(f"{k}={v}" for k, v in sorted(kw.items()))
    recorded = json.loads((Path(__file__).with_name("reference_longer_run.json")).read_text(encoding="utf-8"))
    cache = getattr(request.config, "cache", None)
    ref = recorded["metrics"] if recorded["key"] == key else (cache.get(key, None) if cache is not None else None)
    if ref is None:
        m = simulate(**kw, method="reference").metrics
        ref = {name: getattr(m, name) for name in ("rms_velocity_mm_s", "contact_fraction", "peak_velocity_mm_s")}
        if cache is not None:
            cache.set(key, ref)
    # the contact fraction is read from 10 µs samples by the reference, at every step by the
    # kernel; the peak is one extreme sample: each is still one draw of its distribution
    for name in ("rms_velocity_mm_s", "contact_fraction", "peak_velocity_mm_s"):
        lo, hi = prediction_interval([getattr(m, name) for m in kernel], 0.999)
        assert lo <= ref[name] <= hi, (name, ref[name], lo, hi)


#: 100 K: the ring held by the bore, a regular motion: the 2.5 µs step is within 0.01 % of
#: 1.25 µs (3.778 mm/s; before the bearing damping the ring rang at its 24 kHz contact mode
#: and the step cost 2.7 %); 300 K: the rattling ring, a chaos-level tolerance (measured 0.2 %).
@pytest.mark.parametrize("temperature_K,tol", [(100.0, 0.01), (300.0, 0.05)])
def test_step_halving(temperature_K, tol):
    a = simulate(temperature_K=temperature_K, speed_rpm=18000)   # the default step
    b = simulate(temperature_K=temperature_K, speed_rpm=18000, dt_s=hs.DEFAULT_DT_S / 2)
    assert a.metrics.rms_velocity_mm_s == pytest.approx(b.metrics.rms_velocity_mm_s, rel=tol)


def test_harmonics_of_synthetic_signal():
    fr, dt = 291.7, 1e-5
    t = np.arange(10000) * dt
    amps = [3.0, 1.5, 0.0, 0.7, 0.2, 0.05]
    x = 5.0 + sum(a * np.sin(2 * np.pi * (k + 1) * fr * t + 0.3 * k) for k, a in enumerate(amps))
    got = harmonic_amplitudes(x, dt, fr)
    assert np.allclose(got, amps, atol=0.02)
    assert np.allclose(harmonic_amplitudes(x, dt, fr, orders=(2, 4)), [1.5, 0.7], atol=0.02)
    for bad in ((1.5,), (0, 1), ()):
        with pytest.raises(ValueError, match="orders"):
            harmonic_amplitudes(x, dt, fr, orders=bad)


def test_track_coverage():
    th = np.linspace(-np.pi, np.pi, 1000)
    assert track_coverage(1e-4 * np.cos(th), 1e-4 * np.sin(th), 2e-4) == pytest.approx(1.0)
    half = th[th < 0]
    assert track_coverage(1e-4 * np.cos(half), 1e-4 * np.sin(half), 2e-4) == pytest.approx(0.5, abs=0.03)
    assert track_coverage(np.zeros(10), np.zeros(10), 2e-4) == 0.0


def test_interference_holds_the_ring():
    r = simulate(temperature_K=100.0, speed_rpm=18000, initial_clearance_mm=-0.02)
    m = r.metrics
    assert m.impacts_per_s == 0 and m.contact_fraction == 1.0 and m.track_coverage == 0.0
    assert np.abs(r.series["z_o_m"]).max() < 1e-6
    loose = simulate(temperature_K=600.0, speed_rpm=18000)
    assert loose.metrics.impacts_per_s > 0 and loose.metrics.contact_fraction < 1.0


def test_same_seed_same_result_other_seed_other_balls():
    a = simulate(temperature_K=450.0, speed_rpm=27000, duration_s=0.03, seed=7)
    b = simulate(temperature_K=450.0, speed_rpm=27000, duration_s=0.03, seed=7)
    c = simulate(temperature_K=450.0, speed_rpm=27000, duration_s=0.03, seed=8)
    assert a.metrics == b.metrics
    assert not np.array_equal(a.ball_diameters_m, c.ball_diameters_m)
    # the other ball set reaches the dynamics: another trajectory, not only other numbers drawn
    assert c.metrics.rms_velocity_mm_s != a.metrics.rms_velocity_mm_s
    assert not np.array_equal(a.series["y_o_m"], c.series["y_o_m"])


@pytest.mark.parametrize("kw,match", [
    (dict(speed_rpm=0.0), "speed_rpm"),
    (dict(speed_rpm=-100.0), "speed_rpm"),
    (dict(speed_rpm=float("nan")), "speed_rpm"),
    (dict(temperature_K=float("nan")), "temperature_K"),
    (dict(temperature_K=-3.0), "temperature_K"),
    (dict(duration_s=0.001), "too short"),
    (dict(friction=1.5), "friction"),
    (dict(initial_clearance_mm=float("inf")), "initial_clearance_mm"),
    (dict(dt_s=1e-3), "dt_s"),
    (dict(seed=-1), "seed"),
    (dict(seed=1.5), "seed"),
])
def test_bad_input(kw, match):
    args = dict(temperature_K=300.0, speed_rpm=18000.0)
    args.update(kw)
    with pytest.raises(ParameterError, match=match):
        simulate(**args)


def test_blow_up_is_retried_then_reported(monkeypatch):
    r = simulate(temperature_K=600.0, speed_rpm=40000, friction=0.0, duration_s=0.02, dt_s=1e-5)
    assert r.retries >= 1 and r.dt_s < 1e-5 and math.isfinite(r.metrics.rms_velocity_mm_s)
    monkeypatch.setattr(hs, "MIN_DT_S", 1e-5)
    with pytest.raises(SimulationError, match="non-finite"):
        simulate(temperature_K=600.0, speed_rpm=40000, friction=0.0, duration_s=0.02, dt_s=1e-5)


def test_result_exports(tmp_path):
    r = simulate(temperature_K=300.0, speed_rpm=18000, duration_s=0.02)
    df = r.to_frame()
    assert len(df) == 2000 and "v_mm_s" in df
    import pyarrow.parquet as pq

    path = r.to_parquet(tmp_path / "ts.parquet")
    t = pq.read_table(path)
    assert t.num_rows == 2000 and b"fitadvisor.run" in t.schema.metadata
    d = r.metrics_dict()
    for key in ("rms_velocity_mm_s", "peak_velocity_mm_s", "harmonics_mm_s", "rotation_frequency_Hz", "clearance_mm",
                "contact_fraction", "impacts_per_s", "max_pedestal_force_N", "max_ball_force_N", "track_coverage",
                "rms_velocity_scatter_mm_s"):
        assert key in d
    assert len(d["harmonics_mm_s"]) == 6 and d["rotation_frequency_Hz"] == pytest.approx(300.0)


@pytest.mark.parametrize("temperature_K,clearance_mm", [(300.0, None), (600.0, None), (100.0, -0.02)])
def test_static_equilibrium_is_one_for_the_twin_too(params, temperature_K, clearance_mm):
    """The equilibrium is solved on the compiled right-hand side; the independent numpy twin
    must find the same state at rest (residual forces tiny against the axial preload)."""
    kw = {} if clearance_mm is None else {"initial_clearance_mm": clearance_mm}
    asm = assemble(params, operating_point(params, temperature_K, 18000.0, **kw))
    p = asm.p.copy()
    p[K.P_U] = 0.0
    p[K.P_KSY] = p[K.P_KSZ] = 0.0   # the solve carries the rotor by its static force alone
    q = asm.equilibrium.q
    masses = _masses(p, asm.ball_d.size)
    residual_N = accelerations(0.0, q, np.zeros_like(q), p, asm.ball_d, asm.psi0) * masses
    assert np.max(np.abs(residual_N)) < 1e-5 * p[K.P_FA]
    # and a wrong state is not: 1 µm of rotor displacement leaves a large residual
    q2 = q.copy()
    q2[K.Q_ZI] += 1e-6
    assert np.max(np.abs(accelerations(0.0, q2, np.zeros_like(q), p, asm.ball_d, asm.psi0) * masses)) > 1.0


# ------------------------------------------------------------- steady-state settle (#13.4)
def test_is_steady_on_synthetic_signals():
    t = np.arange(2000) * 1e-5
    ring = 0.1 * np.sin(2 * np.pi * 300 * t), 0.1 * np.cos(2 * np.pi * 300 * t)
    assert hs.is_steady(*ring)                                    # stationary orbit
    decay = np.exp(-t / 0.01)                                     # a transient: −63 % per block
    assert not hs.is_steady(ring[0] * decay, ring[1] * decay)
    assert hs.is_steady(ring[0] * 1e-6, ring[1] * 1e-6 * decay)   # a ring at rest in the bore
    assert not hs.is_steady(np.full(10, np.nan), np.zeros(10))


def test_settle_ends_when_steady_and_not_before_the_slowest_mode(params):
    r = simulate(params, temperature_K=600.0, speed_rpm=18000)
    tau = hs.slowest_decay_time_s(params)
    assert r.steady and r.settle_s >= hs.SETTLE_TIME_CONSTANTS * tau - 1e-12
    extra = (r.settle_s - hs.settle_time_s(18000, params)) / hs.steady_block_s(18000)
    assert extra == pytest.approx(round(extra), abs=1e-6) and extra >= 0   # whole blocks after the minimum
    assert r.series["t_s"][0] == pytest.approx(r.settle_s, abs=hs.DEFAULT_DT_S)   # the window opens there


def test_settle_extends_while_the_test_fails(params, monkeypatch):
    monkeypatch.setattr(hs, "STEADY_RMS_TOLERANCE", -1.0)   # nothing is ever steady
    monkeypatch.setattr(hs, "STEADY_QUIET_MM_S", 0.0)
    r = simulate(params, temperature_K=600.0, speed_rpm=18000)
    assert not r.steady and r.settle_s == pytest.approx(hs.SETTLE_MAX_S, abs=hs.DEFAULT_DT_S)
    assert np.isfinite(r.metrics.rms_velocity_mm_s)


def test_given_settle_is_exact(params):
    r = simulate(params, temperature_K=600.0, speed_rpm=18000, settle_s=0.02, duration_s=0.02)
    assert r.steady and r.settle_s == pytest.approx(0.02)


def test_sliding_ring_resonates_where_its_linear_mode_crosses():
    """Issue #23.2, the seated ring that slides (G 2.5): the simulated ring keeps contact all
    the time and never impacts, yet its vibration rises several-fold through the sliding
    regime's rotor-y crossing (≈ 19500 rpm at 300 K, δ0 0.02 mm; measured 0.84 → 6.0 mm/s
    from 16000 to 22000 rpm), which the sticking model (resting) puts out of range — and the
    rise moves with the clearance as the crossing does: at 100 K, δ0 0.004 mm (crossing
    ≈ 35000 rpm) the ring is still quiet at that speed. Both points lie above the stick limit
    (15621 rpm). Mean of two ball sets; the margins (≥ 3× where 6× was measured) are far
    above their scatter. The article's floating seat: on its shoulder this ring is held to
    63800 rpm (μ_s·Fa = 200 N, issue #37), and slides nowhere in the domain."""
    from highfi.model.domain import with_machine
    from highfi.analysis.modes import campbell, campbell_speeds_rpm, stick_limit_speed_rpm
    from highfi.replication.plan import article_params

    p = with_machine(article_params(), {"balance_grade_mm_s": 2.5})
    assert stick_limit_speed_rpm(with_machine(ModelParams(), {"balance_grade_mm_s": 2.5})) > 60000.0
    grid = campbell_speeds_rpm((9000.0, 40000.0))

    def crossing(T, d0, regime):
        cs = campbell(p, temperatures_K=[T], speeds_rpm=grid, initial_clearance_mm=d0, regime=regime).critical_speeds
        return next((c.speed_rpm for c in cs if c.mode == "rotor y"), None)

    assert crossing(300.0, 0.02, "resting") is None
    n_c = crossing(300.0, 0.02, "sliding")
    assert 18500 < n_c < 21000 and crossing(100.0, 0.004, "sliding") > 1.5 * n_c

    def run(T, d0, n):
        rs = [simulate(p, temperature_K=T, speed_rpm=n, initial_clearance_mm=d0, seed=s).metrics for s in (0, 1)]
        assert all(m.contact_fraction > 0.99 and m.impacts_per_s == 0 for m in rs), (T, d0, n)
        return np.mean([m.rms_velocity_mm_s for m in rs])

    below, above = 0.85 * n_c, 1.12 * n_c
    assert below > stick_limit_speed_rpm(p)
    quiet, loud = run(300.0, 0.02, below), run(300.0, 0.02, above)
    assert loud > 3 * quiet, (quiet, loud)
    assert run(100.0, 0.004, above) < loud / 3


def test_the_loose_ring_rides_the_bore_bottom_along_the_chord_at_its_lift():
    """The mechanism docs/calibration.md gives for misses 3b and 5a (highfi.analysis.riding): at
    18000 rpm and 300 / 500 K the ring is on the bore most of the window and its sideways
    travel is the clearance circle's half-chord √(h·(2c − h)) at the height h it lifts to
    (measured within 1–3 % on four ball sets, docs/ring_riding); so the RMS grows as about
    √δ (exponent 0.54–0.59), far from the faster-than-δ rise finding 3 asks for. Two ball
    sets each: their mean contact ≥ 0.75 (each ≥ 0.6; seeds range 0.81–0.99 here, and the
    regime is narrow in speed), the law within 8 % per run (≤ 3 % measured), an exponent
    below 0.8 on the ensemble means."""
    from highfi.analysis.riding import RIDING_CONTACT_FRACTION, growth_exponents, read_riding
    from highfi.replication.plan import article_params

    rms, delta = [], []
    for t in (300.0, 500.0):     # the article's floating seat: the replication's model
        runs = [simulate(article_params(), temperature_K=t, speed_rpm=18000.0, seed=s) for s in (0, 1)]
        contact = [r.metrics.contact_fraction for r in runs]
        assert np.mean(contact) >= RIDING_CONTACT_FRACTION and min(contact) >= 0.6, (t, contact)
        for r in runs:
            rd = read_riding(r.series["y_o_m"], r.series["z_o_m"], r.metrics.clearance_mm * 1e-3)
            assert abs(rd.law_error) <= 0.08, (t, rd)
            assert rd.lift_m < 0.5 * rd.clearance_radius_m     # it rocks low in the bore: never near the top
        rms.append(np.mean([r.metrics.rms_velocity_mm_s for r in runs]))
        delta.append(runs[0].metrics.clearance_mm)
    assert 0.3 < growth_exponents(delta, rms)[0] < 0.8


def test_a_ring_its_seat_holds_lifts_off_without_impacts():
    """The G 40 rotor at 300 K, 12750 rpm (0.8× its stick limit on the shoulder), δ0 0.1 mm:
    held by its shoulder the ring lifts off the bore bottom part of each revolution (the
    unbalance's pull passes its weight, the face holds it within its stretch) and touches
    down again at sub-mm/s — not an impact; floating (the article's seat) the same rotor
    rattles across its clearance hundreds of times a second."""
    from highfi.replication.plan import article_params

    kw = dict(temperature_K=300.0, speed_rpm=12750.0, initial_clearance_mm=0.1)
    held = simulate(ModelParams(), **kw).metrics
    free = simulate(article_params(), **kw).metrics
    assert held.contact_fraction < 0.95 and held.impacts_per_s == 0.0
    assert free.impacts_per_s > 100.0
