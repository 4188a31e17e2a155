"""Measured wheel and rail profiles (components/geometry/measured_profiles.py): the nominal S1002 / UIC 60
sampled like a profile-measuring device's export, smoothed, give back the nominal contact geometry;
measurement noise does not make the curvature noisy; bad files are refused naming the file and line;
the shipped sample worn profiles run through `cosim geometry` and a curving scenario."""

import json
import pickle
import shutil
import subprocess
import sys

import numpy as np
import pytest

from components.contact.hertz import hertz_contact
from components.geometry.contact_geometry import ContactGeometry, TrackGeometry, equivalent_conicity
from components.geometry.measured_profiles import (
    MeasuredRail,
    MeasuredWheel,
    check_points,
    describe,
    read_profile_csv,
    read_rail_profile,
    read_wheel_profile,
)
from components.geometry.profiles import RAIL_VARIANTS, s1002_mm
from components.io.errors import InputError
from scenarios.generators.generate_sample_profiles import rail_points, wheel_points

from .conftest import REPO, SCENARIOS

SHIFTS = np.round(np.arange(-0.0095, 0.00951, 0.0005), 6)
FINE = np.arange(-0.006, 0.00601, 0.0001)


def wheel(spacing=0.3, noise=0.0, seed=0, **kw):
    return MeasuredWheel(check_points("wheel", *wheel_points(spacing_mm=spacing, noise_mm=noise, seed=seed)), **kw)


def rail(spacing=0.3, noise=0.0, seed=50, **kw):
    return MeasuredRail(check_points("rail", *rail_points(spacing_mm=spacing, noise_mm=noise, seed=seed)), **kw)


def away_from_jumps(tab):
    """Shifts where neither contact jumps (its wheel position moves by less than 3 mm to the
    neighbouring shifts): at a jump the rigid contact is a two-point contact and its position is
    decided by hundredths of a millimetre of the profiles."""
    ok = np.ones(len(tab["lateral_shift"]), bool)
    for side in ("left", "right"):
        jump = np.abs(np.diff(tab[f"{side}_wheel_lateral_position"])) > 3e-3
        ok[1:] &= ~jump
        ok[:-1] &= ~jump
    return ok


def flange(tab):
    return (tab["left_contact_angle"] > np.radians(45)) | (tab["right_contact_angle"] > np.radians(45))


@pytest.fixture(scope="module", params=[20.0, 40.0], ids=["1:20", "1:40"])
def nominal(request):
    g = TrackGeometry(rail_inclination=1.0 / request.param)
    cg = ContactGeometry(g)
    return g, cg.table(SHIFTS), cg.table(FINE)["rolling_radius_difference"]


def _compare(tab, ref):
    ok = away_from_jumps(ref)
    fl = flange(ref)
    angle = np.degrees(np.abs(np.concatenate([tab["left_contact_angle"] - ref["left_contact_angle"],
                                              tab["right_contact_angle"] - ref["right_contact_angle"]])))
    both = np.concatenate([ok, ok])
    fl2 = np.concatenate([fl, fl])
    dr = np.abs(tab["rolling_radius_difference"] - ref["rolling_radius_difference"]) * 1e3
    return {"angle_tread_deg": angle[both & ~fl2].max(), "angle_flange_deg": angle[both & fl2].max(),
            "dr_tread_mm": dr[ok & ~fl].max(), "dr_flange_mm": dr[ok & fl].max()}


# ---- the nominal profiles as measured points -------------------------------------------------------------

@pytest.mark.parametrize("spacing", [0.1, 0.5])
def test_sampled_s1002_gives_the_nominal_wheel(spacing):
    """F, slope and curvature of the smoothed points against the S1002 formulas: the tread within
    micrometres and 0.1 deg; the flange, whose arcs meet with jumps in curvature that a spline with
    continuous curvature rounds over a few millimetres, within 0.1 mm."""
    w = wheel(spacing)
    s = np.linspace(-58.0, 59.9, 4000)
    f, f1, _ = s1002_mm(s)
    g, g1, _ = w(s)
    tread = (s > -24) & (s < 30)
    assert np.abs(g - f)[tread].max() < 0.005
    assert np.degrees(np.abs(np.arctan(g1) - np.arctan(f1)))[tread].max() < 0.15
    assert np.abs(g - f).max() < 0.1
    # on the tread the S1002 polynomial's curvature is smooth: the spline keeps it
    k = -w(s)[2] / (1 + g1 ** 2) ** 1.5
    kn = -s1002_mm(s)[2] / (1 + f1 ** 2) ** 1.5
    assert np.abs(k - kn)[(s > -20) & (s < 28)].max() < 0.5e-3          # 1/mm (0.5 1/m)


@pytest.mark.parametrize("spacing", [0.1, 0.5])
def test_sampled_uic60_gives_the_nominal_head(spacing):
    """The head's transverse radius from the spline curvature in the middle of its arcs (5 mm from
    the junctions, where the smoothing averages the curvature jumps of the nominal head: R80 next to
    R13 by 20%, the crown next to R80 by 10%), and its height within hundredths of a millimetre."""
    r = rail(spacing)
    head = RAIL_VARIANTS["uic60"]
    for lo, hi, tol in ((0.0, 5.0, 0.12), (15.5, 21.0, 0.22), (30.5, 31.5, 0.03)):
        y = np.linspace(lo, hi, 50)
        for side in (1, -1):
            assert np.abs(r.transverse_radius_mm(side * y) / head.transverse_radius_mm(y) - 1).max() < tol
    yh, hh = head.half_profile_mm()
    y = np.linspace(-34.0, 34.0, 500)
    assert np.abs(r.graph(y)[0] - np.interp(np.abs(y), yh, hh)).max() < 0.04


@pytest.mark.parametrize("spacing", [0.1, 0.5])
def test_sampled_nominal_pair_gives_the_nominal_contact_geometry(nominal, spacing):
    """Contact angles and rolling radius difference against the lateral shift, away from the contact
    jumps: within 0.3 deg and 0.07 mm on the tread, 0.5 deg and 0.1 mm in flange contact (where
    Delta r is 14-22 mm); the equivalent conicity within 3% at 1:40 and 0.001 at 1:20 (0.009)."""
    g, ref, dr_fine = nominal
    cg = ContactGeometry(g, wheel(spacing), rail(spacing))
    e = _compare(cg.table(SHIFTS), ref)
    assert e["angle_tread_deg"] < 0.3 and e["angle_flange_deg"] < 0.5, e
    assert e["dr_tread_mm"] < 0.07 and e["dr_flange_mm"] < 0.1, e
    dr = cg.table(FINE)["rolling_radius_difference"]
    for amp in (2e-3, 4e-3):
        lam, lam0 = equivalent_conicity(FINE, dr, amp), equivalent_conicity(FINE, dr_fine, amp)
        assert abs(lam - lam0) < max(0.03 * lam0, 1e-3), (amp, lam, lam0)


@pytest.mark.parametrize("which", ["wheel", "rail"])
def test_one_measured_profile_with_the_other_nominal(which):
    """Each profile on its own (the other nominal) reproduces the 1:20 geometry as well."""
    g = TrackGeometry()
    ref = ContactGeometry(g).table(SHIFTS)
    cg = ContactGeometry(g, wheel()) if which == "wheel" else ContactGeometry(g, rail_profile=rail())
    e = _compare(cg.table(SHIFTS), ref)
    assert e["angle_tread_deg"] < 0.3 and e["angle_flange_deg"] < 0.5, e
    assert e["dr_tread_mm"] < 0.07 and e["dr_flange_mm"] < 0.2, e


# ---- measurement noise -----------------------------------------------------------------------------------

def _semi_axes_b(tab):
    out = []
    for side in ("left", "right"):
        for a, b in zip(tab[f"{side}_curvature_rolling"], tab[f"{side}_curvature_transverse"], strict=True):
            out.append(hertz_contact(a, b, 42500.0).b if b > 0 else np.nan)
    return np.array(out)


def test_noise_curvature_is_bounded_by_the_filter():
    """A 0.02 mm noise every 0.2 mm: the curvature's noise is about sigma sqrt(h/2pi) (2pi/L)^2.5
    sqrt(0.56) ~ 0.8e-3 1/mm for the default L = 10 mm (the smoothing spline's transfer function
    1/(1 + (omega/omega_c)^4)), not the 1/mm of a finite-difference curvature of the points."""
    s = np.linspace(-20.0, 28.0, 2000)
    clean = wheel(0.2).curvature(s)
    err = np.concatenate([wheel(0.2, 0.02, seed).curvature(s) - clean for seed in range(4)])
    predicted = 0.02 * np.sqrt(0.2 / (2 * np.pi)) * (2 * np.pi / 10.0) ** 2.5 * np.sqrt(0.5554)
    assert 0.5 * predicted < err.std() < 1.5 * predicted
    assert np.abs(err).max() < 4e-3
    # a stronger smoothing, a quieter curvature (the user's choice)
    err15 = np.concatenate([wheel(0.2, 0.02, seed, smoothing_mm=15.0).curvature(s) - wheel(
        0.2, smoothing_mm=15.0).curvature(s) for seed in range(4)])
    assert err15.std() < 0.5 * err.std()


@pytest.mark.parametrize("seed", [1, 2])
def test_noisy_profiles_keep_the_contact_angles_and_hertz_b(seed):
    """0.02 mm of noise normal to the surface on both profiles (0.3 mm spacing, 1:20): contact angles
    within 0.6 deg of the nominal ones away from the jumps; against the same points without noise
    the relative curvature B at every contact within 3 1/m (B is 2-64 1/m here; the curvature noise
    of either profile about 0.8 1/m), so the Hertz semi-axis b at 42.5 kN within 35% where B >= 3 1/m
    and with a median error under 10% (b grows fast as B falls towards conformity: 2 1/m). Over ten
    seeds the largest B error was 2.5 1/m."""
    g = TrackGeometry()
    ref = ContactGeometry(g).table(SHIFTS)
    clean = ContactGeometry(g, wheel(), rail()).table(SHIFTS)
    noisy = ContactGeometry(g, wheel(noise=0.02, seed=seed), rail(noise=0.02, seed=50 + seed)).table(SHIFTS)
    e = _compare(noisy, ref)
    assert e["angle_tread_deg"] < 0.6 and e["angle_flange_deg"] < 0.6, e
    ok = np.concatenate([away_from_jumps(ref)] * 2)
    b_clean = np.concatenate([clean["left_curvature_transverse"], clean["right_curvature_transverse"]])
    b_noisy = np.concatenate([noisy["left_curvature_transverse"], noisy["right_curvature_transverse"]])
    assert np.abs(b_noisy - b_clean)[ok].max() < 3.0
    rel = np.abs(_semi_axes_b(noisy) / _semi_axes_b(clean) - 1)[ok]
    assert np.nanmax(rel[b_clean[ok] >= 3.0]) < 0.35 and np.nanmedian(rel) < 0.1


# ---- files ---------------------------------------------------------------------------------------------

def _write(path, y, z, header="y_mm,z_mm"):
    path.write_text(header + "\n" + "".join(f"{a:.4f},{b:.4f}\n" for a, b in zip(y, z, strict=True)))
    return path


def test_a_file_reads_like_the_points(tmp_path):
    """Header, comments, separators, reversed order and the flip options give the same profile."""
    y, z = wheel_points(spacing_mm=0.3)
    a = read_wheel_profile(_write(tmp_path / "a.csv", y, z))
    lines = ["# exported", "S;F   # semicolons"] + [f"{-u:.4f}; {v:.4f}" for u, v in zip(y[::-1], z[::-1],
                                                                                          strict=True)]
    (tmp_path / "b.csv").write_text("\n".join(lines) + "\n")
    b = read_wheel_profile(tmp_path / "b.csv", flip_lateral=True)
    s = np.linspace(-50, 50, 101)
    np.testing.assert_allclose(a(s), b(s), atol=1e-9)
    (tmp_path / "c.txt").write_text("".join(f"{u + 70:.4f}\t{-v:.4f}\n" for u, v in zip(y, z, strict=True)))
    c = read_wheel_profile(tmp_path / "c.txt", flip_vertical=True, lateral_offset_mm=-70.0)
    np.testing.assert_allclose(a(s)[0], c(s)[0], atol=1e-6)
    assert b.points.lines[0] == len(lines)                    # the reversed file keeps its line numbers


def _points(kind="wheel"):
    y, z = wheel_points(spacing_mm=0.5) if kind == "wheel" else rail_points(spacing_mm=0.5)
    return list(y), list(z)


def _lines(y, z):
    return ["y_mm,z_mm"] + [f"{a:.4f},{b:.4f}" for a, b in zip(y, z, strict=True)]


@pytest.mark.parametrize("case,line,words", [
    ("number", 41, "not a number: '0.1x'"),
    ("columns", 41, "3 columns"),
    ("nan", 41, "not a finite number"),
    ("zigzag", 42, "goes back"),
    ("gap", 41, "a gap of"),
    ("duplicate", 41, "duplicate point"),
    ("few", None, "points; at least 30"),
    ("metres", None, "look like metres"),
    ("micrometres", None, "micrometres"),
    ("no_flange", None, "no flange top"),
    ("fold", None, "folds back"),
])
def test_bad_wheel_file_names_file_and_line(tmp_path, case, line, words):
    y, z = _points()
    text = _lines(y, z)
    i = 40                       # the 40th point is on line 41 (after the header)
    if case == "number":
        text[i] = text[i].split(",")[0] + ",0.1x"
    elif case == "columns":
        text[i] += ",7"
    elif case == "nan":
        text[i] = text[i].split(",")[0] + ",nan"
    elif case == "zigzag":
        text[i], text[i + 3] = text[i + 3], text[i]
    elif case == "gap":
        text = text[:i] + text[i + 6:]
    elif case == "duplicate":
        text.insert(i, text[i - 1])
    elif case == "few":
        text = text[:20]
    elif case == "metres":
        text = _lines(np.array(y) * 1e-3, np.array(z) * 1e-3)
    elif case == "micrometres":
        text = _lines(np.array(y) * 1e3, np.array(z) * 1e3)
    elif case == "no_flange":
        text = _lines(*[np.array(v)[np.array(y) > -30] for v in (y, z)])
    elif case == "fold":
        # measured beyond the vertical: the R20.5 flange back of S1002 continued round below its
        # vertical tangent at S = -70 (lateral steps back of 0.06 mm at most: only the smoothed
        # profile shows the fold)
        phi = np.arange(-0.22, 0.2195, 0.3 / 20.5)
        arc = [(-49.5 - 20.5 * np.cos(a), 9.519259302 + 20.5 * np.sin(a)) for a in phi]
        text = ["y_mm,z_mm"] + [f"{a:.4f},{b:.4f}" for a, b in arc] + text[1:]
    p = tmp_path / "bad.csv"
    p.write_text("\n".join(text) + "\n")
    with pytest.raises(InputError) as err:
        read_wheel_profile(p)
    msg = str(err.value)
    assert str(p) in msg and words in msg, msg
    if line is not None:
        assert f"bad.csv:{line}:" in msg, msg
    if case == "fold":
        assert err.value.line is not None and err.value.line <= 30, msg


@pytest.mark.parametrize("case,words", [
    ("no_crown", "does not contain the head centre line"),
    ("upside_down", "highest point is at an end"),
])
def test_bad_rail_file(tmp_path, case, words):
    y, z = (np.array(v) for v in _points("rail"))
    if case == "no_crown":
        keep = y < -1.0
        y, z = y[keep], z[keep]
    else:
        z = -z
    p = _write(tmp_path / "rail.csv", y, z)
    with pytest.raises(InputError, match=words):
        read_rail_profile(p)


def test_a_rail_too_shallow_for_the_gauge_point(tmp_path):
    """The gauge is measured 14 mm below the crown: a profile that stops at 10 mm cannot be placed."""
    y, z = rail_points(spacing_mm=0.3, depth_mm=10.0)
    r = read_rail_profile(_write(tmp_path / "shallow.csv", y, z))
    with pytest.raises(InputError, match="shallow.csv: the rail profile's gauge side reaches"):
        ContactGeometry(TrackGeometry(), rail_profile=r)


def test_cli_bad_wheel_profile_exits_2(tmp_path):
    y, z = _points()
    text = _lines(y, z)
    text[12] = text[12].split(",")[0] + ",abc"
    p = tmp_path / "bad.csv"
    p.write_text("\n".join(text) + "\n")
    r = subprocess.run([sys.executable, "-m", "cosim.cli", "geometry", "--wheel-profile", str(p), "--out",
                        str(tmp_path / "o")], cwd=REPO, capture_output=True, text=True, timeout=300)
    assert r.returncode == 2, r.stdout + r.stderr
    assert f"{p}:13: wheel profile: not a number: 'abc'" in r.stderr and "Traceback" not in r.stderr


# ---- the shipped samples ---------------------------------------------------------------------------------

PROFILES = SCENARIOS / "profiles"


def test_shipped_samples_are_what_the_generator_writes():
    r = subprocess.run([sys.executable, "-m", "scenarios.generators.generate_sample_profiles", "--check"], cwd=REPO,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr


def test_cli_geometry_with_the_worn_samples(tmp_path):
    """The hollow-worn wheel (0.8 mm at S = +10 mm) on the worn rail: the tread is concave (negative
    curvature) in the hollow, where the nominal S1002 is nearly flat, and the rolling radius at the
    taping line is 0.6-0.8 mm smaller; `cosim geometry` runs and records the profiles it used."""
    w = read_wheel_profile(PROFILES / "s1002_hollow_worn.csv")
    assert w.curvature(np.array([10.0]))[0] < -1e-3
    assert -0.8 < w(0.0)[0][0] - s1002_mm(0.0)[0][0] < -0.6
    out = tmp_path / "geo"
    r = subprocess.run([sys.executable, "-m", "cosim.cli", "geometry", "--wheel-profile",
                        PROFILES / "s1002_hollow_worn.csv", "--rail-profile", PROFILES / "uic60_worn.csv",
                        "--out", out, "--quiet"], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["wheel"]["file"] == "s1002_hollow_worn.csv" and s["rail"]["file"] == "uic60_worn.csv"
    assert 0.01 < s["wheel"]["rms_residual_mm"] < 0.03        # the 0.015 mm noise, and little else
    assert (out / "measured_profiles.png").stat().st_size > 0
    assert s["max_contact_angle_deg"] > 60                     # the flange is still there


def test_curving_with_the_worn_samples_runs_from_the_data_alone(tmp_path, monkeypatch):
    """The shipped curving scenario with the sample worn profiles: its profile paths resolve next to
    the scenario file, the loaded scenario carries the points (so a Dask worker elsewhere needs no
    file: the files are deleted before the run here), and the vehicle reaches its steady state with
    the leading outer wheel in flange contact. About 15 s with the patch table cached, 60 s to build it."""
    from cosim.analyses.curving import run_curving
    from cosim.input.curving import load_curving

    work = tmp_path / "scen"
    (work / "profiles").mkdir(parents=True)
    shutil.copy(SCENARIOS / "curving_R150_V6_worn.yaml", work / "worn.yaml")
    for f in PROFILES.glob("*.csv"):
        shutil.copy(f, work / "profiles" / f.name)
    monkeypatch.chdir(tmp_path)                     # not next to the scenario file
    cur = pickle.loads(pickle.dumps(load_curving(work / "worn.yaml")))
    shutil.rmtree(work)
    assert cur.wheel_profile_points.source.endswith("s1002_hollow_worn.csv")
    s = run_curving(cur, tmp_path / "out")
    assert s["roll_balance"] and s["residual_max_N"] < 1e-3
    # the leading outer wheel touches with its flange: on the worn pair's patches (the default contact model)
    # in two-point contact, a tread-side patch near 15 deg and a flange patch near 69 deg
    lead = s["patches"]["leading_outer"]
    assert s["contact_model"] == "non_hertzian" and max(p["contact_angle_deg"] for p in lead) > 30
    assert sum(p["share"] for p in lead) == pytest.approx(1.0)
    assert s["profiles"]["wheel"] == describe(read_wheel_profile(PROFILES / "s1002_hollow_worn.csv"))


def test_missing_profile_file_names_the_scenario_field(tmp_path):
    from cosim.input.curving import load_curving

    p = tmp_path / "worn.yaml"
    p.write_text((SCENARIOS / "curving_R150_V6_worn.yaml").read_text())
    with pytest.raises(InputError) as err:
        load_curving(p)
    assert "worn.yaml:" in str(err.value) and "track.wheel_profile" in str(err.value)
    assert "profile file not found: profiles/s1002_hollow_worn.csv" in str(err.value)


def test_profile_points_read_as_data():
    pts = read_profile_csv(PROFILES / "uic60_worn.csv", "rail")
    assert pts.lines[0] == 6 and np.all(np.diff(pts.lateral_mm) > -0.1)


# ---- the kind of a profile from its shape -------------------------------------------------------------------

def _mirrored(y, z):
    return -np.asarray(y)[::-1], np.asarray(z)[::-1]


@pytest.mark.parametrize("source", ["shipped", "nominal"])
def test_a_rail_profile_is_refused_as_a_wheel_and_a_wheel_as_a_rail(tmp_path, source):
    """A rail head (convex, crown highest, falling on both sides) read as a wheel, and a wheel (a tread
    and a flange rising 30 mm on its S < 0 side) read as a rail: both were accepted; each is refused
    naming the file and what it looks like."""
    if source == "shipped":
        rail_file, wheel_file = PROFILES / "uic60_worn.csv", PROFILES / "s1002_hollow_worn.csv"
    else:
        rail_file = _write(tmp_path / "uic60.csv", *rail_points(spacing_mm=0.3))
        wheel_file = _write(tmp_path / "s1002.csv", *wheel_points(spacing_mm=0.3))
    with pytest.raises(InputError) as err:
        read_wheel_profile(rail_file)
    msg = str(err.value)
    assert msg.startswith(f"{rail_file}: wheel profile: this looks like a rail profile (convex head"), msg
    assert "--rail-profile" in msg
    with pytest.raises(InputError) as err:
        read_rail_profile(wheel_file)
    msg = str(err.value)
    assert msg.startswith(f"{wheel_file}: rail profile: this looks like a wheel profile (a flange"), msg
    assert "--wheel-profile" in msg and "S < 0" in msg
    read_wheel_profile(wheel_file), read_rail_profile(rail_file)            # each in its own role


def test_a_mirrored_wheel_names_its_flange_side_and_reads_with_flip_lateral(tmp_path):
    """The S1002 with + towards the gauge side (the flange at S > 0): the message says the flange is on
    the + side; flip_lateral reads it as the original; read as a rail it is still a wheel."""
    y, z = wheel_points(spacing_mm=0.3)
    p = _write(tmp_path / "mirrored.csv", *_mirrored(y, z))
    with pytest.raises(InputError) as err:
        read_wheel_profile(p)
    msg = str(err.value)
    assert str(p) in msg and "flange is on the + side" in msg and "flip_lateral" in msg, msg
    s = np.linspace(-50, 50, 101)
    np.testing.assert_allclose(read_wheel_profile(p, flip_lateral=True)(s),
                               read_wheel_profile(_write(tmp_path / "w.csv", y, z))(s), atol=1e-9)
    with pytest.raises(InputError, match="looks like a wheel profile .*on its S > 0 side"):
        read_rail_profile(p)


def test_cli_and_curving_refuse_a_swapped_pair(tmp_path):
    r = subprocess.run([sys.executable, "-m", "cosim.cli", "geometry", "--wheel-profile", PROFILES / "uic60_worn.csv",
                        "--out", tmp_path / "o", "--quiet"], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert r.returncode == 2 and "Traceback" not in r.stderr, r.stderr
    assert "uic60_worn.csv: wheel profile: this looks like a rail profile" in r.stderr, r.stderr
    from cosim.input.curving import load_curving

    work = tmp_path / "scen"
    (work / "profiles").mkdir(parents=True)
    text = (SCENARIOS / "curving_R150_V6_worn.yaml").read_text()
    assert "profiles/s1002_hollow_worn.csv" in text and "profiles/uic60_worn.csv" in text
    text = text.replace("profiles/s1002_hollow_worn.csv", "SWAP").replace("profiles/uic60_worn.csv",
                                                                          "profiles/s1002_hollow_worn.csv")
    (work / "swapped.yaml").write_text(text.replace("SWAP", "profiles/uic60_worn.csv"))
    for f in PROFILES.glob("*.csv"):
        shutil.copy(f, work / "profiles" / f.name)
    with pytest.raises(InputError, match="uic60_worn.csv: wheel profile: this looks like a rail profile"):
        load_curving(work / "swapped.yaml")
