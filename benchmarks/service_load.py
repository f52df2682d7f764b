"""Load test of the what-if service: starts the real server (uvicorn) on 127.0.0.1, sends
bounded numbers of requests, stops by itself, and prints p50/p99 latency, throughput and
the error counts. Scenarios: single-point /predict at 1, 8 and 32 in flight; /health while
10k-point batches run back to back (target p99 ≤ 50 ms); /predict while 4 /advise are in
flight (the advise queue admits ADVISE_CONCURRENCY + ADVISE_QUEUE, the rest get 429).
Targets: p50 ≤ 5 ms with one request in flight, zero 5xx.

    python benchmarks/service_load.py [--requests 3000]
"""
from __future__ import annotations

import argparse
import asyncio
import os
import socket
import subprocess
import sys
import time

TARGET_P50_S = 0.005
TARGET_HEALTH_P99_S = 0.050


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


async def load(base: str, n: int, concurrency: int):
    import httpx

    lat, errors, s5xx = [], 0, 0
    body = {"temperature_K": 450.0, "speed_rpm": 27000.0, "initial_clearance_mm": 0.005}
    sem = asyncio.Semaphore(concurrency)
    async with httpx.AsyncClient(base_url=base, timeout=10.0,
                                 limits=httpx.Limits(max_connections=concurrency)) as client:
        async def one(i):
            nonlocal errors, s5xx
            async with sem:
                b = dict(body, speed_rpm=9000.0 + (i % 3100) * 10)
                t0 = time.perf_counter()
                try:
                    r = await client.post("/predict", json=b)
                    lat.append(time.perf_counter() - t0)
                    if r.status_code >= 500:
                        s5xx += 1
                    elif r.status_code != 200:
                        errors += 1
                except httpx.HTTPError:
                    errors += 1
        t0 = time.perf_counter()
        await asyncio.gather(*(one(i) for i in range(n)))
        wall = time.perf_counter() - t0
    return sorted(lat), errors, s5xx, wall


async def during(base: str, background: list[tuple[str, dict]], probe: str, probe_body: dict | None, n: int):
    """Latencies of ``n`` sequential ``probe`` requests while the ``background`` requests run."""
    import httpx

    lat, codes = [], []
    async with httpx.AsyncClient(base_url=base, timeout=120.0) as client:
        async def bg(path, body):
            r = await client.post(path, json=body)
            codes.append(r.status_code)

        tasks = [asyncio.create_task(bg(p, b)) for p, b in background]
        await asyncio.sleep(0.2)
        for _ in range(n):
            t0 = time.perf_counter()
            r = await (client.get(probe) if probe_body is None else client.post(probe, json=probe_body))
            lat.append(time.perf_counter() - t0)
            codes.append(r.status_code)
            if all(t.done() for t in tasks):
                break
        await asyncio.gather(*tasks)
    return sorted(lat), codes


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--requests", type=int, default=3000)
    args = ap.parse_args(argv)
    port = free_port()
    env = dict(os.environ, OMP_NUM_THREADS="1")
    proc = subprocess.Popen([sys.executable, "-m", "uvicorn", "--factory", "advisor.service:create_app", "--host",
                             "127.0.0.1", "--port", str(port), "--log-level", "warning"], env=env)
    base = f"http://127.0.0.1:{port}"
    try:
        import httpx

        deadline = time.time() + 60
        while time.time() < deadline:
            try:
                if httpx.get(base + "/health", timeout=1).status_code == 200:
                    break
            except httpx.HTTPError:
                time.sleep(0.2)
        else:
            print("server did not start", file=sys.stderr)
            return 1
        asyncio.run(load(base, 200, 8))  # warm-up
        runs = {c: asyncio.run(load(base, args.requests if c > 1 else min(args.requests, 1000), c)) for c in (1, 8, 32)}
        point = {"temperature_K": 450.0, "speed_rpm": 27000.0, "initial_clearance_mm": 0.005}
        batch = {"points": [dict(point, speed_rpm=9000.0 + i * 3.1) for i in range(10_000)]}
        health = asyncio.run(during(base, [("/predict", batch)] * 4, "/health", None, 400))
        advising = asyncio.run(during(base, [("/advise", {"temperature_range_K": [100.0, 300.0]})] * 4, "/predict",
                                      point, 2000))
    finally:
        proc.terminate()
        proc.wait(timeout=20)
    print(f"{'scenario':<34}{'n':>6}{'p50 ms':>9}{'p99 ms':>9}{'req/s':>9}{'errors':>8}{'5xx':>6}")
    ok = True
    for c, (lat, errors, s5xx, wall) in runs.items():
        p50 = lat[len(lat) // 2]
        p99 = lat[int(len(lat) * 0.99) - 1]
        print(f"{f'/predict, {c} in flight':<34}{len(lat):>6}{p50 * 1e3:>9.2f}{p99 * 1e3:>9.2f}{len(lat) / wall:>9.0f}"
              f"{errors:>8}{s5xx:>6}")
        ok &= s5xx == 0
    for name, (lat, codes) in (("/health during 4 × 10k batches", health), ("/predict during 4 × /advise", advising)):
        p50 = lat[len(lat) // 2]
        p99 = lat[max(int(len(lat) * 0.99) - 1, 0)]
        s5 = sum(c >= 500 for c in codes)
        ok &= s5 == 0
        print(f"{name:<34}{len(lat):>6}{p50 * 1e3:>9.2f}{p99 * 1e3:>9.2f}{'':>9}{sum(c == 429 for c in codes):>8}{s5:>6}")
    p50_single = runs[1][0][len(runs[1][0]) // 2]
    h99 = health[0][max(int(len(health[0]) * 0.99) - 1, 0)]
    print("(errors column of the last two rows: 429 answers of the bounded /advise queue)")
    print(f"target p50 ≤ {TARGET_P50_S * 1e3:g} ms, one request in flight: {'PASS' if p50_single <= TARGET_P50_S else 'FAIL'}")
    print(f"target /health p99 ≤ {TARGET_HEALTH_P99_S * 1e3:g} ms during 10k batches: "
          f"{'PASS' if h99 <= TARGET_HEALTH_P99_S else 'FAIL'}")
    print(f"zero 5xx: {'PASS' if ok else 'FAIL'}")
    return 0 if ok and p50_single <= TARGET_P50_S else 1


if __name__ == "__main__":
    sys.exit(main())
