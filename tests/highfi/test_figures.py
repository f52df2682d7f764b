"""The figures an engineer reads (issue #25.5): the Campbell diagram per temperature with
AF labels, API 684 bands and the window; a true cascade; the sweep on a log scale."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from highfi.standards.api684 import exclusion_zone_rpm  # noqa: E402
from highfi.replication.plan import article_params  # noqa: E402


@pytest.fixture(scope="module")
def campbell_300_600():
    from highfi.analysis.modes import campbell

    return campbell(article_params(), temperatures_K=[300.0, 600.0], speeds_rpm=list(range(9000, 40001, 1000)))


def test_campbell_one_panel_per_temperature_with_bands_labels_and_window(campbell_300_600):
    res = campbell_300_600
    axes = res.plot(window_rpm=(9000.0, 15000.0))
    assert len(axes) == 2 and [a.get_title() for a in axes] == ["300 K", "600 K"]
    for a, T in zip(axes, res.temperatures_K):
        crit = [c for c in res.critical_speeds if c.temperature_K == T and c.amplification_factor >= 2.5]
        assert crit, "the floating ring's 18901 / 29895 rpm crossings"
        texts = [t.get_text() for t in a.texts]
        for c in crit:
            assert f"AF {c.amplification_factor:.3g}" in texts
        spans = [p.get_x() for p in a.patches]   # axvspan rectangles: x = left edge
        for c in crit:   # each critical speed's API 684 band, on the operating-speed basis
            assert any(abs(x - exclusion_zone_rpm(c.speed_rpm, c.amplification_factor)[0]) < 1e-6 for x in spans)
        assert any(abs(x - 9000.0) < 1e-9 for x in spans)   # the window
        labels = a.get_legend_handles_labels()[1]
        assert "speed window" in labels and "API 684 exclusion" in labels
        f_top = a.get_ylim()[1]
        drawn = {ln.get_label() for ln in a.lines if not ln.get_label().startswith("_")}
        frame = res.to_frame()
        out_of_range = set(frame[(frame.temperature_K == T)].groupby("mode").frequency_Hz.min().loc[lambda s: s > f_top].index)
        assert not (drawn & out_of_range)
    plt.close("all")
    with pytest.raises(ValueError, match="one panel per temperature"):
        fig, ax = plt.subplots()
        res.plot(ax)
    plt.close("all")


@pytest.fixture(scope="module")
def small_sweep():
    from highfi.analysis.sweep import continuation_sweep

    return continuation_sweep(article_params(), [600.0], [16000.0, 20000.0, 24000.0], direction="up", duration_s=0.05,
                              workers=1, progress=False)


def test_sweep_carries_spectra_on_one_grid_and_plots_a_cascade(small_sweep):
    sw = small_sweep
    assert len(sw.spectra) == len(sw.rows) == 3
    widths = {df for df, _ in sw.spectra}
    assert len(widths) == 1 and all(len(a) > 100 for _, a in sw.spectra)
    assert not any(k.startswith("_") for r in sw.rows for k in r)   # the rows (CSV, JSON) stay flat
    # the 1× line carries the largest synchronous amplitude: the bin at f_r is a peak of the spectrum
    df, amp = sw.spectra[-1]
    fr = sw.rows[-1]["speed_rpm"] / 60.0
    k = int(round(fr / df))
    assert amp[k - 1:k + 2].max() > 5 * np.median(amp)
    ax = sw.plot_cascade()
    assert "cascade at 600 K" in ax.get_title() and ax.get_ylabel() == "frequency (Hz)"
    assert len(ax.collections) >= 1    # the pcolormesh
    plt.close("all")
    from highfi.analysis.sweep import SweepResult

    with pytest.raises(ValueError, match="no spectra"):
        SweepResult(sw.rows).plot_cascade()


def test_sweep_plot_is_log_with_limit_criticals_and_window(small_sweep):
    ax = small_sweep.plot(limit_mm_s=50.0, critical_speeds_rpm=[18901.0], window_rpm=(16000.0, 18000.0))
    assert ax.get_yscale() == "log"
    labels = ax.get_legend_handles_labels()[1]
    assert "limit 50 mm/s" in labels and "critical speed" in labels and "speed window" in labels
    plt.close("all")


def test_the_sample_interval_is_the_stride_times_the_step():
    """highfi.model.series reads the record stride as a whole number: the interval is exactly
    record_every(dt) · dt, whatever the last bits of the recorded times."""
    from types import SimpleNamespace

    import numpy as np

    from highfi.model.series import sample_interval_s
    from highfi.model.simulation import record_every

    for dt in (2.5e-6, 1.25e-6, 1e-6, 3e-6):
        every = record_every(dt)
        t = 0.0213 + np.arange(5) * every * dt * (1 + 3e-13)   # the accumulation's rounding, exaggerated
        assert sample_interval_s(SimpleNamespace(series={"t_s": t}, dt_s=dt)) == every * dt
