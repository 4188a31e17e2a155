"""A third-party wheel FMU's modes label themselves (cosim/master/fmu_modes.py): a frequency-scaled copy of the
Class 158 wheel, compiled as a C FMU, gets its modes' labels by their modeshape at the contact (not the
definition's mode of nearest frequency), as the native wheel scaled alike; an FMU declaring labels gets them;
labels that only a frequency gave are marked approximate in the summaries. `cosim fmus check --map-file`."""

import subprocess
import sys
import types
import zipfile

import numpy as np
import pytest
import yaml

from components.io.errors import InputError
from components.io.shipped import DATA_DIR
from components.structures.definitions import load_structure
from cosim.analyses.acoustics import band_pressure_gains
from cosim.analyses.stability import blocks_from_scenario, fmu_wheel, radiating_wheel, stability_summary, summary_text
from cosim.analyses.time_domain import DIRS, VEL, analyse_run
from cosim.frequency.nyquist import analyse
from cosim.input.scenario import Scenario
from cosim.master.fmu_modes import APPROXIMATE, RESOURCE
from cosim.master.observers import LimitCycleDetector
from cosim.tools.fmu_check import mapping_from_options, read_map_file

from .conftest import REPO, SCENARIOS

sys.path.insert(0, str(REPO / "tests" / "fmu_sources" / "c_wheel"))
from build_c_wheel import build_c_wheel  # noqa: E402

MAP = {"force_longitudinal": "Fx", "force_lateral": "Fy", "force_normal": "Fz", "moment_spin": "Mz",
       "velocity_longitudinal": "vx", "velocity_lateral": "vy", "velocity_normal": "vz",
       "angular_velocity_spin": "wz", "displacement_normal": "uz"}
CLASS158 = DATA_DIR / "class158_wheel_right.yaml"
ALL_FE = DATA_DIR / "class158_wheel_right_all_fe_modes.yaml"


def scaled_definition(out, factor: float):
    """The Class 158 wheel with every natural frequency times ``factor`` (same modeshapes, masses, damping)."""
    d = yaml.safe_load(CLASS158.read_text())
    for m in d["modes"]:
        m["frequency_hz"] *= factor
    p = out / f"class158_x{factor:g}.yaml"
    p.write_text(yaml.safe_dump(d, sort_keys=False))
    return p


def scenario(out, name, definition=CLASS158, fmu=None):
    d = yaml.safe_load((SCENARIOS / "case01.yaml").read_text())
    d["wheel"]["definition"] = str(definition)
    d["rail"]["definition"] = str(DATA_DIR / d["rail"]["definition"])
    if fmu is not None:
        d["wheel"].update({"fmu": str(fmu), "fmu_variables": MAP})
    p = out / f"{name}.yaml"
    p.write_text(yaml.safe_dump(d, sort_keys=False))
    return Scenario.load(p)


def with_declaration(fmu, out, name, modes, where="resource"):
    """A copy of ``fmu`` declaring ``modes`` [(frequency, label, kind)] in resources/wheel_modes.yaml or as an
    annotation of its modelDescription.xml (FMI 2.0 VendorAnnotations / FMI 3.0 Annotations)."""
    target = out / f"{name}.fmu"
    with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(target, "w") as dst:
        for item in src.infolist():
            data = src.read(item)
            if item.filename == "modelDescription.xml" and where == "annotation":
                xml = data.decode()
                tool = "curve_squeal.wheel_modes"
                tags = "".join(f'<Mode frequency_hz="{f!r}" label="{lb}" kind="{k}"/>' for f, lb, k in modes)
                if 'fmiVersion="3.0"' in xml:
                    block = f'<Annotations><Annotation type="{tool}">{tags}</Annotation></Annotations>'
                    xml = xml.replace("</fmiModelDescription>", block + "</fmiModelDescription>")
                else:
                    block = f'<VendorAnnotations><Tool name="{tool}">{tags}</Tool></VendorAnnotations>'
                    xml = xml.replace("<ModelVariables>", block + "<ModelVariables>")
                data = xml.encode()
            dst.writestr(item, data)
        if where == "resource":
            dst.writestr(RESOURCE, modes if isinstance(modes, str) else yaml.safe_dump(
                {"modes": [{"frequency_hz": f, "label": lb, "kind": k} for f, lb, k in modes]}))
    return target


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    out = tmp_path_factory.mktemp("labels")
    defs = {f: scaled_definition(out, f) for f in (1.05, 1.3)}
    fmus = {f: build_c_wheel(d, out, name=f"x{f:g}") for f, d in defs.items()}
    all_fe = build_c_wheel(ALL_FE, out, name="all_fe")
    all_fe3 = build_c_wheel(ALL_FE, out, name="all_fe3", fmi_version=3)
    return types.SimpleNamespace(out=out, defs=defs, fmus=fmus, all_fe=all_fe, all_fe3=all_fe3)


@pytest.mark.parametrize("factor", [1.05, 1.3])
def test_a_frequency_scaled_wheel_fmu_gets_each_mode_s_own_label(built, factor):
    sc = scenario(built.out, f"fmu_x{factor:g}", fmu=built.fmus[factor])
    w, definition = fmu_wheel(sc), sc.wheel_structure()
    assert w.frequency_hz == pytest.approx(factor * definition.frequency_hz, rel=1e-6)
    assert w.labels == definition.labels and w.mode_ids == definition.mode_ids and w.kinds == definition.kinds
    assert set(w.modes.found_by) == {"modeshape"} and not w.label_note.startswith("approximate")
    k = int(np.argmin(np.abs(w.frequency_hz - factor * 1976.0)))
    assert w.labels[k] == "(4,0)"
    if factor == 1.05:       # what the nearest frequency of the definition calls it
        assert definition.labels[definition.nearest_mode(w.frequency_hz[k])] == "(1,c)"


def test_its_stability_labels_are_those_of_the_native_wheel_scaled_alike(built):
    fmu = scenario(built.out, "fmu_x1.05", fmu=built.fmus[1.05])
    native = scenario(built.out, "native_x1.05", definition=built.defs[1.05])
    summaries = []
    for sc in (fmu, native):
        blocks = blocks_from_scenario(sc)
        summaries.append(stability_summary(sc, blocks, analyse(blocks, (0, 5000))))
    a, b = summaries
    assert [u["mode"] for u in a["unstable"]] == [u["mode"] for u in b["unstable"]]
    assert [u["frequency_hz"] for u in a["unstable"]] == pytest.approx([u["frequency_hz"] for u in b["unstable"]],
                                                                      rel=1e-6)
    assert any(u["mode"] == "(4,0)" and abs(u["frequency_hz"] - 2075) < 5 for u in a["unstable"])
    assert a["mode_labels"].startswith("from the FMU's modes: 27 of 27 matched") and "mode_labels" not in b
    assert {m["found_by"] for m in a["fmu_wheel_modes"]} == {"modeshape"}


def synthetic_run(sc, frequency_hz):
    """analyse_run on a wheel vibrating at ``frequency_hz`` laterally (0.6 s at 20 kHz)."""
    t = np.arange(0, 0.6, 5e-5)
    names = [f"wheel.{VEL[d]}" for d in DIRS]
    y = np.zeros((len(t), len(names)))
    y[:, 1] = 1e-3 * np.sin(2 * np.pi * frequency_hz * t)
    detectors = [LimitCycleDetector(n, 0.02, 5, 0.02) for n in names]
    system = types.SimpleNamespace(signal_index=names.index)
    for d in detectors:
        d.on_start(system, 0.0, t[-1])
        for ti, yi in zip(t, y, strict=True):
            d.on_sample(ti, None, yi)
    return analyse_run(sc, names, t, y, detectors)[0]


def test_a_run_s_dominant_mode_and_sound_radiation_come_from_the_fmu_s_modes(built):
    fmu = scenario(built.out, "fmu_x1.05", fmu=built.fmus[1.05])
    s = synthetic_run(fmu, 1.05 * 1976.0)
    assert s["dominant_mode"] == "(4,0)" and s["dominant_wheel_mode_id"] == 14
    assert s["mode_labels"] == fmu_wheel(fmu).label_note and not s["radiating_modes"].startswith("approximate")
    # the radiation of each one-third-octave band follows the FMU's modes: that of the native wheel scaled alike,
    # not that of the definition (up to 83 % apart at 125 Hz for a 30 % shift)
    fmu13 = scenario(built.out, "fmu_x1.3", fmu=built.fmus[1.3])
    native13 = scenario(built.out, "native_x1.3", definition=built.defs[1.3])
    g, g_native, g_def = (band_pressure_gains(sc, 5e-5) for sc in (fmu13, native13, scenario(built.out, "def")))
    for kind in ("axial", "radial"):
        assert g[kind] == pytest.approx(g_native[kind], rel=1e-9)
    assert np.max(np.abs(g["axial"] / g_def["axial"] - 1)) > 0.1


def test_labels_a_frequency_alone_gave_are_marked_approximate(built):
    """An FE export with all 44 modes against the definition of the 27 identified: the 27 keep their labels by
    their modeshapes; the 17 others get the nearest frequency's, and the summaries say so."""
    sc = scenario(built.out, "all_fe", fmu=built.all_fe)
    w, truth = fmu_wheel(sc), load_structure(ALL_FE)
    identified = set(sc.wheel_structure().mode_ids)
    assert w.frequency_hz == pytest.approx(truth.frequency_hz, rel=1e-6)
    for label, true, how in zip(w.labels, truth.labels, w.modes.found_by, strict=True):
        assert how == ("nearest frequency" if true.endswith(",x)") else "modeshape")  # (n,x): not identified
        if how == "modeshape":
            assert label == true
    assert len(identified) == w.modes.found_by.count("modeshape") == 27
    assert w.label_note.startswith(f"{APPROXIMATE} for 17 of 44 modes (340 Hz,")
    s = synthetic_run(sc, 340.0)
    assert s["mode_labels"].startswith(APPROXIMATE) and s["radiating_modes"].startswith("approximate")
    assert s["dominant_mode_label_found_by"] == "nearest frequency"
    assert synthetic_run(sc, 1976.0)["dominant_mode_label_found_by"] == "modeshape"
    blocks = blocks_from_scenario(sc)
    summary = stability_summary(sc, blocks, analyse(blocks, (0, 5000)))
    assert summary["mode_labels"] == w.label_note
    text = summary_text(summary, built.out)
    assert f"wheel FMU mode labels: {APPROXIMATE}" in text
    for u in summary["unstable"]:        # the unidentified FE modes (e.g. (0,x) at 402 Hz) are marked
        k = int(np.argmin(np.abs(truth.frequency_hz - u["frequency_hz"])))
        assert u["label_found_by"] == ("nearest frequency" if truth.labels[k].endswith(",x)") else "modeshape")
        assert ("approximate label" in next(ln for ln in text.splitlines() if f"{u['frequency_hz']:9.1f} Hz" in ln)
                ) == (u["label_found_by"] == "nearest frequency")
    assert any(u["label_found_by"] == "nearest frequency" for u in summary["unstable"])


def test_an_fmu_that_does_not_linearise_leaves_a_run_the_definition_s_labels_marked_approximate(built, monkeypatch):
    sc = scenario(built.out, "fails", fmu=built.fmus[1.05])
    monkeypatch.setenv("MODAL_WHEEL_FAIL_INSTANTIATE", "1")
    w = radiating_wheel(sc)
    assert w.labels == sc.wheel_structure().labels
    assert w.label_note.startswith(f"{APPROXIMATE}: the FMU could not be linearised (")
    assert "instantiate" in w.label_note
    s = synthetic_run(sc, 1.05 * 1976.0)
    assert s["mode_labels"] == w.label_note and s["radiating_modes"].startswith("approximate")


@pytest.mark.parametrize("where,which", [("resource", "all_fe"), ("annotation", "all_fe"), ("annotation", "all_fe3")])
def test_an_fmu_declaring_its_labels_gets_them(built, where, which):
    truth = load_structure(ALL_FE)
    modes = [(float(f), lb, k) for f, lb, k in zip(truth.frequency_hz, truth.labels, truth.kinds, strict=True)]
    fmu = with_declaration(getattr(built, which), built.out, f"declared_{where}_{which}", modes, where)
    w = fmu_wheel(scenario(built.out, f"declared_{where}_{which}", fmu=fmu))
    assert w.labels == truth.labels and w.kinds == truth.kinds and set(w.modes.found_by) == {"declared"}
    assert w.label_note.startswith("from the FMU's modes: 44 of 44 declared by the FMU")
    if where == "annotation":
        return
    r = check(fmu, "--role", "wheel", "--map-file", scenario_file(built, fmu), "--no-dynamic")
    assert r.returncode == 0 and "mode labels: 44 declared in" in r.stdout, r.stdout + r.stderr


def test_a_faulty_declaration_is_named_with_its_line(built):
    text = "modes:\n  - {frequency_hz: 70.0, label: '(0,c)'}\n  - {frequency_hz: -1, label: '(1,0)'}\n"
    fmu = with_declaration(built.fmus[1.05], built.out, "faulty", text)
    with pytest.raises(InputError) as e:
        fmu_wheel(scenario(built.out, "faulty", fmu=fmu))
    assert f"faulty.fmu!{RESOURCE}:3: modes[1].frequency_hz: a positive finite frequency" in str(e.value)
    r = check(fmu, "--role", "wheel", "--map-file", scenario_file(built, fmu), "--no-dynamic")
    assert r.returncode == 2 and "problem: mode labels:" in r.stdout and "modes[1].frequency_hz" in r.stdout


def check(fmu, *args):
    return subprocess.run([sys.executable, "-m", "cosim.cli", "fmus", "check", str(fmu), *map(str, args)], cwd=REPO,
                          capture_output=True, text=True, timeout=300)


def scenario_file(built, fmu):
    return scenario(built.out, f"for_{fmu.stem}", fmu=fmu).path


def test_map_file_takes_a_mapping_or_a_scenario_and_map_overrides_it(built):
    fmu = built.fmus[1.05]
    plain = built.out / "map.yaml"
    plain.write_text(yaml.safe_dump(MAP))
    assert read_map_file(plain, "wheel") == read_map_file(scenario_file(built, fmu), "wheel") == MAP
    assert mapping_from_options("wheel", plain, ["velocity_lateral=vz"]) == {**MAP, "velocity_lateral": "vz"}
    r = check(fmu, "--role", "wheel", "--map-file", scenario_file(built, fmu), "--no-dynamic")
    assert r.returncode == 0 and "meets the wheel interface" in r.stdout, r.stdout + r.stderr


@pytest.mark.parametrize("text,role,words", [
    ("force_longitudinal: Fx\nforce_sideways: Fy\n", "wheel", ":2: force_sideways: not a role of the wheel interface"),
    ("force_longitudinal: Fx\nforce_lateral: [Fy]\n", "wheel", ":2: force_lateral: the FMU's variable name (text)"),
    ("title: t\nwheel:\n  definition: w.yaml\n", "wheel", ":2: wheel: this scenario has no wheel.fmu_variables"),
    ("wheel:\n  fmu_variables: {force_lateral: Fy}\n", "contact", ":1: a scenario names no contact FMU variables"),
    ("- force_lateral\n", "wheel", ":1: a mapping of role: FMU variable name"),
])
def test_a_bad_map_file_is_named_with_its_line_and_field(tmp_path, text, role, words):
    p = tmp_path / "bad_map.yaml"
    p.write_text(text)
    with pytest.raises(InputError) as e:
        read_map_file(p, role)
    assert f"{p}{words}" in str(e.value)


def test_a_bad_map_file_exits_2_without_a_traceback(built):
    p = built.out / "bad_map.yaml"
    p.write_text("force_sideways: Fy\n")
    r = check(built.fmus[1.05], "--role", "wheel", "--map-file", p, "--no-dynamic")
    assert r.returncode == 2 and f"cosim: error: {p}:1: force_sideways: not a role" in r.stderr, r.stderr
    assert "Traceback" not in r.stderr
