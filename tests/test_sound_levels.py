"""The sound file and the band SPL are one prediction: the axial and radial parts of the wheel's radiation
combine by power in both (cosim/analyses/acoustics.py combine_by_power, docs/sound.md).

Checked: a synthetic vibration whose axial and radial parts are in phase, in quadrature or in antiphase
radiates the same level in the file and in the bands (the coherent sum read +3 dB in phase and cancelled in
antiphase); and, end to end, on every squealing case of the validation report and on a bogie leading inner
wheel, the WAV read back (IEC A-filter, Leq over the analysis window) is within 1 dB of the band spl_dba.
"""

import math

import numpy as np
import pytest

import cosim
from components.acoustics.sound import a_weighted, leq_db, read_wav
from cosim.analyses.acoustics import band_pressure_gains, pressure_signal, wheel_sound
from cosim.input.scenario import Scenario

from .conftest import SCENARIOS


@pytest.mark.parametrize("phase_deg", [0.0, 90.0, 180.0])
def test_axial_and_radial_parts_radiate_their_power_sum_whatever_their_phase(phase_deg):
    """A 1000 Hz vibration (a band centre: the filter's and the band's A-weighting are both 0 dB there) with
    its axial and radial parts scaled to give equal pressures at the receiver: the band SPL is their power sum
    (+3.01 dB over either alone), and so is the signal's level, in phase (a coherent sum: +6 dB) and in
    antiphase (a coherent sum: silence) alike."""
    sc = Scenario.load(SCENARIOS / "case01.yaml")               # contact angle 0: lateral = axial, vertical = radial
    fs = 20000.0
    t = np.arange(int(fs)) / fs
    gains = band_pressure_gains(sc, 1 / fs)
    k = int(np.argmin(abs(gains["centre_hz"] - 1000.0)))
    ratio = math.sqrt(gains["axial"][k] / gains["radial"][k])   # radial amplitude per axial: equal pressures
    v = 0.01
    axial = v * np.sin(2 * np.pi * 1000.0 * t)
    radial = ratio * v * np.sin(2 * np.pi * 1000.0 * t + math.radians(phase_deg))
    alone = wheel_sound(sc, t, axial, 0 * t)["spl_db"]
    both = wheel_sound(sc, t, axial, radial)["spl_db"]
    assert both - alone == pytest.approx(10 * math.log10(2), abs=0.02)
    rate, p = pressure_signal(sc, t, axial, radial)
    assert leq_db(p[-int(0.5 * rate):]) == pytest.approx(both, abs=0.05)


def _cases():
    from cosim.studies.validation import validation_cases

    ids = ("case05", "case07", "case08", "case09", "case12_x10", "case13", "twin_dry_0.02")
    return {c["id"]: c for c in validation_cases() if c["id"] in ids}


CASES = _cases()


def _wav_laeq(out, summary):
    w = summary["sound_wav"]
    p, fs = read_wav((out / "sound.wav").read_bytes(), w["full_scale_pa"])
    last = int(summary["level_window_s"][1] * fs) - int(summary["level_window_s"][0] * fs)
    return leq_db(a_weighted(p, fs)[-last:])


@pytest.mark.parametrize("case_id", sorted(CASES))
def test_sound_file_has_the_band_level_on_every_squealing_validation_case(case_id, tmp_path):
    """The validation report's squealing cases (Cases 5, 7, 8, 9, 12 x10, 13 and the twin disc at 2 %; Case 1
    is tests/test_sound.py's), as the report runs them: the file's A-weighted Leq over the analysis window
    within 1 dB of spl_dba. Before the parts were combined by power, Case 9 read 2.1 dB and Case 5 1.5 dB
    high in the file."""
    c = CASES[case_id]
    sc = Scenario.load(c["base"], overrides=c["set"])
    out = tmp_path / case_id
    s = cosim.run(sc, out, quiet=True, plots=False)
    assert s["response"] in ("limit cycle", "growing") and s["spl_dba"] > 80.0    # a squealing case
    assert _wav_laeq(out, s) == pytest.approx(s["spl_dba"], abs=1.0)


@pytest.mark.parametrize("contact", ["leading_inner", "leading_outer"])
def test_sound_file_has_the_band_level_on_the_leading_bogie_wheels(contact, tmp_path):
    """The leading wheels of R 150 m, 6 m/s, mu0 0.3 on the thesis' contacts (Table 7-1: no curving run): the
    inner tread contact, and the outer flange contact at 39 deg, whose axial and radial parts radiate about
    equally (the coherent sum of the two parts is then furthest from their power sum)."""
    from cosim.input.bogie import load_bogie_squeal
    from cosim.studies.bogie_squeal import plan, tabulated_curving

    study_file = tmp_path / "study.yaml"
    study_file.write_text("title: tabulated\nsource: test\nkind: bogie_squeal\ncontacts_from: table\n"
                          f"curves: [{SCENARIOS / 'curving_R150_V6.yaml'}]\nfrictions: [0.3]\n")
    study = load_bogie_squeal(study_file)
    curvings = {(str(p), mu): tabulated_curving(study, str(p), mu) for p in study.curve_paths for mu in study.frictions}
    _, meta = plan(study, curvings, tmp_path / "plan")
    case = next(m for m in meta if m["contact"] == contact)
    sc = Scenario.load(case["scenario"], overrides={"time_domain.blocks": "native"})
    out = tmp_path / contact
    s = cosim.run(sc, out, quiet=True, plots=False)
    assert s["spl_dba"] > 80.0 and s["response"] != "decaying"
    assert _wav_laeq(out, s) == pytest.approx(s["spl_dba"], abs=1.0)

