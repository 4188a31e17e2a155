"""Caches keyed by content and private (issue 29, items 1 and 2): built FMUs, the cache folder,
numba's compiled kernels, the study workers' file cache and resumed study cases."""

from __future__ import annotations

import os
import shutil
import stat
import subprocess
import sys
import tempfile
import time
import warnings
import zipfile
from pathlib import Path

import numpy as np
import pytest

from components.io.shipped import DATA_DIR
from cosim.input.scenario import Scenario

from .conftest import REPO, SCENARIOS


def _definition_in(fmu: Path) -> bytes:
    with zipfile.ZipFile(fmu) as z:
        return z.read("resources/definition.yaml")


@pytest.fixture(scope="module")
def two_wheels(tmp_path_factory):
    """Two different wheels both named w2.yaml, in folders A and B, each with a case01 scenario
    using it; and a private FMU cache folder."""
    root = tmp_path_factory.mktemp("two_wheels")
    text = (SCENARIOS / "case01.yaml").read_text().replace("definition: class158_wheel_right.yaml",
                                                           "definition: w2.yaml")
    out = {"cache": root / "cache"}
    for name, src in (("A", "class158_wheel_right.yaml"), ("B", "twin_disc_wheel_adjusted.yaml")):
        (root / name).mkdir()
        shutil.copy(DATA_DIR / src, root / name / "w2.yaml")
        (root / name / "s.yaml").write_text(text)
        out[name] = root / name
    return out


def _wheel_fmu(folder: Path, cache: Path) -> Path:
    from fmus.builder import build_scenario_fmus

    return build_scenario_fmus(Scenario.load(folder / "s.yaml"), out_dir=cache, roles=("wheel",))["wheel"]


def test_two_definitions_of_one_name_give_two_fmus_each_with_its_own_physics(two_wheels):
    """The old cache, keyed by the file's name and date, gave B the FMU of A (A's 1099.5 Hz for B's 30 Hz)."""
    from cosim.master.assembly import loop_system, native_system
    from cosim.master.integrators import RK4
    from cosim.master.manipulators import ForcePulse
    from cosim.master.observers import Recorder

    fa = _wheel_fmu(two_wheels["A"], two_wheels["cache"])
    fb = _wheel_fmu(two_wheels["B"], two_wheels["cache"])
    assert fa != fb
    assert _definition_in(fa) == (two_wheels["A"] / "w2.yaml").read_bytes()
    assert _definition_in(fb) == (two_wheels["B"] / "w2.yaml").read_bytes()
    assert _wheel_fmu(two_wheels["A"], two_wheels["cache"]) == fa          # reused, both still there
    # B's FMU run is B's native run (the wheel's lateral velocity after a short pulse): B's wheel, not A's
    kinds = {"wheel": "fmu", "rail": "native", "contact": "native"}
    v = {}
    for name, fmu in (("A", fa), ("B", fb)):
        sc = Scenario.load(two_wheels[name] / "s.yaml")
        for kind, s in (("fmu", loop_system(sc, kinds, {"wheel": fmu})), ("native", native_system(sc))):
            rec = Recorder()
            RK4(1e-5).run(s, s.initial_states(), 0.0, 0.002, 5e-5, [rec],
                          [ForcePulse("wheel.force_lateral", 100.0, 0.0, 1e-4)])
            s.terminate()
            v[name, kind] = rec.result()[1][:, s.signal_index("wheel.velocity_lateral")]
    scale = np.max(np.abs(v["B", "native"]))
    assert np.max(np.abs(v["B", "fmu"] - v["B", "native"])) < 1e-9 * scale
    assert np.max(np.abs(v["A", "fmu"] - v["A", "native"])) < 1e-9 * np.max(np.abs(v["A", "native"]))
    assert np.max(np.abs(v["A", "native"] - v["B", "native"])) > 0.1 * scale        # two different wheels


def test_a_one_byte_change_of_a_definition_rebuilds_even_with_its_old_date(two_wheels):
    wheel = two_wheels["B"] / "w2.yaml"
    before = _wheel_fmu(two_wheels["B"], two_wheels["cache"])
    st = wheel.stat()
    original = wheel.read_bytes()
    changed = original.replace(b"damping_ratio: 0.", b"damping_ratio: 0.0", 1)   # a 10 times smaller ratio
    assert changed != original and len(changed) == len(original) + 1
    try:
        wheel.write_bytes(changed)
        os.utime(wheel, ns=(st.st_atime_ns, st.st_mtime_ns))       # as restored from a backup: the old date
        after = _wheel_fmu(two_wheels["B"], two_wheels["cache"])
        assert _definition_in(after) == changed
        assert after != before
    finally:
        wheel.write_bytes(original)
    assert _wheel_fmu(two_wheels["B"], two_wheels["cache"]) == before


@pytest.mark.parametrize("manifest", ["kept", "removed"])
def test_a_planted_fmu_in_the_cache_is_never_loaded(two_wheels, manifest):
    """A file put where the cache keeps B's FMU (A's FMU, dated in the future), with the manifest of
    the real one (wrong SHA-256) or none: rebuilt with a warning, not returned."""
    fb = _wheel_fmu(two_wheels["B"], two_wheels["cache"])
    fa = _wheel_fmu(two_wheels["A"], two_wheels["cache"])
    shutil.copy(fa, fb)
    future = time.time() + 86400
    os.utime(fb, (future, future))
    if manifest == "removed":
        fb.with_name(fb.name + ".json").unlink(missing_ok=True)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        again = _wheel_fmu(two_wheels["B"], two_wheels["cache"])
    assert _definition_in(again) == (two_wheels["B"] / "w2.yaml").read_bytes()
    assert any("not loaded" in str(w.message) and str(fb) in str(w.message) for w in caught)


def test_the_builds_go_to_the_user_cache_folder_not_the_package(tmp_path, monkeypatch):
    from fmus import builder

    monkeypatch.setenv("COSIM_CACHE_DIR", str(tmp_path / "c"))
    monkeypatch.delenv("COSIM_FMU_BUILD_DIR", raising=False)
    assert builder.build_dir() == tmp_path / "c" / "fmus"
    assert stat.S_IMODE((tmp_path / "c").stat().st_mode) == 0o700
    monkeypatch.setenv("COSIM_FMU_BUILD_DIR", str(tmp_path / "w"))      # a study worker's own folder
    assert builder.build_dir() == tmp_path / "w"


@pytest.mark.parametrize("fault, words", [
    ("group-writable", "writable by its group or by others (mode 0775)"),
    ("world-writable", "writable by its group or by others (mode 0777)"),
    ("another user's", "is owned by user id"),
    ("a symbolic link", "is a symbolic link"),
])
def test_an_unsafe_cache_folder_is_refused_naming_it(tmp_path, monkeypatch, fault, words):
    from components.io import cache
    from fmus import builder

    folder = tmp_path / "cache"
    folder.mkdir(mode=0o700)
    if fault == "group-writable":
        folder.chmod(0o775)
    elif fault == "world-writable":
        folder.chmod(0o777)
    elif fault == "another user's":
        monkeypatch.setattr(cache, "_current_uid", lambda: os.geteuid() + 1)
    else:
        (tmp_path / "real").mkdir(mode=0o700)
        folder.rmdir()
        folder.symlink_to(tmp_path / "real")
    monkeypatch.setenv("COSIM_CACHE_DIR", str(folder))
    monkeypatch.delenv("COSIM_FMU_BUILD_DIR", raising=False)
    with pytest.raises(cache.CacheFolderError) as e:
        builder.build_dir()
    assert str(folder) in str(e.value) and words in str(e.value) and "COSIM_CACHE_DIR" in str(e.value)
    monkeypatch.setenv("COSIM_FMU_BUILD_DIR", str(folder))             # the FMU folder's override: the same check
    with pytest.raises(cache.CacheFolderError, match=words.replace("(", r"\(").replace(")", r"\)")):
        builder.build_dir()


def test_the_command_line_refuses_an_unsafe_cache_folder_with_exit_2(tmp_path):
    folder = tmp_path / "shared-cache"
    folder.mkdir()
    folder.chmod(0o777)
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "COSIM_FMU_BUILD_DIR")}
    env.update(COSIM_CACHE_DIR=str(folder), PYTHONPATH=str(REPO))
    r = subprocess.run([sys.executable, "-m", "cosim.cli", "scenarios"], capture_output=True, text=True, env=env,
                       timeout=300, cwd=tmp_path)
    assert r.returncode == 2, r.stdout + r.stderr
    assert str(folder) in r.stderr and "mode 0777" in r.stderr and "Traceback" not in r.stderr
    assert list(folder.iterdir()) == []                                 # nothing was cached there


def test_numba_caches_in_the_user_cache_folder_keyed_by_the_sources(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env.update(COSIM_CACHE_DIR=str(tmp_path / "c"), PYTHONPATH=str(REPO))
    code = ("import os, components.contact.hertz as h; from components.io.cache import source_key; "
            "h.semi_axes_at_load(1.0, 2.0, 1.0, 8.0); print(os.environ['NUMBA_CACHE_DIR'], source_key())")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=300,
                       cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    folder, key = r.stdout.split()
    assert Path(folder) == tmp_path / "c" / "numba" / key
    assert list(Path(folder).rglob("*hertz*.nbi")) and list(Path(folder).rglob("*hertz*.nbc"))
    assert stat.S_IMODE((tmp_path / "c" / "numba").stat().st_mode) == 0o700


def test_the_source_key_changes_with_one_byte_of_a_source(tmp_path):
    from components.io.cache import source_key

    for pkg in ("components", "cosim"):
        shutil.copytree(REPO / pkg, tmp_path / pkg, ignore=shutil.ignore_patterns("__pycache__", "data"))
    k = source_key(root=tmp_path)
    with open(tmp_path / "cosim" / "master" / "compiled_rk4.py", "a") as fh:
        fh.write(" ")
    assert source_key(root=tmp_path) != k


# ---- the study workers ----------------------------------------------------------------------------
def test_the_worker_folder_is_private_and_unpredictable():
    from cosim.studies import executor

    files = executor._worker_folder("files")
    root = files.parent
    assert root != Path(tempfile.gettempdir()) / f"cosim-worker-{os.getpid()}"
    for p in (root, files):
        st = os.lstat(p)
        assert stat.S_ISDIR(st.st_mode) and stat.S_IMODE(st.st_mode) == 0o700 and st.st_uid == os.geteuid()


def test_a_tampered_cached_worker_file_is_never_used():
    from cosim.studies import executor

    content = (DATA_DIR / "single_mode_wheel.yaml").read_bytes()
    digest = executor.sha256(content)
    files, blobs = {"wheel.definition": (digest, "w.yaml")}, {digest: content}
    path = executor._materialise(files, blobs)["wheel.definition"]
    assert path.read_bytes() == content
    path.write_bytes(content.replace(b"frequency_hz:", b"frequency_hz: 1", 1))        # planted or damaged
    again = executor._materialise(files, blobs)["wheel.definition"]
    assert again.read_bytes() == content
    again.write_bytes(b"planted")
    with pytest.raises(RuntimeError, match="SHA-256"):                   # and data that is not its key: refused
        executor._materialise(files, {digest: content + b"#"})


def test_a_resumed_case_whose_files_changed_is_run_again(tmp_path):
    """done.json's key says the inputs are the same; the case's files must be those written too."""
    from cosim.studies.executor import completed, write_case

    folder = tmp_path / "cases" / "c1"
    result = {"row": {"status": "complete", "reason": None, "x": 1}, "files": {"summary.json": b'{"a": 1}\n'}}
    write_case(folder, result, "k1")
    assert completed(folder, "k1")["x"] == 1 and completed(folder, "k2") is None
    (folder / "summary.json").write_text('{"a": 2}\n')
    assert completed(folder, "k1") is None
    write_case(folder, result, "k1")
    (folder / "summary.json").unlink()
    assert completed(folder, "k1") is None


def test_the_resume_key_covers_the_content_of_shipped_definitions(tmp_path, monkeypatch):
    """A case on a shipped wheel, computed with other shipped data (another version), is not reused."""
    from cosim.studies import executor

    base = SCENARIOS / "case01.yaml"
    task, blobs = executor.scenario_task("c", base, {}, ["stability"])
    assert blobs == {}                                           # shipped: not sent, but its content keys
    data = tmp_path / "data"
    shutil.copytree(DATA_DIR, data)
    p = data / "class158_wheel_right.yaml"
    p.write_bytes(p.read_bytes().replace(b"frequency_hz: ", b"frequency_hz: 1", 1))
    real = executor.shipped_data_key
    assert real(data) != real(DATA_DIR)
    monkeypatch.setattr(executor, "shipped_data_key", lambda folder=None: real(data))
    other, _ = executor.scenario_task("c", base, {}, ["stability"])
    assert other.key != task.key


def test_two_processes_building_one_key_at_once_get_one_good_fmu(tmp_path):
    from fmus.builder import fmu_key, verify_cached

    env = {**os.environ, "PYTHONPATH": str(REPO)}
    code = f"from fmus.builder import cached_fmu; print(cached_fmu('contact', None, {str(tmp_path / 'c')!r}))"
    procs = [subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              text=True, env=env) for _ in range(2)]
    outs = [p.communicate(timeout=600) for p in procs]
    assert [p.returncode for p in procs] == [0, 0], outs
    paths = {Path(o.strip()) for o, _ in outs}
    assert len(paths) == 1
    assert verify_cached(paths.pop(), fmu_key("contact")) is None
    assert not [p for p in (tmp_path / "c").iterdir() if p.name.endswith(".part")]


def test_the_patch_table_is_cached_by_content_and_rebuilt_when_its_file_is_not_one(tmp_path, monkeypatch):
    """The non-Hertzian curving's patch table (cosim/analyses/patch_table_cache.py): built once, then read
    back equal from the private cache; another inclination, profile or load is another table; a file
    that is damaged or names another key is rebuilt, never used. The build is a stand-in here (the real
    one takes ~30 s; tests/test_curving_patches.py tests it)."""
    import numpy as np

    import cosim.analyses.patch_table_cache as ptc
    from components.curving.patch_table import PatchTable
    from cosim.input.curving import load_curving
    from tests.conftest import SCENARIOS

    monkeypatch.setenv("COSIM_CACHE_DIR", str(tmp_path / "c"))
    builds = []

    def build(geometry, load, shear_modulus, poisson):
        builds.append(load)
        shifts = np.linspace(-0.01, 0.01, 5)
        return PatchTable(shifts, np.array([0.0, 0.01]), {"roll_angle": shifts * load,
                                                          "left_share": np.ones((2, 2, 5))}, load)

    monkeypatch.setattr(PatchTable, "build", staticmethod(build))
    cur = load_curving(SCENARIOS / "curving_R150_V6.yaml")
    first, reused = ptc.cached_patch_table(cur, None, 0.42, 6e4, 8.1e10, 0.3)
    again, reused_again = ptc.cached_patch_table(cur, None, 0.42, 6e4, 8.1e10, 0.3)
    assert (reused, reused_again, builds) == (False, True, [6e4])
    assert again.reference_load == 6e4 and set(again.data) == {"roll_angle", "left_share"}
    np.testing.assert_array_equal(again.data["roll_angle"], first.data["roll_angle"])
    np.testing.assert_array_equal(again.yaw, first.yaw)
    folder = tmp_path / "c" / "patch_tables"
    assert oct(folder.stat().st_mode & 0o777) == "0o700" and len(list(folder.glob("*.npz"))) == 1
    # other inputs, other tables
    steeper = load_curving(SCENARIOS / "curving_R150_V6.yaml", {"track.rail_inclination": 40.0})
    worn = load_curving(SCENARIOS / "curving_R150_V6_worn.yaml")
    keys = {ptc.table_key(c, 0.42, load, 8.1e10, 0.3) for c, load in ((cur, 6e4), (steeper, 6e4), (worn, 6e4),
                                                                       (cur, 5e4))}
    assert len(keys) == 4
    # a damaged file, and a file that names another key, are rebuilt
    path = next(folder.glob("*.npz"))
    path.write_bytes(path.read_bytes()[:100])
    assert ptc.cached_patch_table(cur, None, 0.42, 6e4, 8.1e10, 0.3)[1] is False and len(builds) == 2
    other = folder / f"{ptc.table_key(cur, 0.42, 5e4, 8.1e10, 0.3)}.npz"
    other.write_bytes(path.read_bytes())           # the 6e4 table under the 5e4 key
    assert ptc.cached_patch_table(cur, None, 0.42, 5e4, 8.1e10, 0.3)[1] is False and builds[-1] == 5e4
    assert not list(folder.glob("*.part"))


def test_the_hertz_contact_table_is_cached_by_its_inputs_and_read_back_whole(tmp_path, monkeypatch):
    """The Hertz path's contact table (cosim/analyses/patch_table_cache.py, contact_tables/): built once, read
    back with every array equal and interpolating alike; another grid or inclination is another table."""
    from components.curving.wheelset import ContactTable
    from components.geometry.contact_geometry import ContactGeometry, TrackGeometry
    from cosim.analyses import patch_table_cache as ptc
    from cosim.input.curving import load_curving
    from tests.conftest import SCENARIOS

    monkeypatch.setenv("COSIM_CACHE_DIR", str(tmp_path / "c"))
    cur = load_curving(SCENARIOS / "curving_R150_V6.yaml")
    cg = ContactGeometry(TrackGeometry(rail_inclination=1 / 20, nominal_rolling_radius=0.42))
    grid = {"max_shift": 0.004, "step": 1e-3, "fine_zone": None}
    first, reused = ptc.cached_contact_table(cur, cg, 0.42, **grid)
    again, reused_again = ptc.cached_contact_table(cur, cg, 0.42, **grid)
    assert (reused, reused_again) == (False, True) and isinstance(again, ContactTable)
    assert set(again.data) == set(first.data) and again.reference_load == first.reference_load
    for k in first.data:
        np.testing.assert_array_equal(again.data[k], first.data[k])
    assert again.at(1.7e-3) == first.at(1.7e-3)
    folder = tmp_path / "c" / "contact_tables"
    assert oct(folder.stat().st_mode & 0o777) == "0o700" and len(list(folder.glob("*.npz"))) == 1
    assert ptc.cached_contact_table(cur, cg, 0.42, **{**grid, "step": 2e-3})[1] is False
    steeper = load_curving(SCENARIOS / "curving_R150_V6.yaml", {"track.rail_inclination": 40.0})
    assert ptc.cached_contact_table(steeper, cg, 0.42, **grid)[1] is False
    assert len(list(folder.glob("*.npz"))) == 3


def test_a_definition_parsed_once_in_a_process_is_read_again_when_its_content_changes(tmp_path):
    """load_structure keeps what it parsed keyed by the file's content: the same text is not parsed again, an edit
    is seen even with the old date and size (a one-character change), and a caller's copy changed in place does
    not change what the next caller gets."""
    from components.structures.definitions import load_structure

    wheel = tmp_path / "w.yaml"
    text = (DATA_DIR / "class158_wheel_right.yaml").read_text()
    wheel.write_text(text)
    first = load_structure(wheel)
    first.frequency_hz[:] = 0.0                       # a caller that scribbles on its copy
    again = load_structure(wheel)
    assert again.frequency_hz.min() > 0 and again is not first
    st = wheel.stat()
    i = text.index("damping_ratio: 0.") + len("damping_ratio: 0.")
    edited = text[:i] + ("1" if text[i] != "1" else "2") + text[i + 1:]           # same length
    wheel.write_text(edited)
    os.utime(wheel, ns=(st.st_atime_ns, st.st_mtime_ns))
    changed = load_structure(wheel)
    assert not np.array_equal(changed.damping_ratio, again.damping_ratio)
