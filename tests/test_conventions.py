"""The sign conventions of docs/conventions.md, checked on the blocks and on the assembled loop.

- sliding velocity = rail minus wheel (Eq 5.35), creepages over the rolling speed;
- contact forces act on the rail; friction opposes the sliding of the rail on the wheel, so in the
  linear limit F = -G a b C11 gamma1 and F2 = -G a b C22 gamma2;
- the normal force grows with the compression x3_wheel - x3_rail (axis 3 points into the rail);
- the wheel receives minus the contact forces, on the connections (gain -1), the rail plus.
Left/right wheels: tests/test_wheel.py (mirror) and tests/test_bogie_squeal.py (mirror images have the
same roots); curving -> squeal sign flip: tests/test_bogie_squeal.py.
"""

import numpy as np
import pytest

from components.contact.dynamics import ContactDynamics
from components.contact.kalker import creep_coefficients
from cosim.input.scenario import Scenario
from cosim.master.assembly import native_system

from .conftest import SCENARIOS

V0, N0, A, B, G, NU = 10.0, 62e3, 0.005, 0.005, 7.9e10, 0.27


@pytest.fixture(scope="module")
def contact():
    sc = Scenario.load(SCENARIOS / "case01.yaml", overrides={"contact.creepages.lateral": 0.0,
                                                            "contact.creepages.spin_per_m": 0.0,
                                                            "contact.friction.falling_ratio": 0.0,
                                                            # Kalker's table for a = b = 5 mm, not Table C-1's
                                                            "contact.creep_coefficients": None})
    return ContactDynamics(sc.contact_model(), sc.steady_creepages(), V0, sc.hertz_stiffness())


def _forces(contact, wheel=(0, 0, 0, 0), rail=(0, 0, 0, 0), x3_wheel=0.0, x3_rail=0.0):
    return contact.forces(np.array(wheel, float), x3_wheel, np.array(rail, float), x3_rail)


@pytest.mark.parametrize("direction, coefficient", [(0, "c11"), (1, "c22")])
def test_sliding_is_rail_minus_wheel_and_the_force_on_the_rail_opposes_it(contact, direction, coefficient):
    v = 1e-6 * V0                                   # creepage 1e-6: the linear limit
    wheel = [0.0] * 4
    wheel[direction] = v
    f_wheel_moves, _ = _forces(contact, wheel=wheel)
    f_rail_moves, _ = _forces(contact, rail=wheel)
    c = getattr(creep_coefficients(A, B, NU), coefficient)
    # the wheel moving +v is a creepage of -v/V0 (rail minus wheel): the force on the rail is +G a b C v/V0
    assert f_wheel_moves[direction] == pytest.approx(G * A * B * c * v / V0, rel=0.02)
    np.testing.assert_allclose(f_rail_moves[direction], -f_wheel_moves[direction], rtol=1e-9)


def test_normal_force_grows_with_the_compression_into_the_rail(contact):
    f, n = _forces(contact, x3_wheel=1e-6)
    k_h = contact.hertz_stiffness
    assert f[2] == pytest.approx(k_h * 1e-6, rel=1e-12) and n == pytest.approx(N0 + k_h * 1e-6, rel=1e-12)
    f, n = _forces(contact, x3_rail=1e-6)
    assert f[2] == pytest.approx(-k_h * 1e-6, rel=1e-12)


def test_the_wheel_gets_minus_the_contact_forces_the_rail_plus():
    system = native_system(Scenario.load(SCENARIOS / "case01.yaml"))
    gains = {(c.source, c.target): c.gain for c in system.connections}
    for sig in ("force_longitudinal", "force_lateral", "force_normal", "moment_spin"):
        assert gains[(f"contact.{sig}", f"wheel.{sig}")] == -1.0
        assert gains[(f"contact.{sig}", f"rail.{sig}")] == 1.0
    for sig in ("velocity_longitudinal", "velocity_lateral", "velocity_normal"):
        assert gains[(f"wheel.{sig}", f"contact.wheel_{sig}")] == 1.0
        assert gains[(f"rail.{sig}", f"contact.rail_{sig}")] == 1.0
