"""The mission spec (`interfaces/mission.toml`): modes, reasons, flags, the step, the default
mission and the guidance loop's tunables, each with its unit, range and rationale.

Python reads the spec here (no generated copy that could drift); the firmware gets
`firmware/generated/mission_spec.hpp` from `cpp_header()` through `glider-tools tables`, which
`make check-generated` compares with the committed file. A spec that breaks a rule (a value out
of its own range, a missing doc, a duplicate name or bit) raises SpecError naming the key.
"""
from __future__ import annotations

import hashlib
import math
import tomllib
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from .vehicle import REPO_ROOT

SPEC_PATH = REPO_ROOT / "interfaces" / "mission.toml"


class SpecError(ValueError):
    """The mission spec breaks one of its rules; the message names the key."""


@dataclass(frozen=True)
class Param:
    name: str
    value: float | int | bool | str
    unit: str
    min: float | None
    max: float | None
    doc: str
    choices: tuple[str, ...] = ()


@dataclass(frozen=True)
class Spec:
    path: str
    sha256: str
    dt: Param
    modes: tuple[str, ...]
    mode_docs: tuple[str, ...]
    reasons: tuple[str, ...]
    reason_texts: tuple[str, ...]
    refusals: tuple[str, ...]       # MISSION_ACK.reason: why an upload was refused (0: accepted)
    refusal_texts: tuple[str, ...]
    flags: dict  # name -> (bit, doc)
    mission: dict  # name -> Param (the default mission)
    params: dict   # name -> Param (the tunables)

    def reason_text(self, i: int) -> str:
        return self.reason_texts[i] if 0 <= i < len(self.reason_texts) else f"reason {i}"

    def refusal_text(self, i: int) -> str:
        return self.refusal_texts[i] if 0 <= i < len(self.refusal_texts) else f"refusal {i}"

    def mode_name(self, i: int) -> str:
        return self.modes[i] if 0 <= i < len(self.modes) else str(i)

    def default_mission(self) -> dict:
        return {k: p.value for k, p in self.mission.items()}


def _param(section: str, name: str, d) -> Param:
    where = f"{section}.{name}"
    if not isinstance(d, dict) or "value" not in d or not str(d.get("doc", "")).strip():
        raise SpecError(f"{where}: needs a value and a doc")
    val = d["value"]
    if isinstance(val, str):
        choices = tuple(d.get("choices", ()))
        if val not in choices:
            raise SpecError(f"{where}: {val!r} is not one of its choices {choices}")
        return Param(name, val, "", None, None, d["doc"], choices)
    if isinstance(val, bool):
        return Param(name, val, "", None, None, d["doc"])
    lo, hi = d.get("min"), d.get("max")
    if "unit" not in d or lo is None or hi is None:
        raise SpecError(f"{where}: a number needs a unit, a min and a max")
    if not (math.isfinite(val) and lo <= val <= hi):
        raise SpecError(f"{where}: value {val} outside its range [{lo}, {hi}]")
    return Param(name, val, d["unit"], lo, hi, d["doc"])


def _named(doc, key: str, field: str) -> tuple[list, list]:
    names, extra = [], []
    for i, e in enumerate(doc.get(key, [])):
        if not e.get("name") or not str(e.get(field, "")).strip():
            raise SpecError(f"{key}[{i}]: needs a name and a {field}")
        if e["name"] in names:
            raise SpecError(f"{key}[{i}]: duplicate name {e['name']}")
        names.append(e["name"])
        extra.append(e[field])
    return names, extra


def load_spec(path: str | Path = SPEC_PATH) -> Spec:
    path = Path(path)
    try:
        raw = path.read_bytes()
        doc = tomllib.loads(raw.decode())
    except FileNotFoundError:
        raise SpecError(f"{path}: mission spec not found") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
        raise SpecError(f"{path}: not valid TOML: {e}") from None
    modes, mode_docs = _named(doc, "modes", "doc")
    reasons, texts = _named(doc, "reasons", "text")
    if len(set(texts)) != len(texts):
        raise SpecError(f"{path}: reasons: two reasons share a text")
    refusals, refusal_texts = _named(doc, "refusals", "text")
    if not refusals or refusals[0] != "ACCEPTED":
        raise SpecError(f"{path}: refusals: the first (0) must be ACCEPTED")
    flag_names, flag_docs = _named(doc, "flags", "doc")
    bits = [e.get("bit") for e in doc.get("flags", [])]
    if sorted(bits) != list(range(len(bits))) or len(bits) > 16:
        raise SpecError(f"{path}: flags: bits must be 0..N-1, each once, at most 16 (GUIDANCE_STATUS.flags)")
    if len(modes) > 16:
        raise SpecError(f"{path}: modes: at most 16 (GUIDANCE_STATUS.mode has 4 bits)")
    return Spec(path=str(path), sha256=hashlib.sha256(raw).hexdigest(),
                dt=_param("step", "dt", doc.get("step", {}).get("dt")),
                modes=tuple(modes), mode_docs=tuple(mode_docs), reasons=tuple(reasons), reason_texts=tuple(texts),
                refusals=tuple(refusals), refusal_texts=tuple(refusal_texts),
                flags={n: (b, d) for n, b, d in zip(flag_names, bits, flag_docs)},
                mission={k: _param("mission", k, d) for k, d in doc.get("mission", {}).items()},
                params={k: _param("params", k, d) for k, d in doc.get("params", {}).items()})


@lru_cache(maxsize=1)
def spec() -> Spec:
    """The project's spec, loaded once."""
    return load_spec()


# --- C++ ------------------------------------------------------------------------------------------

def _f32(x: float) -> str:
    from .codegen import f32
    return f32(x)


def _cpp_value(p: Param) -> tuple[str, str]:
    if isinstance(p.value, bool):
        return "bool", "true" if p.value else "false"
    if isinstance(p.value, str):  # a choice: its enum is named after the key (guidance -> Guidance)
        return p.name.capitalize(), f"{p.name.capitalize()}::{p.value.upper()}"
    if isinstance(p.value, int) and isinstance(p.min, int):
        return "int", str(p.value)
    return "float", _f32(p.value)


def _cpp_comment(p: Param) -> str:
    rng = f"[{p.min:g}, {p.max:g}]" if p.min is not None else ""
    head = " ".join(x for x in (p.unit, rng) if x)
    return f"  // {head}: {p.doc}" if head else f"  // {p.doc}"


def cpp_header(s: Spec) -> str:
    """firmware/generated/mission_spec.hpp: enums, names, the step, defaults and tunables."""
    lines = [f"// Generated by glider_tools.mission_spec from {Path(s.path).name}.",
             f"// mission spec sha256: {s.sha256}", "// Do not edit: change interfaces/mission.toml, run `make generate`.",
             "#pragma once", "", "#include <cstdint>", "", "namespace gg {", "",
             "enum class Mode : std::uint8_t {"]
    lines += [f"    {m} = {i},  // {d}" for i, (m, d) in enumerate(zip(s.modes, s.mode_docs))]
    lines += ["};", f"inline constexpr int mode_count = {len(s.modes)};", "",
              "enum class Reason : std::uint8_t {"]
    lines += [f"    {r} = {i},  // \"{t}\"" for i, (r, t) in enumerate(zip(s.reasons, s.reason_texts))]
    lines += ["};", f"inline constexpr int reason_count = {len(s.reasons)};", "",
              "// Why a mission upload was refused (MISSION_ACK.reason).", "enum class Refusal : std::uint8_t {"]
    lines += [f"    {r} = {i},  // \"{t}\"" for i, (r, t) in enumerate(zip(s.refusals, s.refusal_texts))]
    lines += ["};", f"inline constexpr int refusal_count = {len(s.refusals)};", ""]
    for p in s.mission.values():  # the mission's choices (on the wire as their index)
        if p.choices:
            lines.append(f"enum class {p.name.capitalize()} : std::uint8_t {{ "
                         + ", ".join(f"{g.upper()} = {i}" for i, g in enumerate(p.choices)) + " };")
    lines += ["", "// Status flags (bit set), reported in GUIDANCE_STATUS.", "enum Flag : std::uint16_t {"]
    lines += [f"    FLAG_{n} = 1u << {b},  // {d}" for n, (b, d) in sorted(s.flags.items(), key=lambda kv: kv[1][0])]
    lines += ["};", "", "// GUIDANCE_STATUS carries one 1-bit signal per flag (interfaces/glider.dbc, written from this",
              "// file): the codec struct's fields from the flag set.",
              "template <class Status>", "inline void set_status_flags(Status& s, std::uint16_t f) {"]
    lines += [f"    s.flag_{n.lower()} = static_cast<std::uint8_t>((f >> {b}) & 1u);"
              for n, (b, _) in sorted(s.flags.items(), key=lambda kv: kv[1][0])]
    lines += ["}", "", "namespace spec {", "",
              "inline constexpr const char* mode_names[mode_count] = {" + ", ".join(f'"{m}"' for m in s.modes) + "};",
              "inline constexpr const char* reason_texts[reason_count] = {",
              *[f'    "{t}",' for t in s.reason_texts], "};",
              "inline constexpr const char* refusal_texts[refusal_count] = {",
              *[f'    "{t}",' for t in s.refusal_texts], "};", "",
              "// The default mission (gg::Config's defaults; the flight image flies it).",
              f"inline constexpr float dt = {_f32(s.dt.value)};{_cpp_comment(s.dt)}"]
    for p in s.mission.values():
        typ, val = _cpp_value(p)
        lines.append(f"inline constexpr {typ} {p.name} = {val};{_cpp_comment(p)}")
    lines += ["", "// The admissible range of each number of the mission: an uploaded mission outside it is refused."]
    for p in s.mission.values():
        if p.min is not None:
            typ, _ = _cpp_value(p)
            lo, hi = (str(p.min), str(p.max)) if typ == "int" else (_f32(p.min), _f32(p.max))
            lines.append(f"inline constexpr {typ} {p.name}_min = {lo}, {p.name}_max = {hi};")
    lines += ["", "}  // namespace spec", "", "// Tunables of the guidance loop.", "namespace params {", ""]
    for p in s.params.values():
        typ, val = _cpp_value(p)
        lines.append(f"inline constexpr {typ} {p.name} = {val};{_cpp_comment(p)}")
    lines += ["", "}  // namespace params", "", "}  // namespace gg", ""]
    return "\n".join(lines)
