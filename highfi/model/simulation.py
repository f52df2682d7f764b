"""The friendly API of the high-fidelity model: :func:`simulate` one operating point."""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import _kernels as kern
from .metrics import Metrics, compute_metrics
from .assembly import Assembly, OperatingPoint, assemble, operating_point
from .params import ModelParams, ParameterError, check_range

#: Default time step (s). RK4 is stable up to ≈ 4 µs in regular cases (ball modes along
#: the contact line ≈ 60 kHz). Chosen by measurement on 40 LHS points of the default design
#: (`python benchmarks/step_size.py --points 40 --seed 7`, which checks it): at 2.5 µs the
#: RMS of log(RMS velocity) against dt = 0.5 µs stays below the difference between two
#: statistically equivalent runs (another ball-set seed), the run-to-run scatter of the
#: chaotic rattle; at 3 µs it does not. The figures of the current code are in
#: docs/calibration.md ("Step size and convergence"). Was 2 µs (25 % more steps per run).
DEFAULT_DT_S = 2.5e-6
#: Smallest step the blow-up retry goes down to (s).
MIN_DT_S = 0.5e-6
#: Start-up transient rule (issue #13.4): integrate at least SETTLE_TIME_CONSTANTS · τ, τ =
#: 2·m_rotor / c the decay time of the rotor's viscously supported modes (radial and axial;
#: the ball contacts only add damping), so the slowest mode has decayed by e^-3 (95 %), and
#: at least two steady-state blocks; then open the window as soon as the measured
#: steady-state test passes (:func:`is_steady`), testing again after every further block,
#: up to SETTLE_MAX_S. Was a fixed max(0.05 s, 10 revolutions, 3τ).
SETTLE_TIME_CONSTANTS = 3.0
#: Steady-state test: the RMS ring speed of the last two blocks of STEADY_BLOCK_S (and at
#: least STEADY_BLOCK_REVOLUTIONS shaft revolutions) before the window differ by at most
#: STEADY_RMS_TOLERANCE of the larger. Calibration: in the analysis windows of the 3000-run
#: reference dataset the RMS of 25 ms sub-windows scatters by 1.1 % (median) and 8.8 %
#: (99th percentile) about the window's, so 10 % separates a decaying transient from the
#: stationary scatter of a rattling ring.
STEADY_BLOCK_S = 0.01
STEADY_BLOCK_REVOLUTIONS = 2.0
STEADY_RMS_TOLERANCE = 0.10
#: Below this RMS ring speed (mm/s) in both blocks the ring is at rest (held by the bore):
#: steady whatever the ratio.
STEADY_QUIET_MM_S = 0.05
#: The settle time never exceeds this (s); a run still drifting then is analysed anyway and
#: says so (``SimulationResult.steady`` is False).
SETTLE_MAX_S = 0.3
#: Default analysis window (s), as the article's 0.1 s tracks.
DEFAULT_DURATION_S = 0.1
#: Recorded sample interval (s): 10 µs, 100 kHz (every 4th step at the default step).
RECORD_INTERVAL_S = 1e-5


def record_every(dt_s: float) -> int:
    """Steps between recorded samples: RECORD_INTERVAL_S / dt, at least 1."""
    return max(1, int(round(RECORD_INTERVAL_S / dt_s)))


class SimulationError(RuntimeError):
    """The integration failed (non-finite or exploding state) even at the smallest step."""


@dataclass(frozen=True)
class RunState:
    """The full dynamic state at the end of a run, to start the next one from it
    (run-up / run-down continuation, :mod:`highfi.analysis.sweep`): positions and velocities in the
    kernel layout (m, m/s), the cage angle and the unbalance phase (rad), and the stretches
    of the seat's sticking springs (m, :data:`highfi.model._kernels.N_STRETCH`; ``None``:
    unstretched)."""

    q: np.ndarray = field(repr=False)
    v: np.ndarray = field(repr=False)
    cage_phase_rad: float = 0.0
    unbalance_phase_rad: float = 0.0
    stretch_m: np.ndarray | None = field(default=None, repr=False)


@dataclass(frozen=True)
class SimulationResult:
    """One high-fidelity run: operating point, recorded series of the analysis window
    (SI, columns :data:`highfi.model._kernels.REC_COLUMNS`) and the metrics."""

    params: ModelParams
    op: OperatingPoint
    series: dict[str, np.ndarray]
    metrics: Metrics
    dt_s: float
    settle_s: float
    duration_s: float
    seed: int | None
    wall_s: float
    retries: int
    ball_diameters_m: np.ndarray = field(repr=False)
    #: State at the end of the run (start of the next one in a continuation sweep).
    final_state: RunState | None = field(default=None, repr=False)
    #: True when the steady-state test passed before the window (or the settle time was
    #: given by the caller, who then owns it); False when SETTLE_MAX_S ran out first.
    steady: bool = True

    def metrics_dict(self) -> dict:
        """Metrics as a JSON-ready dict (keys of DESIGN.md) plus the operating point and the
        bearing frequencies (Hz) at this speed."""
        from .geometry import bearing_frequencies

        d = {"temperature_K": self.op.temperature_K, "speed_rpm": self.op.speed_rpm,
             "initial_clearance_mm": self.op.initial_clearance_m * 1e3, "friction": self.op.friction}
        d.update(self.metrics.to_dict())
        d["bearing_frequencies_Hz"] = bearing_frequencies(self.params.bearing, self.op.speed_rpm).to_dict()
        return d

    def save(self, out_dir: str | Path) -> list[Path]:
        """timeseries.parquet, metrics.json and the figures (velocity, spectrum, track) into
        ``out_dir`` (each file atomically)."""
        import json

        from highfi.files.io import atomic_write_text
        from .plots import save_run_figures

        out = Path(out_dir)
        paths = [self.to_parquet(out / "timeseries.parquet"),
                 atomic_write_text(out / "metrics.json", json.dumps(self.metrics_dict(), indent=2))]
        return paths + save_run_figures(self, out)

    def to_frame(self):
        """The analysis-window time series as a pandas DataFrame in user units
        (t_s, y_o_um, z_o_um, vy_o_mm_s, vz_o_mm_s, v_mm_s, forces in N)."""
        import pandas as pd

        s = self.series
        return pd.DataFrame({
            "t_s": s["t_s"],
            "y_o_um": s["y_o_m"] * 1e6,
            "z_o_um": s["z_o_m"] * 1e6,
            "vy_o_mm_s": s["vy_o_m_s"] * 1e3,
            "vz_o_mm_s": s["vz_o_m_s"] * 1e3,
            "v_mm_s": np.hypot(s["vy_o_m_s"], s["vz_o_m_s"]) * 1e3,
            "pedestal_force_N": s["pedestal_force_N"],
            "friction_force_N": s["friction_force_N"],
            "max_ball_force_N": s["max_ball_force_N"],
            "y_i_um": s["y_i_m"] * 1e6,
            "z_i_um": s["z_i_m"] * 1e6,
        })

    def to_parquet(self, path: str | Path) -> Path:
        """Write the time series to Parquet (atomically), operating point in the metadata."""
        import json

        import pyarrow as pa
        import pyarrow.parquet as pq

        from highfi.files.io import atomic_write

        table = pa.Table.from_pandas(self.to_frame(), preserve_index=False)
        meta = {"fitadvisor.run": json.dumps({**self.metrics_dict(), "dt_s": self.dt_s, "settle_s": self.settle_s,
                                               "steady": self.steady, "seed": self.seed})}
        table = table.replace_schema_metadata({**(table.schema.metadata or {}), **meta})
        return atomic_write(path, lambda p: pq.write_table(table, p))

    # plots live in highfi.model.plots (matplotlib imported lazily)
    def plot_velocity(self, ax=None):
        """v(t) over the analysis window (:func:`highfi.model.plots.plot_velocity`)."""
        from .plots import plot_velocity
        return plot_velocity(self, ax)

    def plot_spectrum(self, ax=None, max_frequency_Hz: float | None = None):
        """Per-channel spectra with k·f_r and the bearing frequencies (:func:`highfi.model.plots.plot_spectrum`)."""
        from .plots import plot_spectrum
        return plot_spectrum(self, ax, max_frequency_Hz)

    def plot_track(self, ax=None):
        """Relative track with the clearance circle (:func:`highfi.model.plots.plot_track`)."""
        from .plots import plot_track
        return plot_track(self, ax)


def slowest_decay_time_s(params: ModelParams) -> float:
    """Decay time constant τ = 2m/c (s) of the slowest rotor mode with its viscous support
    (radial c_s, axial c_ax): a lower bound on the decay rate, the contacts add damping."""
    dyn = params.dynamics
    c = min(dyn.support_damping_N_s_m, dyn.rotor_axial_damping_N_s_m)
    return math.inf if c <= 0 else 2.0 * dyn.rotor_mass_kg / c


def steady_block_s(speed_rpm: float) -> float:
    """Length of one steady-state test block (s): STEADY_BLOCK_S, and at least
    STEADY_BLOCK_REVOLUTIONS shaft revolutions."""
    return max(STEADY_BLOCK_S, STEADY_BLOCK_REVOLUTIONS * 60.0 / speed_rpm)


def settle_time_s(speed_rpm: float, params: ModelParams | None = None) -> float:
    """Shortest start-up transient discarded before the analysis window (s): the larger of
    SETTLE_TIME_CONSTANTS decay times of the slowest mode (:func:`slowest_decay_time_s`)
    and two steady-state blocks (:func:`steady_block_s`), capped at SETTLE_MAX_S. A run
    settles longer when :func:`is_steady` fails there."""
    tau = slowest_decay_time_s(params or ModelParams())
    return min(max(SETTLE_TIME_CONSTANTS * tau, 2.0 * steady_block_s(speed_rpm)), SETTLE_MAX_S)


def is_steady(vy_m_s: np.ndarray, vz_m_s: np.ndarray) -> bool:
    """The measured steady-state test on the ring velocity of the two blocks before the
    window (the samples' first and second halves): their RMS speeds agree within
    STEADY_RMS_TOLERANCE of the larger, or both are below STEADY_QUIET_MM_S."""
    speed = np.hypot(vy_m_s, vz_m_s) * 1e3
    half = speed.size // 2
    r1 = float(np.sqrt(np.mean(speed[:half] ** 2)))
    r2 = float(np.sqrt(np.mean(speed[half:2 * half] ** 2)))
    if not (math.isfinite(r1) and math.isfinite(r2)):
        return False
    return max(r1, r2) < STEADY_QUIET_MM_S or abs(r2 - r1) <= STEADY_RMS_TOLERANCE * max(r1, r2)


def _start(asm: Assembly, start: RunState | None):
    """Initial (q, v, stretches) and the parameter vector with the start phases."""
    p = asm.p.copy()
    if start is None:
        return asm.equilibrium.q.copy(), np.zeros_like(asm.equilibrium.q), np.zeros(kern.N_STRETCH), p
    if start.q.shape != asm.equilibrium.q.shape or start.v.shape != asm.equilibrium.q.shape:
        raise ParameterError(f"initial_state has {start.q.size} positions; this model has {asm.equilibrium.q.size}")
    p[kern.P_CAGE_PHASE] = start.cage_phase_rad
    p[kern.P_UNB_PHASE] = start.unbalance_phase_rad
    s = np.zeros(kern.N_STRETCH) if start.stretch_m is None else np.array(start.stretch_m, float)
    kern.return_map(np.array(start.q, float), s, p)     # a state from another clearance: within its caps
    return np.array(start.q, float), np.array(start.v, float), s, p


def _settle_until_steady(asm: Assembly, q, v, s, p, dt_s: float, n_min: int, every: int) -> tuple[int, int, bool]:
    """The transient of :func:`run_kernel` with the steady-state test: at least ``n_min``
    steps, then block by block (:func:`steady_block_s`) until :func:`is_steady` passes on
    the last two blocks or SETTLE_MAX_S is reached. Advances ``q``, ``v``, ``s`` in place; returns
    (status, steps done, steady)."""
    n_block = max(every, int(round(steady_block_s(asm.op.speed_rpm) / dt_s)))
    n_max = max(n_min, int(round(SETTLE_MAX_S / dt_s)))
    n_done, n_next = 0, n_min
    # the last two blocks, as recorded (the kernel records only the tail of each piece)
    blocks = np.full((2 * ((n_block + every - 1) // every), kern.N_REC), np.nan)
    while True:
        n_head = min(max(n_next - n_done - 2 * n_block, 0), n_next - n_done)   # steps not recorded
        piece = np.full(((n_next - n_done - n_head + every - 1) // every, kern.N_REC), np.nan)
        status, _ = kern.integrate_rk4(q, v, s, p, asm.ball_d, asm.psi0, n_done * dt_s, dt_s, n_next - n_done,
                                    n_head, every, piece, np.zeros(kern.N_ACC))
        if status != kern.STATUS_OK:
            return status, n_next, False
        blocks = np.concatenate([blocks, piece])[-blocks.shape[0]:]
        n_done = n_next
        steady = is_steady(blocks[:, kern.REC_INDEX["vy_o_m_s"]], blocks[:, kern.REC_INDEX["vz_o_m_s"]])
        if steady or n_done >= n_max:
            return status, n_done, steady
        n_next = min(n_done + n_block, n_max)


def run_kernel(asm: Assembly, dt_s: float, settle_s: float, duration_s: float, start: RunState | None = None,
               steady_test: bool = False):
    """Integrate one assembled model with the compiled RK4 kernel from its static
    equilibrium (or from ``start``): ``settle_s`` of transient, then ``duration_s`` of
    analysis window. With ``steady_test`` the transient goes on block by block
    (:func:`_settle_until_steady`) until :func:`is_steady` passes or SETTLE_MAX_S is reached.

    Returns (status, series dict, accumulators, final state, settle time (s), steady).
    """
    n_skip = int(round(settle_s / dt_s))
    n_win = int(round(duration_s / dt_s))
    every = record_every(dt_s)
    q, v, s, p = _start(asm, start)
    steady, n_first = True, 0
    if steady_test:
        status, n_first, steady = _settle_until_steady(asm, q, v, s, p, dt_s, n_skip, every)
        if status != kern.STATUS_OK:
            return status, None, None, None, n_first * dt_s, False
        n_skip = 0
    n_rec = (n_win + every - 1) // every
    rec = np.full((n_rec, kern.N_REC), np.nan)
    acc = np.zeros(kern.N_ACC)
    status, _ = kern.integrate_rk4(q, v, s, p, asm.ball_d, asm.psi0, n_first * dt_s, dt_s, n_skip + n_win, n_skip,
                                every, rec, acc)
    series = {name: rec[:, i].copy() for i, name in enumerate(kern.REC_COLUMNS)}
    settle_done = (n_first + n_skip) * dt_s
    t_end = (n_first + n_skip + n_win) * dt_s
    final = RunState(q, v, float((p[kern.P_CAGE_PHASE] + p[kern.P_OMEGAC] * t_end) % (2 * math.pi)),
                     float((p[kern.P_UNB_PHASE] + p[kern.P_OMEGA] * t_end) % (2 * math.pi)), s)
    return status, series, acc, final, settle_done, steady


def run_reference(asm: Assembly, dt_s: float, settle_s: float, duration_s: float,
                  start: RunState | None = None, method: str = "RK45",
                  rtol: float = 1e-7):
    """The same run through the numpy equations and ``solve_ivp`` (:mod:`highfi.model.twin`).

    Samples at the kernel's record times; contact time, impacts and the largest forces are
    taken from those samples (the kernel gathers them at every step). The transient is
    ``settle_s`` exactly (no steady-state test: this path validates the kernel)."""
    from .twin import ball_forces, integrate_reference, pedestal_force, seat_holds

    n_skip = int(round(settle_s / dt_s))
    n_win = int(round(duration_s / dt_s))
    t_eval = (n_skip + np.arange(0, n_win, record_every(dt_s))) * dt_s
    q0, v0, s0, p = _start(asm, start)
    sol = integrate_reference(q0, v0, p, asm.ball_d, asm.psi0, 0.0, t_eval[-1], t_eval,
                              method=method, rtol=rtol, s0=s0)
    n = q0.shape[0]
    ns = s0.shape[0]
    rec = np.empty((t_eval.size, kern.N_REC))
    contact = np.zeros(t_eval.size, dtype=bool)
    held = np.zeros(t_eval.size, dtype=bool)
    edot = np.zeros(t_eval.size)
    for k, t in enumerate(t_eval):
        q, v, st = sol.y[:n, k], sol.y[n:2 * n, k], sol.y[2 * n:, k]
        fy, fz, qp, fp, _ = pedestal_force(q, v, p, st)
        Qi, Qo, *_ = ball_forces(t, q, v, p, asm.ball_d, asm.psi0)
        e = np.hypot(q[kern.Q_YO], q[kern.Q_ZO])
        contact[k] = asm.p[kern.P_BONDED] > 0.5 or e > 0.5 * asm.p[kern.P_DELTA]
        held[k] = seat_holds(q, v, p, st)
        edot[k] = (q[kern.Q_YO] * v[kern.Q_YO] + q[kern.Q_ZO] * v[kern.Q_ZO]) / e if e > 0 else 0.0
        row = {"t_s": t, "y_o_m": q[kern.Q_YO], "z_o_m": q[kern.Q_ZO], "vy_o_m_s": v[kern.Q_YO],
               "vz_o_m_s": v[kern.Q_ZO], "pedestal_force_N": qp, "friction_force_N": fp,
               "max_ball_force_N": max(Qi.max(), Qo.max()), "y_i_m": q[kern.Q_YI], "z_i_m": q[kern.Q_ZI]}
        rec[k] = [row[name] for name in kern.REC_COLUMNS]
    acc = np.zeros(kern.N_ACC)
    acc[kern.A_STEPS] = t_eval.size
    acc[kern.A_CONTACT_STEPS] = contact.sum()
    # an onset of a ring its seat held through the flight is no impact (kernel: A_IMPACTS)
    onsets = np.flatnonzero(contact[1:] & ~contact[:-1] & ~held[:-1]) + 1 if asm.p[kern.P_BONDED] < 0.5 \
        else np.array([], int)
    acc[kern.A_IMPACTS] = onsets.size
    acc[kern.A_MAX_IMPACT_SPEED] = edot[onsets].max() if onsets.size else 0.0
    acc[kern.A_MAX_QP] = rec[:, kern.REC_INDEX["pedestal_force_N"]].max()
    acc[kern.A_MAX_QBALL] = rec[:, kern.REC_INDEX["max_ball_force_N"]].max()
    series = {name: rec[:, i].copy() for i, name in enumerate(kern.REC_COLUMNS)}
    t_end = float(t_eval[-1])
    final = RunState(sol.y[:n, -1].copy(), sol.y[n:2 * n, -1].copy(),
                     float((p[kern.P_CAGE_PHASE] + p[kern.P_OMEGAC] * t_end) % (2 * math.pi)),
                     float((p[kern.P_UNB_PHASE] + p[kern.P_OMEGA] * t_end) % (2 * math.pi)),
                     sol.y[2 * n:2 * n + ns, -1].copy())
    return kern.STATUS_OK, series, acc, final, settle_s, True


def simulate(params: ModelParams | None = None, *, temperature_K: float, speed_rpm: float,
             initial_clearance_mm: float | None = None, friction: float | None = None,
             duration_s: float = DEFAULT_DURATION_S, seed: int | None = 0, settle_s: float | None = None,
             dt_s: float = DEFAULT_DT_S, ring_temperature_K: float | None = None,
             ball_diameters_m=None, method: str = "kernel", initial_state: RunState | None = None) -> SimulationResult:
    """Simulate the bearing at one operating point and return its series and metrics.

    Starts from the static equilibrium, discards the start-up transient (at least
    :func:`settle_time_s`, then until the steady-state test :func:`is_steady` passes; exactly
    ``settle_s`` when it is given), then records ``duration_s`` of
    outer-ring motion. The step is ``dt_s``; a run that goes non-finite or explodes is
    retried with half the step down to MIN_DT_S, then raises :class:`SimulationError`.

    Units: K, rpm, mm (``initial_clearance_mm``, default the parameter set's δ0), s.
    ``seed`` draws the ball-diameter scatter; same seed → identical result.
    ``method="reference"`` integrates the plain-numpy twin with solve_ivp (RK45) instead of
    the compiled RK4 kernel: hundreds of times slower, used to validate it.
    ``initial_state`` (a previous result's ``final_state``) starts the run from that state
    instead of the static equilibrium: the continuation of run-up / run-down sweeps.

    References
    ----------
    .. [1] "Effect of Thermal-Related Fit Clearance between Outer Ring and Pedestal on the
       Vibration of Full Ceramic Ball Bearing", Shock and Vibration 2019, 8357807,
       doi:10.1155/2019/8357807, eqs. (1)–(21).
    """
    if method not in ("kernel", "reference"):
        raise ParameterError(f"method = {method!r}; allowed: 'kernel', 'reference'")
    params = params or ModelParams()
    op = operating_point(params, temperature_K, speed_rpm, initial_clearance_mm, friction, ring_temperature_K)
    dt = check_range("dt_s", dt_s, 1e-8, 1e-5, unit="s")
    f_r = op.rotation_frequency_Hz
    min_window = max(0.01, 6.0 / f_r)
    duration = check_range("duration_s", duration_s, 0.0, 10.0, low_inclusive=False, unit="s")
    if duration < min_window:
        raise ParameterError(f"duration_s = {duration:g} s is too short for the analysis window: need at least "
                             f"{min_window:g} s (0.01 s and 6 revolutions at {op.speed_rpm:g} rpm)")
    auto_settle = settle_s is None
    settle = settle_time_s(op.speed_rpm, params) if auto_settle else check_range("settle_s", settle_s, 0.0, 10.0, unit="s")
    t0 = time.perf_counter()
    asm = assemble(params, op, seed, ball_diameters_m)
    retries = 0
    while True:
        if method == "kernel":
            status, series, acc, final, settled_s, steady = run_kernel(asm, dt, settle, duration, start=initial_state,
                                                                       steady_test=auto_settle)
        else:
            status, series, acc, final, settled_s, steady = run_reference(asm, dt, settle, duration,
                                                                          start=initial_state)
        if status == kern.STATUS_OK:
            break
        if dt / 2 < MIN_DT_S * (1 - 1e-9):
            raise SimulationError(
                f"integration went non-finite at T = {op.temperature_K:g} K, {op.speed_rpm:g} rpm even with "
                f"dt = {dt:g} s; no metrics computed")
        dt /= 2
        retries += 1
    n_steps = max(acc[kern.A_STEPS], 1.0)
    metrics = compute_metrics(series["t_s"], series["y_o_m"], series["z_o_m"], series["vy_o_m_s"],
                              series["vz_o_m_s"], f_r, op.clearance_m, acc[kern.A_CONTACT_STEPS] / n_steps,
                              acc[kern.A_IMPACTS], acc[kern.A_MAX_IMPACT_SPEED], acc[kern.A_MAX_QP], acc[kern.A_MAX_QBALL],
                              friction_force_N=series["friction_force_N"])
    return SimulationResult(params, op, series, metrics, dt, settled_s, duration, seed,
                            time.perf_counter() - t0, retries, asm.ball_d, final, steady)

