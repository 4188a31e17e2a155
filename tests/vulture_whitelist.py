# ruff: noqa: B018  (the attribute accesses are the whitelist)
"""Names vulture cannot see used, because they are used by name or only read by the tests.

tests/test_packaging.py::test_no_dead_code passes this file to vulture with the package folders;
vulture only parses it. Each entry says who uses the name. Before adding one, check the name is
really used; if nothing uses it, remove the code instead.
"""

from vulture.whitelist_utils import Whitelist

_ = Whitelist()

# pythonfmu3 builds the FMU from the class in the script (fmus/builder.py passes the file) and its
# runtime calls these FMI 3 callbacks by name (fmus/contact_fmu.py, fmus/squeal_fmu_common.py)
_.SquealContact
_.SquealWheel
_.SquealRail
_.exit_initialization_mode
_.set_continuous_states
_.get_continuous_states
_.get_number_of_continuous_states

# numba reads its cache folder from numba.core.config.CACHE_DIR (components/io/cache.py sets it when
# numba was imported before us)
_.CACHE_DIR

# reprlib.Repr reads its size limits from these attributes (components/io/errors.py, the short repr)
_.maxlevel
_.maxlist
_.maxtuple
_.maxdict
_.maxset
_.maxstring
_.maxother
_.maxlong

# Python itself: the records' __module__ (repr, pickling, components/io/schema.py) and the module
# __getattr__ hook of PEP 562 (cosim.Scenario loaded lazily, cosim/__init__.py)
_.__module__
_.__getattr__

# public API used by the tests and the docs, not by the package itself
_.physical                 # components/structures/lumped.py, tests/test_lumped.py
_.linearize                # cosim/master/system.py, tests/test_fmus.py, docs/master.md
_.max_pressure             # components/contact/hertz.py HertzContact, tests/test_hertz.py
_.axle_drop                # components/geometry/contact_geometry.py WheelsetContact, tests/test_wheelset_curving.py
_.track_lateral_position   # ContactPoint; read with getattr by contact_geometry.py's contact table, and tests
_.longitudinal_force       # components/curving/wheelset.py ContactState, tests/test_wheelset_curving.py
_.lateral_force            # idem
_.spin_moment              # ContactState, tests/test_bogie_squeal.py
_.position                 # components/curving/patches.py ContactPatch (issue 23), tests/test_normal_problem.py
_.half_space_doubtful      # idem: the non-Hertzian path's only flag
_.parabolic                # contact/patch_tangential.py StripPatch on FASTSIM's grid, tests/test_patch_tangential.py
_.linear_creep_coefficients  # PatchContactModel (for issue 23 item 4), tests/test_patch_tangential.py

# the Python API's typed results (cosim/api_results.py): fields read by users' scripts, docs/python-api.md,
# docs/examples/ and tests/test_python_api.py, not by the package
_.criterion
_.dominant_frequency_hz
_.dominant_mode
_.simulated_s
_.largest_loop_gain
_.residual_max_N
_.why
_.n_squeal
_.current_stable
_.squeal_threshold
_.thresholds
