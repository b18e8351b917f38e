"""Where a SIL run lies on the Earth: its east and north metres (the vertical plane's along-track x
is east) around a reference point, for everything that needs a latitude and longitude (MAVLink,
OG1 files). A local tangent plane: over a glider's mission area (tens of km) its error is far
below a GPS fix's."""
from __future__ import annotations

import numpy as np

EARTH_R = 6378137.0           # m, WGS-84 equatorial radius (a local tangent plane is plenty for a glide)
ORIGIN = (41.0, -71.0)        # (lat, lon) deg: off Rhode Island, where Slocums are at home


def en_to_latlon(east, north, lat0: float = ORIGIN[0], lon0: float = ORIGIN[1]):
    """(lat, lon) in degrees of points east and north metres from (lat0, lon0)."""
    e, n = np.asarray(east, float), np.asarray(north, float)
    lat = lat0 + np.degrees(n / EARTH_R)
    lon = lon0 + np.degrees(e / (EARTH_R * np.cos(np.radians(lat0))))
    return lat, lon
