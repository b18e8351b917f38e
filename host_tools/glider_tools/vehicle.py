"""Load and validate a vehicle file (`vehicles/<name>.toml`), derive R_m, W_m, R_I.

The vehicle file is the one source of truth for coefficients, masses and actuator limits.
Every problem with a file is reported as one `VehicleError` naming the file, the key and
what is wrong; the CLI turns it into exit code 2.
"""
from __future__ import annotations

import dataclasses
import hashlib
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

from .shown_path import shown_path

REPO_ROOT = Path(__file__).resolve().parents[2]
DEFAULT_VEHICLE = REPO_ROOT / "vehicles" / "slocum.toml"


class VehicleError(ValueError):
    """A vehicle file that cannot be used; the message names file, key and problem."""


# Rule kinds: "pos" > 0, "nonneg" >= 0, "neg" < 0, "any" finite, "str" text.
_SCHEMA: dict[str, dict[str, str]] = {
    "vehicle": {"name": "str", "description": "str"},
    "hydrodynamics": {"C_L_alpha": "pos", "C_D0": "pos", "K": "pos", "C_m0": "any",
                      "C_m_alpha": "neg", "C_m_q": "neg"},
    "geometry": {"S": "pos", "chord": "pos", "span": "pos", "hull_length": "pos",
                 "hull_diameter": "pos"},
    "environment": {"rho": "pos", "g": "pos"},
    "mass": {"m_vehicle": "pos", "m_u": "pos", "m_w": "pos", "I_q": "pos", "m_eff": "pos",
             "m_net": "pos"},
    "moving_mass": {"mass": "pos", "r1z": "pos", "r1x_min": "any", "r1x_max": "any",
                    "speed_max": "pos"},
    "pump": {"volume_min": "any", "volume_max": "any", "rate_max": "pos"},
    "drop_weight": {"mass": "pos"},
    "energy": {"pump_efficiency": "pos", "mass_shifter_efficiency": "pos", "mass_shifter_power": "nonneg",
               "hotel_power": "nonneg", "battery_capacity": "pos", "battery_voltage": "pos"},
    "limits": {"C_L_min": "pos", "C_L_max": "pos", "stall_margin": "pos"},
    "guidance": {"table_u_c_min": "any", "table_u_c_max": "any", "table_w_c_min": "any",
                 "table_w_c_max": "any"},
}
# Sections a vehicle file may have: [calibration] is written by `glider-tools calibrate` (the
# steady model's offsets for the pump reading and the pitch sensor); without it they are zero.
_OPTIONAL_SCHEMA: dict[str, dict[str, str]] = {
    "calibration": {"volume_offset": "any", "pitch_offset": "any", "w_rms": "nonneg"},
    # [rudder]: the heading actuator (issue 12). Without it the vehicle flies in its vertical plane
    # only (no scenario with waypoints can use it).
    "rudder": {"angle_max": "pos", "rate_max": "pos", "turn_time": "pos", "turn_length": "pos"},
}
_ORDERED_PAIRS = [  # (section, lower key, upper key)
    ("limits", "C_L_min", "C_L_max"),
    ("moving_mass", "r1x_min", "r1x_max"),
    ("pump", "volume_min", "volume_max"),
    ("guidance", "table_u_c_min", "table_u_c_max"),
    ("guidance", "table_w_c_min", "table_w_c_max"),
]


@dataclass(frozen=True)
class Vehicle:
    """A validated vehicle. Field names follow the file: `<section>_<key>` is flattened."""

    name: str
    path: str
    sha256: str  # hash of the file bytes: stamps generated tables
    C_L_alpha: float   # 1/rad
    C_D0: float
    K: float
    C_m0: float
    C_m_alpha: float   # 1/rad
    C_m_q: float       # s/rad
    S: float           # m^2
    chord: float       # m
    rho: float         # kg/m^3
    g: float           # m/s^2
    m_vehicle: float   # kg, in air
    m_u: float         # kg
    m_w: float         # kg
    I_q: float         # kg m^2
    m_eff: float       # kg
    m_net: float       # kg, positive = heavy (diving)
    mm_mass: float     # kg
    mm_r1z: float      # m
    mm_r1x_min: float  # m
    mm_r1x_max: float  # m
    mm_speed_max: float  # m/s
    pump_volume_min: float  # m^3
    pump_volume_max: float  # m^3
    pump_rate_max: float    # m^3/s
    drop_weight_mass: float  # kg, released in an abort that cannot rise
    energy_pump_efficiency: float          # -, hydraulic work / electrical energy of the pump
    energy_mass_shifter_efficiency: float  # -, mechanical work / electrical energy of the shifter
    energy_mass_shifter_power: float       # W, the shifter motor's draw while it moves
    energy_hotel_power: float              # W, avionics and sensors, always on
    energy_battery_capacity: float         # Wh
    energy_battery_voltage: float          # V, nominal
    C_L_min: float
    C_L_max: float
    stall_margin: float
    table_u_c: tuple[float, float]  # m/s
    table_w_c: tuple[float, float]  # m/s
    calib_volume_offset: float = 0.0       # m^3, added to the pump's reading ([calibration])
    calib_pitch_offset: float = 0.0        # rad, added to the measured pitch ([calibration])
    # [rudder] (0: none fitted). First-order turn: turn_time r' + r = V_r rudder / turn_length.
    rudder_angle_max: float = 0.0          # rad, full deflection either way
    rudder_rate_max: float = 0.0           # rad/s, servo slew
    rudder_turn_time: float = 0.0          # s, time constant of the turn rate
    rudder_turn_length: float = 0.0        # m: steady turn rate = V_r * rudder / turn_length

    @property
    def has_rudder(self) -> bool:
        return self.rudder_angle_max > 0.0

    # Reduced constants of eqs. (2.51)-(2.53).
    @property
    def R_m(self) -> float:  # 1/m
        return self.rho * self.S / (2.0 * self.m_eff)

    @property
    def W_m(self) -> float:  # m/s^2
        return self.m_net * self.g / self.m_eff

    @property
    def R_I(self) -> float:  # 1/m
        return self.rho * self.S * self.chord / (2.0 * self.I_q)

    @property
    def speed_scale(self) -> float:
        """sqrt(W_m / R_m), m/s: the steady optimum depends on currents only through
        u_c / speed_scale and w_c / speed_scale (V_r scales with it at any C_L)."""
        return math.sqrt(self.W_m / self.R_m)

    @property
    def alpha_stall(self) -> float:  # rad, the alpha at C_L_max
        return self.C_L_max / self.C_L_alpha

    def C_D(self, C_L):
        return self.C_D0 + self.K * C_L * C_L  # eq. (2.46)

    def net_mass(self, pump_volume: float) -> float:
        """Net (negative) buoyancy mass, kg, at a pump volume (m^3): the pump convention of the whole
        project is neutral at zero volume, each m^3 pumped out making the vehicle rho kg lighter."""
        return -self.rho * pump_volume

    @property
    def dive_volume(self) -> float:
        """The pump volume at which the net mass is the nominal m_net, m^3."""
        return -self.m_net / self.rho

    def with_net_mass(self, m_net: float) -> "Vehicle":
        return dataclasses.replace(self, m_net=float(m_net))


def _fail(path: Path, where: str, what: str) -> VehicleError:
    return VehicleError(f"{shown_path(path)}: {where}: {what}")


def load_vehicle(path: str | Path = DEFAULT_VEHICLE) -> Vehicle:
    path = Path(path)
    try:
        raw_bytes = path.read_bytes()
    except FileNotFoundError:
        raise VehicleError(f"{shown_path(path)}: vehicle file not found") from None
    except OSError as e:
        raise VehicleError(f"{shown_path(path)}: cannot read vehicle file: {e.strerror}") from None
    try:
        doc = tomllib.loads(raw_bytes.decode("utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
        raise VehicleError(f"{shown_path(path)}: not valid TOML: {e}") from None

    for section in doc:
        if section not in _SCHEMA and section not in _OPTIONAL_SCHEMA:
            raise _fail(path, f"[{section}]",
                        f"unknown section (expected one of {', '.join([*_SCHEMA, *_OPTIONAL_SCHEMA])})")
    vals: dict[tuple[str, str], object] = {}
    schema = _SCHEMA | {s: k for s, k in _OPTIONAL_SCHEMA.items() if s in doc}
    for section, keys in schema.items():
        table = doc.get(section)
        if table is None:
            raise _fail(path, f"[{section}]", "missing section")
        if not isinstance(table, dict):
            raise _fail(path, f"[{section}]", "must be a table")
        for key in table:
            if key not in keys:
                raise _fail(path, f"[{section}] {key}", "unknown key")
        for key, rule in keys.items():
            where = f"[{section}] {key}"
            if key not in table:
                raise _fail(path, where, "missing key")
            v = table[key]
            if rule == "str":
                if not isinstance(v, str):
                    raise _fail(path, where, f"must be a string, got {type(v).__name__}")
            else:
                if isinstance(v, bool) or not isinstance(v, (int, float)):
                    raise _fail(path, where, f"must be a number, got {type(v).__name__} {v!r}")
                v = float(v)
                if not math.isfinite(v):
                    raise _fail(path, where, f"must be finite, got {v}")
                if rule == "pos" and v <= 0:
                    raise _fail(path, where, f"must be positive, got {v}")
                if rule == "nonneg" and v < 0:
                    raise _fail(path, where, f"must be zero or positive, got {v}")
                if rule == "neg" and v >= 0:
                    raise _fail(path, where, f"must be negative (stabilising), got {v}")
            vals[(section, key)] = v
    for section, lo, hi in _ORDERED_PAIRS:
        if not vals[(section, lo)] < vals[(section, hi)]:
            raise _fail(path, f"[{section}] {lo}/{hi}",
                        f"inverted bounds: {lo} = {vals[(section, lo)]} must be < {hi} = {vals[(section, hi)]}")
    if vals[("limits", "stall_margin")] > 1.0:
        raise _fail(path, "[limits] stall_margin", "must be in (0, 1]")
    for key in ("pump_efficiency", "mass_shifter_efficiency"):
        if vals[("energy", key)] > 1.0:
            raise _fail(path, f"[energy] {key}", f"an efficiency is at most 1, got {vals[('energy', key)]}")

    def v(s: str, k: str) -> float:
        return vals[(s, k)]  # type: ignore[return-value]

    return Vehicle(
        name=str(vals[("vehicle", "name")]), path=str(path),
        sha256=hashlib.sha256(raw_bytes).hexdigest(),
        C_L_alpha=v("hydrodynamics", "C_L_alpha"), C_D0=v("hydrodynamics", "C_D0"),
        K=v("hydrodynamics", "K"), C_m0=v("hydrodynamics", "C_m0"),
        C_m_alpha=v("hydrodynamics", "C_m_alpha"), C_m_q=v("hydrodynamics", "C_m_q"),
        S=v("geometry", "S"), chord=v("geometry", "chord"),
        rho=v("environment", "rho"), g=v("environment", "g"),
        m_vehicle=v("mass", "m_vehicle"), m_u=v("mass", "m_u"), m_w=v("mass", "m_w"), I_q=v("mass", "I_q"),
        m_eff=v("mass", "m_eff"), m_net=v("mass", "m_net"),
        mm_mass=v("moving_mass", "mass"), mm_r1z=v("moving_mass", "r1z"),
        mm_r1x_min=v("moving_mass", "r1x_min"), mm_r1x_max=v("moving_mass", "r1x_max"),
        mm_speed_max=v("moving_mass", "speed_max"),
        pump_volume_min=v("pump", "volume_min"), pump_volume_max=v("pump", "volume_max"),
        pump_rate_max=v("pump", "rate_max"),
        drop_weight_mass=v("drop_weight", "mass"),
        energy_pump_efficiency=v("energy", "pump_efficiency"),
        energy_mass_shifter_efficiency=v("energy", "mass_shifter_efficiency"),
        energy_mass_shifter_power=v("energy", "mass_shifter_power"), energy_hotel_power=v("energy", "hotel_power"),
        energy_battery_capacity=v("energy", "battery_capacity"),
        energy_battery_voltage=v("energy", "battery_voltage"),
        calib_volume_offset=float(vals.get(("calibration", "volume_offset"), 0.0)),
        calib_pitch_offset=float(vals.get(("calibration", "pitch_offset"), 0.0)),
        rudder_angle_max=float(vals.get(("rudder", "angle_max"), 0.0)),
        rudder_rate_max=float(vals.get(("rudder", "rate_max"), 0.0)),
        rudder_turn_time=float(vals.get(("rudder", "turn_time"), 0.0)),
        rudder_turn_length=float(vals.get(("rudder", "turn_length"), 0.0)),
        C_L_min=v("limits", "C_L_min"), C_L_max=v("limits", "C_L_max"),
        stall_margin=v("limits", "stall_margin"),
        table_u_c=(v("guidance", "table_u_c_min"), v("guidance", "table_u_c_max")),
        table_w_c=(v("guidance", "table_w_c_min"), v("guidance", "table_w_c_max")),
    )
