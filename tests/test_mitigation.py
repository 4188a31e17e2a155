"""The mitigation finder against analytic answers and the time domain (docs/mitigation.md)."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

from components.contact.linearise import friction_derivatives
from cosim.input.scenario import Scenario
from cosim.studies.mitigation import TOLERANCE, find_thresholds, lever

from .conftest import REPO, SCENARIOS


def _single_mode(**over):
    return Scenario.load(SCENARIOS / "single_mode_wheel_unstable.yaml",
                         {"wheel.damping_applies_to": "all", **over})


def _critical_damping_ratio(sc, creepages=None):
    """Section 4.2.3 (Eqs 4.30-4.31): a single lateral mode (mass-normalised modeshape phi at the contact)
    on a rigid rail, friction force on the rail N mu2(gamma2), gamma2 = gamma20 - v/V0. Linearised, the
    friction adds the damping -phi^2 N dmu2/dgamma2 / V0 to 2 zeta omega: stable iff
    zeta > phi^2 N (dmu2/dgamma2) / (2 omega V0)."""
    w = sc.wheel_structure()
    phi = w.contact_modeshape[1, 0]
    omega = 2 * math.pi * w.frequency_hz[0]
    d = friction_derivatives(sc.contact_model(), creepages or sc.steady_creepages())
    slope = d.d_mu_d_gamma[1, 1]
    return phi ** 2 * d.normal_load * slope / (2 * omega * sc.contact.rolling_speed_m_s), slope


def test_single_mode_wheel_needs_the_critical_damping_of_its_friction_slope():
    sc = _single_mode()
    zeta_c, slope = _critical_damping_ratio(sc)
    assert slope > 0                      # beyond the turning point: the friction acts as negative damping
    zeta0 = sc.wheel_structure().damping_ratio[0]
    m = find_thresholds(sc, lever("damping", 1.0, (1.0, 100.0)))
    assert m.threshold is not None and m.threshold.stable_side == "above" and len(m.boundaries) == 1
    assert m.threshold.value * zeta0 == pytest.approx(zeta_c, rel=2 * TOLERANCE)
    assert all(e.roots_agree for e in m.evaluations)


def test_creepage_lever_is_not_monotonic_and_gives_both_symmetric_boundaries():
    """The lateral creepage acts both ways: the contact is unstable beyond the critical slope on either
    side of zero. The friction curve is odd in the creepage, so the two boundaries are opposite, and at
    each the friction slope equals the one the mode's damping can absorb (the analytic critical ratio)."""
    sc = _single_mode()
    m = find_thresholds(sc, lever("contact.creepages.lateral", sc.contact.creepages.lateral, (-0.01, 0.01)))
    assert len(m.boundaries) == 2
    lo, hi = sorted(b.value for b in m.boundaries)
    assert lo == pytest.approx(-hi, abs=2 * TOLERANCE * 0.02)
    assert {b.stable_side for b in m.boundaries} == {"above", "below"}
    assert m.threshold.value == pytest.approx(hi)             # the scenario's 5e-3 is beyond +boundary
    zeta0 = sc.wheel_structure().damping_ratio[0]
    zeta_at_boundary, _ = _critical_damping_ratio(sc, (0.0, hi, 0.0))
    assert zeta_at_boundary == pytest.approx(zeta0, rel=0.05)


def test_case12_damping_threshold_in_both_domains_and_what_the_cap_does(tmp_path):
    """Case 12 (Section 5.7.5.1): the factor on the flexible modes' damping. Without a cap there is a
    threshold, and time-domain runs 10 % below and above it keep (or grow) their vibration and decay.
    With the thesis' cap of 0.01 the treated ratios stop growing: the (1,0) mode stays unstable and no
    factor in 1-1000 stops it (the command says so and exits 0)."""
    out = tmp_path / "free"
    r = subprocess.run([sys.executable, "-m", "cosim.cli", "mitigate", "case12", "--lever", "damping", "--out",
                        str(out), "--quiet"], cwd=REPO, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["threshold"] > 100.0 and s["stable_side"] == "above"      # docs/validation.md: x100 is unstable
    c = s["time_domain_confirmation"]
    assert c["unstable_side"]["value"] == pytest.approx(0.9 * s["threshold"])
    assert c["stable_side"]["value"] == pytest.approx(1.1 * s["threshold"])
    assert not c["unstable_side"]["stable"] and c["stable_side"]["stable"] and c["agrees"]
    assert s["roots_disagree_at"] == []
    assert (out / "mitigation.png").stat().st_size > 0 and (out / "report.html").exists()
    capped = tmp_path / "capped"
    r = subprocess.run([sys.executable, "-m", "cosim.cli", "mitigate", "case12", "--lever", "damping", "--set",
                        "wheel.damping_cap=0.01", "--no-confirm", "--out", str(capped)], cwd=REPO,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    assert "never stable" in r.stdout
    s = json.loads((capped / "summary.json").read_text())
    assert s["never_stable"] and s["threshold"] is None
    assert s["least_max_gain"]["mode"] == "(1,0)" and s["least_max_gain"]["loop_gain"] > 1.0


def test_bogie_study_gives_the_damping_each_wheel_needs(tmp_path):
    study = tmp_path / "study.yaml"
    study.write_text(f"""title: two wheels on the thesis' contacts
source: test
kind: bogie_squeal
curves: [{SCENARIOS / 'curving_R150_V6.yaml'}]
frictions: [0.3]
contacts: [leading_outer, leading_inner]
contacts_from: table
""")
    out = tmp_path / "out"
    r = subprocess.run([sys.executable, "-m", "cosim.cli", "mitigate", str(study), "--lever", "damping", "--no-confirm",
                        "--out", str(out), "--workers", "2"], cwd=REPO, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    s = json.loads((out / "summary.json").read_text())
    cases = {c["contact"]: c for c in s["cases"]}
    assert set(cases) == {"leading_outer", "leading_inner"}
    # every contact has an answer: a threshold, stable already, or not in range with its least gain
    for c in cases.values():
        assert c["status"] == "complete"
        assert (c["mitigate.threshold"] is not None) or c["mitigate.current_stable"] or c["mitigate.never_stable"]
    assert "| curve | mu0 | leading outer | leading inner |" in (out / "tables.md").read_text()
    assert (out / "threshold_map.png").stat().st_size > 0
    # the same case on its own gives the same threshold (the study runs the single-case finder)
    case = next(c for c in cases.values() if c["mitigate.threshold"] is not None)
    one = Scenario.load(out / "scenarios" / f"{case['id']}.yaml")
    m = find_thresholds(one, lever("damping", 1.0, (1.0, 1000.0)))
    assert m.threshold.value == pytest.approx(case["mitigate.threshold"], rel=1e-12)


def test_a_lever_range_the_linearised_loop_cannot_describe_gets_no_threshold(tmp_path):
    """As `cosim stability` (tests/test_stability.py): at k_H = 1e3 N/m Case 1's 62 kN would compress the
    contact spring by 93 m, far beyond the contact patch; mitigate gave a 'threshold' from it before."""
    out = tmp_path / "m"
    r = subprocess.run([sys.executable, "-m", "cosim.cli", "mitigate", str(SCENARIOS / "case01.yaml"),
                        "--lever", "contact.hertz_stiffness_N_m", "--range", "1e3", "1e4", "--no-confirm",
                        "--quiet", "--out", str(out)], cwd=REPO, capture_output=True, text=True, timeout=600)
    assert r.returncode == 1, r.stderr
    assert "no stability verdict at contact.hertz_stiffness_N_m" in r.stderr and "Traceback" not in r.stderr
    assert json.loads((out / "summary.json").read_text())["complete"] is False
