import os
from pathlib import Path

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")

REPO = Path(__file__).resolve().parent.parent
SCENARIOS = REPO / "scenarios"
SHARED = REPO.parent / "shared"
needs_shared = pytest.mark.skipif(
    not (SHARED / "thesis" / "tables").is_dir(),
    reason="../shared/thesis/tables is not beside this checkout (a user's machine): the comparison of the shipped "
           "data with the thesis tables runs only where they are; every physics test uses the shipped data")


#: the test files that take longest (minutes: Dask clusters, venv installs, long runs), started first so
#: that the two pytest-xdist processes (pyproject.toml: --dist loadfile) end together; the rest follow
#: in their usual order
LONGEST_FIRST = ("test_cluster.py", "test_packaging.py", "test_mitigation.py", "test_bogie_squeal.py",
                 "test_sweep.py", "test_measured_profiles.py", "test_python_api.py", "test_wheel_fit.py",
                 "test_network.py", "test_bogie_curving.py", "test_third_party_fmu.py", "test_wheelset_curving.py",
                 "test_vehicle_curving.py", "test_timedomain.py", "test_results_folders.py", "test_sound.py",
                 "test_modulated_limit_cycle.py")


def pytest_collection_modifyitems(config, items):
    rank = {name: i for i, name in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))      # stable: each file's order kept


@pytest.fixture
def repo():
    return REPO


def unchecked(scenario, **changes):
    """The scenario with fields changed past the input checks (``section__field=value``): what the
    analysis makes of values the schema may or may not let through."""
    import copy
    import dataclasses

    data = copy.deepcopy(scenario.data)
    for key, value in changes.items():
        section, name = key.split("__")
        data[section][name] = value
    return dataclasses.replace(scenario, data=data)
