"""Whether a run ended in a touchdown a vehicle survives: its outcome, judged by the scenario's [touchdown] limits.

The simulator measures each contact (landing.sim.plants.Contact); this module judges
it. The first contact decides, since a multirotor that has touched the water or
broken its gear does not fly on:

  landed         deck contact within every limit
  hard_landing   deck contact breaking a speed or tilt limit
  off_deck       deck contact closer to the deck's edge than footprint_margin
                 (whatever the speeds: the gear is at or over the edge)
  water_contact  the water, away from the deck
  no_touchdown   no contact, and the run reached its end
  aborted_run    no contact, and the run did not reach its end (a process died, Ctrl-C)
"""
from __future__ import annotations

OUTCOMES = ("landed", "hard_landing", "off_deck", "water_contact", "no_touchdown", "aborted_run")
# what the simulator's TOUCHDOWN event carries besides its position, f_W and v_rel: f_W's mean
# over a period there (m^2/s^2), the deck's vertical speed (m/s) and tilt (deg), and the
# contact's margin inside the deck's edge (m)
CONTACT_METRICS = ("mean_f_w", "deck_v_z", "deck_tilt_deg", "edge_margin")

# limit key -> (the touchdown metric it bounds, its unit); each is a maximum of that metric's size
SPEED_AND_TILT = {
    "max_v_rel_z": ("v_rel_z", "m/s"),
    "max_v_rel_xy": ("v_rel_xy", "m/s"),
    "max_deck_tilt": ("deck_tilt_deg", "deg"),
}


def violations(touchdown: dict, limits: dict) -> list[dict]:
    """Each limit of [touchdown] that the touchdown metrics break: the limit's key, the metric's
    value and the bound (a maximum; for footprint_margin, a minimum)."""
    broken = [{"limit": f"touchdown.{key}", "value": abs(touchdown[metric]), "bound": limits[key], "unit": unit}
              for key, (metric, unit) in SPEED_AND_TILT.items() if abs(touchdown[metric]) > limits[key]]
    if touchdown["edge_margin"] < limits["footprint_margin"]:
        broken.append({"limit": "touchdown.footprint_margin", "value": touchdown["edge_margin"],
                       "bound": limits["footprint_margin"], "unit": "m"})
    return broken


def outcome(first_contact: str | None, broken: list[dict], complete: bool) -> str:
    """The run's outcome from its first contact ("deck", "water" or None), the limits that
    contact broke, and whether the run reached its end."""
    if first_contact == "water":
        return "water_contact"
    if first_contact == "deck":
        if any(v["limit"] == "touchdown.footprint_margin" for v in broken):
            return "off_deck"
        return "hard_landing" if broken else "landed"
    return "no_touchdown" if complete else "aborted_run"


def describe(violation: dict) -> str:
    """One violation in words, e.g. 'touchdown.max_v_rel_z: 1.89 m/s > 0.5 m/s'."""
    relation = "<" if violation["limit"] == "touchdown.footprint_margin" else ">"
    unit = violation["unit"]
    return f"{violation['limit']}: {violation['value']:.3g} {unit} {relation} {violation['bound']:g} {unit}"
