"""Reduced (--quick) replication of the article: the findings that need no full sweep.

Thresholds come from the physics, not from the numbers: a spectral line "sits at k·f_r"
if within one frequency bin (1/0.1 s = 10 Hz); "varies much more over speed" is a spread at
least 5× larger (an order-of-magnitude reading of the article's Figure 6).
"""
import numpy as np
import pytest

import highfi.replication.study as rep
from highfi.replication.plan import Spec, spectral_peaks_at_harmonics
from highfi.replication.study import replicate


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("replication")
    res = replicate(out, quick=True, progress=False)
    results = rep.run_all(rep.article_params(), [s for ss in rep.studies(True).values() for s in ss], out / "cache",
                          progress=False)
    return out, res, results


def _finding(res, fid):
    return next(f for f in res["findings"] if f["id"] == fid)


def test_clearance_values(quick):
    assert _finding(quick[1], "1")["passed"]


def test_every_file_a_replication_writes_is_one_it_names(quick):
    """replicate --out checks rep.OUTPUTS before the runs (highfi.files.io.work_folder): a file it
    writes under another name would escape that check."""
    written = {p.name for p in quick[0].iterdir() if p.is_file()}
    assert written <= set(rep.OUTPUTS), written - set(rep.OUTPUTS)
    # the quick run draws neither the branches nor Fig. 13 (the full plan only)
    assert set(rep.OUTPUTS) - written == {"fig13_branches.png", "fig13_speed.png"}


@pytest.mark.parametrize("temperature_K", [
    pytest.param(100.0, marks=pytest.mark.xfail(strict=True, reason="finding 2a at 100 K: the held ring's "
                                                 "friction-sustained 1330–1340 Hz line is among the three largest "
                                                 "(the contact that sticks, issue #37)")),
    300.0, 600.0])
def test_spectrum_peaks_at_harmonics_with_1x_or_2x_largest(quick, temperature_K):
    r = quick[2][Spec(temperature_K, 18000.0)]
    ok, top = spectral_peaks_at_harmonics(r, 18000.0)
    assert ok, top
    m = r["metrics"]
    h = [m[f"harmonic_{k}x_mm_s"] for k in range(1, 7)]
    assert int(np.argmax(h)) in (0, 1)


def test_100K_spectrum_needs_the_bearing_damping():
    """Without the bearing's own damping (Dynamics.bearing_damping_N_s_m = 0, the model
    before issue #11's last round) the ring resting on the bore at 100 K carries a line
    near 1360 Hz among the three largest (finding 2a failed on it); at 24000 rpm, where the
    ring never leaves the bore, the line is there with friction and gone without: a
    friction-sustained oscillation, the mechanism docs/calibration.md describes."""
    import dataclasses

    base = rep.article_params()
    undamped = base.replace(dynamics=dataclasses.replace(base.dynamics, bearing_damping_N_s_m=0.0))

    def top(spec):
        return spectral_peaks_at_harmonics(rep.run_one(undamped, spec), spec.speed_rpm)

    near_1360 = lambda fs: any(abs(f - 1360.0) <= 30.0 for f in fs)  # noqa: E731
    ok, fs = top(Spec(100.0, 18000.0))
    assert not ok and near_1360(fs), fs
    ok, fs = top(Spec(100.0, 24000.0))
    assert near_1360(fs), fs
    ok, fs = top(Spec(100.0, 24000.0, friction=0.0))
    assert ok and not near_1360(fs), fs


def test_harmonics_grow_with_temperature(quick):
    sums = [sum(quick[2][Spec(t, 18000.0)]["metrics"][f"harmonic_{k}x_mm_s"] for k in range(1, 7))
            for t in (100.0, 300.0, 600.0)]
    assert sums[0] < sums[1] < sums[2]


def test_600K_varies_much_more_over_speed_than_100K(quick):
    assert _finding(quick[1], "4a")["passed"]


def test_small_clearance_track_covers_more(quick):
    cov = {t: quick[2][Spec(t, 18000.0)]["metrics"]["track_coverage"] for t in (100.0, 300.0, 600.0)}
    assert cov[100.0] > cov[600.0]


def test_outputs_written_and_rerun_uses_cache(quick, monkeypatch):
    out = quick[0]
    for name in ("report.md", "numbers.csv", "runs.parquet", "fig04_clearance.png", "fig06_speed.png",
                 "fig09_spectra_18000rpm.png", "fig10_harmonics.png", "fig11_12_tracks_by_temperature.png"):
        assert (out / name).is_file(), name
    report = (out / "report.md").read_text()
    assert report.count("**PASS**") + report.count("**FAIL**") == len(quick[1]["findings"])

    def boom(*a, **k):
        raise AssertionError("a cached run was recomputed")

    monkeypatch.setattr(rep, "run_one", boom)
    again = replicate(out, quick=True, progress=False, workers=1)
    assert again["findings"] == quick[1]["findings"]


# ---------------------------------------------------------------------------------------
# The full replication (≈ 250 runs on the uniform 1000 rpm grid, ~1 min on 2 cores; the
# committed docs/replication adds run-up/run-down branches and the sensitivity study):
# every finding the defaults do not reproduce stays a strict xfail with its measured
# reason, so that a later fix of the model shows up.
@pytest.fixture(scope="module")
def full_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("replication_full")
    return out, replicate(out, quick=False, progress=False, extras=False)


@pytest.fixture(scope="module")
def full(full_run):
    return {f["id"]: f for f in full_run[1]["findings"]}


def test_the_reports_first_line_is_the_strict_score(full_run):
    """Issue #23.3: the report opens with the strict score, counted from the findings it
    lists (the calibrated input apart), and the table says PASS exactly where they passed."""
    import re

    out, res = full_run
    text = (out / "report.md").read_text(encoding="utf-8")
    first = text.splitlines()[0]
    scored = [f for f in res["findings"] if not f["calibrated"]]
    n_pass = sum(f["passed"] for f in scored)
    assert re.search(rf"— {n_pass} of {len(scored)} findings reproduced under the strict rules$", first), first
    for f in res["findings"]:
        row = next(line for line in text.splitlines() if line.startswith(f"| {f['id']} |"))
        verdict = row.rsplit("|", 2)[-2]
        assert ("CALIBRATED INPUT" in verdict) == f["calibrated"], row
        assert ("**PASS**" in verdict) == (f["passed"] and not f["calibrated"]), row


@pytest.mark.parametrize("fid", ["1", "4a", "5b", "6a"])
def test_full_replication_reproduced(full, fid):
    assert full[fid]["passed"] and not full[fid]["calibrated"], full[fid]["evidence"]


def test_calibrated_input_is_marked_and_still_holds(full):
    """4c-600K is where the support stiffness was sized to put the critical speeds: it is
    reported as a calibrated input, not counted, and the calibration still holds."""
    assert full["4c-600K"]["calibrated"] and full["4c-600K"]["passed"], full["4c-600K"]["evidence"]


# The strict rules (issue #23.3: each harmonic, each temperature step, each temperature the
# article names), read on the mean of 4 ball sets; the numbers are this machine's.
NOT_REPRODUCED = {
    "2a": "at 100 K the 18000 rpm spectrum's three largest peaks are 1330–1340 Hz, 300 Hz and 1030–1040 Hz (all four "
          "ball sets): the ring held on the bore by a contact that sticks (issue #37) sustains a friction-driven "
          "oscillation at the rotor-on-held-ring mode, which the regularised law's creep damped (docs/calibration.md)",
    "2b": "at 200 K the 2× (35.6 mm/s) and the 3× (32.2) exceed the 1× (29.8); f_r and 2f_r are the two largest "
          "orders only from 300 K up",
    "3a": "only the 1× rises at every step: among the falls, the 2× from 200 to 300 K (35.6 → 31.5 mm/s) and from 500 "
          "to 600 K, the 3× from 200 to 400 K",
    "3b": "the harmonic sum rises most from 100 to 200 K (+105.8 mm/s), against +15.5 from 200 to 300 K and +20.3 from "
          "500 to 600 K: not slow below 300 K; above 300 K the ring rides the bore bottom, its travel the chord "
          "√(h(2c−h)) at a lift h the vertical support caps, so the RMS grows as ≈ √δ (highfi.analysis.riding)",
    "4b": "at 600 K the response peaks at 21000 and 29000 rpm: the 29000 rpm peak is within 2000 rpm of the 29895 rpm "
          "critical speed, the 21000 rpm one 2100 rpm above the 18901 rpm critical speed (bore-limited: its linear "
          "orbit exceeds δ/2), so not every critical speed has its peak",
    "4c-300K": "the modal critical speeds are the same (18901/29895 rpm), but the 300 K response shows no dip where the "
               "track covers the clearance and no maxima at 15000/25000 rpm",
    "5a": "the track covers the whole bore at 100 K (1.00) but only 0.08 of it at 200 K: at 200 K the ring bounces "
          "low in the bore",
    "6b": "the friction gap (mean of 4 ball sets) is 14.3 % at 300 K, 16.7 % at 450 K, 13.0 % at 600 K: it shrinks "
          "from 450 to 600 K but grows from 300 to 450 K",
    "8": "the 1…3× rise from 100 to 200 to 300 K except the 3× (12.9 → 11.1 mm/s from 200 to 300 K), and the three "
         "largest peaks are not 400/800/1200 Hz: 1350 Hz at 100 K (the held ring's friction-sustained line, as in "
         "2a), 570 Hz at 200 K, 510 Hz at 300 K",
}


@pytest.mark.parametrize("fid", sorted(NOT_REPRODUCED))
def test_full_replication_not_reproduced(full, fid, request):
    request.applymarker(pytest.mark.xfail(strict=True, reason=NOT_REPRODUCED[fid]))
    assert full[fid]["passed"], full[fid]["evidence"]


def test_findings_are_one_table_with_a_rule_and_a_figure_each():
    """The findings are data (highfi.replication.findings.FINDINGS): unique ids in MODEL.md's order,
    each with its rule in words and a figure the committed report has."""
    from pathlib import Path

    from highfi.replication.findings import FINDINGS

    ids = [f.id for f in FINDINGS]
    assert len(ids) == len(set(ids)) == 14
    committed = Path(__file__).resolve().parents[2] / "docs" / "replication"
    for f in FINDINGS:
        assert len(f.rule) > 20, f.id
        assert f.figure == "—" or (committed / f.figure).is_file(), (f.id, f.figure)
    report = (committed / "report.md").read_text(encoding="utf-8")
    assert [line.split("|")[1].strip() for line in report.splitlines() if line.startswith("| ") and "**" in line] == ids


def test_strict_5b_reads_every_ball_set_at_500_and_600_K():
    """5b as the article's Figure 12 reads: at 500 and 600 K no ball set's track reaches the
    top (0.9·δ/2), while at 100 K every one goes round. One ball set at 600 K that reaches the
    top fails it; so does a missing 500 K."""
    from types import SimpleNamespace

    from highfi.replication.findings import check_5b

    def readings(reach_by_point):
        groups, results = [], {}
        for t, reaches in reach_by_point.items():
            g = [Spec(t, 18000.0, seed=k) for k in range(len(reaches))]
            groups.append(g)
            for s, x in zip(g, reaches):
                results[s] = {"track_z_um": np.array([-50.0, x * 50.0]), "clearance_mm": 0.1}   # δ/2 = 50 µm
        return SimpleNamespace(fig9=(groups, [g[0] for g in groups], None), results=results)

    ok = {100.0: [1.1, 1.0, 0.95, 1.2], 500.0: [-0.8, -0.9, -0.7, -0.85], 600.0: [-0.9, -0.6, -0.8, -0.9]}
    assert check_5b(readings(ok))[1]
    assert not check_5b(readings({**ok, 600.0: [-0.9, 0.95, -0.8, -0.9]}))[1]     # one ball set at the top
    assert not check_5b(readings({**ok, 100.0: [1.1, 0.5, 1.0, 1.2]}))[1]         # one cold set that does not go round
    assert not check_5b(readings({t: v for t, v in ok.items() if t != 500.0}))[1]
