"""Mission scenarios (TOML in sil_harness/scenarios/): currents, target depth, dives, sensors,
faults, seed, initial state and guidance. Bad files give one clear message (file and key)."""
from __future__ import annotations

import math
import re
import tomllib
import dataclasses
from dataclasses import dataclass, field, fields
from pathlib import Path

from glider_tools.mission_spec import spec
from glider_tools.shown_path import shown_path
from glider_tools.vehicle import DEFAULT_VEHICLE, REPO_ROOT, load_vehicle

from .faults import Fault, FaultError
from .priors import Priors, read_priors
from .waypoints import Mission, read_mission

# Sim time 0 when a scenario names no epoch: a fixed date, so two runs of a scenario log the same.
DEFAULT_EPOCH_S = 1767225600.0  # 2026-01-01T00:00:00Z
from .plant.currents import CurrentField, ScenarioError
from .sensors import SensorConfig

SCENARIO_DIR = REPO_ROOT / "sil_harness" / "scenarios"
_DEFAULT = spec().default_mission()  # interfaces/mission.toml: what a key left out means


@dataclass
class Scenario:
    name: str
    path: str
    vehicle: str = str(DEFAULT_VEHICLE)
    # The plant's vehicle is `vehicle` with these coefficients scaled (the firmware's tables stay
    # built from vehicles/slocum.toml): the glider in the water is not the one in its file.
    vehicle_scale: dict[str, float] = field(default_factory=dict)
    target_depth: float = _DEFAULT["target_depth"]
    dives: int = _DEFAULT["dives"]
    guidance: str = _DEFAULT["guidance"]  # or "ldmax": holds the still-water best glide
    initial: str = "seed_glide"          # inertial V0, gamma0 (as the seed's tables); "seed_glide_relative":
                                         # V0, gamma0 relative to the water (a steady glide in the current);
                                         # "surface_rest"
    V0: float = 0.356                    # m/s, inertial (seed eq. 3.22)
    gamma0: float = -0.4060              # rad
    heading0: float = math.pi / 2        # rad from north, clockwise: east, the vertical plane's direction
    current: CurrentField = field(default_factory=CurrentField)
    current_hint: bool = True            # the plant sends the true current as CURRENT_HINT
    hint_sigma: float = 0.02             # m/s
    sensors: SensorConfig = field(default_factory=SensorConfig)
    faults: list[Fault] = field(default_factory=list)
    seed: int = 1
    ballast_offset: float = 0.0          # m^3: the plant's hull displaces this much more than its vehicle file says
    trim_offset: float = 0.0             # m: the plant's centre of gravity sits as if its moving mass were this much
                                         # further forward than the actuator reads (a pitch-trim error, + nose down)
    epoch_s: float = DEFAULT_EPOCH_S     # UTC seconds of sim time 0: the CAN log's absolute timestamps
    munk_moment: bool = False           # see plant/dynamics.py: the seed's C_m already holds it
    max_sim_time: float | None = None    # s; None: time_limit() derives it from the mission
    dt: float = spec().dt.value          # s, the firmware's step (interfaces/mission.toml)
    plant_substeps: int = 2              # plant RK4 steps per firmware step (20 Hz)
    mission: Mission = field(default_factory=Mission)
    priors: Priors = field(default_factory=Priors)


_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,63}")  # a run folder's name: no path, no dot first
_INITIAL = ("seed_glide", "seed_glide_relative", "surface_rest")
# Top-level numbers: (low, high, low included). Ranges say what the bench can fly, not physics.
_NUMBERS = {"target_depth": (0.0, 600.0, False), "V0": (0.0, 2.0, False), "gamma0": (-1.5, 1.5, True),
            "hint_sigma": (0.002, 0.51, True), "max_sim_time": (0.0, 1e7, False),
            "ballast_offset": (-300e-6, 300e-6, True), "trim_offset": (-0.02, 0.02, True), "heading0": (0.0, 2 * math.pi, True)}
_INTS = {"dives": (1, 10000), "seed": (0, 2**31 - 1), "plant_substeps": (1, 100)}
_BOOLS = ("current_hint", "munk_moment")
# Coefficients a scenario may scale for the plant, and by how much (issue 10's mismatch sweep).
SCALABLE = ("C_D0", "K", "C_L_alpha", "C_m_alpha", "C_m_q", "m_net", "I_q", "m_u", "m_w")
_SCALE_RANGE = (0.5, 2.0)
_TOP = {"name", "epoch", "vehicle", "vehicle_scale", "guidance", "initial", "current", "sensors", "faults", "mission", "priors",
        *_NUMBERS, *_INTS, *_BOOLS}


class _Reader:
    """Typed, ranged reads from a scenario document; every error names the file (on one line:
    shown_path) and the key."""

    def __init__(self, path: Path):
        self.path = path

    def fail(self, key, what) -> ScenarioError:
        key = "".join(c if c.isprintable() else ascii(c)[1:-1] for c in str(key))  # a TOML key may hold a newline
        return ScenarioError(f"{shown_path(self.path)}: {key}: {what}")

    def number(self, key, val, lo=-math.inf, hi=math.inf, lo_in=True) -> float:
        if isinstance(val, bool) or not isinstance(val, (int, float)) or not math.isfinite(val):
            raise self.fail(key, f"must be a finite number, got {val!r}")
        if not ((lo <= val if lo_in else lo < val) and val <= hi):
            raise self.fail(key, f"must be in {'[' if lo_in else '('}{lo:g}, {hi:g}], got {val!r}")
        return float(val)

    def integer(self, key, val, lo, hi) -> int:
        if isinstance(val, bool) or not isinstance(val, int) or not lo <= val <= hi:
            raise self.fail(key, f"must be an integer in [{lo}, {hi}], got {val!r}")
        return val

    def table(self, key, val) -> dict:
        if not isinstance(val, dict):
            raise self.fail(key, f"must be a table ([{key}]), got {val!r}")
        return val


def read_document(path: Path) -> tuple[dict, Path]:
    """The TOML document of a scenario file (found as given or in SCENARIO_DIR) and its path;
    ScenarioError says why it cannot be read."""
    if not path.exists() and (SCENARIO_DIR / path).exists():
        path = SCENARIO_DIR / path
    try:
        return tomllib.loads(path.read_bytes().decode("utf-8")), path
    except FileNotFoundError:
        raise ScenarioError(f"{shown_path(path)}: scenario file not found") from None
    except IsADirectoryError:
        raise ScenarioError(f"{shown_path(path)}: is a directory, not a scenario file") from None
    except UnicodeDecodeError as e:
        raise ScenarioError(f"{shown_path(path)}: not UTF-8 text ({e.reason} at byte {e.start})") from None
    except tomllib.TOMLDecodeError as e:
        raise ScenarioError(f"{shown_path(path)}: not valid TOML: {e}") from None
    except OSError as e:
        raise ScenarioError(f"{shown_path(path)}: cannot read: {e.strerror}") from None


def load_scenario(path: str | Path) -> Scenario:
    doc, path = read_document(Path(path))
    r = _Reader(path)
    if not doc:
        raise ScenarioError(f"{shown_path(path)}: empty scenario (give at least a name; see sil_harness/scenarios/default.toml)")
    for k in doc:
        if k not in _TOP:
            raise r.fail(k, "unknown key")
    name = doc.get("name", path.stem)
    if not isinstance(name, str) or not _NAME.fullmatch(name):
        raise r.fail("name", f"must be a plain name (letters, digits, _ . -; it names the run folder), got {name!r}")
    sc = Scenario(name=name, path=str(path))
    if "epoch" in doc:
        sc.epoch_s = _epoch(r, doc["epoch"])
    for k, (lo, hi, lo_in) in _NUMBERS.items():
        if k in doc:
            setattr(sc, k, r.number(k, doc[k], lo, hi, lo_in))
    for k, (lo, hi) in _INTS.items():
        if k in doc:
            setattr(sc, k, r.integer(k, doc[k], lo, hi))
    for k in _BOOLS:
        if k in doc:
            if not isinstance(doc[k], bool):
                raise r.fail(k, f"must be true or false, got {doc[k]!r}")
            setattr(sc, k, doc[k])
    if "vehicle" in doc:
        if not isinstance(doc["vehicle"], str):
            raise r.fail("vehicle", f"must be a path, got {doc['vehicle']!r}")
        p = Path(doc["vehicle"])
        sc.vehicle = str(p if p.is_absolute() else REPO_ROOT / p)
    for k, val in r.table("vehicle_scale", doc.get("vehicle_scale", {})).items():
        if k not in SCALABLE:
            raise r.fail(f"vehicle_scale.{k}", f"unknown coefficient (one of {', '.join(SCALABLE)})")
        sc.vehicle_scale[k] = r.number(f"vehicle_scale.{k}", val, *_SCALE_RANGE)
    for k, choices in (("guidance", ("optimal", "ldmax")), ("initial", _INITIAL)):
        if k in doc:
            if doc[k] not in choices:
                raise r.fail(k, f"must be one of {', '.join(map(repr, choices))}, got {doc[k]!r}")
            setattr(sc, k, doc[k])
    sc.current = _current(r, r.table("current", doc.get("current", {})), sc.target_depth)
    sc.sensors = _sensors(r, r.table("sensors", doc.get("sensors", {})))
    sc.mission = read_mission(r, r.table("mission", doc.get("mission", {})), sc)
    sc.priors = read_priors(r, r.table("priors", doc.get("priors", {})))
    if sc.mission.active:
        if not plant_vehicle(sc).has_rudder:
            raise r.fail("mission.waypoints", f"the vehicle {sc.vehicle} has no [rudder]: it cannot steer to waypoints")
        sc.sensors.compass = True  # a waypoint mission steers on the compass
    faults = doc.get("faults", [])
    if not isinstance(faults, list):
        raise r.fail("faults", f"must be a list of tables ([[faults]]), got {faults!r}")
    try:
        sc.faults = [Fault.from_toml(f, f"faults[{i}]") for i, f in enumerate(faults)]
    except FaultError as e:
        raise ScenarioError(f"{shown_path(path)}: {e}") from None
    return sc


def _epoch(r: "_Reader", val) -> float:
    """The mission's start as UTC: a TOML date-time with its offset (epoch = 2026-06-01T08:00:00Z)
    or the same as an ISO 8601 string. A local time without offset is refused: logs say UTC."""
    import datetime as dt
    if isinstance(val, str):
        try:
            val = dt.datetime.fromisoformat(val)
        except ValueError:
            raise r.fail("epoch", f"not an ISO 8601 date-time: {val!r}") from None
    if not isinstance(val, dt.datetime):
        raise r.fail("epoch", f"must be a date-time such as 2026-06-01T08:00:00Z, got {val!r}")
    if val.tzinfo is None:
        raise r.fail("epoch", f"give a UTC offset (2026-06-01T08:00:00Z), got {val.isoformat()}")
    return val.timestamp()


def plant_vehicle(sc: Scenario):
    """The vehicle in the water: the scenario's vehicle file with its vehicle_scale applied."""
    v = load_vehicle(sc.vehicle)
    return dataclasses.replace(v, **{k: getattr(v, k) * f for k, f in sc.vehicle_scale.items()}) if sc.vehicle_scale else v


def at_dive_buoyancy(sc: Scenario, v):
    """v at the net buoyancy its first dive flies, which the optima a run is judged against are
    solved at: the firmware pumps to its own file's dive volume (firmware/core/params.hpp, -m_net /
    rho of vehicles/slocum.toml, whatever the plant's vehicle says), and the plant's hull displaces
    ballast_offset beyond it. The file's vehicle without a ballast offset: the file's m_net. 30 cc
    light: 0.219 kg, not 0.25 (the pump trims it out once the ballast is learnt, from the second
    dive); no glide at 0.219 kg reaches the range of one at 0.25, so that is not the optimum to
    judge the first dive by. A vehicle_scale of m_net moves only the plant's first second (its
    start volume), until the pump reaches the firmware's."""
    firmware_dive_volume = load_vehicle(DEFAULT_VEHICLE).dive_volume
    return v.with_net_mass(v.net_mass(firmware_dive_volume + sc.ballast_offset))


GRADIENT_MAX = 1e-3  # 1/s: 1 m/s over a kilometre, far beyond an ocean current's horizontal shear


def _current(r: _Reader, cur: dict, target_depth: float) -> CurrentField:
    """u_c (east) and v_c (north), uniform or linear in depth (u_surface/u_bottom, v_surface/v_bottom
    to z_bottom), or a CSV depth profile; w_c (down); and `gradient` = [du/de, du/dn, dv/de, dv/dn]
    (1/s) for a field that varies along a leg."""
    known = {"u_c", "u_surface", "u_bottom", "v_c", "v_surface", "v_bottom", "z_bottom", "w_c", "profile_csv",
             "gradient"}
    for k in cur:
        if k not in known:
            raise r.fail(f"current.{k}", "unknown key")
    gradient = (0.0, 0.0, 0.0, 0.0)
    if "gradient" in cur:
        g = cur["gradient"]
        if not isinstance(g, list) or len(g) != 4:
            raise r.fail("current.gradient", f"must be [du/de, du/dn, dv/de, dv/dn] in 1/s, got {g!r}")
        gradient = tuple(r.number(f"current.gradient[{i}]", x, -GRADIENT_MAX, GRADIENT_MAX) for i, x in enumerate(g))
    if "profile_csv" in cur:
        if not isinstance(cur["profile_csv"], str):
            raise r.fail("current.profile_csv", f"must be a path, got {cur['profile_csv']!r}")
        for k in sorted(set(cur) - {"profile_csv", "gradient"}):
            raise r.fail(f"current.{k}", "not with profile_csv (the profile gives the current at every depth)")
        p = Path(cur["profile_csv"])
        field = CurrentField.from_csv(p if p.is_absolute() else r.path.parent / p)
        field.gradient = gradient
        return field
    v = {k: r.number(f"current.{k}", cur[k], -3.0, 3.0)
         for k in ("u_c", "u_surface", "u_bottom", "v_c", "v_surface", "v_bottom", "w_c") if k in cur}
    z_bottom = r.number("current.z_bottom", cur["z_bottom"], 0.0, 1e4, False) if "z_bottom" in cur else target_depth
    u0 = v.get("u_surface", v.get("u_c", 0.0))
    v0 = v.get("v_surface", v.get("v_c", 0.0))
    return CurrentField(u0, v.get("u_bottom", v.get("u_c", u0)), z_bottom, v.get("w_c", 0.0),
                        v_surface=v0, v_bottom=v.get("v_bottom", v.get("v_c", v0)), gradient=gradient)


def _sensors(r: _Reader, sens: dict) -> SensorConfig:
    cfg = SensorConfig()
    defaults = {f.name: getattr(cfg, f.name) for f in fields(SensorConfig)}
    for k, val in sens.items():
        if k not in defaults:
            raise r.fail(f"sensors.{k}", "unknown key")
        if isinstance(defaults[k], bool):
            if not isinstance(val, bool):
                raise r.fail(f"sensors.{k}", f"must be true or false, got {val!r}")
            setattr(cfg, k, val)
        else:  # sigmas, periods and depths are >= 0; a bias may have either sign
            lo = -math.inf if k.endswith("_bias") else 0.0
            setattr(cfg, k, r.number(f"sensors.{k}", val, lo, 1e6))
    return cfg


SLOWEST_GROUND_SPEED = 0.1     # m/s: a waypoint mission slower over ground than this is stuck
SLOWEST_VERTICAL_SPEED = 0.02  # m/s: the slowest dive or climb the bench flies (Table 3.5's 0.1 m/s
                               # updraft dives at 0.03 m/s); a mission longer than this allows is stuck


def time_limit(sc: Scenario) -> float:
    """The scenario's max_sim_time, or one derived from its mission: every dive down and up at
    SLOWEST_VERTICAL_SPEED, the pull-ups and push-overs, and the surface waits (issue 11: a fixed
    6000 s cut a 600 m mission off mid-climb, with no word)."""
    if sc.max_sim_time is not None:
        return sc.max_sim_time
    d = spec().default_mission()
    if sc.mission.active:  # every leg at SLOWEST_GROUND_SPEED, and a dive cycle per surfacing allowed
        pts = [(0.0, 0.0), *sc.mission.waypoints]
        legs = sum(math.dist(a, b) for a, b in zip(pts, pts[1:]))
        cycle = 2.0 * sc.target_depth / SLOWEST_VERTICAL_SPEED + 2 * 60.0 + d["surface_wait_max"]
        return legs / SLOWEST_GROUND_SPEED + sc.dives * d["surface_wait_max"] + cycle
    per_dive = 2.0 * sc.target_depth / SLOWEST_VERTICAL_SPEED + 2 * 60.0 + d["surface_wait_max"]
    return sc.dives * per_dive + 300.0


def inertial_start(sc: Scenario) -> tuple[float, float]:
    """(V0, gamma0) over ground of the scenario's initial glide (for the offline optimum)."""
    if sc.initial != "seed_glide_relative":
        return sc.V0, sc.gamma0
    u_c, w_c = sc.current.at(0.0)
    vx = sc.V0 * math.cos(sc.gamma0) + u_c
    up = sc.V0 * math.sin(sc.gamma0) - w_c  # z' = -V_r sin(gamma_r) + w_c
    return math.hypot(vx, up), math.atan2(up, vx)
