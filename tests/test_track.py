"""Analytical track mobilities (Appendix K, Wu & Thompson support) and their rational fits."""

import json
import subprocess
import sys

import numpy as np
import pytest
import yaml

from components import DATA_DIR
from components.definitions import load_shipped, load_structure
from components.fitting import fit_report, fit_to_tolerance
from components.track import Track, point_mobilities, point_receptance

from .conftest import REPO

TRACK = Track.from_definition(yaml.safe_load((DATA_DIR / "uic60_track.yaml").read_text()))
F = np.geomspace(1.0, 10000.0, 3000)
W = 2 * np.pi * F


def test_static_limit_is_the_winkler_beam():
    t = Track(**{**TRACK.__dict__, "rail_loss_factor": 0.0, "pad_loss_factor": 0.0, "ballast_loss_factor": 0.0})
    kf = t.support_stiffness([1e-3], "vertical")[0].real
    ei = t.youngs_modulus * t.second_moment_vertical
    lam = (kf / (4 * ei)) ** 0.25
    a = point_receptance(t, [1e-3], "vertical", timoshenko=False)[0]
    assert a.real == pytest.approx(1 / (8 * ei * lam ** 3), rel=1e-6)
    a_t = point_receptance(t, [1e-3], "vertical", timoshenko=True)[0]
    assert 1.0 < a_t.real / a.real < 1.1            # shear deformation adds a little flexibility


def test_low_frequency_stiffness_like_and_high_frequency_free_beam():
    y = point_mobilities(TRACK, W, timoshenko=False)
    for k in ("longitudinal", "lateral", "vertical", "spin"):
        # a spring at low frequency: Y / (j omega) tends to a constant receptance
        r = y[k][:3] / (1j * W[:3])
        assert abs(r[0] / r[2] - 1) < 0.01, k
    # a free Euler-Bernoulli beam far above the support: Y ~ (1 - j) / (...), phase -45 deg
    assert np.degrees(np.angle(y["vertical"][-1])) == pytest.approx(-45.0, abs=5.0)


def test_timoshenko_tends_to_euler_bernoulli_without_shear_flexibility():
    stiff = Track(**{**TRACK.__dict__, "shear_modulus": TRACK.shear_modulus * 1e6, "density": TRACK.density})
    a = point_receptance(stiff, W[F < 1000], "vertical", timoshenko=True)
    b = point_receptance(stiff, W[F < 1000], "vertical", timoshenko=False)
    # with the rotary inertia still present the two differ only by it: (k r)^2 ~ 0.08 at 1 kHz
    assert np.max(np.abs(a / b - 1)) < 0.03


def test_pad_resonance_and_passivity():
    y = point_mobilities(TRACK, W)
    for k, v in y.items():
        assert v.real.min() >= 0.0, k
    f_pad = np.sqrt(TRACK.pad_stiffness["vertical"] / (TRACK.density * TRACK.area)) / (2 * np.pi)
    m = (F > 200) & (F < 1500)
    f_peak = F[m][np.argmax(np.abs(y["vertical"][m]))]
    assert f_peak == pytest.approx(f_pad, rel=0.25)


def test_analytical_against_table_l1():
    """Vertical within 3 dB from 100 Hz to 5 kHz. The lateral beam here bends only: the thesis'
    lateral model (Wu & Thompson) lets the rail section deform and twist under a force at the
    railhead, so this one is stiffer (docs/track.md)."""
    table = load_shipped("uic60_rail.yaml").nominal_mobility(W)
    y = point_mobilities(TRACK, W)
    band = (F >= 100) & (F <= 5000)
    dev = 20 * np.log10(np.abs(y["vertical"][band]) / np.abs(table[band, 2, 2]))
    assert np.abs(dev).max() < 3.0
    lat = 20 * np.log10(np.abs(y["lateral"][band]) / np.abs(table[band, 1, 1]))
    assert np.median(lat) < 0                        # stiffer, as explained


@pytest.mark.parametrize("direction", ["longitudinal", "lateral", "vertical", "spin"])
def test_rational_fit_within_1_db_stable_and_passive(direction):
    f = np.geomspace(20.0, 8000.0, 800)
    y = point_mobilities(TRACK, 2 * np.pi * f)[direction]
    fit, rep = fit_to_tolerance(f, y, 1.0)
    assert rep["max_error_db"] <= 1.0 and rep["stable"] and rep["passive"]
    assert np.all(fit.poles.real < 0)
    again = fit_report(fit, f, y)
    assert again["max_error_db"] == rep["max_error_db"]


def test_fitted_rail_is_a_component_definition(tmp_path):
    r = subprocess.run([sys.executable, "-m", "cosim.cli", "track", "--out", str(tmp_path), "--quiet"], cwd=REPO,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    rail = load_structure(tmp_path / "rail_fitted.yaml")
    y_ss = rail.state_space().frequency_response(W[(F > 50) & (F < 5000)])
    y = point_mobilities(TRACK, W[(F > 50) & (F < 5000)])
    for i, k in enumerate(("longitudinal", "lateral", "vertical", "spin")):
        assert np.max(np.abs(20 * np.log10(np.abs(y_ss[:, i, i]) / np.abs(y[k])))) < 1.0
    s = json.loads((tmp_path / "summary.json").read_text())
    assert all(v["passive"] for v in s["fits"].values())


def test_fit_of_a_measured_csv(tmp_path):
    f = np.geomspace(30, 6000, 400)
    y = point_mobilities(TRACK, 2 * np.pi * f)["vertical"]
    p = tmp_path / "measured.csv"
    np.savetxt(p, np.column_stack([f, y.real, y.imag]), delimiter=",", header="frequency_hz,real,imag")
    r = subprocess.run([sys.executable, "-m", "cosim.cli", "fit", str(p), "--direction", "vertical", "--out",
                        str(tmp_path / "fit"), "--quiet"], cwd=REPO, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    s = json.loads((tmp_path / "fit" / "summary.json").read_text())
    assert s["max_error_db"] < 1.0 and s["stable"] and s["passive"]
