"""`cosim mitigate`'s two thresholds, fast (docs/mitigation.md): linear stability worded by the side that is
stable, "no audible squeal" by the studies' criterion, and the friction lever's held creepages.

The single-mode wheel of Chapter 4 (one 90 Hz lateral mode on a rigid rail), its runs shortened to 0.3 s."""

from __future__ import annotations

import json
from pathlib import Path
from types import SimpleNamespace

import pytest

from cosim.input.scenario import Scenario
from cosim.studies.audible_squeal import RunCache, find_squeal_threshold
from cosim.studies.mitigation import (
    CONFIRM_MARGIN,
    TOLERANCE,
    evaluate,
    find_thresholds,
    lever,
    linear_stability_text,
    run_mitigation,
    summary_text,
)

from .conftest import SCENARIOS

SHORT_RUNS = {"time_domain.initial_conditions": [], "time_domain.duration_s": 0.3, "time_domain.time_step_s": 2e-5,
              "time_domain.output_interval_s": 1e-4, "time_domain.spectrum.last_s": 0.1,
              "time_domain.spectrum.window_s": 0.05}


def _single_mode(**over):
    return Scenario.load(SCENARIOS / "single_mode_wheel_unstable.yaml",
                         {"wheel.damping_applies_to": "all", **SHORT_RUNS, **over})


def test_boundary_is_worded_by_the_side_an_independent_evaluation_finds_stable():
    """The falling ratio steepens the friction curve's falling slope: the contact is stable below some
    lambda. Evaluations just either side of the reported boundary (not those of the search) disagree, and
    the stable one is on the side the text names."""
    sc = _single_mode()
    lv = lever("falling_ratio", value_range=(0.0, 0.9))
    m = find_thresholds(sc, lv, n_scan=4)
    assert len(m.boundaries) == 1 and not m.current.stable
    b = m.threshold
    below, above = (evaluate(sc, lv.path, b.value * (1 + s * 3 * TOLERANCE)) for s in (-1, 1))
    assert below.stable != above.stable
    side = "below" if below.stable else "above"
    assert side == "below" == b.stable_side
    assert linear_stability_text(m.summary()) == f"stable below falling ratio {b.value:.3g}"


def test_linearly_unstable_quiet_contact_is_not_audible_squeal_and_louder_criterion_gives_a_threshold(tmp_path):
    """The single-mode wheel is linearly unstable at its own damping and reaches a limit cycle of about
    66 dB(A) at 7.5 m: below 80 dB(A) it is not squeal (the studies' criterion), although a mode is
    unstable. With a 40 dB(A) criterion it squeals, and the damping that silences it lies between the
    scenario's damping and the linear-stability threshold (squeal needs instability), quiet above."""
    sc = _single_mode()
    m = find_thresholds(sc, lever("damping", 1.0, (1.0, 30.0)), n_scan=4)
    assert not m.current.stable and m.threshold.stable_side == "above"
    cache80 = RunCache(sc, m.lever.path, tmp_path, 80.0, plots=False)
    at80 = find_squeal_threshold(m, cache80, CONFIRM_MARGIN)
    current = at80["runs"][0]
    assert not current["stable"] and current["spl_dba"] < 80.0           # unstable, vibrating, yet quiet
    assert at80["squeals_at_current"] is False and at80["threshold"] is None
    assert "no audible squeal at the scenario's value" in at80["text"]
    cache40 = RunCache(sc, m.lever.path, tmp_path, 40.0, runs=cache80.raw, plots=False)   # its run at 1 again
    at40 = find_squeal_threshold(m, cache40, CONFIRM_MARGIN)
    assert at40["squeals_at_current"] is True and at40["quiet_side"] == "above"
    assert 1.0 < at40["threshold"] < m.threshold.value * (1 + CONFIRM_MARGIN)
    loud, calm = at40["bracket"]["not_quiet"], at40["bracket"]["quiet"]
    assert loud["value"] < calm["value"] and calm["quiet"] and (loud["squeals"] or loud["still_growing"])
    for r in at40["runs"]:                     # every run past the linear threshold decays
        if r["value"] > m.threshold.value:
            assert r["stable"]
    assert at40["text"].startswith(f"no audible squeal above damping factor {at40['threshold']:.3g}")


def test_friction_lever_on_a_case_without_curving_says_its_creepages_are_held(tmp_path):
    sc = _single_mode()
    s = run_mitigation(sc, "friction", tmp_path, value_range=(0.3, 0.5), confirm=False, quiet=True)
    assert s["creepages"] == "held at the scenario's values"
    assert "no curving behind it" in s["warning"]
    assert "WARNING: the friction lever changes mu0 only" in summary_text(s, tmp_path)
    d = run_mitigation(sc, "damping", tmp_path / "d", value_range=(1.0, 2.0), confirm=False, quiet=True)
    assert d["warning"] is None                # damping does not change what a curving gives


@pytest.fixture
def curving_following_friction(monkeypatch):
    """cosim.analyses.curving.run_curving replaced by a curving whose leading inner contact is the single-mode
    wheel's at mu0 0.4 (lateral creepage 5e-3, its load and ellipse) and whose lateral creepage falls with the
    friction (gamma2 = 5e-3 (0.4 / mu)^2, vehicle-dynamics sign): each friction it is called at is recorded."""
    import cosim.analyses.curving as curving

    calls = []

    def fake(scenario, out, progress=None):
        mu = scenario.curve.friction
        calls.append(mu)
        row = {"gamma1_pct": 0.0, "gamma2_pct": -0.5 * (0.4 / mu) ** 2, "gamma6_per_m": 0.0, "wheel_ly_mm": 0.0,
               "wheel_lz_mm": 0.0, "rail_ly_mm": 0.0, "rail_lz_mm": 0.0, "N0_kN": 42.0, "a_mm": 10.0, "b_mm": 5.0,
               "delta_deg": 0.0}
        summary = {"analysis": "curving", "complete": True, "vehicle": "fake", "roll_balance": True,
                   "curve": {"radius_m": 150.0, "speed_m_s": 12.25, "cant_deg": 0.0}, "residual_max_N": 1e-3,
                   "contacts": {"leading_inner": row}, "material": {"shear_modulus_Pa": 7.9e10, "poisson_ratio": 0.27}}
        (Path(out) / "summary.json").write_text(json.dumps(summary))
        return summary

    monkeypatch.setattr(curving, "run_curving", fake)
    return calls


def test_friction_lever_on_a_curving_derived_case_re_solves_the_curving_at_each_friction(tmp_path,
                                                                                       curving_following_friction):
    """The case names its curving: at its own mu0 the re-solved case is the case (same stability); at every
    other friction the stability is that of the case with the curving's creepage at that friction, set by
    hand (an independent path), and each friction is solved once."""
    origin = {"scenario": str(SCENARIOS / "curving_R150_V6.yaml"), "overrides": {}, "contact": "leading_inner"}
    sc = _single_mode(curving=origin)
    s = run_mitigation(sc, "friction", tmp_path, value_range=(0.4, 0.7), confirm=False, quiet=True)
    assert s["creepages"] == "re-solved by the case's curving at each friction" and s["warning"] is None
    solved = {c["friction"]: c for c in s["curving"]["solved"]}
    assert sorted(curving_following_friction) == sorted(solved)           # each friction once
    own = next(e for e in s["evaluations"] if e["value"] == 0.4)
    plain = evaluate(_single_mode(), "contact.friction.mu0", 0.4)
    assert (own["nyquist_unstable_count"], own["max_gain"]) == (plain.nyquist_unstable_count,
                                                                pytest.approx(plain.max_gain, rel=1e-9))
    for e in s["evaluations"][::3]:
        mu = e["value"]
        assert solved[mu]["creepages"]["lateral"] == pytest.approx(5e-3 * (0.4 / mu) ** 2)
        by_hand = evaluate(_single_mode(**{"contact.creepages.lateral": 5e-3 * (0.4 / mu) ** 2}),
                           "contact.friction.mu0", mu)
        assert e["max_gain"] == pytest.approx(by_hand.max_gain, rel=1e-9)
        assert e["nyquist_unstable_count"] == by_hand.nyquist_unstable_count


def test_a_study_case_records_its_curving_and_re_solved_at_its_own_friction_is_itself(tmp_path,
                                                                                     curving_following_friction):
    """The bogie study writes each contact with the record of its curving; the friction lever's re-solved
    case at the case's own mu0 has the same curving-given fields as the file (the round trip of
    contact_scenario through the record)."""
    import cosim.analyses.curving as curving
    from cosim.input.bogie import load_bogie_squeal
    from cosim.studies.bogie_squeal import plan
    from cosim.studies.curving_lever import CURVING_FIELDS, CurvingAtFriction

    study_file = tmp_path / "study.yaml"
    study_file.write_text("title: one wheel\nsource: test\nkind: bogie_squeal\n"
                          f"curves: [{SCENARIOS / 'curving_R150_V6.yaml'}]\nfrictions: [0.4]\n"
                          "contacts: [leading_inner]\ncontact_model: hertz\n"
                          "squeal: {wheel_definition: single_mode_wheel.yaml, rail_definition: null}\n")
    study = load_bogie_squeal(study_file)
    path = str(study.curve_paths[0])
    summary = curving.run_curving(SimpleNamespace(curve=SimpleNamespace(friction=0.4)), tmp_path)   # the fake
    cases, meta = plan(study, {(path, 0.4): summary}, tmp_path / "out")
    case = Scenario.load(meta[0]["scenario"])
    # the study's curvings ran the RK4 path (curving_histories, for Figure 3-21): the record says so
    assert case.data["curving"] == {"scenario": path, "contact": "leading_inner",
                                    "overrides": {"integration.solver": "rk4", "contact.model": "hertz"}}
    again = CurvingAtFriction(case, tmp_path / "m")(0.4)
    for p in CURVING_FIELDS:
        a, b = again.data, case.data
        for k in p.split("."):
            a, b = a[k], b[k]
        assert a == pytest.approx(b, rel=1e-12, abs=1e-15), p
