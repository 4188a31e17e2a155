"""What each command prints for a result, fixed byte for byte (issue 22: the text moved from cli.py to
the analysis or study that produced it, and must not change).

The analyses are replaced by fakes that return a fixed summary, so that these tests are fast and the
text does not depend on numbers or timings; the command line, the loading of the scenario, the
results folder and the printing are the real ones. Every branch of the texts is covered."""

from __future__ import annotations

import pytest

CASE01 = "Case 1 of the parametric study: right-hand Class 158 wheel on a UIC 60 rail"
BOGIE = "Class 158 leading bogie on four curves, mu0 0.3 and 0.4 (Tables 7-4 to 7-6)"
CURVING = "Class 158 steady-state curving, R = 150 m, 6 m/s, cant 1.4 deg"


def _fake(summary, write=None):
    def run(*args, **kwargs):
        if write is not None:
            write(args, kwargs)
        return summary
    return run


def _command(tmp_path, monkeypatch, capsys, target, summary, argv, write=None):
    from cosim.cli import main

    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(target, _fake(summary, write))
    rc = main([*argv, "--out", str(tmp_path / "out")])
    cap = capsys.readouterr()
    return rc, cap.out.replace(str(tmp_path / "out"), "OUT"), cap.err.replace(str(tmp_path / "out"), "OUT")


# ---- curve -------------------------------------------------------------------------------------------------

def test_curve(tmp_path, monkeypatch, capsys):
    s = {"title": CASE01, "turning_point": {"creepage": 0.0123456, "abs_mu": 0.312345},
         "steepest_falling_slope": {"d_abs_mu_d_creepage": -1.234567, "creepage": 0.0456789}}
    target = "cosim.analyses.friction_characteristic.run_friction_characteristic"
    rc, out, _ = _command(tmp_path, monkeypatch, capsys, target, s, ["friction", "case01"])
    assert rc == 0
    assert out == (f"{CASE01}\n"
                   "  turning point: creepage 0.012346, |mu| = 0.3123\n"
                   "  steepest falling slope: d|mu|/dgamma = -1.235 at 0.045679\n"
                   "  results: OUT\n")


# ---- stability ---------------------------------------------------------------------------------------------

STABILITY_UNSTABLE = {"title": CASE01, "unstable": [
    {"frequency_hz": 1234.56, "loop_gain": 3.14159, "mode": "(0, 2) axial"},
    {"frequency_hz": 456.7, "loop_gain": 1.2, "mode": "(0, 1) radial"}],
    "nyquist_unstable_count": 2, "unstable_root_count": {"full": 3},
    "verdict": {"text": "UNSTABLE (the verdict line)"}}


def test_stability_unstable(tmp_path, monkeypatch, capsys):
    rc, out, _ = _command(tmp_path, monkeypatch, capsys, "cosim.analyses.stability.run_stability",
                          STABILITY_UNSTABLE, ["stability", "case01"])
    assert rc == 0
    assert out == (f"{CASE01}\n"
                   "  unstable    1234.6 Hz  loop gain     3.14  mode (0, 2) axial\n"
                   "  unstable     456.7 Hz  loop gain     1.20  mode (0, 1) radial\n"
                   "  generalised Nyquist: 2 unstable closed-loop poles (full linearised model: 3)\n"
                   "  results: OUT\n"
                   "UNSTABLE (the verdict line)\n")


def test_stability_stable(tmp_path, monkeypatch, capsys):
    s = {"title": CASE01, "unstable": [], "nyquist_unstable_count": 0, "unstable_root_count": {"full": 0}}
    rc, out, _ = _command(tmp_path, monkeypatch, capsys, "cosim.analyses.stability.run_stability", s,
                          ["stability", "case01"])
    assert rc == 0
    assert out == (f"{CASE01}\n"
                   "  no eigenlocus crosses the positive real axis beyond 1: stable\n"
                   "  generalised Nyquist: 0 unstable closed-loop poles (full linearised model: 0)\n"
                   "  results: OUT\n")


def test_quiet_prints_nothing(tmp_path, monkeypatch, capsys):
    rc, out, _ = _command(tmp_path, monkeypatch, capsys, "cosim.analyses.stability.run_stability",
                          STABILITY_UNSTABLE, ["--quiet", "stability", "case01"])
    assert rc == 0 and out == ""


# ---- mitigate ----------------------------------------------------------------------------------------------

MITIGATE_BASE = {"title": CASE01, "lever": "friction", "field": "contact.friction.mu0", "range": [0.05, 0.6],
                 "current_value": 0.3, "boundaries": [], "n_evaluations": 17, "flexible_threshold": None,
                 "never_stable": False, "threshold": None, "last_unstable_mode": None}


@pytest.mark.parametrize("case,changes,expected", [
    ("never stable", {"never_stable": True, "lever": "damping", "range": [1.0, 1000.0],
                      "least_max_gain": {"loop_gain": 1.23456, "mode": "(0, 1) axial", "frequency_hz": 432.4,
                                         "value": 123.456}},
     "  linear stability (every mode): never stable for damping factor in [1, 1000]; the smallest largest loop "
     "gain is 1.23 ((0, 1) axial, 432 Hz) at 123.5\n"),
    ("never stable, flexible threshold",
     {"never_stable": True, "flexible_threshold": 0.123456,
      "least_max_gain": {"loop_gain": 2.0, "mode": "rigid", "frequency_hz": 12.6, "value": 0.6}},
     "  linear stability (every mode): never stable for mu0 in [0.05, 0.6]; the smallest largest loop gain is 2 "
     "(rigid, 13 Hz) at 0.6\n"
     "  the flexible (squeal) modes are stable from mu0 0.123; what stays unstable is a rigid-body or axle mode\n"),
    ("stable, no boundary", {},
     "  linear stability (every mode): stable at the scenario's mu0 0.3; boundaries: none in the range\n"),
    ("stable, boundaries", {"boundaries": [{"value": 0.512345, "stable_side": "below"},
                                           {"value": 0.55, "stable_side": "above"}]},
     "  linear stability (every mode): stable at the scenario's mu0 0.3; boundaries: stable below mu0 0.512, "
     "stable above mu0 0.55\n"),
    ("threshold", {"threshold": 0.2345678, "stable_side": "below",
                   "boundaries": [{"value": 0.2345678, "stable_side": "below"}],
                   "last_unstable_mode": {"mode": "(0, 2) axial", "frequency_hz": 1234.4, "loop_gain": 1.0123456}},
     "  linear stability (every mode): stable below mu0 0.235; last unstable mode (0, 2) axial at 1234 Hz, loop "
     "gain 1.012\n"),
    ("threshold without a mode, two boundaries, confirmed",
     {"threshold": 0.2, "stable_side": "below", "last_unstable_mode": None,
      "boundaries": [{"value": 0.2, "stable_side": "below"}, {"value": 0.5, "stable_side": "above"}],
      "time_domain_confirmation": {"unstable_side": {"value": 0.21, "response": "limit cycle"},
                                   "stable_side": {"value": 0.19, "response": "decays"}, "agrees": True}},
     "  linear stability (every mode): stable below mu0 0.2; last unstable mode None at 0 Hz, loop gain 0\n"
     "  all stability boundaries: stable below mu0 0.2; stable above mu0 0.5\n"
     "  time domain: 0.21 -> limit cycle, 0.19 -> decays\n"),
    ("threshold, disagreeing confirmation",
     {"threshold": 0.2, "stable_side": "below", "boundaries": [{"value": 0.2, "stable_side": "below"}],
      "last_unstable_mode": {"mode": "m", "frequency_hz": 100.0, "loop_gain": 1.5},
      "time_domain_confirmation": {"unstable_side": {"value": 0.21, "response": "decays"},
                                   "stable_side": {"value": 0.19, "response": "decays"}, "agrees": False}},
     "  linear stability (every mode): stable below mu0 0.2; last unstable mode m at 100 Hz, loop gain 1.5\n"
     "  time domain: 0.21 -> decays, 0.19 -> decays  (DISAGREES with the frequency domain)\n"),
], ids=lambda v: v if isinstance(v, str) and not v.startswith(" ") else "")
def test_mitigate(tmp_path, monkeypatch, capsys, case, changes, expected):
    s = {**MITIGATE_BASE, **changes}
    rc, out, _ = _command(tmp_path, monkeypatch, capsys, "cosim.studies.mitigation.run_mitigation", s,
                          ["mitigate", "case01", "--lever", s["lever"]])
    assert rc == 0
    assert out == f"{CASE01}\n{expected}  17 frequency-domain evaluations; results: OUT\n"


def test_mitigate_bogie(tmp_path, monkeypatch, capsys):
    s = {"title": BOGIE, "table_text": "| curve | threshold |\n|---|---|\n| R 150 | 0.25 |", "failed": []}
    rc, out, _ = _command(tmp_path, monkeypatch, capsys, "cosim.studies.bogie_mitigation.run_bogie_mitigation", s,
                          ["mitigate", "bogie_squeal_class158", "--lever", "friction"])
    assert rc == 0
    assert out == "| curve | threshold |\n|---|---|\n| R 150 | 0.25 |\n  results: OUT\n"
    rc, _, _ = _command(tmp_path, monkeypatch, capsys, "cosim.studies.bogie_mitigation.run_bogie_mitigation",
                        {**s, "failed": [{"id": "x"}]}, ["mitigate", "bogie_squeal_class158", "--lever", "friction"])
    assert rc == 1


# ---- run ---------------------------------------------------------------------------------------------------

def test_run(tmp_path, monkeypatch, capsys):
    s = {"title": CASE01, "dominant_frequency_hz": 1234.56, "dominant_mode": "(0, 2) axial",
         "dominant_direction": "lateral", "limit_cycle": {"reached": True}, "stable": False,
         "simulated_s": 0.25, "blocks": "native", "integration": {"wall_s": 3.456},
         "verdict": {"text": "SQUEAL: (the verdict line)"}}
    rc, out, _ = _command(tmp_path, monkeypatch, capsys, "cosim.analyses.time_domain.run_time_domain", s,
                          ["run", "case01", "--native"])
    assert rc == 0
    assert out == (f"{CASE01}\n"
                   "  dominant 1234.6 Hz, mode (0, 2) axial, lateral; limit cycle: True; stable: False\n"
                   "  0.250 s simulated with native blocks in 3.5 s\n"
                   "  results: OUT\n"
                   "SQUEAL: (the verdict line)\n")
    rc, out, _ = _command(tmp_path, monkeypatch, capsys, "cosim.analyses.time_domain.run_time_domain",
                          {**s, "dominant_frequency_hz": None, "verdict": None}, ["run", "case01"])
    assert out == f"{CASE01}\n  0.250 s simulated with native blocks in 3.5 s\n  results: OUT\n"


# ---- sweep, track, geometry, fit ---------------------------------------------------------------------------

def test_sweep(tmp_path, monkeypatch, capsys):
    (tmp_path / "s.yaml").write_text("title: t\n")
    s = {"title": "A sweep", "n_complete": 3, "n_cases": 5, "n_skipped": 1, "n_failed": 0, "failed": []}
    rc, out, err = _command(tmp_path, monkeypatch, capsys, "cosim.studies.sweep.run_sweep", s,
                            ["sweep", str(tmp_path / "s.yaml")])
    assert rc == 0 and err == ""
    assert out == "A sweep: 3 of 5 cases complete (1 skipped, 0 failed); table: OUT/table.csv\n"
    failed = {**s, "n_failed": 2, "failed": [{"id": "c1", "reason": "diverged"}, {"id": "c2", "reason": "FMU"}]}
    rc, out, err = _command(tmp_path, monkeypatch, capsys, "cosim.studies.sweep.run_sweep", failed,
                            ["sweep", str(tmp_path / "s.yaml")])
    assert rc == 1
    assert out == "A sweep: 3 of 5 cases complete (1 skipped, 2 failed); table: OUT/table.csv\n"
    assert err == "  failed c1: diverged\n  failed c2: FMU\n"
    rc, out, err = _command(tmp_path, monkeypatch, capsys, "cosim.studies.sweep.run_sweep", failed,
                            ["--quiet", "sweep", str(tmp_path / "s.yaml")])
    assert rc == 1 and out == "" and err == "  failed c1: diverged\n  failed c2: FMU\n"


def test_track(tmp_path, monkeypatch, capsys):
    s = {"fits": {"vertical": {"order": 12, "max_error_db": 0.456, "passive": True,
                               "analytical_vs_table_L1_db": {"max_abs": 1.26}},
                  "lateral": {"order": 10, "max_error_db": 0.9, "passive": False}}}
    rc, out, _ = _command(tmp_path, monkeypatch, capsys, "cosim.analyses.track.run_track", s, ["track"])
    assert rc == 0
    assert out == ("  vertical: fit order 12, max error 0.46 dB, passive True; analytical vs Table L-1 within 1.3 dB\n"
                   "  lateral: fit order 10, max error 0.90 dB, passive False\n"
                   "  fitted rail definition: OUT/rail_fitted.yaml\n")


def test_geometry(tmp_path, monkeypatch, capsys):
    s = {"title": "S1002 on UIC 60 inclined 1:20", "equivalent_conicity": {"2mm": 0.12345, "3mm": 0.2},
         "flange_contact_from_shift_m": 0.00612}
    rc, out, _ = _command(tmp_path, monkeypatch, capsys, "cosim.analyses.geometry.run_geometry", s, ["geometry"])
    assert rc == 0
    assert out == "S1002 on UIC 60 inclined 1:20: equivalent conicity 2mm 0.123, 3mm 0.200; flange contact from " \
                  "6.1 mm; OUT\n"
    rc, out, _ = _command(tmp_path, monkeypatch, capsys, "cosim.analyses.geometry.run_geometry",
                          {**s, "flange_contact_from_shift_m": None}, ["geometry"])
    assert out == ("S1002 on UIC 60 inclined 1:20: equivalent conicity 2mm 0.123, 3mm 0.200; flange contact "
                   "from -; OUT\n")


def test_fit(tmp_path, monkeypatch, capsys):
    s = {"order": 8, "max_error_db": 0.5, "band_hz": [50, 5000], "stable": True, "passive": True}
    rc, out, _ = _command(tmp_path, monkeypatch, capsys, "cosim.analyses.track.run_fit", s, ["fit", "m.csv"])
    assert rc == 0
    assert out == "order 8, max error 0.50 dB over [50, 5000] Hz, stable True, passive True; OUT\n"


# ---- curving, bogie-squeal ---------------------------------------------------------------------------------

def _contacts(base):
    from cosim.analyses.curving import COLUMNS

    return {name: {c: base + i + 0.01 * j for j, c in enumerate(COLUMNS)}
            for i, name in enumerate(("leading_outer", "leading_inner", "trailing_outer", "trailing_inner"))}


CURVING_SUMMARY = {"title": CURVING, "residual_max_N": 1.234e-7, "roll_balance": True, "contacts": _contacts(1.0),
                   "thesis_tables_7_1_7_2": {"leading_outer": {"gamma1_pct": -0.3, "N0_kN": 64.0}},
                   "hertz_validity": {"leading_outer": {"valid": True, "text": "Hertz holds"},
                                      "trailing_inner": {"valid": False, "text": "semi-axis ratio 0.05 < 0.1"}}}

CURVING_TEXT = (
    f"{CURVING}: residual 1.23e-07 N, roll balance True\n"
    "  contact            gamma1_pct   gamma2_pct gamma6_per_m        N0_kN         a_mm         b_mm    "
    "delta_deg  wheel_ly_mm  wheel_lz_mm   rail_ly_mm   rail_lz_mm\n"
    "  leading_outer            1.00         1.01         1.02         1.03         1.04         1.05    "
    "     1.06         1.07         1.08         1.09         1.10\n"
    "    thesis                -0.30                                  64.00                              "
    "                                                             \n"
    "  leading_inner            2.00         2.01         2.02         2.03         2.04         2.05    "
    "     2.06         2.07         2.08         2.09         2.10\n"
    "  trailing_outer           3.00         3.01         3.02         3.03         3.04         3.05    "
    "     3.06         3.07         3.08         3.09         3.10\n"
    "  trailing_inner           4.00         4.01         4.02         4.03         4.04         4.05    "
    "     4.06         4.07         4.08         4.09         4.10\n"
    "  trailing_inner: outside Hertz: semi-axis ratio 0.05 < 0.1\n"
    "  OUT\n")


def test_curving_scenario(tmp_path, monkeypatch, capsys):
    rc, out, _ = _command(tmp_path, monkeypatch, capsys, "cosim.analyses.curving.run_curving", CURVING_SUMMARY,
                          ["curving", "curving_R150_V6"])
    assert rc == 0
    assert out == CURVING_TEXT


def test_curving_without_roll_balance_exits_1(tmp_path, monkeypatch, capsys):
    s = {**CURVING_SUMMARY, "roll_balance": False, "thesis_tables_7_1_7_2": None, "hertz_validity": None}
    rc, out, _ = _command(tmp_path, monkeypatch, capsys, "cosim.analyses.curving.run_curving", s,
                          ["curving", "curving_R150_V6"])
    assert rc == 1
    assert out.splitlines()[0] == f"{CURVING}: residual 1.23e-07 N, roll balance False"
    assert len(out.splitlines()) == 7 and "thesis" not in out and "Hertz" not in out


def test_bogie_squeal(tmp_path, monkeypatch, capsys):
    """The study prints its verdict table (one row per wheel: squeals, frequency, mode, level; "-" for a wheel
    that does not squeal), where its thesis tables are, the counts and the failed cases."""
    from cosim.studies.bogie_verdict import bogie_verdict

    curve = {"curve_id": "c", "radius_m": 150.0, "speed_m_s": 6.0, "cant_deg": 1.4, "friction": 0.3, "variant": "base"}
    table = [{**curve, "contact": "leading_outer", "status": "failed", "reason": "diverged"},
             {**curve, "contact": "leading_inner", "status": "complete", "run.spl_dba": 92.54, "run.stable": False,
              "run.response": "limit cycle", "run.dominant_frequency_hz": 1102.4, "run.dominant_mode": "(3,0)",
              "run.dominant_direction": "lateral"}]
    s = {"n_complete": 31, "n_cases": 32, "n_squeal": 5, "wall_time_s": 123.4, "verdict": bogie_verdict(table, 80.0),
         "failed": [{"id": "curving_R150_V6_mu0.3_leading_outer", "reason": "diverged"}]}

    rc, out, _ = _command(tmp_path, monkeypatch, capsys, "cosim.studies.bogie_squeal.run_bogie_squeal", s,
                          ["bogie-squeal", "bogie_squeal_class158"])
    assert rc == 1
    assert out == (
        "SQUEAL at 1 of 2 wheels on R 150 m, 6 m/s, cant 1.4 deg, mu0 0.3: leading inner\n"
        "  wheel          squeals  frequency  wheel mode  direction  SPL at 7.5 m (point source)  why not / note\n"
        "  leading outer  failed   -          -           -          -                            diverged\n"
        "  leading inner  yes      1102 Hz    (3,0)       lateral    92.5 dB(A)\n"
        "  (a time-domain run squeals when it does not decay and its SPL at the receiver exceeds 80 dB(A))\n"
        "Table 7-4 layout, variants and contact cases: OUT/tables.md; report: OUT/report.html\n"
        "31/32 cases complete, 5 squeal; 123 s; OUT\n"
        "  failed curving_R150_V6_mu0.3_leading_outer: diverged\n")
