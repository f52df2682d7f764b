"""The ``fitadvisor`` command-line interface (typer).

Every command that answers a question has ``--json`` (one JSON value on stdout; logs and
progress on stderr). User errors print one line on stderr and exit with status 2.
Heavy imports happen inside the commands so ``fitadvisor --help`` starts fast.
"""
from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import List, Optional

import typer

try:  # typer ≥ 0.20 vendors its own copy of click
    from typer._click import exceptions as _cx
except ImportError:  # pragma: no cover
    from click import exceptions as _cx

#: click's Abort / Exit under whichever name this click copy spells them
_ABORT = tuple(c for c in (getattr(_cx, "Abort", None), KeyboardInterrupt) if c is not None)
_EXIT = tuple(c for c in (getattr(_cx, "Exit", None),) if c is not None)

app = typer.Typer(
    name="fitadvisor",
    help="Fit clearance and speed-window advisor for full-ceramic ball bearings in steel pedestals.",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
)

#: Options that take several space-separated values (``--temperature-K 100 300 600``).
MULTI_VALUE_OPTIONS = ("--temperature-K", "--friction", "--initial-clearance-mm", "--bounds", "--temperature-range-K",
                       "--speed-range-rpm", "--required-speed-rpm")


class UserError(Exception):
    """A mistake of the user's (bad value, missing file): one line on stderr, exit 2."""


def _version_callback(value: bool) -> None:
    if value:
        from highfi.version import code_version

        typer.echo(f"fitadvisor {code_version()}")
        raise typer.Exit()


@app.callback()
def _root(version: bool = typer.Option(False, "--version", help="Print the version and exit.",
                                       callback=_version_callback, is_eager=True)) -> None:
    """Fit clearance and speed-window advisor for full-ceramic ball bearings in steel pedestals."""


def _params(config: Optional[Path]):
    from highfi.params import ModelParams, load_params

    return load_params(config) if config is not None else ModelParams()


def _emit_json(value) -> None:
    """One JSON value on stdout (NaN and inf become null: JSON has neither)."""
    from advisor.jsonsafe import clean

    sys.stdout.write(json.dumps(clean(value), indent=2, allow_nan=False) + "\n")


def _fmt(x, digits=4) -> str:
    """``digits`` significant figures; numbers from 1 to 1e6 in fixed notation (no exponent)."""
    if not isinstance(x, float):
        return str(x)
    if 1.0 <= abs(x) < 1e6:
        return f"{x:.{max(digits - int(math.log10(abs(x))) - 1, 0)}f}"
    return f"{x:.{digits}g}"


def print_table(rows: list[dict], columns: list[str] | None = None) -> None:
    """Readable fixed-width table of ``rows`` on stdout."""
    if not rows:
        typer.echo("(no rows)")
        return
    cols = columns or list(rows[0])
    cells = [[_fmt(r.get(c, "")) for c in cols] for r in rows]
    widths = [max(len(c), *(len(row[i]) for row in cells)) for i, c in enumerate(cols)]
    typer.echo("  ".join(c.rjust(w) for c, w in zip(cols, widths)))
    typer.echo("  ".join("-" * w for w in widths))
    for row in cells:
        typer.echo("  ".join(v.rjust(w) for v, w in zip(row, widths)))


# ----------------------------------------------------------------------------- clearance
@app.command()
def clearance(
    temperature_K: List[float] = typer.Option(..., "--temperature-K", help="Temperatures in kelvin (one or more)."),
    initial_clearance_mm: Optional[float] = typer.Option(None, "--initial-clearance-mm",
                                                         help="Initial diametral fit clearance δ0 at T0 (mm); negative = interference."),
    ring_temperature_K: Optional[float] = typer.Option(None, "--ring-temperature-K",
                                                       help="Outer-ring temperature if it differs from the pedestal's (K)."),
    config: Optional[Path] = typer.Option(None, "--config", help="Parameter file (.toml or .json)."),
    as_json: bool = typer.Option(False, "--json", help="Print a JSON array of records."),
    plot: Optional[Path] = typer.Option(None, "--plot", help="Write δ(T) (and its parts) to this PNG."),
) -> None:
    """Thermal fit clearance δ(T) between outer ring and pedestal (article eqs. 11–20)."""
    from highfi.thermal import clearance_table

    params = _params(config)
    table = clearance_table(temperature_K, params, initial_clearance_mm,
                            None if ring_temperature_K is None else [ring_temperature_K] * len(temperature_K))
    records = table.to_records()
    if plot is not None:
        _plot_clearance(params, initial_clearance_mm, plot, min(temperature_K), max(temperature_K))
    if as_json:
        _emit_json(records)
        return
    cols = ["temperature_K", "clearance_mm", "pedestal_growth_mm", "ring_growth_mm"]
    if any(r["interference"] for r in records):
        cols += ["fit_pressure_MPa", "ring_hoop_stress_MPa", "internal_clearance_loss_um"]
    print_table(records, cols)


def _plot_clearance(params, initial_clearance_mm, path: Path, t_lo: float, t_hi: float) -> None:
    import numpy as np
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from highfi.io import atomic_write
    from highfi.thermal import clearance_table

    lo, hi = min(t_lo, 100.0), max(t_hi, 600.0)
    tab = clearance_table(np.linspace(lo, hi, 101), params, initial_clearance_mm)
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(tab.temperature_K, tab.pedestal_growth_m * 1e3, "s-", markevery=10, label="pedestal bore growth δp")
    ax.plot(tab.temperature_K, tab.ring_growth_m * 1e3, "o-", markevery=10, label="outer ring growth δo")
    ax.plot(tab.temperature_K, tab.clearance_m * 1e3, "^-", markevery=10, label="fit clearance δ")
    ax.axhline(0, color="0.6", lw=0.6)
    ax.set_xlabel("temperature (K)")
    ax.set_ylabel("mm")
    ax.set_title("Thermal fit clearance (article Fig. 4)")
    ax.legend()
    fig.tight_layout()
    atomic_write(path, lambda p: fig.savefig(p, dpi=110, format="png"))
    plt.close(fig)


# ----------------------------------------------------------------------------- simulate
@app.command()
def simulate(
    temperature_K: float = typer.Option(..., "--temperature-K", help="Temperature (K)."),
    speed_rpm: float = typer.Option(..., "--speed-rpm", help="Shaft speed (rpm)."),
    initial_clearance_mm: Optional[float] = typer.Option(None, "--initial-clearance-mm", help="δ0 at T0 (mm)."),
    friction: Optional[float] = typer.Option(None, "--friction", help="Ring–bore friction coefficient (article 0.2)."),
    duration_s: float = typer.Option(0.1, "--duration-s", help="Analysis window after the transient (s)."),
    seed: int = typer.Option(0, "--seed", help="Seed of the ball-diameter scatter."),
    config: Optional[Path] = typer.Option(None, "--config", help="Parameter file (.toml or .json)."),
    out: Optional[Path] = typer.Option(None, "--out", help="Directory for the time series (Parquet) and figures."),
    as_json: bool = typer.Option(False, "--json", help="Print the metrics as one JSON object."),
) -> None:
    """Run the high-fidelity model at one operating point and print its metrics."""
    from highfi.simulation import simulate as run

    params = _params(config)
    res = run(params, temperature_K=temperature_K, speed_rpm=speed_rpm, initial_clearance_mm=initial_clearance_mm,
              friction=friction, duration_s=duration_s, seed=seed)
    if out is not None:
        from highfi.plots import save_run_figures

        out.mkdir(parents=True, exist_ok=True)
        res.to_parquet(out / "timeseries.parquet")
        save_run_figures(res, out)
        from highfi.io import atomic_write_text

        atomic_write_text(out / "metrics.json", json.dumps(res.metrics_dict(), indent=2))
    if as_json:
        _emit_json(res.metrics_dict())
        return
    d = res.metrics_dict()
    for k, v in d.items():
        if isinstance(v, list):
            v = "  ".join(f"{x:.3g}" for x in v)
        typer.echo(f"{k:>28}  {_fmt(v) if not isinstance(v, str) else v}")
    typer.echo(f"{'(wall time)':>28}  {res.wall_s:.2f} s at dt = {res.dt_s * 1e6:g} µs", err=True)


# ----------------------------------------------------------------------------- sweep
@app.command()
def sweep(
    speed_rpm: str = typer.Option("10000:40000:5000", "--speed-rpm", help="START:STOP:STEP or a comma list (rpm)."),
    temperature_K: List[float] = typer.Option([100.0, 300.0, 600.0], "--temperature-K", help="Temperatures (K)."),
    friction: List[float] = typer.Option([], "--friction", help="Friction coefficients (default: the parameter set's)."),
    initial_clearance_mm: Optional[float] = typer.Option(None, "--initial-clearance-mm", help="δ0 at T0 (mm)."),
    duration_s: float = typer.Option(0.1, "--duration-s", help="Analysis window per run (s)."),
    seed: int = typer.Option(0, "--seed"),
    workers: Optional[int] = typer.Option(None, "--workers", help="Worker processes (default: all cores)."),
    config: Optional[Path] = typer.Option(None, "--config", help="Parameter file (.toml or .json)."),
    out: Optional[Path] = typer.Option(None, "--out", help="Directory for sweep.csv and sweep.png."),
    as_json: bool = typer.Option(False, "--json", help="Print the table as a JSON array."),
) -> None:
    """Vibration vs speed at several temperatures (article Figures 6, 13, 16)."""
    from highfi.sweep import grid_specs, parse_range, run_many

    params = _params(config)
    speeds = parse_range(speed_rpm)
    specs = grid_specs(temperature_K, speeds, [initial_clearance_mm], friction or [None], duration_s, seed)
    rows = run_many(params, specs, workers, desc="sweep")
    if out is not None:
        _write_sweep(rows, out)
    if as_json:
        _emit_json(rows)
        return
    print_table(rows, ["temperature_K", "speed_rpm", "friction", "rms_velocity_mm_s", "peak_velocity_mm_s",
                       "contact_fraction", "track_coverage", "status"])


def _write_sweep(rows: list[dict], out: Path) -> None:
    import pandas as pd
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from highfi.io import atomic_write, atomic_write_text

    out.mkdir(parents=True, exist_ok=True)
    df = pd.DataFrame(rows)
    atomic_write_text(out / "sweep.csv", df.to_csv(index=False))
    fig, ax = plt.subplots(figsize=(6.5, 4))
    ok = df[df["status"] == "ok"]
    for (t, f), g in ok.groupby(["temperature_K", "friction"]):
        ax.plot(g["speed_rpm"], g["rms_velocity_mm_s"], "o-", label=f"{t:g} K, f = {f:g}")
    ax.set_xlabel("speed (rpm)")
    ax.set_ylabel("RMS outer-ring velocity (mm/s)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    atomic_write(out / "sweep.png", lambda p: fig.savefig(p, dpi=110, format="png"))
    plt.close(fig)


# ----------------------------------------------------------------------------- dataset
@app.command()
def dataset(
    out: Path = typer.Option(..., "--out", help="Dataset file (*.parquet) or directory (→ DIR/dataset.parquet)."),
    design: str = typer.Option("lhs", "--design", help="lhs | sobol | grid."),
    runs: int = typer.Option(200, "--runs", help="Number of design points (grid: levels^d, see --levels)."),
    seed: int = typer.Option(0, "--seed", help="Seed of the design and of the ball sets."),
    bounds: List[str] = typer.Option([], "--bounds", help="NAME=LOW:HIGH, repeatable; names: temperature_K, speed_rpm, "
                                                          "initial_clearance_mm, friction, axial_load_N, radial_load_N."),
    levels: int = typer.Option(5, "--levels", help="Grid levels per variable (--design grid)."),
    block_size: int = typer.Option(512, "--block-size", help="LHS block size (kept when a campaign is extended)."),
    duration_s: float = typer.Option(0.1, "--duration-s", help="Analysis window of each run (s)."),
    workers: Optional[int] = typer.Option(None, "--workers", help="Local worker processes (default: all cores)."),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", help="Dask scheduler address, e.g. tcp://host:8786."),
    dask_local: Optional[int] = typer.Option(None, "--dask-local", help="Start a Dask LocalCluster with N workers."),
    timeout_s: float = typer.Option(120.0, "--timeout-s", help="Per-run timeout (s)."),
    flush_every_s: float = typer.Option(5.0, "--flush-every-s", help="Write the file at least this often (s)."),
    config: Optional[Path] = typer.Option(None, "--config", help="Parameter file (.toml or .json)."),
    as_json: bool = typer.Option(False, "--json", help="Print the summary as JSON."),
) -> None:
    """Run a design of experiments through the high-fidelity model into a resumable Parquet dataset."""
    from surrogate.campaign import command_line, run_campaign
    from surrogate.design import make_design, parse_bounds

    if runs < 1:
        raise UserError(f"--runs = {runs} must be ≥ 1")
    b = parse_bounds(bounds)
    kw = {"block_size": block_size} if design == "lhs" else ({"levels": levels} if design == "grid" else {})
    d = make_design(design, b, seed, **kw)
    summary = run_campaign(out, d, runs, _params(config), workers=workers, seed=seed, duration_s=duration_s,
                           timeout_s=timeout_s, scheduler=scheduler, dask_local=dask_local, command=command_line(),
                           flush_every_s=flush_every_s)
    s = summary.to_dict()
    if as_json:
        _emit_json(s)
        return
    typer.echo(f"dataset {s['path']}: {s['done']} done, {s['failed']} failed, {s['skipped']} skipped (already there) "
               f"of {s['total']}; {s['wall_s']} s wall, {s['runs_per_min']} runs/min")


@app.command()
def inspect(
    path: Path = typer.Argument(..., help="A dataset (.parquet) or a model directory."),
    as_json: bool = typer.Option(False, "--json", help="Print as JSON."),
) -> None:
    """Describe a dataset (rows, failures, coverage, metadata) or a model directory (model card)."""
    if path.is_dir() and (path / "model_card.json").exists():
        from surrogate.persist import read_model_card

        card = read_model_card(path)
        if as_json:
            _emit_json(card)
            return
        _print_nested(card)
        return
    from surrogate.store import read_dataset, summarize

    df, meta = read_dataset(path)
    s = summarize(df, meta)
    if as_json:
        _emit_json(s)
        return
    typer.echo(f"dataset {path}: {s['rows']} rows, {s['ok']} ok, {s['failed']} failed")
    for c, v in s["coverage"].items():
        typer.echo(f"  {c:>22}: {v['min']:g} … {v['max']:g} ({v['unique']} distinct)")
    if s["rms_velocity_mm_s"]:
        r = s["rms_velocity_mm_s"]
        typer.echo(f"  {'rms_velocity_mm_s':>22}: min {r['min']:.3g}, median {r['median']:.3g}, max {r['max']:.3g}")
    for e, n in s["top_errors"].items():
        typer.echo(f"  failed ×{n}: {e}")
    m = s["metadata"]
    typer.echo(f"  design {m.get('design')}, seed {m.get('seed')}, code {m.get('code_version')}, created {m.get('created')}")
    typer.echo(f"  command: {m.get('command')}")


def _print_nested(d: dict, indent: int = 0) -> None:
    for k, v in d.items():
        if isinstance(v, dict):
            typer.echo(" " * indent + f"{k}:")
            _print_nested(v, indent + 2)
        else:
            typer.echo(" " * indent + f"{k}: {v}")


# ----------------------------------------------------------------------------- surrogate
@app.command()
def train(
    dataset: Path = typer.Option(..., "--dataset", help="Training dataset (.parquet)."),
    out: Path = typer.Option(..., "--out", help="Model directory to write."),
    kind: str = typer.Option("gp", "--kind", help="gp | nn | auto (auto: 3-fold CV picks)."),
    targets: str = typer.Option("main", "--targets", help="main (RMS velocity only), all, or a comma list."),
    holdout: Optional[Path] = typer.Option(None, "--holdout", help="Held-out dataset (another design) to score on."),
    seed: int = typer.Option(0, "--seed", help="Random state of the fit."),
    as_json: bool = typer.Option(False, "--json", help="Print the metrics as JSON."),
) -> None:
    """Train a surrogate of vibration amplitude on a campaign dataset."""
    from surrogate.campaign import command_line
    from surrogate.model import ALL_TARGETS, MAIN_TARGET
    from surrogate.train import train as run_train

    tg = [MAIN_TARGET] if targets == "main" else ALL_TARGETS if targets == "all" else [t.strip() for t in targets.split(",")]
    metrics = run_train(dataset, out, kind, tg, holdout, seed, command=command_line(),
                        progress=lambda t: typer.echo(f"fitted {t}", err=True))
    if as_json:
        _emit_json(metrics)
        return
    typer.echo(f"model written to {out}")
    h = metrics.get("held_out")
    if h:
        rows = [{"model": "surrogate", **{k: h[k] for k in ("n", "r2_log", "rmse_log", "mae_mm_s", "coverage_95")}}]
        b = metrics.get("baseline_default_gp_raw_inputs")
        if b:
            rows.append({"model": "baseline GP (raw)", **{k: b[k] for k in ("n", "r2_log", "rmse_log", "mae_mm_s", "coverage_95")}})
        print_table(rows)
        g = metrics["reference_gates"]
        typer.echo("reference gates: " + ("PASS" if g["pass"] else "FAIL: " + "; ".join(g["failures"])))


def _load_surrogate(model: Optional[Path]):
    from surrogate.persist import load_model, load_reference

    return load_reference() if model is None else load_model(model)


@app.command()
def query(
    temperature_K: Optional[float] = typer.Option(None, "--temperature-K", help="Temperature (K)."),
    speed_rpm: Optional[float] = typer.Option(None, "--speed-rpm", help="Speed (rpm)."),
    initial_clearance_mm: Optional[float] = typer.Option(None, "--initial-clearance-mm", help="δ0 at T0 (mm)."),
    input_file: Optional[Path] = typer.Option(None, "--input", help="Batch: CSV or Parquet with the three input columns."),
    output_file: Optional[Path] = typer.Option(None, "--output", help="Batch: predictions file (.parquet or .csv)."),
    model: Optional[Path] = typer.Option(None, "--model", help="Model directory (default: the shipped reference)."),
    confidence: float = typer.Option(0.95, "--confidence", help="Interval confidence level."),
    all_targets: bool = typer.Option(False, "--all-targets", help="Also peak velocity, harmonics, contact fraction."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object (or array for a batch)."),
) -> None:
    """What-if: predicted RMS vibration with its interval at one point or a batch."""
    import warnings

    import pandas as pd

    sur = _load_surrogate(model)
    if input_file is not None:
        if not input_file.is_file():
            raise UserError(f"input file not found: {input_file}")
        try:
            pts = pd.read_parquet(input_file) if input_file.suffix == ".parquet" else pd.read_csv(input_file)
        except Exception as exc:
            raise UserError(f"cannot read {input_file}: {exc}") from None
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            pred = sur.predict_frame(pts, confidence, all_targets=all_targets)
        if output_file is not None:
            from highfi.io import atomic_write

            if output_file.suffix == ".parquet":
                atomic_write(output_file, lambda p: pred.to_parquet(p, index=False))
            else:
                atomic_write(output_file, lambda p: pred.to_csv(p, index=False))
            typer.echo(f"{len(pred)} predictions written to {output_file} "
                       f"({int((~pred.in_domain).sum())} outside the training domain)", err=True)
        if as_json:
            _emit_json(pred.to_dict("records"))
        elif output_file is None:
            print_table(pred.to_dict("records"), ["temperature_K", "speed_rpm", "initial_clearance_mm", "vibration_mm_s",
                                                  "lower_mm_s", "upper_mm_s", "in_domain"])
        return
    if None in (temperature_K, speed_rpm, initial_clearance_mm):
        raise UserError("give --temperature-K, --speed-rpm and --initial-clearance-mm (or --input FILE)")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        d = sur.predict(temperature_K, speed_rpm, initial_clearance_mm, confidence, all_targets=all_targets)
    if as_json:
        _emit_json(d)
        return
    flag = "" if d["in_domain"] else "   (outside the training domain: extrapolation)"
    typer.echo(f"{d['vibration_mm_s']:.3g} mm/s RMS outer-ring velocity "
               f"({confidence:.0%} interval {d['lower_mm_s']:.3g}–{d['upper_mm_s']:.3g} mm/s){flag}")


# ----------------------------------------------------------------------------- advisor
@app.command()
def advise(
    temperature_range_K: Optional[List[float]] = typer.Option(None, "--temperature-range-K",
                                                              help="T_min T_max of the operating range (K); default 100 300."),
    speed_range_rpm: Optional[List[float]] = typer.Option(None, "--speed-range-rpm",
                                                          help="Speeds the window may use (rpm); default 9000 40000."),
    required_speed_rpm: Optional[List[float]] = typer.Option(None, "--required-speed-rpm",
                                                             help="A B: the window must cover this range; maximise the margin."),
    vibration_limit_mm_s: Optional[float] = typer.Option(None, "--vibration-limit-mm-s",
                                                         help="RMS velocity limit (mm/s); default from ISO 10816-3."),
    machine_class: str = typer.Option("group1-flexible", "--machine-class",
                                      help="ISO 10816-3 class for the default limit: group1/2-rigid/flexible."),
    confidence: float = typer.Option(0.95, "--confidence", help="Confidence of the vibration upper bound."),
    margin_pct: Optional[float] = typer.Option(None, "--margin-pct", help="Fixed separation margin (%) instead of API 684."),
    model: Optional[Path] = typer.Option(None, "--model", help="Model directory (default: the shipped reference)."),
    report: Optional[Path] = typer.Option(None, "--report", help="HTML report path (default: fitadvisor-report.html)."),
    as_json: bool = typer.Option(False, "--json", help="Print the advice as one JSON object."),
    verify: bool = typer.Option(False, "--verify", help="Rerun the high-fidelity model at the window edges."),
) -> None:
    """Recommend the initial fit clearance and the operating speed window (writes an HTML report)."""
    from advisor.advise import AdviceRequest, advise as run_advise, public
    from advisor.report import write_report

    def pair(name, v, default):
        if v is None or len(v) == 0:
            return default
        if len(v) != 2:
            raise UserError(f"{name} takes two values (low high), got {len(v)}")
        return (float(v[0]), float(v[1]))

    req = AdviceRequest(temperature_range_K=pair("--temperature-range-K", temperature_range_K, (100.0, 300.0)),
                        speed_range_rpm=pair("--speed-range-rpm", speed_range_rpm, (9000.0, 40000.0)),
                        required_speed_rpm=pair("--required-speed-rpm", required_speed_rpm, None),
                        vibration_limit_mm_s=vibration_limit_mm_s, machine_class=machine_class, confidence=confidence,
                        margin_pct=margin_pct)
    sur = _load_surrogate(model)
    out = run_advise(req, sur, verify=verify)
    path = report or Path("fitadvisor-report.html")
    write_report(out, sur, path)
    res = public(out)
    res["report"] = str(path)
    if as_json:
        _emit_json(res)
        return
    typer.echo(res["recommendation"])
    typer.echo(f"report: {path}")


# ----------------------------------------------------------------------------- replication
@app.command()
def replicate(
    out: Path = typer.Option(Path("docs/replication"), "--out", help="Output directory (figures, numbers, report)."),
    quick: bool = typer.Option(False, "--quick", help="Reduced set of runs (seconds; used by the tests)."),
    workers: Optional[int] = typer.Option(None, "--workers", help="Worker processes (default: all cores)."),
    as_json: bool = typer.Option(False, "--json", help="Print the findings as JSON."),
) -> None:
    """Regenerate the article's studies (Figures 4, 6, 8–16) and check its findings."""
    from highfi.replication import replicate as run_replication

    res = run_replication(out, quick=quick, workers=workers)
    if as_json:
        _emit_json(res)
        return
    for f in res["findings"]:
        typer.echo(f"{'PASS' if f['passed'] else 'FAIL'}  {f['id']:>7}  {f['article']}")
    typer.echo(f"report: {Path(res['out']) / 'report.md'}")


# ----------------------------------------------------------------------------- service
@app.command()
def serve(
    host: str = typer.Option("127.0.0.1", "--host", help="Bind address (loopback by default)."),
    port: int = typer.Option(8000, "--port", help="TCP port."),
    model: Optional[Path] = typer.Option(None, "--model", help="Model directory (default: the shipped reference)."),
) -> None:
    """Serve what-if queries over HTTP (FastAPI; OpenAPI docs at /docs)."""
    from advisor.service import serve as run_serve

    if not 0 < port < 65536:
        raise UserError(f"--port {port} must lie in 1..65535")
    run_serve(host, port, model)


# ----------------------------------------------------------------------------- pipeline
@app.command()
def pipeline(
    budget: str = typer.Option("ci", "--budget", help="ci (main target, minutes) | full (all targets, auto kind)."),
    dataset: Optional[Path] = typer.Option(None, "--dataset", help="Dataset to resume/extend (default: the reference)."),
    model_out: Optional[Path] = typer.Option(None, "--model-out", help="Where a passing model is promoted "
                                                                       "(default: WORK_DIR/model)."),
    holdout: Optional[Path] = typer.Option(None, "--holdout", help="Hold-out dataset (default: the shipped one)."),
    work_dir: Path = typer.Option(Path("pipeline-work"), "--work-dir", help="Working copies, metrics.json, summary.md."),
) -> None:
    """Regenerate/extend data, retrain, evaluate on the fixed hold-out set, promote only if the gates pass."""
    from advisor.pipeline import run_pipeline

    m = run_pipeline(budget, dataset, model_out, holdout, work_dir, log=lambda s: typer.echo(s, err=True))
    if not m["gates_passed"]:
        typer.echo("pipeline: quality gates failed; the current model was left in place", err=True)
        raise typer.Exit(1)


# ----------------------------------------------------------------------------- entry point
def expand_multi_value_options(argv: list[str], names=MULTI_VALUE_OPTIONS) -> list[str]:
    """Turn ``--temperature-K 100 300 600`` into repeated options, which click understands:
    values are the following tokens up to the next one that starts with ``--``."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        tok = argv[i]
        out.append(tok)
        i += 1
        if tok in names:
            first = True
            while i < len(argv) and not argv[i].startswith("--"):
                if not first:
                    out.append(tok)
                out.append(argv[i])
                first = False
                i += 1
    return out


def main(argv: list[str] | None = None) -> int:
    """Console-script entry point: runs the app, turning user errors into one line + exit 2."""
    from highfi.params import ParameterError

    args = expand_multi_value_options(list(sys.argv[1:] if argv is None else argv))
    try:
        rv = app(args=args, prog_name="fitadvisor", standalone_mode=False)
        if isinstance(rv, int) and rv:  # typer.Exit(code) under standalone_mode=False
            return rv
    except _cx.NoArgsIsHelpError as exc:  # pragma: no cover - depends on click version
        typer.echo(exc.ctx.get_help() if exc.ctx else str(exc))
        return 0
    except _cx.UsageError as exc:
        sys.stderr.write(f"fitadvisor: error: {exc.format_message()}\n")
        return 2
    except (ParameterError, UserError, FileNotFoundError, IsADirectoryError, PermissionError) as exc:
        sys.stderr.write(f"fitadvisor: error: {exc}\n")
        return 2
    except _ABORT:
        sys.stderr.write("fitadvisor: aborted\n")
        return 130
    except _EXIT as exc:
        return getattr(exc, "exit_code", 1)
    return 0


def run() -> None:  # pragma: no cover
    sys.exit(main())


if __name__ == "__main__":  # pragma: no cover
    run()
