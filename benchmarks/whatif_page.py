"""The what-if page's slider, timed in a real browser (issue #39: a slider move answers in
< 100 ms p95 on 2 cores). Starts the service (uvicorn) on 127.0.0.1, opens the page in
Debian's headless Chromium through chromedriver (Selenium), moves the sliders MOVES times
(temperature, speed and δ0 in turn, to values not visited before, so nothing is cached) and
reads the page's own timings: from the slider's input event to its plots redrawn
(vibration vs speed, the map, the clearance: three API calls, 63 + 672 predictions and 51
clearances) and, apart, to the Campbell diagram redrawn (a modal analysis at 16 speeds,
cached per temperature and δ0). The reference path in the same run: the same three API
calls from Python (httpx, no browser), so the table shows what the browser adds.

    python benchmarks/whatif_page.py [--moves 60]
"""
from __future__ import annotations

import argparse
import socket
import statistics
import subprocess
import sys
import time
from pathlib import Path

TARGET_P95_MS = 100.0


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def pct(xs, q):
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(round(q / 100 * (len(xs) - 1))))]


def reference(base: str, moves: int) -> list[float]:
    """The page's three calls of one move, from Python (ms per move)."""
    import httpx

    out = []
    with httpx.Client(base_url=base, timeout=30) as c:
        for i in range(moves):
            t, d0 = 100 + (i * 37) % 500, -0.2 + (i * 0.0071) % 0.4
            curve = [{"temperature_K": t, "speed_rpm": n, "initial_clearance_mm": d0} for n in range(9000, 40001, 500)]
            grid = [{"temperature_K": tt, "speed_rpm": n, "initial_clearance_mm": d0}
                    for tt in range(100, 601, 25) for n in range(9000, 40001, 1000)]
            t0 = time.perf_counter()
            c.post("/predict", json={"points": curve}).raise_for_status()
            c.post("/predict", json={"points": grid}).raise_for_status()
            c.post("/clearance", json={"temperature_K": list(range(100, 601, 10)),
                                       "initial_clearance_mm": d0}).raise_for_status()
            out.append(1e3 * (time.perf_counter() - t0))
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--moves", type=int, default=60)
    args = ap.parse_args()
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
    from chromium import CHROMEDRIVER, CHROMIUM, driver

    if not (CHROMIUM and CHROMEDRIVER):
        print("whatif_page: needs Debian's chromium and chromium-driver (apt-get install chromium chromium-driver)",
              file=sys.stderr)
        return 2

    port = free_port()
    server = subprocess.Popen([sys.executable, "-m", "advisor.cli", "serve", "--port", str(port)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    base = f"http://127.0.0.1:{port}"
    try:
        import httpx

        for _ in range(200):
            try:
                if httpx.get(base + "/health", timeout=1).status_code == 200:
                    break
            except httpx.HTTPError:
                time.sleep(0.1)
        drv = driver()
        try:
            drv.get(base + "/")
            wait = lambda js: next(v for v in iter(lambda: drv.execute_script(js), None) if v)   # noqa: E731
            wait("return document.body.dataset.updates >= 1 && document.body.dataset.campbellUpdates >= 1")
            drv.execute_script("window.__timings.length = 0; window.__campbellTimings.length = 0;"
                               "window.__mapTimings.length = 0")
            sliders = [("temperature_K", lambda i: 100 + (i * 37) % 500), ("speed_rpm", lambda i: 9000 + (i * 1250) % 31000),
                       ("initial_clearance_mm", lambda i: round(-0.2 + (i * 0.0071) % 0.4, 3))]
            for i in range(args.moves):
                sid, val = sliders[i % 3]
                n = drv.execute_script("return +document.body.dataset.updates")
                drv.execute_script("const el = document.getElementById(arguments[0]); el.value = arguments[1];"
                                   "el.dispatchEvent(new Event('input', {bubbles: true}));", sid, val(i))
                wait(f"return +document.body.dataset.updates > {n}")
                time.sleep(0.05)
            time.sleep(1.0)   # the last Campbell diagrams land
            plots = drv.execute_script("return window.__timings.slice()")
            camp = drv.execute_script("return window.__campbellTimings.slice()")
            vmap = drv.execute_script("return window.__mapTimings.slice()")
        finally:
            drv.quit()
        ref = reference(base, args.moves)
    finally:
        server.terminate()
        server.wait(timeout=10)
    rows = [("slider → speed + clearance plots (browser)", plots), ("slider → vibration map (δ0 moves)", vmap),
            ("slider → Campbell diagram (T, δ0 moves)", camp),
            ("reference: the same 3 API calls (httpx)", ref)]
    print(f"{'path':<44} {'n':>4} {'p50 ms':>8} {'p95 ms':>8} {'max ms':>8}")
    for name, xs in rows:
        if xs:
            print(f"{name:<42} {len(xs):>4} {statistics.median(xs):>8.1f} {pct(xs, 95):>8.1f} {max(xs):>8.1f}")
    p95 = pct(plots, 95) if plots else float("inf")
    print(f"target: slider → speed + clearance plots p95 < {TARGET_P95_MS:.0f} ms: {'PASS' if p95 < TARGET_P95_MS else 'FAIL'} "
          f"({p95:.1f} ms)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
