"""The verdicts (cosim/analyses/verdict.py, cosim/studies/bogie_verdict.py) and the report that opens with one
(cosim/output/report.py); the bogie study from the curve's options (cosim/cli_curve.py).

Physics-free: the summaries are made by hand, so that each branch of the wording is reached; what is asserted
is the meaning (squeal or not, at which frequency and level, "-" where a wheel does not squeal), and that
every command reads one criterion. The real runs are checked in tests/test_report_browser.py (Case 1
squeals at its summary's frequency), tests/test_until_limit_cycle.py (a stable wheel prints "no squeal")
and tests/test_bogie_squeal.py (the bogie report in a browser)."""

from __future__ import annotations

import json

import pytest
import yaml

from cosim.analyses.verdict import run_verdict, squeals, stability_verdict

SOUND = {"distance_m": 7.5, "directivity": False, "angle_deg": 0.0}
SQUEALING = {"spl_dba": 98.7788, "stable": False, "response": "limit cycle", "dominant_frequency_hz": 1100.0000001,
             "dominant_mode": "(3,0)", "dominant_direction": "lateral", "sound": SOUND,
             "level_from": "limit cycle (onset t = 0.24 s)"}


def test_one_criterion_for_the_studies_and_the_commands():
    from cosim.studies import criteria

    assert criteria.squeals is squeals and criteria.run_squeals is not None
    # the threshold is a strict bound, and a decaying run never squeals however loud its start
    assert run_verdict({**SQUEALING, "spl_dba": 80.0})["squeal"] is False
    assert run_verdict({**SQUEALING, "spl_dba": 80.01})["squeal"] is True
    assert run_verdict({**SQUEALING, "stable": True, "response": "decaying"})["squeal"] is False
    # a study's own threshold
    assert run_verdict(SQUEALING, threshold_dba=100.0)["squeal"] is False


def test_a_squealing_run_says_frequency_mode_direction_level_and_receiver():
    v = run_verdict(SQUEALING)
    assert v["text"] == "SQUEAL: 1100 Hz, wheel mode (3,0), lateral, 98.8 dB(A) at 7.5 m (point source)"
    # with directivity the receiver's angle is said; a level not of a limit cycle says what it is of
    v = run_verdict({**SQUEALING, "sound": {**SOUND, "directivity": True, "angle_deg": 30.0},
                     "response": "growing", "level_from": "still growing at t = 0.3 s (1.67 1/s)"})
    assert v["text"].endswith("98.8 dB(A) at 7.5 m, 30 deg from the axle (dipole directivity of the axial "
                              "modes); still growing at t = 0.3 s (1.67 1/s)")


@pytest.mark.parametrize("changes,start", [
    ({"stable": True, "response": "decaying"}, "no squeal: the vibration decays (stable)"),
    ({"spl_dba": 47.0, "response": "growing", "level_from": "still growing at t = 0.3 s"},
     "no verdict yet: still growing at t = 0.3 s, 47.0 dB(A)"),
    ({"spl_dba": 47.0, "response": "growing", "level_from": "still growing at t = 0.3 s", "growth_rate_per_s": 2.0,
      "duration_s": 0.3}, "no squeal: still growing at t = 0.3 s, but at 47.0 dB(A)"),
    ({"spl_dba": 47.0, "response": "intermittent", "level_from": "intermittent, not steady, at t = 1 s"},
     "no squeal: the vibration does not decay (intermittent, not steady, at t = 1 s) but stays at 47.0 dB(A)"),
    ({"response": "diverged", "level_from": "diverged at t = 0.1 s"}, "no verdict: the run diverged at t = 0.1 s"),
    ({"spl_dba": None}, "no verdict"),
])
def test_a_run_that_does_not_squeal_says_why(changes, start):
    v = run_verdict({**SQUEALING, **changes})
    assert v["text"].startswith(start) and not v["squeal"]


def test_a_run_still_growing_below_the_threshold_has_no_verdict_yet():
    """A run that ended before its vibration saturated, below the threshold, growing fast enough to pass it within
    another run's length: neither squeal nor quiet, in the run's verdict, in a study's row (whose network
    probability counts it as unknown) and in its table. One too weak to pass it at that growth does not squeal."""
    from cosim.analyses.verdict import case_verdict

    growing = {**SQUEALING, "spl_dba": 72.3, "response": "growing", "growth_rate_per_s": 0.51, "max_duration_s": 10.0,
               "level_from": "still growing at t = 10 s (0.51 1/s); no limit cycle within max_duration_s = 10 s"}
    v = run_verdict(growing)
    assert v["squeal"] is None and v["undecided"] and v["text"].startswith("no verdict yet")
    row = {"status": "complete", "run.spl_dba": 72.3, "run.stable": False, "run.response": "growing",
           "run.undecided": True}
    assert squeals(row) is None
    assert case_verdict(row)["squeal"] == "?" and "still growing" in case_verdict(row)["why"]
    # 5 dB(A) growing at 0.36 1/s gains 31 dB in another 10 s: far below 80 dB(A), no squeal
    weak = run_verdict({**growing, "spl_dba": 5.4, "growth_rate_per_s": 0.36})
    assert weak["squeal"] is False and not weak["undecided"] and weak["text"].startswith("no squeal")
    # a growth rate not known: undecided
    assert run_verdict({**growing, "growth_rate_per_s": None})["squeal"] is None
    # the same level of a run that has stopped growing is an answer: no squeal; above the threshold it squeals
    assert squeals({**row, "run.response": "sustained", "run.undecided": False}) is False
    assert squeals({**row, "run.spl_dba": 85.0}) is True


def test_the_stability_verdict_lists_the_unstable_modes_and_the_largest_gain():
    s = {"nyquist_unstable_count": 2, "unstable": [{"frequency_hz": 1100.2, "loop_gain": 2.3456, "mode": "(3,0)"},
                                                   {"frequency_hz": 440.0, "loop_gain": 1.2, "mode": "(2,0)"}],
         "max_gain": {"frequency_hz": 1100.2, "loop_gain": 2.3456, "mode": "(3,0)"}}
    v = stability_verdict(s)
    assert v["squeal"] is True
    assert v["text"] == ("UNSTABLE: 2 unstable modes, (3,0) 1100 Hz, (2,0) 440 Hz; largest loop gain 2.35 at 1100 Hz "
                         "(3,0); generalised Nyquist: 2 unstable closed-loop poles")
    stable = {"nyquist_unstable_count": 0, "unstable": [],
              "max_gain": {"frequency_hz": 800.0, "loop_gain": 0.42, "mode": "(2,0)"}}
    assert stability_verdict(stable)["text"] == ("stable: no unstable mode; largest loop gain 0.42 at 800 Hz (2,0); "
                                                 "generalised Nyquist: 0 unstable closed-loop poles")
    assert stability_verdict(stable)["squeal"] is False


def _entry(contact, **run):
    e = {"curve_id": "c", "radius_m": 250.0, "speed_m_s": 9.0, "cant_deg": 2.0, "friction": 0.35, "variant": "base",
         "contact": contact, "status": "complete", "stability.nyquist_unstable_count": 1, "stability.max_gain": 1.5,
         "stability.max_gain_hz": 1100.0, "stability.max_gain_mode": "(3,0)"}
    return {**e, **{f"run.{k}": v for k, v in run.items()}}


BOGIE = [_entry("leading_outer", spl_dba=-97.7, stable=True, response="decaying", dominant_frequency_hz=23.4,
                dominant_mode="(0,0)", dominant_direction="normal"),
         _entry("leading_inner", spl_dba=92.54, stable=False, response="limit cycle", dominant_frequency_hz=1102.4,
                dominant_mode="(3,0)", dominant_direction="lateral"),
         _entry("trailing_outer", spl_dba=47.2, stable=False, response="sustained", dominant_frequency_hz=80.0,
                dominant_mode="axle", dominant_direction="lateral"),
         {**_entry("trailing_inner"), "status": "failed", "reason": "diverged"}]


def test_the_bogie_verdict_shows_a_dash_for_a_wheel_that_does_not_squeal():
    from cosim.studies.bogie_verdict import bogie_verdict

    v = bogie_verdict(BOGIE + [{**BOGIE[1], "variant": "damping_x10", "run.stable": True}], 80.0)
    assert v["squeal"] is True
    assert v["text"] == "SQUEAL at 1 of 4 wheels on R 250 m, 9 m/s, cant 2 deg, mu0 0.35: leading inner"
    rows = {r[0]: r for r in v["table"]["rows"]}             # the base case only: one row per wheel
    assert list(rows) == ["leading outer", "leading inner", "trailing outer", "trailing inner"]
    assert rows["leading inner"][1:6] == ["yes", "1102 Hz", "(3,0)", "lateral", "92.5 dB(A)"]
    for wheel, why in (("leading outer", "decays (stable)"), ("trailing outer", "not above 80")):
        assert rows[wheel][1] == "no" and rows[wheel][2:6] == ["-"] * 4, rows[wheel]      # no -97.7 dB(A), no 23 Hz
        assert why in rows[wheel][6]
    assert rows["trailing inner"][1] == "failed" and rows["trailing inner"][6] == "diverged"
    # two curves: the curve and its friction in front of each row
    other = [{**e, "curve_id": "d", "radius_m": 150.0} for e in BOGIE]
    several = bogie_verdict(BOGIE + other, 80.0)
    assert several["table"]["columns"][:2] == ["curve", "mu0"] and len(several["table"]["rows"]) == 8
    assert several["text"].startswith("SQUEAL at 2 of 8 wheels")


def _folder(tmp_path, summary):
    from cosim.output.report import render

    (tmp_path / "summary.json").write_text(json.dumps(summary))
    return render(tmp_path)


def test_the_report_opens_with_the_verdict_and_shows_units_not_keys(tmp_path):
    sha = "ab" * 32
    s = {"analysis": "run", "title": "Case 1", **SQUEALING, "spl_db": 98.77, "limit_cycle_amplitude": 0.220084,
         "verdict": run_verdict(SQUEALING), "versions": {"package": "0.1", "fmus": {"/cache/x/wheel.fmu": sha}},
         "sound_wav": {"file": "sound.wav", "duration_s": 1.0, "full_scale_pa": 3.6, "leq_dba_last_s": 99.45}}
    page = _folder(tmp_path, s)
    body = page[page.index("<body>"):]
    first = body.index("id='verdict'")
    assert first < body.index("<h2>"), "the verdict comes before every section"
    assert "SQUEAL: 1100 Hz, wheel mode (3,0), lateral, 98.8 dB(A) at 7.5 m (point source)" in body
    assert "98.8 dB(A)" in body and "98.7788" not in body and "spl_dba" not in body
    assert "A-weighted SPL at 7.5 m (point source)" in body
    assert "0.22 m/s" in body                                   # the amplitude with its unit
    assert sha in body and "wheel.fmu" in body                  # the whole hash, by the FMU's name
    assert "Appendix G" in body and "measured back from" in body    # band SPL and the WAV's LAeq told apart


def test_the_bogie_report_leads_with_the_verdict_table(tmp_path):
    from cosim.studies.bogie_verdict import bogie_verdict, cases_html

    (tmp_path / "table.html").write_text(cases_html(BOGIE, 80.0))
    page = _folder(tmp_path, {"analysis": "bogie_squeal", "title": "bogie", "n_cases": 4,
                              "verdict": bogie_verdict(BOGIE, 80.0), "files": ["table.html"]})
    body = page[page.index("<body>"):]
    verdict = body[body.index("id='verdict'"):body.index("</div>")]
    assert body.index("id='verdict'") < body.index("<h2>")
    assert "<th>squeals</th>" in verdict and "92.5 dB(A)" in verdict and "-97.7" not in body
    assert "stability.nyquist_unstable_count" not in body         # readable headers in the cases table too


def _fake_study(monkeypatch, target):
    got = {}

    def fake(study, *args, **kwargs):
        got["study"] = study
        return {"failed": [], "table_text": "", "n_complete": 0, "n_cases": 0, "n_squeal": 0, "wall_time_s": 0.0,
                "verdict": {"text": "v", "criterion": "c", "table": {"columns": ["wheel"], "rows": []}}}

    monkeypatch.setattr(target, fake)
    return got


@pytest.mark.parametrize("argv,target", [
    (["bogie-squeal"], "cosim.studies.bogie_squeal.run_bogie_squeal"),
    (["mitigate", "--lever", "friction"], "cosim.studies.bogie_mitigation.run_bogie_mitigation")])
def test_the_curve_options_run_the_shipped_study_on_that_curve(tmp_path, monkeypatch, capsys, argv, target):
    """`cosim bogie-squeal --radius 250 --speed 9 --cant-deg 2 --friction 0.35` (and `cosim mitigate` with the
    same options) run the shipped Class 158 study's squeal model on the curving `cosim curving` makes of the
    same options, at that friction, without the study's variants."""
    from cosim.cli import main
    from cosim.input.bogie import load_bogie_squeal
    from cosim.input.curving import curving_from_fields, load_curving
    from scenarios import shipped_scenario

    monkeypatch.chdir(tmp_path)
    got = _fake_study(monkeypatch, target)
    options = ["--radius", "250", "--speed", "9", "--cant-deg", "2", "--friction", "0.35"]
    assert main([*argv, *options, "--out", str(tmp_path / "out")]) == 0
    study = got["study"]
    shipped = load_bogie_squeal(shipped_scenario("bogie_squeal_class158"))
    assert study.squeal == shipped.squeal and study.contacts == shipped.contacts
    assert study.frictions == (0.35,) and study.variants == ()
    curve = load_curving(study.curve_paths[0])
    same = curving_from_fields({"curve.radius_m": 250.0, "curve.speed_m_s": 9.0, "curve.cant_deg": 2.0,
                                "curve.friction": 0.35})
    for section in ("vehicle", "curve", "track", "contact", "integration"):
        assert getattr(curve, section) == getattr(same, section)
    said = capsys.readouterr().out.splitlines()[0]
    assert "--radius 250, --speed 9, --cant-deg 2, --friction 0.35" in said and "--vehicle class158 (default)" in said
    # the study file is kept: it runs again as it is
    again = yaml.safe_load((tmp_path / "out" / "study.yaml").read_text())
    assert again["frictions"] == [0.35] and again["curves"] == [study.curve_paths[0].name]


def test_the_curve_options_and_a_study_file_do_not_go_together(tmp_path, monkeypatch, capsys):
    from cosim.cli import main

    monkeypatch.chdir(tmp_path)
    assert main(["bogie-squeal", "bogie_squeal_class158", "--radius", "250", "--out", str(tmp_path / "o")]) == 2
    assert "--radius" in capsys.readouterr().err
    assert main(["bogie-squeal", "--speed", "9", "--out", str(tmp_path / "o")]) == 2      # no radius
    err = capsys.readouterr().err
    assert "--radius" in err and "bogie_squeal_class158" in err
    assert main(["bogie-squeal", "--radius", "250", "--speed", "9", "--wheel-profile", "nowhere.csv",
                 "--out", str(tmp_path / "o")]) == 2
    assert "--wheel-profile" in capsys.readouterr().err and not (tmp_path / "o").exists()
