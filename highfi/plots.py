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


def spectrum_max_frequency_Hz(res) -> float:
    """Upper end of a run's spectrum axis: 2000 Hz, or 6.5·f_r if that is higher (6× shown)."""
    return max(2000.0, 6.5 * res.op.rotation_frequency_Hz)


def plot_spectrum(res, ax=None, max_frequency_Hz: float | None = None):
    """Amplitude spectra (mm/s) of the ring velocity per channel — ẏ_o, ż_o and the vector
    amplitude sqrt(|Ẏ|² + |Ż|²) — beside FFT(|v|) (labelled: it rectifies 1× into DC and
    2×), with k·f_r (k = 1…6) and the bearing frequencies FTF, BPFO, BPFI, BSF marked."""
    from .geometry import bearing_frequencies

    ax = _axes(ax)
    s = res.series
    fmax = spectrum_max_frequency_Hz(res) if max_frequency_Hz is None else float(max_frequency_Hz)
    dt = float(s["t_s"][1] - s["t_s"][0])
    f, ay = amplitude_spectrum(s["vy_o_m_s"] * 1e3, dt, fmax)
    _, az = amplitude_spectrum(s["vz_o_m_s"] * 1e3, dt, fmax)
    _, av = amplitude_spectrum(np.hypot(s["vy_o_m_s"], s["vz_o_m_s"]) * 1e3, dt, fmax)
    ax.plot(f, np.hypot(ay, az), lw=1.0, color="k", label="vector sqrt(|Ẏ|²+|Ż|²)")
    ax.plot(f, ay, lw=0.6, alpha=0.7, label="ẏ_o")
    ax.plot(f, az, lw=0.6, alpha=0.7, label="ż_o")
    ax.plot(f, av, lw=0.6, ls=":", color="0.4", label="FFT(|v|) (rectified)")
    fr = res.op.rotation_frequency_Hz
    top = ax.get_xaxis_transform()  # x in data, y in axes fraction
    for k in HARMONIC_ORDERS:
        if k * fr <= fmax:
            ax.axvline(k * fr, color="0.7", lw=0.5, ls="--")
            ax.text(k * fr, 1.01, f"{k}×", transform=top, fontsize=7, ha="center", va="bottom")
    bf = bearing_frequencies(res.params.bearing, res.op.speed_rpm)
    for name, fb in (("FTF", bf.ftf_Hz), ("BPFO", bf.bpfo_Hz), ("BPFI", bf.bpfi_Hz), ("BSF", bf.bsf_Hz)):
        if fb <= fmax:
            ax.axvline(fb, color="C3", lw=0.5, ls=":")
            ax.text(fb, 0.93, name, transform=top, fontsize=6, color="C3", ha="center", rotation=90)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("amplitude (mm/s)")
    ax.set_xlim(0, fmax)
    ax.set_title(_label(res), fontsize=9, pad=14)
    ax.legend(loc="upper right", fontsize=7)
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


#: The figures of one run (``simulate --out``), each ``NAME.png``.
RUN_FIGURES = ("velocity", "spectrum", "track")
#: The files of a sweep (``sweep --out``).
SWEEP_FILES = ("sweep.csv", "sweep.png", "waterfall.png")


def save_run_figures(res, out_dir) -> list:
    """Write velocity.png, spectrum.png and track.png of one run into ``out_dir``."""
    from pathlib import Path

    out = Path(out_dir)
    return [save_figure(lambda ax, fn=fn: fn(res, ax), out / f"{name}.png")
            for name, fn in zip(RUN_FIGURES, (plot_velocity, plot_spectrum, plot_track))]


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
    for (T, f, d), rows in result.branches().items():
        c = colors.setdefault((T, f), f"C{len(colors) % 10}")
        ls, mk = style.get(d, ("-", "o"))
        ax.plot([r["speed_rpm"] for r in rows], [r.get(metric, np.nan) for r in rows], ls=ls, marker=mk, ms=3,
                color=c, lw=1.0, label=f"{T:g} K, f = {f:g}, {d}")
    ax.set_xlabel("speed (rpm)")
    ax.set_ylabel(metric.replace("_mm_s", " (mm/s)").replace("_", " "))
    ax.legend(fontsize=7)
    return ax


def plot_waterfall(result, ax=None, temperature_K: float | None = None):
    """Per-channel harmonic amplitudes A_k (mm/s) vs speed at one temperature: each order
    k = 1…6 a curve, offset upwards so the set reads as a waterfall of the order spectrum."""
    ax = _axes(ax)
    branches = result.branches()
    temps = sorted({k[0] for k in branches})
    T = temps[-1] if temperature_K is None else float(temperature_K)
    order = {"up": 0, "independent": 1, "down": 2}
    keys = sorted((k for k in branches if k[0] == T), key=lambda k: order.get(k[2], 3))
    if not keys:
        raise ValueError(f"no sweep rows at {T:g} K")
    key = keys[0]
    rows = branches[key]
    n = np.array([r["speed_rpm"] for r in rows])
    H = np.array([[r.get(f"harmonic_{k}x_mm_s", np.nan) for k in HARMONIC_ORDERS] for r in rows])
    off = np.nanmax(H) * 0.25 if np.isfinite(H).any() else 1.0
    for j, k in enumerate(HARMONIC_ORDERS):
        ax.plot(n, H[:, j] + j * off, lw=1.0, label=f"{k}×")
        ax.fill_between(n, j * off, H[:, j] + j * off, alpha=0.15)
    ax.set_xlabel("speed (rpm)")
    ax.set_ylabel(f"A_k (mm/s), offset {off:.3g} per order")
    ax.set_title(f"order waterfall at {T:g} K, f = {key[1]:g} ({key[2]})", fontsize=9)
    ax.legend(fontsize=7, ncol=3)
    return ax


def save_sweep(result, out) -> list:
    """sweep.csv, sweep.png and waterfall.png of a SweepResult into ``out`` (atomically)."""
    from .io import atomic_write_text

    csv, png, waterfall = SWEEP_FILES
    paths = [atomic_write_text(out / csv, result.to_frame().to_csv(index=False))]
    return paths + [save_figure(fn, out / name, (6.5, 4)) for name, fn in ((png, result.plot),
                                                                          (waterfall, result.plot_waterfall))]


def plot_clearance(table, ax=None):
    """δ(T), δp and δo (mm) of a :class:`highfi.thermal.ClearanceTable` (article Fig. 4)."""
    ax = _axes(ax)
    T = table.temperature_K
    mark = max(len(T) // 10, 1)
    ax.plot(T, table.pedestal_growth_m * 1e3, "s-", markevery=mark, label="pedestal bore growth δp")
    ax.plot(T, table.ring_growth_m * 1e3, "o-", markevery=mark, label="outer ring growth δo")
    ax.plot(T, table.clearance_m * 1e3, "^-", markevery=mark, label="fit clearance δ")
    ax.axhline(0, color="0.6", lw=0.6)
    neg = table.clearance_m < 0
    if neg.any():
        ax.fill_between(T, 0, table.clearance_m * 1e3, where=neg, color="C3", alpha=0.15, label="interference")
    ax.set_xlabel("temperature (K)")
    ax.set_ylabel("mm")
    ax.set_title("Thermal fit clearance (article Fig. 4)")
    ax.legend(fontsize=8)
    return ax


def save_figure(plot, path, size=(6, 4)):
    """Draw ``plot(ax)`` on a new figure and write it to ``path`` (PNG, atomically)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .io import atomic_write

    fig, ax = plt.subplots(figsize=size)
    plot(ax)
    fig.tight_layout()
    try:
        return atomic_write(path, lambda p: fig.savefig(p, dpi=110, format="png"))
    finally:
        plt.close(fig)
