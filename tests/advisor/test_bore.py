"""What the loose ring does to the bore, as the advice judges it: the bore limits and
their sources, their binding and diagnosis, the creep rule, the impact count's ceiling and
how the sentence and the report say it (advisor.checks.bore, advisor.checks.limits)."""
import pytest

from advisor.answer.advise import AdviceRequest, advise


def _default_class_limit(zone: str) -> float:
    """The declared default class's limit at ``zone`` (mm/s)."""
    from advisor.standards.criterion import vibration_limits

    t = vibration_limits()
    return t["classes"][t["default_class"]][zone]


def test_the_bore_is_judged_and_can_bind(reference):
    """The advice reports what the loose ring does to the bore in its window (the surrogate's
    bore targets), and a bore-force limit below that makes it a constraint that binds."""
    from advisor.answer.advise import AdviceRequest, advise

    d = advise(AdviceRequest(), reference).to_dict()
    b = d["bore"]
    assert b["impacts_per_s"]["upper"] >= b["impacts_per_s"]["median"] >= 0
    assert b["max_pedestal_force_N"]["upper"] > 0 and "hit the bore" in d["recommendation"]
    tight = advise(AdviceRequest(max_bore_force_N=0.5 * b["max_pedestal_force_N"]["upper"]), reference).to_dict()
    if tight["feasible"]:
        assert tight["bore"]["max_pedestal_force_N"]["upper"] <= 0.5 * b["max_pedestal_force_N"]["upper"] + 1e-9
    else:
        assert "bore" in " ".join(tight["binding_constraints"]) or tight["temperature_bands"]


def test_fretting_and_location_are_judged_with_their_sources(reference):
    """The friction power at the bore (fretting) and the ring centre's runout (loss of
    radial location) are judged like the other bore targets: the runout by default against
    the radial runout K_ea ISO 492 allows the outer ring of the bearing's class (Ø75:
    Normal 25 µm, P5 8 µm — typed from the standard's table), the friction power only when a
    limit is given; a limit the window meets is reported as the request's, a lower one narrows
    the window at its high edge and says so, one far below it leaves none."""
    from advisor.answer.advise import AdviceRequest, advise

    adv = advise(AdviceRequest(), reference)
    d, full = adv.to_dict(), adv.to_dict(full_precision=True)
    r, f = full["bore"]["ring_runout_um"], full["bore"]["bore_friction_power_W"]
    assert d["feasible"] and r["limit"] == 25.0 and r["limit_source"] == "ISO 492 K_ea" and r["upper"] <= 25.0
    assert f["limit"] is None and f["upper"] >= f["median"] > 0
    assert "Not limited:" in d["recommendation"] and "--max-bore-friction-power-W" in d["recommendation"]
    # P5: K_ea 8 µm — above what the G 2.5 rotor's ring runs out, so the window stands ...
    p5 = advise(AdviceRequest(ring_classes=("P5",)), reference).to_dict(full_precision=True)
    assert p5["feasible"] and p5["bore"]["ring_runout_um"]["limit"] == 8.0 and p5["bore"]["ring_runout_um"]["upper"] <= 8
    # ... a limit below what any window needs (the G 2.5 ring, held by its shoulder, runs out
    # ≈ 0.2 µm, issue #37; the G 40 rotor's held ring too, so no class binds): it binds and
    # says from what to what
    tight_r = advise(AdviceRequest(max_ring_runout_um=0.01), reference).to_dict()
    assert not tight_r["feasible"] and any("ring_runout_um" in b for b in tight_r["binding_constraints"])
    assert tight_r["relaxation"]["current_limit_ring_runout_um"] == 0.01
    assert tight_r["relaxation"]["lowest_workable_ring_runout_um"] > 0.01 and "from 0.01 to" in tight_r["recommendation"]
    # a friction-power limit the window meets: the same window, the limit the request's
    loose = advise(AdviceRequest(max_bore_friction_power_W=2 * f["upper"]), reference).to_dict(full_precision=True)
    assert loose["speed_window_rpm"] == d["speed_window_rpm"]
    assert loose["bore"]["bore_friction_power_W"]["limit_source"] == "request"
    # one below it narrows the window at the high edge (the friction power rises with speed) ...
    tight = advise(AdviceRequest(max_bore_friction_power_W=0.2 * f["median"]), reference).to_dict()
    w, wd = tight["speed_window_rpm"], d["speed_window_rpm"]
    assert tight["feasible"] and w[1] < wd[1] and "bore_friction_power_W" in tight["binding_constraints"][-1]
    # ... and one far below every speed's leaves no window, and says so
    none = advise(AdviceRequest(max_bore_friction_power_W=1e-6), reference).to_dict()
    assert not none["feasible"] and any("bore_friction_power_W" in b for b in none["binding_constraints"])


def test_an_infeasible_bore_limit_says_the_lowest_that_works(reference):
    """A bore-force limit far below what the window needs: not feasible, and the diagnosis
    gives the lowest limit that admits a window, rounded up to the three digits it prints —
    the number the user reads (sentence and JSON) works when typed back, 2 % less does not;
    with a required speed range the number covers it."""
    from advisor.answer.advise import AdviceRequest, advise
    from advisor.answer.sentence import _num

    fine = {"detection_step_rpm": 500.0}   # two map speeds per 1000 rpm bin: a bin needs both
    base = advise(AdviceRequest(**fine), reference).to_dict(full_precision=True)
    cap = 0.2 * base["bore"]["max_pedestal_force_N"]["upper"]
    a = advise(AdviceRequest(max_bore_force_N=cap, **fine), reference).to_dict()
    assert not a["feasible"] and any("max_pedestal_force_N" in b for b in a["binding_constraints"])
    v = a["relaxation"]["lowest_workable_max_pedestal_force_N"]
    assert v > cap and f"to {_num(v)} N (--max-bore-force-N)" in a["recommendation"]
    assert advise(AdviceRequest(max_bore_force_N=float(_num(v)), **fine), reference).feasible
    assert not advise(AdviceRequest(max_bore_force_N=0.98 * v, **fine), reference).feasible
    # a required range the cheapest window misses (runout not limited, so windows reach 15000
    # rpm): the number covers the range — more than without it, and it works
    free = {**fine, "max_ring_runout_um": 1000.0}
    v0 = advise(AdviceRequest(max_bore_force_N=cap, **free), reference)["relaxation"][
        "lowest_workable_max_pedestal_force_N"]
    req = {**free, "required_speed_rpm": (13000.0, 14000.0)}
    vr = advise(AdviceRequest(max_bore_force_N=cap, **req), reference)["relaxation"][
        "lowest_workable_max_pedestal_force_N"]
    assert vr > v0 and advise(AdviceRequest(max_bore_force_N=vr, **req), reference).feasible
    assert not advise(AdviceRequest(max_bore_force_N=v0, **req), reference).feasible
    # no impact at all: the seated G 2.5 ring's surrogate bound (≈ 1e-4 /s) is what works
    i = advise(AdviceRequest(max_impacts_per_s=0.0, **fine), reference).to_dict()
    assert not i["feasible"] and 0 < i["relaxation"]["lowest_workable_impacts_per_s"] < 0.01
    # (an impact limit no window can meet, answered "no limit": the G 40 rotor was that case;
    # held by its shoulder below its stick limit it now meets any limit there, issue #37 —
    # the rule is held by the synthetic tests of advisor.solve.diagnose)


def test_the_bore_limits_reach_the_advice_from_the_cli_and_http(reference, capsys):
    """The flags and the HTTP fields are passed on: a runout limit given either way is the
    one the answer judged against, marked as the request's."""
    import json

    from fastapi.testclient import TestClient

    from advisor.cli import main
    from advisor.service.app import create_app

    assert main(["advise", "--max-ring-runout-um", "30", "--max-bore-friction-power-W", "5", "--json"]) == 0
    b = json.loads(capsys.readouterr().out)["bore"]
    assert b["ring_runout_um"]["limit"] == 30.0 and b["ring_runout_um"]["limit_source"] == "request"
    assert b["bore_friction_power_W"]["limit"] == 5.0
    with TestClient(create_app()) as client:
        r = client.post("/advise", json={"max_ring_runout_um": 30, "max_bore_friction_power_W": 5})
    assert r.status_code == 200, r.text
    b = r.json()["bore"]
    assert b["ring_runout_um"]["limit"] == 30.0 and b["bore_friction_power_W"]["limit_source"] == "request"
    assert b["creep_judged"]   # the condition of rotation by default; pinned when asked, either way
    assert main(["advise", "--outer-ring-pinned", "--zone-boundary", "A/B", "--json"]) == 0
    cli = json.loads(capsys.readouterr().out)
    with TestClient(create_app()) as client:
        r = client.post("/advise", json={"outer_ring_pinned": True, "zone_boundary": "A/B"})
        bad = client.post("/advise", json={"zone_boundary": "B/D"})
        # strict: a boolean is a JSON boolean; the criterion's fields one at a time, each error on its field
        refused = [(f, client.post("/advise", json=body)) for f, body in (
            ("outer_ring_pinned", {"outer_ring_pinned": "yes"}), ("zone_boundary", {"zone_boundary": "A/B",
                                                                                     "vibration_ratio": 10}),
            ("machine_class", {"machine_class": "nope"}),
            ("machine_class", {"machine_class": "group1-rigid", "vibration_limit_mm_s": 3}))]
        garbled = client.post("/clearance", json={"temperature_K": "hot"})
    for field, resp in refused:
        assert resp.status_code == 422 and [d["field"] for d in resp.json()["detail"]] == [field], resp.text
    assert garbled.status_code == 422 and {d["field"] for d in garbled.json()["detail"]} == {"temperature_K"}
    assert r.status_code == 200, r.text
    for ans in (cli, r.json()):
        assert not ans["bore"]["creep_judged"] and ("Creep not judged: the request states the ring is pinned" in ans[
            "recommendation"] or "not applied: the request states the ring is pinned" in ans["recommendation"])
        # the default class's A/B boundary (advisor/standards/limits.json), not the default criterion
        assert ans["vibration_criterion"]["value"] == _default_class_limit("A/B")
        assert "default" not in ans["vibration_criterion"]["source"]
    assert bad.status_code == 422 and "zone_boundary" in bad.text


def test_creep_is_judged_and_said_without_bore_targets(syn):
    """A surrogate without bore targets still has the condition of rotation judged (it
    needs no target): above 26000 rpm (ISO group 1 flexible, 7.1 mm/s) the window stops below
    the G 2.5 machine's 35155 rpm and the answer says so (at 200–300 K: below, the small
    clearances' sliding critical speeds lie in 26000–35000 rpm); at 2.8 mm/s the vibration
    binds, and pinning the ring is offered only with the criterion it would then need."""
    req = AdviceRequest(temperature_range_K=(200.0, 300.0), speed_range_rpm=(26000.0, 40000.0),
                        machine_class="group1-flexible")
    a = advise(req, syn).to_dict()
    assert a["feasible"] and a["speed_window_rpm"][1] <= a["bore"]["load_rotates_above_rpm"] < 36000
    assert "bore limit (creep)" in a["binding_constraints"][-1]
    assert a["bore"]["creep_judged"] and "no creep" in a["recommendation"]
    assert " The static load through the ring is 65 N." in a["recommendation"]
    from advisor.present.report import render

    page = render(advise(req, syn))
    assert "trained without the bore targets" in page and "By default it is a constraint" in page
    loud = advise(AdviceRequest(speed_range_rpm=(26000.0, 40000.0), machine_class="group2-rigid"), syn)   # 2.8 mm/s
    assert not loud.feasible and loud["binding_constraints"][0] == "vibration_limit"
    # pinning is offered only together with the criterion it would then need
    pinned = loud["relaxation"].get("with_outer_ring_pinned")
    assert (pinned is None) == ("--outer-ring-pinned" not in loud.recommendation), loud.recommendation
    assert pinned is None or pinned.get("lowest_workable_criterion"), pinned


def test_impact_rate_ceiling_is_the_records():
    """The advisor's impact-rate ceiling is half the high-fidelity record's sample rate."""
    from advisor.checks.critical import IMPACT_RATE_CEILING_PER_S
    from highfi.model.simulation import RECORD_INTERVAL_S

    assert IMPACT_RATE_CEILING_PER_S == pytest.approx(0.5 / RECORD_INTERVAL_S)
    a = advise(AdviceRequest()).to_dict()
    assert a["bore"]["impacts_per_s"]["upper"] <= IMPACT_RATE_CEILING_PER_S


def test_bore_sentence_and_rows_from_a_made_up_answer():
    """The bore part of the sentence and the report's rows, on a hand-made answer: one target
    only reads as one clause; limits carry units and sources; a verification row states
    each bore check as value ≤ limit in words."""
    from advisor.present.report import bore_rows, verification_rows
    from advisor.answer.sentence import _bore_text

    one = {"confidence": 0.95, "speed_window_rpm": [9000, 12000], "clearance_band_mm": {},
           "bore": {"ring_runout_um": {"median": 12.3, "upper": 20.0, "limit": 25.0, "limit_source": "ISO 492 K_ea"},
                    "static_load_through_ring_N": 65.0, "load_rotates_above_rpm": 8789.0}}
    t = _bore_text(one)
    assert t.startswith(" In the window the ring's centre runs out by ≈ 12.3 µm (95% upper bound 20 µm);")
    assert "runout of the ring centre ≤ 25 µm (the radial runout K_ea ISO 492" in t and " and " not in t
    two = {**one, "bore": {**one["bore"], "max_pedestal_force_N": {"median": 918.4, "upper": 1482.3, "limit": 10161.2,
                                                                   "limit_source": "static load rating"},
                           "bore_friction_power_W": {"median": 0.2, "upper": 0.5, "limit": None, "limit_source": None}}}
    t = _bore_text(two)
    # the JSON's rule for text too (highfi.files.jsonsafe.text: forces to 4 significant digits)
    assert "the peak bore force is ≈ 918.4 N (95% upper bound 1482 N)" in t and "≤ 10160 N (P0 = X0·F + Y0·Fa within the full-ceramic bearing's static rating" in t
    assert "Not limited: friction power at the bore (--max-bore-friction-power-W)." in t
    rows = bore_rows(two["bore"])
    assert [r["quantity"] for r in rows] == ["peak bore contact force, N", "friction power at the bore (fretting), W",
                                             "runout of the ring centre (loss of radial location), µm"]
    assert rows[1]["limit"] == "not limited (--max-bore-friction-power-W)" and rows[0]["limit from"] == "static load rating"
    from advisor.answer.sentence import _num

    assert [_num(x) for x in (918.4, 999.7, 1482.3, 10161.2, 0.0841)] == ["918", "1000", "1482", "10160", "0.0841"]
    ver = {"points": [{"temperature_K": 100.0, "bore": {"ring_runout_um": {"highfi": 30.0, "limit": 25.0,
                                                                          "within_limit": False}}}]}
    assert verification_rows(ver)[0]["bore checks"] == "runout of the ring centre 30 > 25 µm"


def test_the_sentence_says_the_ring_hits_the_bore_when_its_upper_bound_does():
    """"does not hit the bore" rests on the upper bound: a median of 0.5 /s with an upper
    bound of 30 /s is a ring that may hit it."""
    from advisor.answer.sentence import _bore_text

    out = {"confidence": 0.95, "speed_window_rpm": [9000, 12000], "clearance_band_mm": {},
           "bore": {"impacts_per_s": {"median": 0.5, "upper": 30.0, "limit": None, "limit_source": None},
                    "static_load_through_ring_N": 65.0, "load_rotates_above_rpm": 30000.0}}
    t = _bore_text(out)
    assert "does not hit the bore" not in t and "hits the bore" in t
    quiet = {**out, "bore": {**out["bore"], "impacts_per_s": {"median": 0.001, "upper": 9.0, "limit": None,
                                                              "limit_source": None}}}
    assert "does not hit the bore" in _bore_text(quiet)
