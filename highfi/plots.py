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
