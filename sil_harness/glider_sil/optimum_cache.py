"""A disk cache for the offline and achievable optima a run is judged against.

They depend only on the vehicle in the water, the current, the target depth and the start, not on
the noise seed or the faults, so the members of a campaign that share those solve them once
(the achievable optimum of Table 3.5's 0.10 m/s updraft takes longer than the mission itself).
The key also hashes the source of the host tools that solve them, so a code change never reads
a stale optimum."""
from __future__ import annotations

import dataclasses
import fcntl
import hashlib
import json
import os
import pickle
from pathlib import Path

import glider_tools


def _source_hash() -> str:
    h = hashlib.sha256()
    for p in sorted(Path(glider_tools.__file__).parent.glob("*.py")):
        h.update(p.name.encode() + p.read_bytes())
    return h.hexdigest()


def _key(kind: str, sc, v) -> str:
    c = sc.current
    from .scenario import at_dive_buoyancy, inertial_start
    parts = {"kind": kind, "vehicle": dataclasses.asdict(at_dive_buoyancy(sc, v)), "target_depth": sc.target_depth,
             "start": inertial_start(sc), "current": [c.u_surface, c.u_bottom, c.z_bottom, c.w_c, bool(c.profile)],
             "code": _source_hash()}
    return hashlib.sha256(json.dumps(parts, sort_keys=True, default=repr).encode()).hexdigest()[:32]


def _read(path: Path):
    try:
        return pickle.loads(path.read_bytes())
    except (OSError, pickle.UnpicklingError, EOFError):
        return None


def cached(kind: str, solve, sc, v, cache_dir: str | Path | None):
    """solve(sc, v), read from cache_dir/KIND-KEY.pkl when another run solved the same problem.
    Runs that need the same key at once take turns on a lock file (flock): the first solves, the
    others wait and read. Written atomically (temp file, rename): a reader never sees half a file."""
    if cache_dir is None:
        return solve(sc, v)
    path = Path(cache_dir) / f"{kind}-{_key(kind, sc, v)}.pkl"
    found = _read(path)
    if found is not None:
        return found
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path.with_suffix(".lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        found = _read(path)  # solved while this run waited
        if found is not None:
            return found
        result = solve(sc, v)
        tmp = path.with_suffix(f".tmp{os.getpid()}")
        tmp.write_bytes(pickle.dumps(result))
        os.replace(tmp, path)
    return result
