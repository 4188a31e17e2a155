"""A loaded Scenario does not change; overrides give a new one; its wheel and rail are built once
(issue 22, item 2)."""

from __future__ import annotations

import collections
import dataclasses
import pickle
import shutil
from pathlib import Path

import numpy as np
import pytest

import components.structures.definitions as definitions
from components.io.errors import DefinitionError, InputError
from cosim.input.scenario import Scenario

from .conftest import SCENARIOS

DATA = Path(definitions.__file__).resolve().parent.parent / "data"
#: short runs: the counts, not the physics, are under test
SHORT = {"time_domain.duration_s": 0.02, "time_domain.spectrum.last_s": 0.01, "time_domain.spectrum.window_s": 0.005,
         "time_domain.initial_conditions": []}


def _single_mode_with_rail(tmp_path, **over):
    """The single-mode wheel on a one-mode rail of its own file (so that wheel and rail files differ)."""
    rail = tmp_path / "one_mode_rail.yaml"
    shutil.copy(DATA / "single_mode_wheel.yaml", rail)
    return Scenario.load(SCENARIOS / "single_mode_wheel_unstable.yaml",
                         {"wheel.damping_applies_to": "all", "rail.definition": str(rail), **SHORT, **over})


@pytest.fixture
def no_pictures(monkeypatch):
    """Figures are closed, not drawn (drawing is most of a short run's time on a busy machine)."""
    import matplotlib.pyplot as plt

    from cosim.output.results import ResultsFolder

    monkeypatch.setattr(ResultsFolder, "save_figure", lambda self, name, fig: plt.close(fig))


@pytest.fixture
def reads(monkeypatch):
    """How often each definition file is read (by its name), from now on."""
    counts = collections.Counter()
    original = definitions.read_text_file         # load_structure's read of the file (then parsed, or not)

    def counting(path):
        counts[Path(path).name] += 1
        return original(path)

    monkeypatch.setattr(definitions, "read_text_file", counting)
    return counts


def _same(a, b):
    assert type(a) is type(b)
    omega = 2 * np.pi * np.array([50.0, 90.2, 400.0])
    assert np.array_equal(a.mobility(omega), b.mobility(omega))


def test_a_loaded_scenario_cannot_be_changed():
    sc = Scenario.load(SCENARIOS / "twin_disc_dry.yaml")
    for name, value in (("title", "other"), ("data", {}), ("path", None), ("text", ""), ("settings", None),
                        ("_doc", None), ("wheel", None), ("extra", 1)):
        with pytest.raises(dataclasses.FrozenInstanceError):
            setattr(sc, name, value)
    with pytest.raises(dataclasses.FrozenInstanceError):
        sc.contact.friction.mu0 = 0.1               # the typed records too
    with pytest.raises(dataclasses.FrozenInstanceError):
        del sc.path
    assert sc.contact.friction.mu0 == 0.3 and sc.title.startswith("Twin-disc")


def test_an_override_gives_a_new_scenario_and_leaves_the_old_one_unchanged():
    sc = Scenario.load(SCENARIOS / "twin_disc_dry.yaml")
    data, document, text = repr(sc.data), repr(sc.document), sc.text
    damping = sc.wheel_structure().damping_ratio.copy()
    new = sc.with_overrides({"contact.friction.mu0": 0.2, "wheel.damping_factor": 3.0})
    assert new is not sc and new.contact.friction.mu0 == 0.2 and new.document["contact"]["friction"]["mu0"] == 0.2
    assert sc.contact.friction.mu0 == 0.3 and sc.wheel.damping_factor == 1.0
    assert (repr(sc.data), repr(sc.document), sc.text) == (data, document, text)
    assert np.array_equal(sc.wheel_structure().damping_ratio, damping)          # the old wheel is kept ...
    assert not np.array_equal(new.wheel_structure().damping_ratio, damping)     # ... the new one is damped


def test_a_variant_is_a_new_scenario():
    sc = Scenario.load(SCENARIOS / "case12.yaml")
    v = sc.variant("damping_x10")
    assert v.wheel.damping_factor == 10.0 and sc.wheel.damping_factor == 1.0 and sc.wheel.damping_cap is None
    flexible = np.array(sc.wheel_structure().kinds) == "flexible"
    before = sc.wheel_structure().damping_ratio.copy()
    assert np.all(v.wheel_structure().damping_ratio[flexible] >= before[flexible])
    assert np.any(v.wheel_structure().damping_ratio[flexible] > before[flexible])
    assert np.array_equal(sc.wheel_structure().damping_ratio, before)


def test_an_override_of_a_definition_builds_the_new_structure(tmp_path):
    sc = Scenario.load(SCENARIOS / "twin_disc_dry.yaml")
    assert sc.wheel_structure().name == "twin_disc_wheel_adjusted"
    other = sc.with_overrides({"wheel.definition": "twin_disc_wheel_original.yaml", "rail.definition": None})
    assert other.wheel_structure().name == "twin_disc_wheel_original" and other.rail_structure() is None
    assert sc.wheel_structure().name == "twin_disc_wheel_adjusted" and sc.rail_structure() is not None
    # a definition file changed on disk since the scenario was loaded is read again, not taken from the cache
    mine = tmp_path / "wheel.yaml"
    shutil.copy(DATA / "twin_disc_wheel_adjusted.yaml", mine)
    sc = sc.with_overrides({"wheel.definition": str(mine)})
    f0 = sc.wheel_structure().frequency_hz[0]
    mine.write_text(mine.read_text().replace("name: twin_disc_wheel_adjusted", "name: edited"))
    assert sc.with_overrides({"contact.friction.mu0": 0.2}).wheel_structure().name == "edited"
    assert sc.wheel_structure().name == "twin_disc_wheel_adjusted" and sc.wheel_structure().frequency_hz[0] == f0


def test_a_bad_definition_in_an_override_is_named_as_before(tmp_path):
    bad = tmp_path / "bad_wheel.yaml"
    bad.write_text((DATA / "single_mode_wheel.yaml").read_text().replace("modal_mass_kg: 298.3", "modal_mass_kg: -1"))
    sc = Scenario.load(SCENARIOS / "single_mode_wheel_unstable.yaml")
    with pytest.raises(DefinitionError) as direct:
        definitions.load_structure(bad)
    with pytest.raises(DefinitionError) as e:
        sc.with_overrides({"wheel.definition": str(bad)})
    assert str(e.value) == str(direct.value) and str(e.value).startswith(f"{bad}:")
    assert "modes[0].modal_mass_kg" in str(e.value)
    with pytest.raises(InputError) as e:
        sc.with_overrides({"wheel.definition": "no_such_wheel.yaml"})
    assert "single_mode_wheel_unstable.yaml:" in str(e.value)
    assert "wheel.definition: definition file not found: no_such_wheel.yaml" in str(e.value)
    assert sc.wheel_structure().modal_mass_kg[0] == 298.3


def test_run_mitigation_reads_the_wheel_and_rail_definitions_once(tmp_path, reads, monkeypatch, no_pictures):
    """Every lever value is a new Scenario; its wheel and rail come from the one reading of the files
    (before: about 60 readings of the wheel's file
    and 50 of the rail's on this run)."""
    import cosim.studies.mitigation as mitigation

    monkeypatch.setattr(mitigation, "TOLERANCE", 0.05)        # a short bisection
    sc = _single_mode_with_rail(tmp_path)
    assert reads == {"single_mode_wheel.yaml": 1, "one_mode_rail.yaml": 1}
    s = mitigation.run_mitigation(sc, "falling_ratio", tmp_path / "mitigate", value_range=(0.0, 0.1), quiet=True)
    assert s["threshold"] is not None and "time_domain_confirmation" in s          # both domains ran
    assert s["n_evaluations"] > 13
    assert reads == {"single_mode_wheel.yaml": 1, "one_mode_rail.yaml": 1}


def test_a_stability_and_time_domain_run_read_the_definitions_once(tmp_path, reads, no_pictures):
    from cosim.analyses.stability import run_stability
    from cosim.analyses.time_domain import run_time_domain

    sc = _single_mode_with_rail(tmp_path)
    run_stability(sc, tmp_path / "stability", plots=False)
    run_time_domain(sc, tmp_path / "run", blocks="native", quiet=True, plots=False)
    assert reads == {"single_mode_wheel.yaml": 1, "one_mode_rail.yaml": 1}


@pytest.mark.parametrize("built_before", [False, True])
def test_a_pickled_scenario_gives_the_same_structures_without_the_files(tmp_path, reads, monkeypatch, built_before):
    sc = _single_mode_with_rail(tmp_path, **{"wheel.damping_factor": 2.0, "rail.contact_position_m.lateral": 0.01})
    if built_before:
        sc.wheel_structure(), sc.rail_structure()
    copy = pickle.loads(pickle.dumps(sc))

    def no_files(path):
        raise AssertionError(f"read {path}")

    monkeypatch.setattr(definitions, "read_yaml", no_files)     # a worker without the client's files
    assert copy == sc and copy is not sc and copy.settings == sc.settings
    _same(copy.wheel_structure(), sc.wheel_structure())
    _same(copy.rail_structure(), sc.rail_structure())
    assert np.array_equal(copy.wheel_structure().damping_ratio, sc.wheel_structure().damping_ratio)
    with pytest.raises(dataclasses.FrozenInstanceError):
        copy.data = {}
