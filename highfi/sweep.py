"""Run grids of high-fidelity simulations in parallel worker processes (one run per task)."""
from __future__ import annotations

import itertools
import os
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from typing import Callable, Iterable, Sequence

from .params import ModelParams, ParameterError


@dataclass(frozen=True)
class RunSpec:
    """Inputs of one run in user units (K, rpm, mm)."""

    temperature_K: float
    speed_rpm: float
    initial_clearance_mm: float | None = None
    friction: float | None = None
    duration_s: float = 0.1
    seed: int = 0


def run_metrics(params: ModelParams, spec: RunSpec) -> dict:
    """Simulate one spec and return ``{**inputs, **metrics, "status": "ok"}``, or the
    inputs with ``status = "failed"`` and the error text (never raises for a failed run)."""
    from .simulation import simulate

    row = {"temperature_K": spec.temperature_K, "speed_rpm": spec.speed_rpm,
           "initial_clearance_mm": (params.thermal.initial_clearance_m * 1e3 if spec.initial_clearance_mm is None
                                    else spec.initial_clearance_mm),
           "friction": params.loads.friction if spec.friction is None else spec.friction, "seed": spec.seed}
    try:
        res = simulate(params, temperature_K=spec.temperature_K, speed_rpm=spec.speed_rpm,
                       initial_clearance_mm=spec.initial_clearance_mm, friction=spec.friction,
                       duration_s=spec.duration_s, seed=spec.seed)
    except ParameterError:
        raise
    except Exception as exc:  # a failed run is data, not a crash
        row.update(status="failed", error=f"{type(exc).__name__}: {exc}")
        return row
    row.update(res.metrics.to_flat_dict())
    row.update(status="ok", error="", wall_s=res.wall_s, dt_s=res.dt_s)
    return row


def grid_specs(temperatures_K: Sequence[float], speeds_rpm: Sequence[float],
               initial_clearances_mm: Sequence[float | None] = (None,), frictions: Sequence[float | None] = (None,),
               duration_s: float = 0.1, seed: int = 0) -> list[RunSpec]:
    """Full factorial of the given values (temperature slowest)."""
    return [RunSpec(float(t), float(n), c, f, duration_s, seed)
            for t, c, f, n in itertools.product(temperatures_K, initial_clearances_mm, frictions, speeds_rpm)]


def default_workers() -> int:
    """Worker processes to use by default: the cores this process may run on."""
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1))


def run_many(params: ModelParams, specs: Iterable[RunSpec], workers: int | None = None,
             progress: bool = True, on_result: Callable[[RunSpec, dict], None] | None = None,
             desc: str = "runs") -> list[dict]:
    """Run ``specs`` over ``workers`` processes (default: all cores) with a tqdm progress
    bar on stderr; results are returned in the order of ``specs``. ``on_result`` is called
    in the parent as each run finishes (e.g. to cache it)."""
    from tqdm import tqdm

    specs = list(specs)
    workers = default_workers() if workers is None else int(workers)
    if workers < 1:
        raise ParameterError(f"workers = {workers} must be ≥ 1")
    results: list[dict | None] = [None] * len(specs)
    bar = tqdm(total=len(specs), desc=desc, unit="run", disable=not progress, dynamic_ncols=True)
    try:
        if workers == 1 or len(specs) <= 1:
            for i, s in enumerate(specs):
                results[i] = run_metrics(params, s)
                if on_result:
                    on_result(s, results[i])
                bar.update()
        else:
            with ProcessPoolExecutor(max_workers=workers) as pool:
                futs = {pool.submit(run_metrics, params, s): i for i, s in enumerate(specs)}
                for fut in as_completed(futs):
                    i = futs[fut]
                    results[i] = fut.result()
                    if on_result:
                        on_result(specs[i], results[i])
                    bar.update()
    finally:
        bar.close()
    return results  # type: ignore[return-value]


def parse_range(text: str) -> list[float]:
    """``"10000:40000:5000"`` → [10000, 15000, …, 40000] (inclusive); ``"1,2,3"`` → [1, 2, 3]."""
    text = text.strip()
    try:
        if ":" in text:
            parts = [float(x) for x in text.split(":")]
            if len(parts) != 3 or parts[2] <= 0 or parts[1] < parts[0]:
                raise ValueError
            lo, hi, step = parts
            n = int(round((hi - lo) / step))
            vals = [lo + k * step for k in range(n + 1) if lo + k * step <= hi + 1e-9 * abs(step)]
            return vals
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise ParameterError(f"cannot read range {text!r}: use START:STOP:STEP (STEP > 0, STOP ≥ START) "
                             "or a comma-separated list") from None
