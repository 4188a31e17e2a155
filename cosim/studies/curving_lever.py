"""The friction lever on a curving-derived case: the curving re-solved at each friction (docs/mitigation.md).

A bogie study writes each contact as a case scenario with a ``curving`` record (its curving scenario,
the study's overrides, the contact: cosim/studies/bogie_cases.py). A lower or higher mu0 changes the
steady state of the curving, and with it the creepages, load, ellipse, contact position and angle of
the contact. So `cosim mitigate CASE --lever friction` solves that curving at each friction it
evaluates (each once: cached in memory and in ``OUT/curving/mu<value>/`` with the study's resume key)
and builds the case from its contact as the study does (contact_scenario); what is not the curving's
(the wheel and rail, the falling ratio, saturation coefficient, `--set` overrides) stays the case's.

A curving is about 15 s, so the scan is coarser (CURVING_SCAN_POINTS) and the bisection stops at
CURVING_TOLERANCE of the value.
"""

from __future__ import annotations

from pathlib import Path

from components.io.errors import InputError
from cosim.studies.bogie_cases import contact_scenario, second_patch_row

CURVING_SCAN_POINTS = 7
CURVING_TOLERANCE = 1e-2
#: the case's fields a curving gives (contact_scenario), as override paths
CURVING_FIELDS = ("wheel.contact_position_m.lateral", "wheel.contact_position_m.vertical",
                  "rail.contact_position_m.lateral", "rail.contact_position_m.vertical",
                  "contact.normal_load_N", "contact.rolling_speed_m_s", "contact.semi_axes_m.a",
                  "contact.semi_axes_m.b", "contact.contact_angle_deg", "contact.creepages.longitudinal",
                  "contact.creepages.lateral", "contact.creepages.spin_per_m", "contact.friction.mu0",
                  "contact.material.shear_modulus_Pa", "contact.material.poisson_ratio")


class CurvingFailed(InputError):
    """The curving has no steady state at a friction the lever needs."""


def _get(data: dict, dotted: str):
    for k in dotted.split("."):
        data = data[k]
    return data


class CurvingAtFriction:
    """scenario_at(mu): the case with the contact of its curving solved at mu0 = mu."""

    def __init__(self, scenario, out_dir):
        self.scenario, self.origin = scenario, scenario.data["curving"]
        self.out_dir = Path(out_dir) / "curving"
        self.cases: dict = {}
        self.curvings: dict = {}          # {mu: the curving's summary line: residual, roll balance, creepages}

    def __call__(self, mu: float):
        mu = float(mu)
        if mu not in self.cases:
            self.cases[mu] = self._solve(mu)
        return self.cases[mu]

    def _solve(self, mu: float):
        from cosim.studies.curving_cases import curving_task, run_curving_case

        o, sc = self.origin, self.scenario
        path = Path(o["scenario"])
        if not path.exists():
            raise InputError(f"the curving this case comes from is not there: {path}", field="curving.scenario")
        # the steady state alone (no settling history): Newton, whatever the study's curvings ran
        data, key = curving_task(str(path), {**o["overrides"], "curve.friction": mu, "integration.solver": "newton"})
        s = run_curving_case(data, key, self.out_dir / f"mu{mu:.6g}")
        if s.get("status") == "failed" or "contacts" not in s:
            raise CurvingFailed(f"the curving {path.name} at mu0 = {mu:g} has no steady state ({s.get('reason')}); "
                                "give the friction lever a --range where it has", field="--range")
        row = s["contacts"][o["contact"]]
        f = sc.contact.friction
        doc = contact_scenario(row, o["contact"], speed=s["curve"]["speed_m_s"], friction=mu, title=sc.title,
                               source=sc.data["source"], wheel_definition=sc.wheel.definition,
                               rail_definition=sc.rail.definition, falling_ratio=f.falling_ratio,
                               saturation_coefficient=f.saturation_coefficient,
                               shear_modulus=s["material"]["shear_modulus_Pa"],
                               poisson=s["material"]["poisson_ratio"],
                               second_patch=second_patch_row((s.get("patches") or {}).get(o["contact"]), row))
        self.curvings[mu] = {"friction": mu, "residual_max_N": s.get("residual_max_N"),
                             "roll_balance": s.get("roll_balance"),
                             "creepages": doc["contact"]["creepages"], "normal_load_N": doc["contact"]["normal_load_N"]}
        # the second patch of a two-point contact, as the study gives it (or none at this friction)
        return sc.with_overrides({**{p: _get(doc, p) for p in CURVING_FIELDS},
                                  "contact.second_patch": doc["contact"].get("second_patch")})

    def record(self) -> dict:
        """The summary's account: the curving, and its contact at each friction solved."""
        return {"scenario": self.origin["scenario"], "overrides": self.origin["overrides"],
                "contact": self.origin["contact"],
                "solved": [self.curvings[mu] for mu in sorted(self.curvings)]}


__all__ = ["CURVING_SCAN_POINTS", "CURVING_TOLERANCE", "CURVING_FIELDS", "CurvingFailed", "CurvingAtFriction"]
