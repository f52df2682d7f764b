"""Response metrics of a run, MODEL.md §4 / article eq. (21).

v(t) = sqrt(ẏ_o² + ż_o²) is the outer ring's velocity at its 12 o'clock reference point.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

#: Harmonic orders reported (k·f_r), article Figures 9–10.
HARMONIC_ORDERS = (1, 2, 3, 4, 5, 6)
#: Number of equal sub-windows for the RMS scatter.
SCATTER_SUBWINDOWS = 4
#: Angular bins of the clearance circle for the track coverage.
COVERAGE_BINS = 72
#: The track "reaches" the clearance circle where e_o ≥ this fraction of δ/2.
COVERAGE_REACH = 0.9
#: Directions (over half a turn) along which the ring-centre track's span is read for its
#: runout: 36 → 5° apart, so the span of a circular track is under-read by at most
#: 1 − cos(2.5°) = 0.1 %.
RUNOUT_DIRECTIONS = 36


def harmonic_amplitudes(signal, dt_s: float, frequency_Hz: float, orders=HARMONIC_ORDERS) -> np.ndarray:
    """Amplitudes (same unit as ``signal``) of the components at k·f, k in ``orders``
    (positive integers).

    Hann-windowed discrete Fourier transform evaluated exactly at each k·f (no bin
    rounding), scaled by 2/Σw so that a sinusoid A·sin(2πkft) gives A. The mean is removed
    first; leakage from other components is suppressed by the Hann window (side lobes
    −31 dB) once the window spans several periods.

    ``signal`` is one channel (n,) or several (m, n) sampled alike; the result is then
    (len(orders),) or (m, len(orders)). The Fourier phasors are computed once for all
    channels.
    """
    x = np.asarray(signal, dtype=float)
    one = x.ndim == 1
    x = np.atleast_2d(x)
    x = x - x.mean(axis=1, keepdims=True)
    n = x.shape[1]
    w = np.hanning(n)
    t = np.arange(n) * dt_s
    ks = np.asarray(orders)
    if not (np.issubdtype(ks.dtype, np.integer) and ks.ndim == 1 and ks.size and ks.min() >= 1):
        raise ValueError(f"orders must be positive integers, got {orders!r}")
    # e^{-2πi k f t} as powers of the k = 1 phasor: one complex exp per sample
    base = np.exp(-2j * np.pi * frequency_Hz * t)
    powers = np.empty((ks.max(), n), dtype=complex)
    powers[0] = base
    for i in range(1, ks.max()):
        powers[i] = powers[i - 1] * base
    phasors = powers[ks - 1]
    amps = 2.0 * np.abs((x * w) @ phasors.T) / w.sum()
    return amps[0] if one else amps


def amplitude_spectrum(signal, dt_s: float, max_frequency_Hz: float = 2000.0):
    """One-sided Hann-windowed amplitude spectrum (frequency_Hz, amplitude), scaled so a
    sinusoid on a bin shows its amplitude; mean removed."""
    x = np.asarray(signal, dtype=float)
    x = x - x.mean()
    w = np.hanning(x.size)
    spec = 2.0 * np.abs(np.fft.rfft(x * w)) / w.sum()
    f = np.fft.rfftfreq(x.size, dt_s)
    keep = f <= max_frequency_Hz
    return f[keep], spec[keep]


def track_coverage(y_m, z_m, clearance_m: float, bins: int = COVERAGE_BINS, reach: float = COVERAGE_REACH) -> float:
    """Fraction of the clearance circle's angle (0–1) where the ring-centre track reaches
    within ``reach``·δ/2 of the circle. 0 for an interference fit (no circle)."""
    if clearance_m <= 0:
        return 0.0
    y, z = np.asarray(y_m), np.asarray(z_m)
    e = np.hypot(y, z)
    far = e >= reach * 0.5 * clearance_m
    if not far.any():
        return 0.0
    ang = np.arctan2(z[far], y[far])
    idx = np.floor((ang + np.pi) / (2 * np.pi) * bins).astype(int) % bins
    return float(np.unique(idx).size / bins)


def bore_friction_power_W(y_m, z_m, vy_m_s, vz_m_s, friction_force_N) -> float:
    """Mean power (W) the ring–bore friction dissipates over the window, ⟨|F_f·v_t|⟩.

    The fretting indicator of issue #25: F_f is the friction force of eq. (7) (recorded
    signed, 0 out of contact) and v_t = (ẏ_o·z_o − ż_o·y_o)/e_o the ring's slip velocity
    at the contact point (eq. (7)), so F_f·v_t = f·Q_p·|v_t| is the slip velocity times the
    contact force — the product a pv (pressure × sliding speed) criterion integrates over
    the contact, and the energy rate Archard-type and energy wear laws take wear as
    proportional to. 0 for a bonded ring (no slip)."""
    y, z = np.asarray(y_m), np.asarray(z_m)
    e = np.hypot(y, z)
    vt = (np.asarray(vy_m_s) * z - np.asarray(vz_m_s) * y) / np.where(e > 0.0, e, 1.0)   # eq. (7)
    return float(np.mean(np.abs(np.asarray(friction_force_N) * vt)))


def centre_runout_um(y_m, z_m, directions: int = RUNOUT_DIRECTIONS) -> float:
    """Runout (µm) of the ring-centre track: the largest span of its projection on a
    direction, what a dial gauge on the ring reads as total indicator reading — the
    radial location the loose ring loses in motion, comparable with the ring's own radial
    runout tolerance K_ea of ISO 492."""
    th = np.linspace(0.0, np.pi, directions, endpoint=False)
    proj = np.outer(np.cos(th), np.asarray(y_m)) + np.outer(np.sin(th), np.asarray(z_m))
    return float((proj.max(axis=1) - proj.min(axis=1)).max() * 1e6)


@dataclass(frozen=True)
class Metrics:
    """Scalars of one run (units in the names). Keys are the dataset's metric columns."""

    rms_velocity_mm_s: float
    peak_velocity_mm_s: float
    #: Per-channel amplitude of the ring's velocity vector at k·f_r, A_k = sqrt(|Ẏ_k|² + |Ż_k|²)
    #: (MODEL.md §4), k = 1…6.
    harmonics_mm_s: tuple[float, ...]
    harmonics_y_mm_s: tuple[float, ...]     # of ẏ_o
    harmonics_z_mm_s: tuple[float, ...]     # of ż_o
    #: Of the magnitude |v| (FFT(|v|)): rectifies 1× motion into DC and 2×; kept, labelled, for
    #: comparison with spectra of a speed magnitude.
    harmonics_abs_v_mm_s: tuple[float, ...]
    rotation_frequency_Hz: float
    clearance_mm: float
    contact_fraction: float
    #: Onsets of the ring's contact with the bore per second, of a ring its seat does not
    #: hold (a shoulder-held ring that lifts off within the face's stretch is not an impact).
    impacts_per_s: float
    max_impact_speed_mm_s: float
    max_pedestal_force_N: float
    max_ball_force_N: float
    track_coverage: float
    rms_velocity_scatter_mm_s: float
    #: Fretting indicator: mean friction power at the bore (:func:`bore_friction_power_W`).
    bore_friction_power_W: float
    #: Loss of radial location: runout of the ring centre (:func:`centre_runout_um`).
    ring_runout_um: float

    def to_dict(self) -> dict:
        """The metrics as a JSON-ready dict under the DESIGN.md keys."""
        d = dataclasses.asdict(self)
        for k in ("harmonics_mm_s", "harmonics_y_mm_s", "harmonics_z_mm_s", "harmonics_abs_v_mm_s"):
            d[k] = [float(x) for x in d[k]]
        return d

    def to_flat_dict(self) -> dict[str, float]:
        """Flat scalar columns: harmonic lists become ``harmonic_<k>x_mm_s`` etc."""
        d = self.to_dict()
        out = {}
        for k, v in d.items():
            if isinstance(v, list):
                stem = k[:-len("_mm_s")]
                prefix = stem.replace("harmonics", "harmonic")
                for order, a in zip(HARMONIC_ORDERS, v):
                    out[f"{prefix}_{order}x_mm_s"] = a
            else:
                out[k] = float(v)
        return out


def compute_metrics(t_s, y_m, z_m, vy_m_s, vz_m_s, rotation_frequency_Hz: float, clearance_m: float,
                    contact_fraction: float, impacts: float, max_impact_speed_m_s: float,
                    max_pedestal_force_N: float, max_ball_force_N: float, *, friction_force_N) -> Metrics:
    """Metrics of the analysis window from the recorded outer-ring series (SI in);
    ``friction_force_N`` is the recorded bore friction force series."""
    t = np.asarray(t_s)
    if t.size < 16:
        raise ValueError("too few samples in the analysis window to compute metrics")
    vy, vz = np.asarray(vy_m_s), np.asarray(vz_m_s)
    if not (np.all(np.isfinite(vy)) and np.all(np.isfinite(vz))):
        raise ValueError("non-finite velocities in the analysis window: refusing to compute metrics")
    dt = float(t[1] - t[0])
    duration = t.size * dt
    v = np.hypot(vy, vz) * 1e3
    subs = np.array_split(v, SCATTER_SUBWINDOWS)
    sub_rms = np.array([np.sqrt(np.mean(s ** 2)) for s in subs])
    h_y, h_z, h_abs = harmonic_amplitudes(np.stack([vy * 1e3, vz * 1e3, v]), dt, rotation_frequency_Hz)
    return Metrics(
        rms_velocity_mm_s=float(np.sqrt(np.mean(v ** 2))),
        peak_velocity_mm_s=float(v.max()),
        harmonics_mm_s=tuple(np.hypot(h_y, h_z)),
        harmonics_y_mm_s=tuple(h_y),
        harmonics_z_mm_s=tuple(h_z),
        harmonics_abs_v_mm_s=tuple(h_abs),
        rotation_frequency_Hz=float(rotation_frequency_Hz),
        clearance_mm=float(clearance_m * 1e3),
        contact_fraction=float(contact_fraction),
        impacts_per_s=float(impacts / duration),
        max_impact_speed_mm_s=float(max_impact_speed_m_s * 1e3),
        max_pedestal_force_N=float(max_pedestal_force_N),
        max_ball_force_N=float(max_ball_force_N),
        track_coverage=track_coverage(y_m, z_m, clearance_m),
        rms_velocity_scatter_mm_s=float(np.std(sub_rms, ddof=1)),
        bore_friction_power_W=bore_friction_power_W(y_m, z_m, vy, vz, friction_force_N),
        ring_runout_um=centre_runout_um(y_m, z_m),
    )
