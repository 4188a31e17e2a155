"""A modal wheel identified from measured FRFs (components/structures/modal_fit.py, `cosim wheels fit`).

The "measurement" is the Class 158 wheel's own point and cross mobilities at the contact (modal synthesis,
components/structures/modal.py) with 1 % complex noise, seeded: the fit must give back the wheel's modes in
the band, and Case 1's unstable modes must not change when the fitted modes replace the original ones.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from components.structures.definitions import load_shipped, load_structure
from components.structures.modal import ModalStructure
from components.structures.modal_constants import modal_constants
from components.structures.modal_fit import (
    StabilityCriteria,
    _sdypy,
    _second_look,
    _symmetric_pairs,
    fit_modal_set,
    fitted_structure,
)
from cosim.analyses.stability import blocks_from_scenario
from cosim.analyses.wheel_fit import read_frf, run_wheel_fit
from cosim.frequency.closed_loop import full_closed_loop, roots
from cosim.frequency.nyquist import unstable_roots
from cosim.input.scenario import Scenario
from tests.conftest import SCENARIOS

DIRECTIONS = (1, 2, 3, 6)
NAMES = ("longitudinal", "lateral", "vertical", "spin")
BAND = (1000.0, 5000.0)
STEP_HZ = 0.1          # the (4,0) mode's half-power bandwidth, 2 zeta f, is 0.4 Hz


def measured(wheel, band, step=STEP_HZ, noise=0.01, seed=1):
    """The wheel's 10 distinct mobilities over ``band`` with complex noise of ``noise`` times |Y|."""
    f = np.arange(band[0], band[1] + step / 2, step)
    y = wheel.mobility(2 * np.pi * f)
    rng = np.random.default_rng(seed)
    y = y * (1 + noise * (rng.standard_normal(y.shape) + 1j * rng.standard_normal(y.shape)) / np.sqrt(2))
    return f, {(DIRECTIONS[i], DIRECTIONS[j]): y[:, i, j] for i in range(4) for j in range(i, 4)}


@pytest.fixture(scope="module")
def class158():
    return load_shipped("class158_wheel_right.yaml")


@pytest.fixture(scope="module")
def fit(class158):
    return fit_modal_set(*measured(class158, BAND), BAND)


def _in_band(wheel):
    return np.flatnonzero((wheel.frequency_hz > BAND[0]) & (wheel.frequency_hz < BAND[1]))


def _match(wheel, fitted):
    """The original mode nearest each fitted one."""
    return [int(np.argmin(np.abs(wheel.frequency_hz - m.frequency_hz))) for m in fitted.modes]


def test_modes_in_the_band_come_back(class158, fit):
    """Every mode of the wheel in the band is found, the heavily damped ones (zeta 1e-3, 1e-2, peaks 40-70 Hz
    wide beside lightly damped ones) too, and every fitted mode is one of the wheel's (no noise modes), within
    0.5 % in frequency and 20 % in damping."""
    match = _match(class158, fit)
    assert len(set(match)) == len(match)                        # one fitted mode per original mode
    for m, r in zip(fit.modes, match, strict=True):
        assert abs(m.frequency_hz / class158.frequency_hz[r] - 1) < 0.005, class158.labels[r]
        assert abs(m.damping_ratio / class158.damping_ratio[r] - 1) < 0.2, class158.labels[r]
    in_band = set(_in_band(class158).tolist())
    assert {r for r in in_band if class158.damping_ratio[r] > 1e-4}          # the test covers damped modes
    assert set(match) == in_band, [class158.labels[r] for r in in_band - set(match)]


def test_modeshapes_are_the_mass_normalised_ones(class158, fit):
    """The modal constants turned into modeshapes (the rank-1 fit to them, signs from the cross FRFs) give the
    wheel's mass-normalised modeshape at the contact for every mode, the heavily damped ones too, up to the
    sign of the whole mode."""
    for m, r in zip(fit.modes, _match(class158, fit), strict=True):
        true = class158.contact_modeshape[:, r]
        got = np.array([m.modeshape[d] for d in DIRECTIONS])
        got = got * np.sign(got @ true)
        assert np.linalg.norm(got - true) < 0.05 * np.linalg.norm(true), class158.labels[r]
        assert m.signs_known and m.rank1_error < 0.05


def test_close_modes_are_separated(class158, fit):
    """(2,r) at 1959 Hz and (4,0) at 1976 Hz, 0.9 % apart, come out as two modes with their own modeshapes."""
    near = [m for m in fit.modes if 1950 < m.frequency_hz < 1985]
    assert len(near) == 2
    for m, label in zip(sorted(near, key=lambda m: m.frequency_hz), ("(2,r)", "(4,0)"), strict=True):
        r = class158.labels.index(label)
        assert abs(m.frequency_hz / class158.frequency_hz[r] - 1) < 0.001
        true = class158.contact_modeshape[:, r]
        got = np.array([m.modeshape[d] for d in DIRECTIONS])
        assert abs(got @ true) ** 2 / (got @ got * (true @ true)) > 0.99          # MAC


def test_case1_unstable_modes_unchanged_with_the_fitted_wheel(class158, fit):
    """Case 1's full linearised loop (cosim/frequency/closed_loop.py) has the same unstable modes, at the
    same frequencies, when the wheel's modes in 1-5 kHz are the fitted ones (the modes below 1 kHz, which a
    1-5 kHz measurement cannot give, stay the original ones)."""
    blocks = blocks_from_scenario(Scenario.load(SCENARIOS / "case01.yaml"))
    labels = {float(f): lab for f, lab in zip(class158.frequency_hz, class158.labels, strict=True)}
    fitted = fitted_structure(fit, labels)
    keep = np.setdiff1d(np.arange(class158.n_modes), _in_band(class158))
    phi = class158.mass_normalised_modeshape
    hybrid = ModalStructure(np.r_[class158.frequency_hz[keep], fitted.frequency_hz],
                            np.r_[class158.damping_ratio[keep], fitted.damping_ratio],
                            np.ones(len(keep) + fitted.n_modes), np.c_[phi[:, keep], fitted.modeshape],
                            (*[class158.labels[i] for i in keep], *fitted.labels))

    def unstable(wheel):
        b = replace(blocks, wheel=wheel)
        return {r["mode"]: r["frequency_hz"] for r in unstable_roots(b, roots(*full_closed_loop(b)).eigenvalues)}

    original, refitted = unstable(class158), unstable(hybrid)
    assert any(f > BAND[0] for f in original.values())       # the band holds unstable modes: the test can fail
    assert set(refitted) == set(original)
    for mode, f in original.items():
        assert abs(refitted[mode] / f - 1) < 0.005, mode


def test_out_of_band_modes_are_residual_terms_not_modes(class158):
    """Fitted in 1900-2040 Hz the wheel has its two modes there only; the modes below act as a mass-like
    lower residual LR / (j omega) and those above as a spring-like upper one j omega UR, each positive in the
    point FRFs (LR = sum phi^2 of the modes far below, UR = sum phi^2 / omega_r^2 of those far above)."""
    band = (1900.0, 2040.0)
    small = fit_modal_set(*measured(class158, band), band)
    assert [round(m.frequency_hz) for m in small.modes] == [1959, 1976]
    for i, (j, k) in enumerate(small.pairs):
        if j == k:
            assert small.lower_residual[i].real > 0 and small.upper_residual[i].real > 0, (j, k)
    assert fitted_structure(small).n_modes == 2


def test_command_writes_a_loadable_wheel_and_plots(tmp_path, class158):
    """`cosim wheels fit` on a CSV file: the definition loads (load_structure) with the fitted modes, their
    labels, and the plots are in the results folder."""
    band = (1900.0, 2040.0)
    f, frf = measured(class158, band)
    header, columns = ["frequency_hz"], [f]
    for (j, k), y in frf.items():
        name = f"{NAMES[DIRECTIONS.index(j)]}_{NAMES[DIRECTIONS.index(k)]}"
        header += [f"{name}_re", f"{name}_im"]
        columns += [y.real, y.imag]
    csv = tmp_path / "frf.csv"
    np.savetxt(csv, np.array(columns).T, delimiter=",", header=",".join(header), comments="", fmt="%.12g")
    f_read, frf_read = read_frf(csv)
    assert np.allclose(f_read, f) and set(frf_read) == set(frf)
    out = tmp_path / "my_wheel.yaml"
    assert run_wheel_fit(csv, out, labels_text="1976=(4,0),1959=(2,r)", quiet=True) == 0
    wheel = load_structure(out)
    assert wheel.labels == ("(2,r)", "(4,0)")
    assert np.allclose(wheel.frequency_hz, [1959.0, 1976.0], rtol=1e-3)
    folder = tmp_path / "my_wheel_fit"
    assert (folder / "stabilisation_chart.png").stat().st_size > 0
    assert (folder / "frf_lateral-lateral.png").stat().st_size > 0


def test_a_direction_the_mode_does_not_move_in_comes_out_near_zero():
    """The (0,r) has no longitudinal or spin motion at the contact: its constants R_jk = phi_j phi_k with noise
    of 1e-5 (about 0.5 % of its largest) give phi_1 and phi_6 of the order of the noise over phi_3, not the
    square root of the noise in R_11 and R_66 (sqrt(1e-5) = 3e-3), and a rank-1 error at most that of the true
    modeshape."""
    phi = {1: 0.0, 2: -0.0092, 3: 0.0474, 6: 0.0}
    pairs = tuple((j, k) for j in DIRECTIONS for k in DIRECTIONS if j <= k)
    noise = 1e-5 * np.random.default_rng(0).standard_normal(len(pairs))
    pole = 2 * np.pi * 2994.0 * (-1e-3 + 1j)
    residues = np.array([(phi[j] * phi[k] + e) / (2j * pole.imag) for (j, k), e in zip(pairs, noise, strict=True)])
    (got, complexity, rank1_error, signs), = modal_constants(residues[:, None], np.array([pole]), pairs)
    assert signs and complexity < 1e-12
    assert abs(got[2] - phi[2]) < 0.05 * abs(phi[2]) and abs(got[3] - phi[3]) < 0.01 * phi[3]
    assert abs(got[1]) < 3e-5 / phi[3] and abs(got[6]) < 3e-5 / phi[3]      # sqrt(1e-5) would be 3e-3
    # the least-squares fit is no worse than the true modeshape, whose misfit is the noise itself
    measured_constants = np.array([phi[j] * phi[k] for j, k in pairs]) + noise
    assert rank1_error <= np.linalg.norm(noise) / np.linalg.norm(measured_constants)


def test_a_mode_dropped_beside_noise_poles_is_judged_again_with_the_modes_alone(class158):
    """The second look (components/structures/modal_fit.py, step 5): beside the (5,0) alone, the wheel's own
    (0,r) pole, dropped in a pass with noise poles, is a mode; a pole at 3030 Hz where the wheel has none is
    not, and is named in the notes."""
    band = (2900.0, 3050.0)
    f, frf = measured(class158, band)
    pairs, y = _symmetric_pairs(frf)

    def pole(label):
        r = class158.labels.index(label)
        w, z = 2 * np.pi * class158.frequency_hz[r], class158.damping_ratio[r]
        return -z * w + 1j * w * np.sqrt(1 - z * z)

    noise_pole = 2 * np.pi * 3030.0 * (-0.005 + 1j)
    rejected = [(pole("(0,r)"), 10, "the (0,r)"), (noise_pole, 10, "the noise pole")]
    chosen, _, notes = _second_look(_sdypy(), np.array([pole("(5,0)")]), np.array([20]), rejected, y, f, pairs,
                                    StabilityCriteria())
    assert np.allclose(chosen, [pole("(5,0)"), pole("(0,r)")])
    assert notes == ["the noise pole"]


def test_noise_alone_gives_no_modes():
    """FRFs of complex noise only: no pole is stable, the wheel has no modes (and says so)."""
    f = np.arange(1000.0, 1200.0, 0.1)
    rng = np.random.default_rng(0)
    noise = 1e-6 * (rng.standard_normal((2, len(f))) + 1j * rng.standard_normal((2, len(f))))
    fit = fit_modal_set(f, {(2, 2): noise[0], (2, 3): noise[1]})
    assert fit.modes == () and "no modes" in fit.notes[-1]


def test_a_universal_file_of_frfs_reads_as_the_mobilities_written(tmp_path, class158):
    """`cosim wheels fit` reads datasets 58 (components/io/uff.py): the wheel's ten mobilities written as a universal
    file, one as a receptance and one along a negative axis, read back as the same mobilities (binary 58b keeps
    doubles); FRFs at two nodes are refused, naming the file."""
    from components.io.errors import InputError
    from components.io.uff import frf_dataset, write_uff

    f, frf = measured(class158, (1000.0, 1010.0), step=1.0, noise=0.0)
    sets = []
    for k, ((r, q), y) in enumerate(frf.items()):
        if k == 0:              # a receptance: displacement over force, Y / (j omega)
            sets.append(frf_dataset(f, y / (2j * np.pi * f), (7, r), (7, q), "displacement"))
        elif k == 1:            # the response along -x: the sign flips
            sets.append(frf_dataset(f, -y, (7, -r), (7, q), "velocity"))
        else:
            sets.append(frf_dataset(f, y, (7, r), (7, q), "velocity"))
    path = write_uff(tmp_path / "wheel.dat", sets)          # a universal file by its content, not its name
    freq, back = read_frf(path)
    np.testing.assert_allclose(freq, f, rtol=1e-15)
    assert set(back) == set(frf)
    for key, y in frf.items():
        np.testing.assert_allclose(back[key], y, rtol=1e-12)
    sets[3] = frf_dataset(f, frf[(1, 6)] if (1, 6) in frf else y, (8, 1), (7, 6), "velocity")
    write_uff(tmp_path / "two.uff", sets)
    with pytest.raises(InputError, match="nodes"):
        read_frf(tmp_path / "two.uff")
