"""Currents the plant flies through: uniform, linear in depth (Table 3.4), vertical, or a depth
profile from a CSV file (columns depth_m, u_c, w_c; linear interpolation, held beyond the ends).
Conventions (ERRATA): u_c > 0 tail current, w_c > 0 downdraft."""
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
            except (KeyError, TypeError, ValueError):
                raise ScenarioError(f"{path}:{i}: need numeric columns depth_m, u_c, w_c") from None
            if not all(map(math.isfinite, (z, u, w))):
                raise ScenarioError(f"{path}:{i}: non-finite value")
            prof.append((z, u, w))
        if len(prof) < 2:
            raise ScenarioError(f"{path}: a profile needs at least two rows")
        prof.sort()
        return cls(profile=prof)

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
