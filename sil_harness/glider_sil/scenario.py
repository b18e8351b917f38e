"""Mission scenarios (TOML in sil_harness/scenarios/): currents, target depth, dives, sensors,
faults, seed, initial state and guidance. Bad files give one clear message (file and key)."""
from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field, fields
from pathlib import Path

from glider_tools.mission_spec import spec
from glider_tools.vehicle import DEFAULT_VEHICLE, REPO_ROOT

from .faults import KINDS, SENSORS, Fault
from .plant.currents import CurrentField, ScenarioError
from .sensors import SensorConfig

SCENARIO_DIR = REPO_ROOT / "sil_harness" / "scenarios"
_DEFAULT = spec().default_mission()  # interfaces/mission.toml: what a key left out means


@dataclass
class Scenario:
    name: str
    path: str
    vehicle: str = str(DEFAULT_VEHICLE)
    target_depth: float = _DEFAULT["target_depth"]
    dives: int = _DEFAULT["dives"]
    guidance: str = _DEFAULT["guidance"]  # or "ldmax": holds the still-water best glide
    initial: str = "seed_glide"          # inertial V0, gamma0 (as the seed's tables); "seed_glide_relative":
                                         # V0, gamma0 relative to the water (a steady glide in the current);
                                         # "surface_rest"
    V0: float = 0.356                    # m/s, inertial (seed eq. 3.22)
    gamma0: float = -0.4060              # rad
    current: CurrentField = field(default_factory=CurrentField)
    current_hint: bool = True            # the plant sends the true current as CURRENT_HINT
    hint_sigma: float = 0.02             # m/s
    sensors: SensorConfig = field(default_factory=SensorConfig)
    faults: list[Fault] = field(default_factory=list)
    seed: int = 1
    munk_moment: bool = False           # see plant/dynamics.py: the seed's C_m already holds it
    max_sim_time: float = 6000.0         # s
    dt: float = spec().dt.value          # s, the firmware's step (interfaces/mission.toml)
    plant_substeps: int = 2              # plant RK4 steps per firmware step (20 Hz)


_TOP = {"name", "vehicle", "target_depth", "dives", "guidance", "initial", "V0", "gamma0", "current_hint",
        "hint_sigma", "seed", "munk_moment", "max_sim_time", "plant_substeps", "current", "sensors", "faults"}


def load_scenario(path: str | Path) -> Scenario:
    path = Path(path)
    if not path.exists() and (SCENARIO_DIR / path).exists():
        path = SCENARIO_DIR / path
    try:
        doc = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise ScenarioError(f"{path}: scenario file not found") from None
    except tomllib.TOMLDecodeError as e:
        raise ScenarioError(f"{path}: not valid TOML: {e}") from None

    def fail(key, what):
        return ScenarioError(f"{path}: {key}: {what}")

    for k in doc:
        if k not in _TOP:
            raise fail(k, "unknown key")
    sc = Scenario(name=str(doc.get("name", path.stem)), path=str(path))
    for k in ("target_depth", "V0", "gamma0", "hint_sigma", "max_sim_time"):
        if k in doc:
            val = doc[k]
            if isinstance(val, bool) or not isinstance(val, (int, float)) or not math.isfinite(val):
                raise fail(k, f"must be a finite number, got {val!r}")
            setattr(sc, k, float(val))
    for k in ("dives", "seed", "plant_substeps"):
        if k in doc:
            if not isinstance(doc[k], int) or isinstance(doc[k], bool) or doc[k] < (0 if k == "seed" else 1):
                raise fail(k, f"must be a positive integer, got {doc[k]!r}")
            setattr(sc, k, doc[k])
    for k in ("current_hint", "munk_moment"):
        if k in doc:
            if not isinstance(doc[k], bool):
                raise fail(k, "must be true or false")
            setattr(sc, k, doc[k])
    if "vehicle" in doc:
        p = Path(doc["vehicle"])
        sc.vehicle = str(p if p.is_absolute() else REPO_ROOT / p)
    if "guidance" in doc:
        if doc["guidance"] not in ("optimal", "ldmax"):
            raise fail("guidance", "must be 'optimal' or 'ldmax'")
        sc.guidance = doc["guidance"]
    if "initial" in doc:
        if doc["initial"] not in ("seed_glide", "seed_glide_relative", "surface_rest"):
            raise fail("initial", "must be 'seed_glide', 'seed_glide_relative' or 'surface_rest'")
        sc.initial = doc["initial"]
    if sc.target_depth <= 0 or sc.target_depth > 600:
        raise fail("target_depth", f"must be in (0, 600] m, got {sc.target_depth}")
    cur = doc.get("current", {})
    known = {"u_c", "u_surface", "u_bottom", "z_bottom", "w_c", "profile_csv"}
    for k in cur:
        if k not in known:
            raise fail(f"current.{k}", "unknown key")
    if "profile_csv" in cur:
        p = Path(cur["profile_csv"])
        sc.current = CurrentField.from_csv(p if p.is_absolute() else path.parent / p)
    else:
        u0 = float(cur.get("u_surface", cur.get("u_c", 0.0)))
        u1 = float(cur.get("u_bottom", cur.get("u_c", u0)))
        sc.current = CurrentField(u0, u1, float(cur.get("z_bottom", sc.target_depth)), float(cur.get("w_c", 0.0)))
    sens = doc.get("sensors", {})
    names = {f.name for f in fields(SensorConfig)}
    for k, val in sens.items():
        if k not in names:
            raise fail(f"sensors.{k}", "unknown key")
        setattr(sc.sensors, k, val)
    for i, f in enumerate(doc.get("faults", [])):
        kind = f.get("kind")
        if kind not in KINDS:
            raise fail(f"faults[{i}].kind", f"must be one of {sorted(KINDS)}")
        if kind in ("nan", "stuck", "spike") and f.get("sensor") not in SENSORS:
            raise fail(f"faults[{i}].sensor", f"must be one of {sorted(SENSORS)}")
        try:
            sc.faults.append(Fault(**f))
        except TypeError as e:
            raise fail(f"faults[{i}]", str(e)) from None
    return sc


def inertial_start(sc: Scenario) -> tuple[float, float]:
    """(V0, gamma0) over ground of the scenario's initial glide (for the offline optimum)."""
    if sc.initial != "seed_glide_relative":
        return sc.V0, sc.gamma0
    u_c, w_c = sc.current.at(0.0)
    vx = sc.V0 * math.cos(sc.gamma0) + u_c
    up = sc.V0 * math.sin(sc.gamma0) - w_c  # z' = -V_r sin(gamma_r) + w_c
    return math.hypot(vx, up), math.atan2(up, vx)
