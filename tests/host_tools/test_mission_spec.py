"""The mission spec (interfaces/mission.toml) is the one source of the modes, reasons, flags, the
step, the default mission and the tunables: its rules are enforced, and what the firmware compiles
(generated/mission_spec.hpp) and what Python reads are the same facts."""
import shutil
import subprocess

import pytest

from glider_sil.scenario import Scenario
from glider_tools.mission_block import MissionBlock
from glider_tools import codegen
from glider_tools.mission_spec import SPEC_PATH, SpecError, load_spec, spec


def test_the_spec_keeps_its_own_rules():
    s = spec()
    assert s.modes[0] == "INIT" and len(s.modes) == len(set(s.modes)) <= 16
    assert len(s.reason_texts) == len(set(s.reason_texts))
    assert sorted(b for b, _ in s.flags.values()) == list(range(len(s.flags)))
    for p in list(s.params.values()) + [s.dt]:
        assert p.min <= p.value <= p.max and p.unit is not None and p.doc


@pytest.mark.parametrize("edit, key", [
    (("k_theta = { value = 0.06,", "k_theta = { value = 7.0,"), "params.k_theta"),
    (("unit = \"1/s\", min = 0.0, max = 5.0, doc = \"pitch-rate damping of the same mode\"", "unit = \"1/s\", min = 0.0, max = 5.0"), "params.k_q"),
    (('name = "DIVE"', 'name = "INIT"'), "modes[1]"),
    (("bit = 10", "bit = 12"), "flags"),
    (('value = "optimal"', 'value = "fastest"'), "mission.guidance"),
    (("[step]", "[step"), "not valid TOML"),
])
def test_a_broken_spec_is_refused_naming_the_key(tmp_path, edit, key):
    text = SPEC_PATH.read_text()
    assert edit[0] in text
    p = tmp_path / "mission.toml"
    p.write_text(text.replace(edit[0], edit[1], 1))
    with pytest.raises(SpecError, match=key.replace("[", r"\[").replace("]", r"\]")):
        load_spec(p)


def test_a_missing_spec_is_refused(tmp_path):
    with pytest.raises(SpecError, match="not found"):
        load_spec(tmp_path / "nope.toml")


def test_python_reads_the_default_mission_from_the_spec():
    d = spec().default_mission()
    sc = Scenario(name="x", path="x")
    assert (sc.target_depth, sc.dives, sc.guidance, sc.dt) == (d["target_depth"], d["dives"], d["guidance"],
                                                               spec().dt.value)
    b = MissionBlock()  # what an upload carries for a key the scenario leaves out
    assert (b.target_depth, b.dives, b.guidance, b.depth_min, b.yos_per_surfacing, b.capture_radius, b.steering,
            b.identify_polar) == (d["target_depth"], d["dives"], d["guidance"], d["depth_min"], d["yos_per_surfacing"],
                                  d["capture_radius"], d["steering"], d["identify_polar"])


def test_the_committed_header_is_the_spec(slocum):
    assert codegen.mission_spec_hpp(slocum) == (codegen.GENERATED_DIR / "mission_spec.hpp").read_text()


DRIVER = r"""
#include <cstdio>
#include "mission.hpp"
int main() {
    const gg::Config c;
    std::printf("%.9g %.9g %.9g %d %d %d %.9g %.9g %.9g %.9g %d\n", double(c.dt), double(c.target_depth),
                double(c.surface_depth), c.dives, int(c.guidance), c.surface_between_dives ? 1 : 0,
                double(c.gps_sigma), double(c.surface_wait_max), double(c.climb_check_period), double(c.climb_check_rise),
                c.identify_polar ? 1 : 0);
    for (int i = 0; i < gg::mode_count; ++i) std::printf("%s\n", gg::mode_name(static_cast<gg::Mode>(i)));
    for (int i = 0; i < gg::reason_count; ++i) std::printf("%s\n", gg::reason_name(static_cast<gg::Reason>(i)));
}
"""


def test_the_firmware_compiles_the_same_facts(tmp_path):
    """The C++ side, compiled: gg::Config's defaults and the mode and reason names are the spec's."""
    assert shutil.which("g++"), "g++ is installed by `make setup`"
    src = tmp_path / "drv.cpp"
    src.write_text(DRIVER)
    fw = codegen.REPO_ROOT / "firmware"
    subprocess.run(["g++", "-std=c++17", "-O1", f"-I{fw / 'core'}", f"-I{fw / 'generated'}", str(src),
                    str(fw / "core" / "mission.cpp"), "-o", str(tmp_path / "drv")], check=True)
    out = subprocess.run([str(tmp_path / "drv")], capture_output=True, text=True, check=True).stdout.splitlines()
    s, d = spec(), spec().default_mission()
    values = [float(x) for x in out[0].split()]
    guidance = s.mission["guidance"].choices.index(d["guidance"])
    want = [s.dt.value, d["target_depth"], d["surface_depth"], d["dives"], guidance, int(d["surface_between_dives"]),
            d["gps_sigma"], d["surface_wait_max"], d["climb_check_period"], d["climb_check_rise"], int(d["identify_polar"])]
    assert values == pytest.approx(want, rel=1e-7)   # float32 literals of the spec's values
    assert out[1:1 + len(s.modes)] == list(s.modes)
    assert out[1 + len(s.modes):] == list(s.reason_texts)
