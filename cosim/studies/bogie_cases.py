"""One steady-state curving contact as a squeal case (thesis Sections 7.3.1-7.3.2).

Input: a contact row of `cosim curving` (columns of Tables 7-1/7-2, the thesis' vehicle-dynamics
frame: x forward, y to the right, z down; creepages wheel minus rail). Output: a contact scenario
(docs/scenarios.md) for the squeal model, whose contact frame for a right-hand wheel is that same
frame (1 forward, 2 to the right = the field side of the right wheel, 3 down into the rail; the
flange of a right-hand wheel is at negative ly and tilts the contact plane by a negative angle, as in
Case 11 of Section 5.7.1.3). So:

- creepages change sign only: the squeal model's are rail minus wheel (docs/conventions.md);
- the right (inner) wheels use the right-hand wheel definition; the left (outer) wheels its mirror
  image y -> -y (Section 7.3.1), in the same frame, so their flange is at positive ly and positive
  contact angle, exactly as Tables 7-1/7-2 list them;
- the contact positions (ly, lz) on wheel and rail and the contact angle go to the rigid
  transformation of the wheel and rail (Eqs 5.21-5.26); lz is positive downwards (r - r0 on the
  wheel, the depth below the crown on the rail);
- the normal load and the Hertz semi-axes come from the curving solution; the Hertz stiffness
  follows from the ellipse and the load (Appendix B); the rolling speed is the vehicle speed;
- the sound is that of a point source at 7.5 m without directivity, as in the parametric study
  (Section 5.7.2.3);
- the steel (G, nu) is the curving model's, so that with the falling ratio at zero the squeal case's
  steady creep forces are the curving's forces on the rail (tests/test_bogie_squeal.py).
"""

from __future__ import annotations

from components.curving.vehicle import CONTACTS

#: the wheel side of each contact of the leading bogie in a right-hand curve
SIDES = {name: side for name, _wheelset, side in CONTACTS}


def contact_scenario(row: dict, contact: str, *, speed: float, friction: float, title: str, source: str,
                     wheel_definition: str, rail_definition: str | None, falling_ratio: float,
                     saturation_coefficient: float, shear_modulus: float, poisson: float,
                     curving: dict | None = None, second_patch: dict | None = None) -> dict:
    """The contact scenario (a mapping ready to be written as YAML) of one curving contact; ``curving``: the
    record of the curving it comes from ({scenario, overrides, contact}: the scenario's ``curving`` field,
    by which `cosim mitigate --lever friction` re-solves it), None for a contact from a table.
    ``second_patch``: the contact row of a wheel's second patch in two-point contact (the curving summary's
    patches, cosim/analyses/curving.patch_rows), which becomes ``contact.second_patch``: its own load,
    equivalent ellipse (its Hertz stiffness from it, as the main patch's), contact angle, creepages and
    positions; the frequency domain and the time domain take both patches."""
    side = SIDES[contact]
    mm = 1e-3
    doc = {
        "title": title,
        "source": source,
        "description": (f"{contact.replace('_', ' ')} wheel ({side}-hand) from the steady-state curving: "
                        f"vehicle-dynamics creepages gamma1 {row['gamma1_pct']:.3f} %, "
                        f"gamma2 {row['gamma2_pct']:.3f} %, "
                        f"gamma6 {row['gamma6_per_m']:.3f} 1/m, sign-flipped for the squeal model"),
        "curving": curving,
        "wheel": {"definition": wheel_definition, "side": side,
                  "contact_position_m": {"lateral": row["wheel_ly_mm"] * mm, "vertical": row["wheel_lz_mm"] * mm}},
        "rail": {"definition": rail_definition,
                 "contact_position_m": {"lateral": row["rail_ly_mm"] * mm, "vertical": row["rail_lz_mm"] * mm}},
        "contact": {
            "normal_load_N": row["N0_kN"] * 1e3,
            "rolling_speed_m_s": speed,
            "semi_axes_m": {"a": row["a_mm"] * mm, "b": row["b_mm"] * mm},
            "hertz_stiffness_N_m": None,
            "contact_angle_deg": row["delta_deg"],
            "creepages": {"longitudinal": -row["gamma1_pct"] / 100.0, "lateral": -row["gamma2_pct"] / 100.0,
                          "spin_per_m": -row["gamma6_per_m"]},
            "friction": {"mu0": friction, "falling_ratio": falling_ratio,
                         "saturation_coefficient": saturation_coefficient},
            "material": {"shear_modulus_Pa": shear_modulus, "poisson_ratio": poisson},
        },
        "time_domain": {"blocks": "native"},
        # as the parametric study (Section 5.7.2.3): a point source at 7.5 m, no directivity
        "acoustics": {"distance_m": 7.5, "directivity": False},
    }
    if second_patch is not None:
        doc["contact"]["second_patch"] = _second_patch(second_patch)
    return doc


def _second_patch(row: dict) -> dict:
    """contact.second_patch from a patch's contact row (the same conversions as the main contact's)."""
    mm = 1e-3
    return {"normal_load_N": row["N0_kN"] * 1e3, "semi_axes_m": {"a": row["a_mm"] * mm, "b": row["b_mm"] * mm},
            "hertz_stiffness_N_m": None, "contact_angle_deg": row["delta_deg"],
            "creepages": {"longitudinal": -row["gamma1_pct"] / 100.0, "lateral": -row["gamma2_pct"] / 100.0,
                          "spin_per_m": -row["gamma6_per_m"]},
            "wheel_contact_position_m": {"lateral": row["wheel_ly_mm"] * mm, "vertical": row["wheel_lz_mm"] * mm},
            "rail_contact_position_m": {"lateral": row["rail_ly_mm"] * mm, "vertical": row["rail_lz_mm"] * mm}}


def second_patch_row(patches: list | None, main_row: dict) -> dict | None:
    """The contact row of a wheel's second patch: of those the curving gives (patch_rows, each with its
    ``row``), the most loaded one that is not the main contact (the patch of ``main_row``, the largest
    normal force); None with one patch, or patches without rows (a summary written before they had them)."""
    others = [p["row"] for p in patches or () if "row" in p and p["row"] != main_row and p["row"]["N0_kN"] > 0]
    return max(others, key=lambda r: r["N0_kN"]) if others else None


__all__ = ["SIDES", "contact_scenario", "second_patch_row"]
