"""A scenario's [priors]: what the mission tells the firmware the vehicle is at the start, uploaded
in MISSION_PRIORS and MISSION_POLAR (glider_tools.mission_block); the firmware's estimator and its
polar fit start there."""
from __future__ import annotations

from dataclasses import dataclass

from glider_tools.mission_spec import spec

_DEFAULT = spec().default_mission()  # interfaces/mission.toml: what a key left out means


@dataclass
class Priors:
    """[priors]: what the mission tells the firmware the vehicle is at the start (uploaded in
    MISSION_PRIORS and MISSION_POLAR; the mission spec's prior_* keys, whose ranges apply): C_D0 as a
    fraction of the vehicle file's less 1 and its sigma (a fraction of the file's C_D0), the ballast
    offset and its sigma (m^3), and the polar's shape, K and the lift slope C_L_alpha as fractions of
    the file's less 1 with their sigmas (a shape other than the file's is flown from the start, as a
    polar fit is). A pilot sets them from the last deployment's logs (glider-tools telemetry priors)."""
    drag: float = _DEFAULT["prior_drag"]
    drag_sigma: float = _DEFAULT["prior_drag_sigma"]
    ballast: float = _DEFAULT["prior_ballast"]
    ballast_sigma: float = _DEFAULT["prior_ballast_sigma"]
    K: float = _DEFAULT["prior_K"]
    K_sigma: float = _DEFAULT["prior_K_sigma"]
    lift: float = _DEFAULT["prior_lift"]
    lift_sigma: float = _DEFAULT["prior_lift_sigma"]


def read_priors(r, t: dict) -> Priors:
    """The scenario's [priors] table (r: its typed reader), each key within its mission spec range (prior_<key>)."""
    out = Priors()
    for k, val in t.items():
        p = spec().mission.get(f"prior_{k}")
        if p is None:
            raise r.fail(f"priors.{k}", f"unknown key (one of {', '.join(vars(out))})")
        setattr(out, k, r.number(f"priors.{k}", val, p.min, p.max))
    return out
