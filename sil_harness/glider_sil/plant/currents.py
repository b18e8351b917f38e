"""Currents the plant flies through: uniform, linear in depth (Table 3.4), vertical, or a depth
profile from a CSV file (columns depth_m, u_c, w_c and optionally v_c; linear interpolation, held
beyond the ends), plus a field that varies linearly with horizontal position (long legs).
Conventions (ERRATA): u_c > 0 tail current, w_c > 0 downdraft. In three dimensions (issue 12) u_c
is the east component and v_c the north one; a vertical-plane run flies east, so its u_c is the
along-track current as before."""
from __future__ import annotations

import bisect
import csv
import math
from dataclasses import dataclass, field
from pathlib import Path


class ScenarioError(ValueError):
    """A scenario that cannot be run; the message names the file and the key."""


@dataclass
class CurrentField:
    u_surface: float = 0.0
    u_bottom: float = 0.0
    z_bottom: float = 100.0
    w_c: float = 0.0
    profile: list[tuple[float, float, float]] = field(default_factory=list)  # (z, u, w), sorted
    v_surface: float = 0.0   # m/s, north component at the surface ...
    v_bottom: float = 0.0    # ... and at z_bottom (linear between, as u)
    profile_v: list[float] = field(default_factory=list)  # v at each profile depth (CSV column v_c)
    # Horizontal gradient of the horizontal current, 1/s: (du/d east, du/d north, dv/d east,
    # dv/d north), about the origin: a field that changes along a leg of kilometres.
    gradient: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)

    @property
    def horizontal(self) -> bool:
        """True when the current has a north component or varies with position (a 3D current)."""
        return bool(self.v_surface or self.v_bottom or any(self.profile_v) or any(self.gradient))

    @classmethod
    def from_csv(cls, path: str | Path) -> "CurrentField":
        path = Path(path)
        try:
            with path.open() as f:
                rows = list(csv.DictReader(f))
        except FileNotFoundError:
            raise ScenarioError(f"{path}: current profile file not found") from None
        prof = []
        for i, r in enumerate(rows, start=2):
            try:
                z, u, w = float(r["depth_m"]), float(r["u_c"]), float(r["w_c"])
                v = float(r.get("v_c") or 0.0)
            except (KeyError, TypeError, ValueError):
                raise ScenarioError(f"{path}:{i}: need numeric columns depth_m, u_c, w_c (and v_c, if given)") from None
            if not all(map(math.isfinite, (z, u, w, v))):
                raise ScenarioError(f"{path}:{i}: non-finite value")
            prof.append((z, u, w, v))
        if len(prof) < 2:
            raise ScenarioError(f"{path}: a profile needs at least two rows")
        prof.sort()
        return cls(profile=[p[:3] for p in prof], profile_v=[p[3] for p in prof])

    def at(self, z: float) -> tuple[float, float]:
        if self.profile:
            zs = [p[0] for p in self.profile]
            i = bisect.bisect_right(zs, z)
            if i == 0:
                return self.profile[0][1], self.profile[0][2]
            if i == len(zs):
                return self.profile[-1][1], self.profile[-1][2]
            (z0, u0, w0), (z1, u1, w1) = self.profile[i - 1], self.profile[i]
            f = (z - z0) / (z1 - z0)
            return u0 + f * (u1 - u0), w0 + f * (w1 - w0)
        return self.u_surface + (self.u_bottom - self.u_surface) * z / self.z_bottom, self.w_c

    def at3(self, z: float, east: float, north: float) -> tuple[float, float, float]:
        """(u east, v north, w down) at depth z and horizontal position (east, north), m/s."""
        u, w = self.at(z)
        if self.profile:
            v = self._profile_v(z)
        else:
            v = self.v_surface + (self.v_bottom - self.v_surface) * z / self.z_bottom
        g = self.gradient
        if g[0] or g[1] or g[2] or g[3]:
            u += g[0] * east + g[1] * north
            v += g[2] * east + g[3] * north
        return u, v, w

    def _profile_v(self, z: float) -> float:
        if not self.profile_v:
            return 0.0
        zs = [p[0] for p in self.profile]
        i = bisect.bisect_right(zs, z)
        if i == 0:
            return self.profile_v[0]
        if i == len(zs):
            return self.profile_v[-1]
        f = (z - zs[i - 1]) / (zs[i] - zs[i - 1])
        return self.profile_v[i - 1] + f * (self.profile_v[i] - self.profile_v[i - 1])
