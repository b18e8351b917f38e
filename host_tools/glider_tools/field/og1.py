"""A SIL run as an OceanGliders OG1.0 netCDF file (xarray), the format glider data centres take.

One dimension, N_MEASUREMENTS (one per guidance step). What OG1 makes mandatory: TIME, LATITUDE,
LONGITUDE, DEPTH, the GPS fixes (TIME_GPS, LATITUDE_GPS, LONGITUDE_GPS: filled at the surface
samples, NaN below), TRAJECTORY, PLATFORM_MODEL, WMO_IDENTIFIER, PLATFORM_SERIAL_NUMBER and the
DEPLOYMENT_ time and place, with the mandatory global attributes (dates as YYYYmmddTHHMMss).
Then PRES, PITCH and the glider's own variables under upper-case names: the firmware's view
(GLIDER_DEPTH_MEASURED, GLIDER_PITCH_MEASURED, GLIDER_MODE) and the plant's (ANGLE_OF_ATTACK,
GLIDER_SPEED_THROUGH_WATER, GLIDER_PUMP_VOLUME, GLIDER_MASS_POSITION), and PHASE: 1 dive,
2 climb, 3 inflection (the pull-up and push-over), 0 surface. Positions: the along-track x laid
east of the reference point of telemetry/geo.py (a simulated glider has no GPS of its own below)."""
from __future__ import annotations

import datetime as dt
from pathlib import Path

import numpy as np

from ..mission_spec import spec
from ..telemetry.geo import ORIGIN, en_to_latlon

PHASES = {"surface": 0, "dive": 1, "climb": 2, "inflection": 3}
PHASE_OF_MODE = {"INIT": "surface", "DIVE": "dive", "GLIDE_DOWN": "dive", "PULLUP": "inflection",
                 "GLIDE_UP": "climb", "PUSHOVER": "inflection", "SURFACE": "surface", "ABORT": "climb",
                 "COMPLETE": "surface"}
GPS_DEPTH = 0.3  # m: a fix at shallower than this (the plant's sensors.gps_depth default)


class ExportError(ValueError):
    pass


def _stamp(t: float) -> str:
    return dt.datetime.fromtimestamp(t, dt.timezone.utc).strftime("%Y%m%dT%H%M%S")


def _vocab(name: str) -> str:
    return f"http://vocab.nerc.ac.uk/collection/OG1/current/{name}/"


def run_dataset(run_dir: str | Path, rho: float, g: float, glider: str = "sil-glider"):
    import xarray as xr
    from ..telemetry.logs import LogError, read_log
    run_dir = Path(run_dir)
    log = run_dir / "run.lcmlog"
    try:
        tables = read_log(log, {"TRUTH", "GUIDANCE"})
    except LogError as e:
        raise ExportError(str(e)) from None
    truth, guid = tables.rows.get("TRUTH", []), tables.rows.get("GUIDANCE", [])
    if not truth or not guid:
        raise ExportError(f"{log}: needs TRUTH and GUIDANCE messages (a SIL run's log)")
    by_step = {r["step"]: r for r in guid}
    truth = [r for r in truth if r["step"] in by_step]
    n = len(truth)
    T = lambda k: np.array([r[k] for r in truth], float)  # noqa: E731
    G = lambda k: np.array([by_step[r["step"]][k] for r in truth], float)  # noqa: E731
    time = T("utime") * 1e-6
    depth = T("s_depth")
    lat, lon = en_to_latlon(T("s_east"), T("s_north"))  # a waypoint mission's plan; the vertical plane is east
    modes = [spec().mode_name(int(by_step[r["step"]]["mode"])) for r in truth]
    phase = np.array([PHASES[PHASE_OF_MODE.get(m, "dive")] for m in modes], np.int8)
    at_surface = depth < GPS_DEPTH
    nan = np.full(n, np.nan)
    t_units = "seconds since 1970-01-01T00:00:00Z"

    def var(values, units, long_name, standard_name=None, **extra):
        attrs = {"units": units, "long_name": long_name, "vocabulary": _vocab(extra.pop("vocab", "")) if
                 extra.get("vocab") else None, **extra}
        if standard_name:
            attrs["standard_name"] = standard_name
        return ("N_MEASUREMENTS", values, {k: v for k, v in attrs.items() if v is not None})

    data = {
        "TIME": var(time, t_units, "time of measurement", "time", vocab="TIME", calendar="gregorian"),
        "LATITUDE": var(lat, "degrees_north", "latitude", "latitude", vocab="LATITUDE"),
        "LONGITUDE": var(lon, "degrees_east", "longitude", "longitude", vocab="LONGITUDE"),
        "DEPTH": var(depth, "m", "depth below the sea surface", "depth", vocab="DEPTH", positive="down"),
        "PRES": var(depth * rho * g / 1e4, "dbar", "sea water pressure, from depth", "sea_water_pressure",
                    vocab="PRES"),
        "PITCH": var(np.degrees(T("s_theta")), "degrees", "vehicle pitch, nose up positive", "platform_pitch",
                     vocab="PITCH"),
        "TIME_GPS": var(np.where(at_surface, time, nan), t_units, "time of each GPS fix", "time", vocab="TIME_GPS",
                        calendar="gregorian"),
        "LATITUDE_GPS": var(np.where(at_surface, lat, nan), "degrees_north", "latitude of each GPS fix",
                            "latitude", vocab="LATITUDE_GPS"),
        "LONGITUDE_GPS": var(np.where(at_surface, lon, nan), "degrees_east", "longitude of each GPS fix",
                             "longitude", vocab="LONGITUDE_GPS"),
        "PHASE": ("N_MEASUREMENTS", phase, {"long_name": "behavior of the glider at sea",
                                            "flag_values": np.array(list(PHASES.values()), np.int8),
                                            "flag_meanings": " ".join(PHASES), "vocabulary": _vocab("PHASE")}),
        "GLIDER_DEPTH_MEASURED": var(G("m_depth"), "m", "depth as the firmware measured it (pressure sensor)"),
        "GLIDER_PITCH_MEASURED": var(np.degrees(G("m_pitch")), "degrees", "pitch as the firmware measured it"),
        "GLIDER_MODE": ("N_MEASUREMENTS", G("mode").astype(np.int8),
                        {"long_name": "guidance mode (interfaces/mission.toml)",
                         "flag_values": np.arange(len(spec().modes), dtype=np.int8),
                         "flag_meanings": " ".join(m.lower() for m in spec().modes)}),
        "ANGLE_OF_ATTACK": var(np.degrees(T("s_alpha")), "degrees", "angle of attack (simulated truth)"),
        "GLIDER_SPEED_THROUGH_WATER": var(T("s_V_r"), "m s-1", "speed through the water (simulated truth)"),
        "GLIDER_PUMP_VOLUME": var(T("s_pump_volume") * 1e6, "cm3", "buoyancy pump volume, + pumped out (lighter)"),
        "GLIDER_MASS_POSITION": var(T("s_mass_position"), "m", "moving mass position, forward positive"),
    }
    t0, t1 = float(time[0]), float(time[-1])
    scalars = {
        "TRAJECTORY": ((), f"{glider}_{_stamp(t0)}", {"long_name": "trajectory name", "cf_role": "trajectory_id"}),
        "PLATFORM_MODEL": ((), "Slocum G2 (SIL model)", {"long_name": "model of the glider"}),
        "WMO_IDENTIFIER": ((), "none (simulated)", {"long_name": "WMO identifier of the glider"}),
        "PLATFORM_SERIAL_NUMBER": ((), glider, {"long_name": "glider serial number"}),
        "DEPLOYMENT_TIME": ((), t0, {"units": t_units, "long_name": "date of deployment", "calendar": "gregorian"}),
        "DEPLOYMENT_LATITUDE": ((), float(lat[0]), {"units": "degrees_north", "long_name": "latitude of deployment"}),
        "DEPLOYMENT_LONGITUDE": ((), float(lon[0]), {"units": "degrees_east", "long_name": "longitude of deployment"}),
    }
    now = dt.datetime.now(dt.timezone.utc).strftime("%Y%m%dT%H%M%S")
    attrs = {
        "title": f"gliderguide SIL run {run_dir.name}", "platform": "sub-surface gliders",
        "platform_vocabulary": "https://vocab.nerc.ac.uk/collection/L06/current/27/",
        "id": f"{glider}_{_stamp(t0)}", "comment": "Simulated: the gliderguide firmware flown in its SIL plant "
        "(positions laid east of a reference point; no real sea)",
        "contributor_name": "gliderguide", "contributor_email": "none", "contributor_role": "Data scientist",
        "contributor_role_vocabulary": "https://vocab.nerc.ac.uk/collection/W08/current/",
        "contributing_institutions": "gliderguide", "contributing_institutions_role": "Operator",
        "contributing_institutions_role_vocabulary": "https://vocab.nerc.ac.uk/collection/W08/current/",
        "rtqc_method": "none: simulated data", "start_date": _stamp(t0), "date_created": now,
        "time_coverage_start": _stamp(t0), "time_coverage_end": _stamp(t1),
        "featureType": "trajectory", "Conventions": "CF-1.10, OG-1.0",
        "geospatial_lat_min": float(lat.min()), "geospatial_lat_max": float(lat.max()),
        "geospatial_lon_min": float(lon.min()), "geospatial_lon_max": float(lon.max()),
        "reference_point": f"{ORIGIN[0]} N {ORIGIN[1]} E",
    }
    ds = xr.Dataset({k: v for k, v in data.items()} | {k: v for k, v in scalars.items()}, attrs=attrs)
    return ds


def write_og1(run_dir, out, rho: float, g: float) -> Path:
    ds = run_dataset(run_dir, rho, g)
    enc = {k: {"_FillValue": None} for k in ("TIME", "LATITUDE", "LONGITUDE", "DEPTH", "DEPLOYMENT_TIME",
                                             "DEPLOYMENT_LATITUDE", "DEPLOYMENT_LONGITUDE")}
    for k in ds.data_vars:
        if ds[k].dtype.kind == "f" and k not in enc:
            enc[k] = {"_FillValue": np.nan}
        if k in ("TIME", "TIME_GPS", "DEPLOYMENT_TIME"):
            enc.setdefault(k, {})["dtype"] = "float64"
    ds.to_netcdf(out, encoding=enc, format="NETCDF4")
    return Path(out)
