"""Campaign files (sil_harness/campaigns/*.toml): a base scenario and the dimensions to vary.

    name = "smoke"
    base = "default.toml"          # a scenario: next to this file, in sil_harness/scenarios/, or a path
    seed = 20261216                # the random draws' seed: the same file gives the same members
    compare = "optimum"            # what each member is judged against (glider-sil run --compare)
    member_timeout_s = 900         # wall time after which a member is stopped and recorded as hung

    [grid]                         # every combination of these, in this order
    "current.u_c" = [-0.2, 0.0]    # a dotted key sets one scenario key ...
    current = [{ u_c = -0.2 }, { w_c = 0.1 }]   # ... a table replaces the whole [current]
    faults = ["none", "depth_spike_50m"]        # names from sil_harness/faults/library.toml

    [random]                       # `draws` members per grid point, each key drawn from its law
    draws = 2
    seed = { integers = [1, 1000000] }                 # inclusive
    "sensors.depth_sigma" = { uniform = [0.005, 0.05] }
    "vehicle_scale.C_D0" = { normal = [1.0, 0.1], clip = [0.6, 1.6] }
    "vehicle_scale.K" = { loguniform = [0.8, 1.25] }
    faults = { choice = ["none", "mass_jam_glide"] }

Each member is a complete scenario, written to OUT/members/NAME.toml, so `glider-sil run` flies any
one of them alone. The vehicle mismatch is the scenario's own [vehicle_scale] (the plant's vehicle
is the vehicle file with it applied), so a member file says all there is about its vehicle.
Every member is loaded through the scenario loader before anything runs: a campaign that would
make a bad scenario fails at once with the member's name and the loader's message."""
from __future__ import annotations

import copy
import hashlib
import itertools
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import tomli_w

from glider_tools.vehicle import REPO_ROOT

from ..cli import COMPARE
from ..plant.currents import ScenarioError
from ..scenario import load_scenario, read_document

CAMPAIGN_DIR = REPO_ROOT / "sil_harness" / "campaigns"
FAULT_LIBRARY = REPO_ROOT / "sil_harness" / "faults" / "library.toml"
LAWS = ("uniform", "loguniform", "normal", "integers", "choice")
_TOP = {"name", "base", "seed", "compare", "member_timeout_s", "grid", "random"}


class CampaignError(ScenarioError):
    """A campaign file that cannot give valid members; the message names the file and the key."""


@dataclass
class Member:
    name: str
    doc: dict                                   # the scenario document
    values: dict = field(default_factory=dict)  # dimension -> the value this member has


@dataclass
class Campaign:
    name: str
    path: str
    base: str
    seed: int
    compare: str
    member_timeout_s: float
    dimensions: list[str]
    members: list[Member]

    def digest(self) -> str:
        """What the members are: a results folder made by another campaign is refused."""
        h = hashlib.sha256()
        for m in self.members:
            h.update(tomli_w.dumps(m.doc).encode())
        return h.hexdigest()[:16]


def fault_library(path: Path = FAULT_LIBRARY) -> dict[str, dict]:
    try:
        lib = tomllib.loads(path.read_text())
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise CampaignError(f"{path}: cannot read the fault library: {e}") from None
    return lib


def _merge(into: dict, over: dict) -> None:
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(into.get(k), dict):
            _merge(into[k], v)
        else:
            into[k] = copy.deepcopy(v)


def apply_faults(doc: dict, names, lib: dict, where: str) -> None:
    """doc's faults become the named library entries' faults; their scenario keys are merged in."""
    names = [names] if isinstance(names, str) else names
    if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
        raise CampaignError(f"{where}: faults are library names (a name or a list of names), got {names!r}")
    faults = []
    for n in names:
        if n == "none":
            continue
        if n not in lib:
            raise CampaignError(f"{where}: {n!r} is not in {FAULT_LIBRARY.name} (one of none, {', '.join(lib)})")
        faults += copy.deepcopy(lib[n].get("faults", []))
        _merge(doc, lib[n].get("scenario", {}))
    doc["faults"] = faults


def _set(doc: dict, key: str, value, lib: dict, where: str) -> None:
    if key == "faults":
        apply_faults(doc, value, lib, where)
        return
    *parents, leaf = key.split(".")
    d = doc
    for p in parents:
        d = d.setdefault(p, {})
        if not isinstance(d, dict):
            raise CampaignError(f"{where}: {p!r} in {key!r} is not a table of the base scenario")
    d[leaf] = copy.deepcopy(value)


def _draw(rng: np.random.Generator, law: dict, where: str):
    if not isinstance(law, dict) or len(set(law) & set(LAWS)) != 1 or set(law) - set(LAWS) - {"clip"}:
        raise CampaignError(f"{where}: a law is one of {', '.join(LAWS)} (with an optional clip), got {law!r}")
    (kind,) = set(law) & set(LAWS)
    arg = law[kind]
    if kind == "choice":
        if not isinstance(arg, list) or not arg:
            raise CampaignError(f"{where}.choice: must be a non-empty list, got {arg!r}")
        return copy.deepcopy(arg[int(rng.integers(len(arg)))])
    if (not isinstance(arg, list) or len(arg) != 2
            or not all(isinstance(a, (int, float)) and not isinstance(a, bool) and math.isfinite(a) for a in arg)):
        raise CampaignError(f"{where}.{kind}: must be two finite numbers, got {arg!r}")
    a, b = arg
    if kind == "integers":
        if not all(isinstance(x, int) for x in arg) or a > b:
            raise CampaignError(f"{where}.integers: must be [low, high] integers, low <= high, got {arg!r}")
        return int(rng.integers(a, b + 1))
    if kind == "uniform":
        x = float(rng.uniform(a, b))
    elif kind == "loguniform":
        if not 0 < a <= b:
            raise CampaignError(f"{where}.loguniform: must be 0 < low <= high, got {arg!r}")
        x = float(math.exp(rng.uniform(math.log(a), math.log(b))))
    else:
        if b < 0:
            raise CampaignError(f"{where}.normal: [mean, sigma] with sigma >= 0, got {arg!r}")
        x = float(rng.normal(a, b))
    if "clip" in law:
        lo, hi = law["clip"]
        x = min(max(x, lo), hi)
    return x


def _find(path: Path, base_dirs: list[Path]) -> Path:
    for d in [Path("."), *base_dirs]:
        if (d / path).exists():
            return d / path
    return path


def _absolute_paths(doc: dict, scenario_path: Path) -> dict:
    """A member lives in another folder than its base: paths the loader resolves against the
    scenario's folder become absolute (the vehicle is resolved against the repository anyway)."""
    cur = doc.get("current")
    if isinstance(cur, dict) and isinstance(cur.get("profile_csv"), str) and not Path(cur["profile_csv"]).is_absolute():
        cur["profile_csv"] = str((scenario_path.parent / cur["profile_csv"]).resolve())
    return doc


def load_campaign(path: str | Path, members_dir: Path | None = None) -> Campaign:
    """The campaign and its members; with members_dir, each member's file is written there and
    loaded through the scenario loader (the check that makes every member a valid scenario)."""
    path = _find(Path(path), [CAMPAIGN_DIR])
    try:
        doc = tomllib.loads(path.read_bytes().decode("utf-8"))
    except FileNotFoundError:
        raise CampaignError(f"{path}: campaign file not found") from None
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as e:
        raise CampaignError(f"{path}: cannot read the campaign: {e}") from None
    for k in doc:
        if k not in _TOP:
            raise CampaignError(f"{path}: {k}: unknown key (one of {', '.join(sorted(_TOP))})")
    name = doc.get("name", path.stem)
    if not isinstance(name, str) or not name.replace("_", "").replace("-", "").isalnum():
        raise CampaignError(f"{path}: name: letters, digits, _ and - only, got {name!r}")
    if not isinstance(doc.get("base"), str):
        raise CampaignError(f"{path}: base: the base scenario's path is required")
    try:  # the scenario loader's own reading: its messages for a missing, unreadable or bad file
        base_doc, base_path = read_document(_find(Path(doc["base"]), [path.parent]))
    except ScenarioError as e:
        raise CampaignError(f"{path}: base: {e}") from None
    base_doc = _absolute_paths(base_doc, base_path)
    seed = doc.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise CampaignError(f"{path}: seed: must be an integer >= 0, got {seed!r}")
    compare = doc.get("compare", "optimum")
    if compare not in COMPARE:
        raise CampaignError(f"{path}: compare: one of {', '.join(COMPARE)}, got {compare!r}")
    timeout = doc.get("member_timeout_s", 900.0)
    if isinstance(timeout, bool) or not isinstance(timeout, (int, float)) or not 1.0 <= timeout <= 86400.0:
        raise CampaignError(f"{path}: member_timeout_s: must be in [1, 86400] s, got {timeout!r}")
    grid, rand = doc.get("grid", {}), doc.get("random", {})
    for k, t in (("grid", grid), ("random", rand)):
        if not isinstance(t, dict):
            raise CampaignError(f"{path}: {k}: must be a table ([{k}]), got {t!r}")
    rand = dict(rand)
    for table, t in (("grid", grid), ("random", rand)):
        for k in t:  # a dimension names a scenario key (its message must stay one line, whatever it is)
            if not all(part.isidentifier() for part in k.split(".")):
                raise CampaignError(f"{path}: {table}: {k!r} is not a scenario key (dotted names, e.g. current.u_c)")
    for k, vals in grid.items():
        if not isinstance(vals, list) or not vals:
            raise CampaignError(f"{path}: grid.{k}: must be a non-empty list of values, got {vals!r}")
    draws = rand.pop("draws", 1)
    if isinstance(draws, bool) or not isinstance(draws, int) or not 1 <= draws <= 100000:
        raise CampaignError(f"{path}: random.draws: must be an integer in [1, 100000], got {draws!r}")
    lib = fault_library()
    rng = np.random.default_rng(seed)
    members = []
    for point in itertools.product(*grid.values()):
        for _ in range(draws):
            values = dict(zip(grid, point))
            values |= {k: _draw(rng, law, f"{path}: random.{k}") for k, law in rand.items()}
            m_doc = copy.deepcopy(base_doc)
            for k, val in values.items():
                _set(m_doc, k, val, lib, f"{path}: {k}")
            m_name = f"{name}-{len(members):04d}"
            m_doc["name"] = m_name
            members.append(Member(m_name, m_doc, values))
    if not members:
        raise CampaignError(f"{path}: the campaign has no members")
    c = Campaign(name, str(path), str(base_path), seed, compare, float(timeout), [*grid, *rand], members)
    if members_dir is not None:
        write_members(c, members_dir)
    return c


def member_header(c: Campaign, m: Member) -> str:
    lines = [f"# Member of campaign {c.name!r} ({c.path}), base {c.base}."]
    lines += [f"#   {k} = {v!r}" for k, v in m.values.items()]
    return "\n".join(lines) + "\n"


def write_members(c: Campaign, members_dir: Path) -> list[Path]:
    members_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    for m in c.members:
        p = members_dir / f"{m.name}.toml"
        text = member_header(c, m) + tomli_w.dumps(m.doc)
        if not p.exists() or p.read_text() != text:
            p.write_text(text)
        try:
            load_scenario(p)
        except ScenarioError as e:
            raise CampaignError(f"{c.path}: member {m.name} ({m.values}) is not a valid scenario: {e}") from None
        paths.append(p)
    return paths
