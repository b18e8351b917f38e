"""A scenario's [priors]: what the mission tells the firmware the vehicle is at the start, uploaded
in MISSION_PRIORS (glider_tools.mission_block); the firmware's estimator starts there."""
from __future__ import annotations

from dataclasses import dataclass

from glider_tools.mission_spec import spec

_DEFAULT = spec().default_mission()  # interfaces/mission.toml: what a key left out means


@dataclass
class Priors:
    """[priors]: what the mission tells the firmware the vehicle is at the start (uploaded in
    MISSION_PRIORS; the mission spec's prior_* keys, whose ranges apply): C_D0 as a fraction of the
    vehicle file's less 1 and its sigma (a fraction of the file's C_D0), the ballast offset and its
    sigma (m^3). A pilot sets them from the last deployment's logs."""
    drag: float = _DEFAULT["prior_drag"]
    drag_sigma: float = _DEFAULT["prior_drag_sigma"]
    ballast: float = _DEFAULT["prior_ballast"]
    ballast_sigma: float = _DEFAULT["prior_ballast_sigma"]


def read_priors(r, t: dict) -> Priors:
    """The scenario's [priors] table (r: its typed reader), each key within its mission spec range (prior_<key>)."""
    out = Priors()
    for k, val in t.items():
        p = spec().mission.get(f"prior_{k}")
        if p is None:
            raise r.fail(f"priors.{k}", f"unknown key (one of {', '.join(vars(out))})")
        setattr(out, k, r.number(f"priors.{k}", val, p.min, p.max))
    return out
