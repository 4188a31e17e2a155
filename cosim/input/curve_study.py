"""A curve without a scenario file: the fields a curve is given by, and the bogie study of one curve.

`cosim curving|bogie-squeal|mitigate --radius ... --speed ...` (cosim/cli_curve.py) and the Python API's
``cosim.curve(radius=..., speed=...)`` (cosim/api.py) name the same fields (CURVE_FIELDS: keyword -> field of
the curving scenario, cosim/input/curving.py, whose defaults and domains they take). The bogie study of one
curve is the shipped Class 158 study (scenarios/bogie_squeal_class158.yaml) on that curve at its friction,
without its variants: write_curve_study writes the curving scenario and that study into a results folder.
"""

from __future__ import annotations

from pathlib import Path

import yaml

from components.io.yamlio import read_yaml

#: the fields of a curve given without a scenario: keyword (``--`` option without the dashes) -> field of the
#: curving scenario; none is required but the curve's radius and speed
CURVE_FIELDS = {
    "vehicle": "vehicle.parameters",
    "radius": "curve.radius_m",
    "speed": "curve.speed_m_s",
    "cant_deg": "curve.cant_deg",
    "friction": "curve.friction",
    "rail_inclination": "track.rail_inclination",
    "wheel_profile": "track.wheel_profile",
    "rail_profile": "track.rail_profile",
    "settle": "integration.settle_s",
    "solver": "integration.solver",
    "contact_model": "contact.model",
}
#: the vehicles of Table D-1 as the titles name them
VEHICLE_NAMES = {"class158": "Class 158", "wickens": "Wickens vehicle"}
#: the study a curve given by its fields is run on (scenarios/bogie_squeal_class158.yaml)
SHIPPED_STUDY = "bogie_squeal_class158"


def write_curve_study(curve: dict, folder: Path, made_by: str) -> Path:
    """Write the curving scenario ``curve`` (a validated curving document, cosim.input.curving.curving_document)
    and the study of it (the shipped Class 158 study on this one curve at this friction, no variants) into
    ``folder``; ``made_by``: what wrote them, said in the files (e.g. "`cosim bogie-squeal` from its options").
    Returns the study file."""
    from scenarios import shipped_scenario

    c = curve["curve"]
    stem = f"curve_R{c['radius_m']:g}_V{c['speed_m_s']:g}_cant{c['cant_deg']:g}"
    header = f"# Written by {made_by}; `cosim curving {folder / stem}.yaml` runs this curving alone.\n"
    (folder / f"{stem}.yaml").write_text(header + yaml.safe_dump(curve, sort_keys=False))
    shipped = shipped_scenario(SHIPPED_STUDY)
    study = dict(read_yaml(shipped).data)
    vehicle = VEHICLE_NAMES.get(curve["vehicle"]["parameters"], curve["vehicle"]["parameters"])
    study.update({"title": f"Leading bogie of the {vehicle}: R {c['radius_m']:g} m, "
                           f"{c['speed_m_s']:g} m/s, cant {c['cant_deg']:g} deg, mu0 {c['friction']:g}",
                  "source": f"{made_by}, on the squeal model of {shipped.name}",
                  "description": f"{shipped.name} on one curve (the curving of {stem}.yaml) at its friction, "
                                 "without the study's variants",
                  "curves": [f"{stem}.yaml"], "frictions": [c["friction"]], "contact_model": curve["contact"]["model"],
                  "variants": [], "example": {"curve": None, "friction": None}})
    path = folder / "study.yaml"
    path.write_text(f"# Written by {made_by} on top of {shipped.name}; `cosim bogie-squeal {path}` runs it "
                    "again.\n" + yaml.safe_dump(study, sort_keys=False))
    return path


__all__ = ["CURVE_FIELDS", "VEHICLE_NAMES", "SHIPPED_STUDY", "write_curve_study"]
