"""Load test of the what-if service: starts the real server (uvicorn) on 127.0.0.1, sends a
bounded number of single-point /predict requests at a fixed concurrency, stops by itself,
and prints p50/p99 latency, throughput and the error count. Targets (issue #8): p50 ≤ 5 ms,
zero 5xx.

    python benchmarks/service_load.py [--requests 5000] [--concurrency 16]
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


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--requests", type=int, default=5000)
    ap.add_argument("--concurrency", type=int, default=16)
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
        asyncio.run(load(base, 200, args.concurrency))  # warm-up
        runs = {c: asyncio.run(load(base, args.requests if c == args.concurrency else min(args.requests, 1000), c))
                for c in (args.concurrency, 1)}
    finally:
        proc.terminate()
        proc.wait(timeout=20)
    print(f"{'requests':>10}{'conc.':>7}{'p50 ms':>9}{'p99 ms':>9}{'req/s':>9}{'errors':>8}{'5xx':>6}")
    ok = True
    for c, (lat, errors, s5xx, wall) in runs.items():
        p50 = lat[len(lat) // 2]
        p99 = lat[int(len(lat) * 0.99) - 1]
        print(f"{len(lat):>10}{c:>7}{p50 * 1e3:>9.2f}{p99 * 1e3:>9.2f}{len(lat) / wall:>9.0f}{errors:>8}{s5xx:>6}")
        ok &= s5xx == 0
    p50_single = runs[1][0][len(runs[1][0]) // 2]
    p50_conc = runs[args.concurrency][0][len(runs[args.concurrency][0]) // 2]
    print(f"target p50 ≤ {TARGET_P50_S * 1e3:g} ms: one request in flight {'PASS' if p50_single <= TARGET_P50_S else 'FAIL'}"
          f", {args.concurrency} in flight {'PASS' if p50_conc <= TARGET_P50_S else 'FAIL'} "
          "(with many in flight the latency is queueing: concurrency / throughput)")
    print(f"zero 5xx: {'PASS' if ok else 'FAIL'}")
    return 0 if ok and p50_single <= TARGET_P50_S else 1


if __name__ == "__main__":
    sys.exit(main())
