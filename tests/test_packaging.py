"""The project as a new user gets it: declared dependencies only, an installed (not editable)
package that runs from any folder without the checkout or ../shared, and lint."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import venv
import zipfile
from pathlib import Path

import pytest

from .conftest import REPO, SHARED

BIN = Path(sys.executable).parent


def _tool(name: str) -> str:
    exe = BIN / name
    if not exe.exists():
        found = shutil.which(name)
        if found is None:
            pytest.fail(f"{name} is in the test extra but not installed: pip install -e '.[test]'")
        return found
    return str(exe)


def test_every_import_of_the_package_is_a_declared_dependency():
    r = subprocess.run([_tool("deptry"), "--no-ansi", "."], cwd=REPO, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr


def test_every_import_of_the_tests_is_declared():
    first_party = "components,cosim,fmus,scenarios,tests,build_c_wheel,build_c_fmus"
    r = subprocess.run([_tool("deptry"), "--no-ansi", "tests", "--optional-dependencies-dev-groups", "",
                        "--ignore", "DEP002", "--known-first-party", first_party],
                       cwd=REPO, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr


def test_the_dependency_check_catches_an_undeclared_import(tmp_path):
    """The configuration in pyproject.toml does not hide a missing dependency (e.g. one only a
    developer's machine has), nor a test-only one imported by the package."""
    shutil.copy(REPO / "pyproject.toml", tmp_path / "pyproject.toml")
    for pkg in ("components", "cosim", "fmus", "scenarios"):
        (tmp_path / pkg).mkdir()
        (tmp_path / pkg / "__init__.py").write_text("")
    (tmp_path / "cosim" / "uses.py").write_text(
        "import dask\nimport fmpy\nimport matplotlib\nimport numba\nimport numpy\nimport pythonfmu3\nimport scipy\n"
        "import yaml\nimport requests\nimport hypothesis\n")
    r = subprocess.run([_tool("deptry"), "--no-ansi", "."], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert r.returncode == 1
    assert "DEP001 'requests' imported but missing" in r.stdout + r.stderr
    assert "DEP004 'hypothesis' imported but declared as a dev dependency" in r.stdout + r.stderr


def test_ruff_is_clean():
    r = subprocess.run([_tool("ruff"), "check", "."], cwd=REPO, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr


def test_no_dead_code():
    """vulture at its default confidence (60 %: unused functions, methods, classes, attributes,
    variables) finds nothing in the package folders but what tests/vulture_whitelist.py lists, each
    name with who uses it. At 80 % or more it would only see unused imports and arguments."""
    r = subprocess.run([_tool("vulture"), "components", "cosim", "fmus", "scenarios", "tests/vulture_whitelist.py",
                        "--min-confidence", "60"], cwd=REPO, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr


def test_the_layers_hold():
    """pyproject.toml's import-linter contracts: cosim's layers import only downwards, components
    knows no cosim or FMI, the frequency domain no master or FMI, nothing imports the FMU scripts."""
    r = subprocess.run([_tool("lint-imports"), "--no-cache"], cwd=REPO, capture_output=True, text=True, timeout=300,
                       env={**os.environ, "PYTHONPATH": str(REPO)})
    assert r.returncode == 0, r.stdout + r.stderr
    assert "broken" in r.stdout and "0 broken" in r.stdout


@pytest.mark.parametrize("module, line", [
    ("cosim/input/scenario.py", "from cosim.analyses import time_domain"),        # input -> analyses
    ("cosim/frequency/loop.py", "from cosim.master import fmu_block"),             # frequency -> master
    ("components/structures/modal.py", "import cosim.output.results"),                        # physics -> cosim
])
def test_the_layer_check_catches_an_import_against_the_layers(tmp_path, module, line):
    for pkg in ("components", "cosim", "fmus", "scenarios"):
        shutil.copytree(REPO / pkg, tmp_path / pkg, ignore=shutil.ignore_patterns("__pycache__", "*.fmu"))
    shutil.copy(REPO / "pyproject.toml", tmp_path / "pyproject.toml")
    with open(tmp_path / module, "a") as fh:
        fh.write(f"\n{line}  # noqa\n")
    r = subprocess.run([_tool("lint-imports"), "--no-cache"], cwd=tmp_path, capture_output=True, text=True,
                       timeout=300, env={**os.environ, "PYTHONPATH": str(tmp_path)})
    assert r.returncode == 1, r.stdout + r.stderr
    assert "BROKEN" in r.stdout.upper()


def _hide_checkout(cmd: list[str], also=()) -> list[str]:
    """``cmd`` inside a private mount namespace with empty tmpfs over the checkout and ../shared (and
    the folders ``also``), as on a machine that has neither; unchanged where unshare is not permitted."""
    probe = subprocess.run(["unshare", "-m", "true"], capture_output=True)
    if probe.returncode != 0:
        return cmd
    hide = [str(REPO)] + ([str(SHARED)] if SHARED.exists() else []) + [str(p) for p in also]
    mounts = " && ".join(f"mount -t tmpfs none '{p}'" for p in hide)
    quoted = " ".join(f"'{c}'" for c in cmd)
    return ["unshare", "-m", "sh", "-c", f"{mounts} && test -z \"$(ls -A '{REPO}')\" && exec {quoted}"]


def _new_user_env(root: Path) -> dict:
    """A new user's shell with the venv ``root``/venv active and the user cache in ``root``/user-cache."""
    bindir = root / "venv" / "bin"
    env = {k: v for k, v in os.environ.items()
           if k not in ("PYTHONPATH", "VIRTUAL_ENV", "NUMBA_CACHE_DIR", "COSIM_CACHE_DIR", "COSIM_FMU_BUILD_DIR",
                        "PYTHONDONTWRITEBYTECODE")}                     # as a new user's shell
    env.update(VIRTUAL_ENV=str(root / "venv"), PATH=f"{bindir}{os.pathsep}{env.get('PATH', '')}",
               XDG_CACHE_HOME=str(root / "user-cache"), MPLBACKEND="Agg")
    return env


@pytest.fixture(scope="module")
def new_user(tmp_path_factory):
    """The README's first step, `pip install .`, in a new venv from a fresh copy of the checkout, with
    the files pip installed (its RECORD). One install of the declared dependencies (pip's cache makes
    it about a minute) for the installed-package tests and the README test, which runs last in this
    file and then makes the venv editable (``state``: the installed tests make their own venv if so)."""
    root = tmp_path_factory.mktemp("new_user")
    clone = root / "clone"
    shutil.copytree(REPO, clone, ignore=shutil.ignore_patterns(
        ".git", "__pycache__", "*.egg-info", "build", "results", ".pytest_cache", ".ruff_cache", ".hypothesis", "*.fmu",
        "*.nbi", "*.nbc"))
    venv.create(root / "venv", with_pip=True)
    bindir = root / "venv" / "bin"
    py = str(bindir / "python")
    env = _new_user_env(root)
    r = subprocess.run([py, "-m", "pip", "install", "-q", "--disable-pip-version-check", "."], cwd=clone, env=env,
                       capture_output=True, text=True, timeout=1800)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    site = Path(subprocess.run([py, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"], env=env,
                               capture_output=True, text=True, check=True).stdout.strip())
    record = next(site.glob("curve_squeal_cosim-*.dist-info")) / "RECORD"
    work = root / "elsewhere"
    work.mkdir()
    return {"root": root, "clone": clone, "bindir": bindir, "python": py, "cosim": str(bindir / "cosim"),
            "site": site, "record": {row.split(",")[0] for row in record.read_text().splitlines() if row},
            "work": work, "hide": [clone], "state": {"editable": False}}


@pytest.fixture(scope="module")
def installed(new_user, tmp_path_factory):
    """This checkout installed (not editable) with its declared dependencies into a new virtual
    environment: the README test's venv while it is not yet editable, else a venv of its own."""
    if not new_user["state"]["editable"]:
        return new_user
    root = tmp_path_factory.mktemp("installed")
    r = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(root / "dist"), str(REPO)],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    wheel = next((root / "dist").glob("curve_squeal_cosim-*.whl"))
    venv.create(root / "venv", with_pip=True)
    py = root / "venv" / "bin" / "python"
    r = subprocess.run([str(py), "-m", "pip", "install", "-q", "--disable-pip-version-check", str(wheel)],
                       capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    work = root / "elsewhere"
    work.mkdir()
    return {"cosim": str(root / "venv" / "bin" / "cosim"), "python": str(py), "work": work, "hide": []}


def _run_installed(installed, *args, timeout=600):
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    env["MPLBACKEND"] = "Agg"
    return subprocess.run(_hide_checkout([installed["cosim"], *args], installed["hide"]), cwd=installed["work"],
                          capture_output=True, text=True, timeout=timeout, env=env)


def test_installed_package_lives_outside_the_checkout(installed):
    r = subprocess.run([installed["python"], "-c", "import components, cosim, fmus, scenarios; "
                        "print(components.__file__, cosim.__file__, fmus.__file__, scenarios.__file__)"],
                       cwd=installed["work"], capture_output=True, text=True,
                       env={k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")})
    assert r.returncode == 0, r.stderr
    for f in r.stdout.split():
        assert "site-packages" in f and not f.startswith(str(REPO)), f


def test_installed_cosim_runs_a_shipped_scenario_by_name_from_any_folder(installed):
    r = _run_installed(installed, "scenarios")
    assert r.returncode == 0, r.stderr
    assert "case01" in r.stdout and "bogie_squeal_class158" in r.stdout
    r = _run_installed(installed, "stability", "case01", "--out", "stab", "--no-plots", "--quiet")
    assert r.returncode == 0, r.stdout + r.stderr
    s = json.loads((installed["work"] / "stab" / "summary.json").read_text())
    assert s["nyquist_unstable_count"] > 0
    # the FMUs are built from the installed package (its components, its data) and run
    r = _run_installed(installed, "run", "case01", "--duration", "0.01", "--out", "run", "--quiet")
    assert r.returncode == 0, r.stdout + r.stderr
    s = json.loads((installed["work"] / "run" / "summary.json").read_text())
    assert s["complete"] and s["blocks"] == "fmu"
    assert (installed["work"] / "run" / "report.html").exists()
    r = _run_installed(installed, "bench", "--only", "fastsim")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["fastsim_us"] > 0
    r = _run_installed(installed, "curving", "curving_R150_V6", "--out", "curv", "--quiet")
    assert r.returncode == 0, r.stderr
    s = json.loads((installed["work"] / "curv" / "summary.json").read_text())
    assert s["complete"] and s["roll_balance"] and s["solver"].startswith("newton from the track centre")
    assert s["thesis_tables_7_1_7_2"]["leading_outer"]["delta_deg"] == 39.0   # Table 7-1, shipped as data


def test_installed_package_ships_the_sample_profiles(installed):
    """The sample worn profiles are package data: the installed curving scenario finds them next to
    itself, and `cosim geometry` reads them from the installed package."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    code = ('from scenarios import SCENARIO_DIR, shipped_scenario; from cosim.input.curving import load_curving; '
            'd = load_curving(shipped_scenario("curving_R150_V6_worn")); '
            'print(SCENARIO_DIR, d.wheel_profile_points.lateral_mm.size)')  # no ' (see _hide_checkout)
    r = subprocess.run(_hide_checkout([installed["python"], "-c", code], installed["hide"]), cwd=installed["work"],
                       capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 0, r.stderr
    folder, n = r.stdout.split()
    assert "site-packages" in folder and int(n) > 500
    profiles = Path(folder) / "profiles"
    r = _run_installed(installed, "geometry", "--wheel-profile", str(profiles / "s1002_hollow_worn.csv"),
                       "--rail-profile", str(profiles / "uic60_worn.csv"), "--max-shift-mm", "3", "--out", "geo",
                       "--quiet")
    assert r.returncode == 0, r.stderr
    s = json.loads((installed["work"] / "geo" / "summary.json").read_text())
    assert s["wheel"]["file"] == "s1002_hollow_worn.csv" and s["rail"]["file"] == "uic60_worn.csv"


#: a generator script: it writes shipped files (data, scenarios, sample profiles) from the thesis tables
#: in ../shared or from code, and is run from the checkout (`--check` in the tests), never by a user
GENERATOR = re.compile(r"(^|/)(generators/.*|generate_\w*|convert_\w*)\.py$")
#: a path into ../shared spelt in code (`... / "shared" / ...`)
SHARED_PATH = re.compile(r"""/\s*["']shared["']""")


@pytest.fixture(scope="module")
def built_wheel(tmp_path_factory) -> Path:
    """The wheel of this checkout (`pip wheel --no-deps`, no install): what a user's pip installs."""
    root = tmp_path_factory.mktemp("wheel")
    r = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(root), str(REPO)],
                       capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stdout + r.stderr
    return next(root.glob("curve_squeal_cosim-*.whl"))


def test_the_wheel_holds_no_generator_script(built_wheel):
    """The generators read ../shared, which a user does not have: they stay in the checkout, out of
    the wheel (pyproject.toml excludes their folders), and no module of the wheel spells a path into
    ../shared."""
    in_checkout = [p.relative_to(REPO).as_posix() for pkg in ("components", "cosim", "fmus", "scenarios")
                   for p in (REPO / pkg).rglob("*.py")]
    assert [f for f in in_checkout if GENERATOR.search(f)], "no generator found in the checkout: pattern stale?"
    with zipfile.ZipFile(built_wheel) as z:
        names = z.namelist()
        sources = {n: z.read(n).decode("utf-8") for n in names if n.endswith(".py")}
    assert "cosim/cli.py" in names and "scenarios/case01.yaml" in names
    assert not [n for n in names if GENERATOR.search(n)], "generator scripts in the wheel"
    assert not [n for n, text in sources.items() if SHARED_PATH.search(text)], "a module of the wheel reads ../shared"


def test_the_wheel_ships_the_typed_records_stub(built_wheel):
    """cosim/input/records.pyi (the record classes' fields, tests/test_record_stubs.py) and the PEP 561
    marker are installed with the package, so that type checkers of a user's code see them too."""
    with zipfile.ZipFile(built_wheel) as z:
        names = set(z.namelist())
    assert {"cosim/input/records.pyi", "cosim/input/records.py", "cosim/py.typed"} <= names


def test_the_wheel_ships_the_fmu_loader_source(built_wheel):
    """The FMU builder compiles fmus/native/fmu_loader.c into every FMU (fmus/native_loader.py): an
    installed package must carry it, or its FMUs load only in Python hosts."""
    with zipfile.ZipFile(built_wheel) as z:
        assert {"fmus/native/fmu_loader.c", "fmus/native_loader.py"} <= set(z.namelist())


def _package_files(site: Path) -> set[str]:
    """The files of the installed package's folders in site-packages, relative to it."""
    return {p.relative_to(site).as_posix() for pkg in ("components", "cosim", "fmus", "scenarios")
            for p in (site / pkg).rglob("*") if p.is_file() or p.is_symlink()}


def test_the_readmes_two_commands_in_order_in_one_venv(new_user, tmp_path):
    """What a new user does (issue 29, item 0), in one new venv and a fresh copy of the checkout:
    `pip install . && cosim run case01 --out results/case01` (the README's first command, with
    `--duration 0.05` for CI: the full 1 s FMU run takes 30 s on an idle machine and over 3 minutes on a
    busy one, and the first 0.05 s build the FMUs and compile every kernel, all that writes), then
    `pip install -e ".[test]"` and, from another folder, the tests that failed when the first command
    had written into the installed package (its FMUs in fmus/build, numba's .nbi/.nbc beside
    components/contact, left behind by pip as a namespace package shadowing the checkout). The venv of
    `pip install .` is the fixture ``new_user``'s, shared with the installed-package tests above (which
    run first: nothing they ran may have written into the package either). Costs about 2 minutes on an
    idle 2-core machine, most of it the two pip installs (from pip's cache)."""
    clone, bindir, py, site = new_user["clone"], new_user["bindir"], new_user["python"], new_user["site"]
    env = {**_new_user_env(new_user["root"]), "XDG_CACHE_HOME": str(tmp_path / "user-cache")}   # a cache of its own

    def run(cmd, cwd=clone, timeout=1800, hide=False):
        r = subprocess.run(_hide_checkout(cmd) if hide else cmd, cwd=cwd, env=env, capture_output=True, text=True,
                           timeout=timeout)
        assert r.returncode == 0, f"{cmd}: {r.stdout[-3000:]}{r.stderr[-3000:]}"
        return r

    # 1. pip install . (the fixture) && cosim run case01 --out results/case01
    installed = new_user["record"]
    assert _package_files(site) <= installed
    run([str(bindir / "cosim"), "run", "case01", "--out", "results/case01", "--duration", "0.05"], hide=True)
    s = json.loads((clone / "results" / "case01" / "summary.json").read_text())
    assert s["complete"] and s["blocks"] == "fmu"
    added = _package_files(site) - installed
    assert not added, f"the run wrote into the installed package: {sorted(added)[:10]}"
    assert not (site / "fmus" / "build").exists()
    cache = tmp_path / "user-cache" / "curve-squeal-cosim"            # where it went instead
    assert len(list((cache / "fmus").glob("*.fmu"))) == 3 and list((cache / "numba").rglob("*.nbi"))
    # 2. pip install -e ".[test]" && python -m pytest (the tests that failed, from the copy)
    new_user["state"]["editable"] = True                               # from here on the venv is not the wheel's
    run([py, "-m", "pip", "install", "-q", "--disable-pip-version-check", "-e", ".[test]"])
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    r = run([py, "-c", "import components.contact; from components.contact import ContactModel; "
                       "print(components.contact.__file__)"], cwd=elsewhere)
    assert Path(r.stdout.strip()) == clone / "components" / "contact" / "__init__.py"
    run([py, "-m", "pytest", "-q", "-p", "no:cacheprovider", "tests/test_cli.py", "-k",
         "global_quiet or bad_option_exits_2 and (duration or out)"])
