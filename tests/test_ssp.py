"""The coupled system as SSP (issue 27 item 3): `cosim export SCENARIO --ssp FILE.ssp` writes an SSP 1.0 archive
that FMPy's reader validates against the SSP schemas, `cosim run FILE.ssp` runs it through our master to the
same response as `cosim run SCENARIO --fmu`, a third-party wheel FMU in other units runs in it (the unit
conversion from the SSD's units), and bad archives exit 2 naming the element."""

import json
import re
import subprocess
import sys
import zipfile

import numpy as np
import pytest
import yaml

from components.io.shipped import DATA_DIR
from cosim.analyses.ssp_export import export_ssp
from cosim.cli import main
from cosim.input.scenario import Scenario

from .conftest import REPO, SCENARIOS

sys.path.insert(0, str(REPO / "tests" / "fmu_sources" / "c_wheel"))
from build_c_wheel import build_c_wheel  # noqa: E402

#: the C wheel's variables (kN, mm/s, mm; tests/fmu_sources/c_wheel) by role
C_WHEEL_NAMES = {"force_longitudinal": "Fx", "force_lateral": "Fy", "force_normal": "Fz", "moment_spin": "Mz",
                 "velocity_longitudinal": "vx", "velocity_lateral": "vy", "velocity_normal": "vz",
                 "angular_velocity_spin": "wz", "displacement_normal": "uz"}
DURATION = "0.02"


def cosim(*args):
    return subprocess.run([sys.executable, "-m", "cosim.cli", *map(str, args)], cwd=REPO, capture_output=True,
                          text=True, timeout=600)


def run(target, out, *extra):
    r = cosim("run", target, "--duration", DURATION, "--out", out, "--quiet", "--no-plots", *extra)
    assert r.returncode == 0, r.stderr
    return json.loads((out / "summary.json").read_text()), np.load(out / "time_histories.npz")


@pytest.fixture(scope="module")
def case01(tmp_path_factory):
    """Case 1 exported (by the command), its SSP run and the scenario's own run of the FMUs, 20 ms each."""
    d = tmp_path_factory.mktemp("ssp")
    r = cosim("export", "case01", "--ssp", d / "case01.ssp", "--quiet")
    assert r.returncode == 0, r.stderr
    return {"ssp": d / "case01.ssp", "dir": d, "ssp_run": run(d / "case01.ssp", d / "ssp_run"),
            "fmu_run": run("case01", d / "fmu_run", "--fmu")}


def test_the_export_validates_against_the_ssp_schemas(case01):
    from fmpy.ssp.ssd import read_ssd

    ssd = read_ssd(str(case01["ssp"]), validate=True)        # raises on any schema error
    comps = {c.name: c.source for c in ssd.system.elements}
    assert comps == {r: f"resources/{r}.fmu" for r in ("wheel", "rail", "contact")}
    with zipfile.ZipFile(case01["ssp"]) as z:
        names = set(z.namelist())
        text = z.read("SystemStructure.ssd").decode()
    assert {"resources/parameters.ssv", "resources/scenario.yaml"} <= names
    # Newton's third law on the connections: the wheel gets -f (factor -1), the rail +f (no transformation)
    flips = re.findall(r'endElement="(\w+)" endConnector="(\w+)">\s*<ssc:LinearTransformation factor="([-.\d]+)"',
                       text)
    assert sorted(flips) == sorted(("wheel", f, "-1.0") for f in ("force_longitudinal", "force_lateral",
                                                                   "force_normal", "moment_spin"))


def test_the_ssp_reproduces_the_scenarios_run(case01):
    a, ya = case01["ssp_run"]
    b, yb = case01["fmu_run"]
    assert a["rms_velocity_m_s"].keys() == b["rms_velocity_m_s"].keys()
    for k, v in b["rms_velocity_m_s"].items():
        assert v > 0
        assert a["rms_velocity_m_s"][k] == pytest.approx(v, rel=1e-9, abs=0), k
    assert list(ya["names"]) == list(yb["names"])


def test_an_ssp_with_a_third_party_wheel_in_other_units_runs(case01, tmp_path):
    """The C wheel (kN, mm/s, its own names) in the wheel's place: the SSD carries its units and the tool (our
    master) converts; the response is Case 1's with our wheel FMU (an independent wheel, the same modes)."""
    fmu = build_c_wheel(DATA_DIR / "class158_wheel_right.yaml", tmp_path / "c")
    d = yaml.safe_load((SCENARIOS / "case01.yaml").read_text())
    d["wheel"].update({"fmu": str(fmu), "fmu_variables": C_WHEEL_NAMES, "fmu_parameters": {}})
    sc = Scenario.from_text(yaml.safe_dump(d, sort_keys=False), "third_party.yaml", SCENARIOS)
    export_ssp(sc, tmp_path / "c_wheel.ssp")
    with zipfile.ZipFile(tmp_path / "c_wheel.ssp") as z:
        text = z.read("SystemStructure.ssd").decode()
    assert '<ssd:Connector name="Fy" kind="input">\n            <ssc:Real unit="kN"/>' in text
    _, y = run(tmp_path / "c_wheel.ssp", tmp_path / "run")
    yb = case01["fmu_run"][1]["y"]
    scale = np.maximum(np.abs(yb).max(axis=0), 1e-300)
    assert np.max(np.abs(y["y"] - yb) / scale) < 1e-6


def _edited(src, dst, ssd=None, ssv=None, drop=(), add=None):
    """A copy of the SSP ``src`` with its SSD replaced by ``ssd(text)`` (its .ssv by ``ssv(text)``), entries
    ``drop`` left out, ``add`` added."""
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for info in zin.infolist():
            if info.filename in drop:
                continue
            data = zin.read(info)
            edit = {"SystemStructure.ssd": ssd, "resources/parameters.ssv": ssv}.get(info.filename)
            if edit is not None:
                data = edit(data.decode()).encode()
            zout.writestr(info.filename, data)
        for name, data in (add or {}).items():
            zout.writestr(name, data)
    return dst


def _rewire(text):
    """wheel.velocity_normal -> contact.wheel_velocity_normal now starts at wheel.displacement_normal (m, not m/s)."""
    old = 'startElement="wheel" startConnector="velocity_normal" endElement="contact"'
    assert old in text
    return text.replace(old, 'startElement="wheel" startConnector="displacement_normal" endElement="contact"')


BAD = {
    "connector renamed": (dict(ssd=lambda t: t.replace('<ssd:Connector name="velocity_lateral"',
                                                       '<ssd:Connector name="velocity_lat"', 1)),
                          ["Component 'wheel': Connector 'velocity_lat'", "no variable"]),
    "connection to no connector": (dict(ssd=lambda t: t.replace('endConnector="force_lateral"',
                                                                'endConnector="force_sideways"', 1)),
                                   ["Connection contact.force_lateral -> rail.force_sideways", "no connector"]),
    "fmu removed": (dict(drop=("resources/rail.fmu",)),
                    ["Component 'rail': source 'resources/rail.fmu'", "missing FMU"]),
    "unit changed": (dict(ssd=lambda t: t.replace('<ssd:Connector name="velocity_lateral" kind="output">\n'
                                                  '            <ssc:Real unit="m/s"/>',
                                                  '<ssd:Connector name="velocity_lateral" kind="output">\n'
                                                  '            <ssc:Real unit="N"/>', 1)),
                     ["Component 'wheel': Connector 'velocity_lateral'", "unit N", "m/s"]),
    "unit mismatch on a connection": (dict(ssd=_rewire), ["Connection wheel.displacement_normal -> "
                                                          "contact.wheel_velocity_normal", "unit mismatch"]),
    "parameter renamed": (dict(ssv=lambda t: t.replace('name="contact.mu0"', 'name="contact.mu_0"', 1)),
                          ["ParameterValues: contact.mu_0", "no variable"]),
    "parameter unit changed": (dict(ssv=lambda t: re.sub(r'(name="wheel.lateral_offset">\s*<ssv:Real value="[^"]*" '
                                                         r'unit=)"m"', r'\1"mm"', t, count=1)),
                               ["ParameterValues: wheel.lateral_offset", "unit mm", "in m"]),
    "component not named by its role": (dict(ssd=lambda t: t.replace('"rail"', '"track"')),
                                        ["Component 'track'", "named wheel, rail, contact"]),
    "malformed XML": (dict(ssd=lambda t: t[: len(t) // 2]), ["SystemStructure.ssd", "malformed XML"]),
    "schema error": (dict(ssd=lambda t: t.replace('kind="output"', 'kind="sideways"', 1)),
                     ["SystemStructure.ssd", "not a valid SSP 1.0 document", "kind", "sideways"]),
    "entry escaping": (dict(add={"../escape.txt": "x"}), ["'../escape.txt'", "escapes its folder"]),
}


@pytest.mark.parametrize("case", list(BAD), ids=list(BAD))
def test_bad_ssps_exit_2_naming_the_element(case01, tmp_path, capsys, case):
    edit, words = BAD[case]
    bad = _edited(case01["ssp"], tmp_path / "bad.ssp", **edit)
    rc = main(["run", str(bad), "--duration", "0.001", "--out", str(tmp_path / "out"), "--quiet"])
    err = capsys.readouterr().err
    assert rc == 2, err
    assert str(bad) in err
    for w in words:
        assert w in err, (w, err)
    assert not (tmp_path / "out" / "summary.json").exists()


def test_export_refuses_a_file_that_is_not_an_ssp(tmp_path, capsys):
    assert main(["export", "case01", "--ssp", str(tmp_path / "case01.zip")]) == 2
    assert "--ssp" in capsys.readouterr().err


@pytest.mark.parametrize("option,words", [(["--native"], "an SSP runs its FMUs"),
                                          (["--set", "contact.friction.mu0=0.4"], "export the scenario again")])
def test_options_that_do_not_apply_to_an_ssp_exit_2(case01, tmp_path, capsys, option, words):
    rc = main(["run", str(case01["ssp"]), "--duration", "0.001", "--out", str(tmp_path / "out"), *option])
    err = capsys.readouterr().err
    assert rc == 2 and option[0] in err and words in err, err
