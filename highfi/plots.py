"""Figures of one run like the article's: velocity trace, spectrum, relative track.
matplotlib is imported here only (Agg backend), so the rest of highfi starts fast."""
from __future__ import annotations

import numpy as np

from .metrics import HARMONIC_ORDERS, amplitude_spectrum


def _axes(ax):
    if ax is not None:
        return ax
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt.subplots(figsize=(6, 4))[1]


def _label(res) -> str:
    return f"{res.op.temperature_K:g} K, {res.op.speed_rpm:g} rpm"


def plot_velocity(res, ax=None):
    """v(t) = |(ẏ_o, ż_o)| in mm/s over the analysis window (eq. (21))."""
    ax = _axes(ax)
    s = res.series
    ax.plot(s["t_s"], np.hypot(s["vy_o_m_s"], s["vz_o_m_s"]) * 1e3, lw=0.6, label=_label(res))
    ax.set_xlabel("time (s)")
    ax.set_ylabel("outer-ring velocity v (mm/s)")
    ax.legend(loc="upper right", fontsize=8)
    return ax


def plot_spectrum(res, ax=None, max_frequency_Hz: float = 2000.0):
    """Amplitude spectrum of v (mm/s) over 0–max_frequency_Hz with k·f_r marked."""
    ax = _axes(ax)
    s = res.series
    dt = float(s["t_s"][1] - s["t_s"][0])
    f, a = amplitude_spectrum(np.hypot(s["vy_o_m_s"], s["vz_o_m_s"]) * 1e3, dt, max_frequency_Hz)
    ax.plot(f, a, lw=0.8, label=_label(res))
    fr = res.op.rotation_frequency_Hz
    top = ax.get_xaxis_transform()  # x in data, y in axes fraction
    for k in HARMONIC_ORDERS:
        if k * fr <= max_frequency_Hz:
            ax.axvline(k * fr, color="0.7", lw=0.5, ls="--")
            ax.text(k * fr, 1.01, f"{k}×", transform=top, fontsize=7, ha="center", va="bottom")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("amplitude (mm/s)")
    ax.set_xlim(0, max_frequency_Hz)
    ax.legend(loc="upper left", fontsize=8)
    return ax


def plot_track(res, ax=None):
    """Relative track of the outer-ring centre (µm) with the clearance circle δ/2."""
    ax = _axes(ax)
    s = res.series
    ax.plot(s["y_o_m"] * 1e6, s["z_o_m"] * 1e6, lw=0.5, label=_label(res))
    r = 0.5 * res.op.clearance_m * 1e6
    if r > 0:
        th = np.linspace(0, 2 * np.pi, 361)
        ax.plot(r * np.cos(th), r * np.sin(th), "k--", lw=0.8, label="clearance δ/2")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("y_o (µm)")
    ax.set_ylabel("z_o (µm)")
    ax.legend(loc="upper right", fontsize=8)
    return ax


def save_run_figures(res, out_dir) -> list:
    """Write velocity.png, spectrum.png and track.png of one run into ``out_dir``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from pathlib import Path

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, fn in (("velocity", plot_velocity), ("spectrum", plot_spectrum), ("track", plot_track)):
        fig, ax = plt.subplots(figsize=(6, 4))
        fn(res, ax)
        fig.tight_layout()
        path = out / f"{name}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths


def plot_campbell(result, ax=None):
    """Campbell diagram of a :class:`highfi.modes.CampbellResult`: mode frequency (Hz) vs
    speed (rpm), one line style per temperature, the excitation lines k×, critical speeds
    as circles (filled: bore-limited)."""
    ax = _axes(ax)
    import itertools

    frame = result.to_frame()
    styles = itertools.cycle(["-", "--", ":", "-."])
    colors = {}
    for T in result.temperatures_K:
        ls = next(styles)
        sub = frame[frame.temperature_K == T]
        for name, g in sub.groupby("mode"):
            color = colors.setdefault(name, f"C{len(colors) % 10}")
            ax.plot(g.speed_rpm, g.frequency_Hz, ls=ls, color=color, lw=1.0,
                    label=f"{name}, {T:g} K")
    n = np.array([min(result.speeds_rpm), max(result.speeds_rpm)])
    for k in sorted(set(result.orders) | {1.0, 2.0}):
        ax.plot(n, k * n / 60.0, color="k", lw=0.8, alpha=0.6)
        ax.text(n[1], k * n[1] / 60.0, f" {k:g}×", fontsize=7, va="center")
    for c in result.critical_speeds:
        ax.plot(c.speed_rpm, c.frequency_Hz, "o", ms=6, mfc="k" if c.bore_limited else "none", mec="k")
    fmax = max(max(max(result.orders), 2.0) * n[1] / 60.0, 1.0) * 1.3
    ax.set_ylim(0, fmax)
    ax.set_xlabel("shaft speed (rpm)")
    ax.set_ylabel("natural frequency (Hz)")
    ax.set_title("Campbell diagram (● bore-limited crossing)", fontsize=9)
    ax.legend(fontsize=6, loc="upper left", ncol=2)
    return ax


def plot_critical_speed_map(result, ax=None):
    """Critical speed (rpm) vs temperature (K), marker area by amplification factor."""
    ax = _axes(ax)
    crit = result.critical_speeds
    if crit:
        T = [c.temperature_K for c in crit]
        n = [c.speed_rpm for c in crit]
        af = np.array([c.amplification_factor for c in crit])
        ax.scatter(T, n, s=20 + 10 * np.clip(af, 0, 30), c=["k" if c.bore_limited else "C0" for c in crit])
        for c in crit:
            ax.annotate(f"{c.mode} {c.order:g}×", (c.temperature_K, c.speed_rpm), fontsize=6,
                        xytext=(4, 4), textcoords="offset points")
    ax.set_xlabel("temperature (K)")
    ax.set_ylabel("critical speed (rpm)")
    ax.set_ylim(min(result.speeds_rpm), max(result.speeds_rpm))
    ax.set_title("critical-speed map (black: bore-limited)", fontsize=9)
    return ax


def plot_sweep(result, ax=None, metric: str = "rms_velocity_mm_s"):
    """``metric`` vs speed for each (temperature, direction) branch of a SweepResult:
    run-up solid with ▲, run-down dashed with ▼, independent runs dotted."""
    ax = _axes(ax)
    style = {"up": ("-", "^"), "down": ("--", "v"), "independent": (":", "o")}
    colors: dict = {}
    for (T, d), rows in result.branches().items():
        c = colors.setdefault(T, f"C{len(colors) % 10}")
        ls, mk = style.get(d, ("-", "o"))
        ax.plot([r["speed_rpm"] for r in rows], [r.get(metric, np.nan) for r in rows], ls=ls, marker=mk, ms=3,
                color=c, lw=1.0, label=f"{T:g} K, {d}")
    ax.set_xlabel("speed (rpm)")
    ax.set_ylabel(metric.replace("_mm_s", " (mm/s)").replace("_", " "))
    ax.legend(fontsize=7)
    return ax


def plot_waterfall(result, ax=None, temperature_K: float | None = None):
    """Per-channel harmonic amplitudes A_k (mm/s) vs speed at one temperature: each order
    k = 1…6 a curve, offset upwards so the set reads as a waterfall of the order spectrum."""
    ax = _axes(ax)
    branches = result.branches()
    temps = sorted({T for T, _ in branches})
    T = temps[-1] if temperature_K is None else float(temperature_K)
    key = next((k for k in ((T, "up"), (T, "independent"), (T, "down")) if k in branches), None)
    if key is None:
        raise ValueError(f"no sweep rows at {T:g} K")
    rows = branches[key]
    n = np.array([r["speed_rpm"] for r in rows])
    H = np.array([[r.get(f"harmonic_{k}x_mm_s", np.nan) for k in HARMONIC_ORDERS] for r in rows])
    off = np.nanmax(H) * 0.25 if np.isfinite(H).any() else 1.0
    for j, k in enumerate(HARMONIC_ORDERS):
        ax.plot(n, H[:, j] + j * off, lw=1.0, label=f"{k}×")
        ax.fill_between(n, j * off, H[:, j] + j * off, alpha=0.15)
    ax.set_xlabel("speed (rpm)")
    ax.set_ylabel(f"A_k (mm/s), offset {off:.3g} per order")
    ax.set_title(f"order waterfall at {T:g} K ({key[1]})", fontsize=9)
    ax.legend(fontsize=7, ncol=3)
    return ax


def save_sweep(result, out) -> list:
    """sweep.csv, sweep.png and waterfall.png of a SweepResult into ``out`` (atomically)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .io import atomic_write, atomic_write_text

    out.mkdir(parents=True, exist_ok=True)
    paths = [atomic_write_text(out / "sweep.csv", result.to_frame().to_csv(index=False))]
    for name, fn in (("sweep.png", result.plot), ("waterfall.png", result.plot_waterfall)):
        fig, ax = plt.subplots(figsize=(6.5, 4))
        fn(ax)
        fig.tight_layout()
        paths.append(atomic_write(out / name, lambda p: fig.savefig(p, dpi=110, format="png")))
        plt.close(fig)
    return paths
