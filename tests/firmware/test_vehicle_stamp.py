"""The firmware refuses to build against tables generated for another vehicle file: each
generated table carries its vehicle's SHA-256 stamp and a static_assert compares it with the
vehicle constants it is compiled with (polar_table.cpp, pullup.cpp, singular_arc.cpp)."""
import shutil
import subprocess

import pytest

from conftest import REPO
from glider_tools.codegen import GENERATED_DIR, polar_table_hpp
from glider_tools.vehicle import load_vehicle

CORE = REPO / "firmware" / "core"


def compile_core(source: str, firmware) -> subprocess.CompletedProcess:
    """Compiles one core file of a firmware tree (core/ includes ../generated/ by relative path)."""
    return subprocess.run(["g++", "-std=c++17", "-fsyntax-only", "-DEIGEN_NO_MALLOC", f"-I{firmware / 'core'}",
                           f"-I{firmware / 'generated'}", "-isystem", "/usr/include/eigen3",
                           str(firmware / "core" / source)], capture_output=True, text=True)


def tree(tmp_path):
    fw = tmp_path / "firmware"
    shutil.copytree(CORE, fw / "core")
    shutil.copytree(GENERATED_DIR, fw / "generated")
    return fw, fw / "generated"


@pytest.fixture(scope="module")
def other_vehicle(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("other")
    text = (REPO / "vehicles" / "slocum.toml").read_text().replace('name = "slocum"', 'name = "other"')
    p = tmp / "other.toml"
    p.write_text(text.replace("C_D0 = 0.056 ", "C_D0 = 0.060 "))
    return load_vehicle(p)


def test_the_committed_tables_compile(tmp_path):
    assert shutil.which("g++"), "g++ is missing: `make setup` installs it"
    fw, _ = tree(tmp_path)
    for source in ("polar_table.cpp", "pullup.cpp", "singular_arc.cpp"):
        p = compile_core(source, fw)
        assert p.returncode == 0, p.stderr


def test_a_table_for_another_vehicle_does_not_compile(tmp_path, other_vehicle):
    fw, gen = tree(tmp_path)
    (gen / "polar_table_data.hpp").write_text(polar_table_hpp(other_vehicle))  # the other vehicle's real table
    p = compile_core("polar_table.cpp", fw)
    assert p.returncode != 0
    assert "polar_table_data.hpp was generated for another vehicle file" in p.stderr


@pytest.mark.parametrize("header, source", [("pullup_schedule.hpp", "pullup.cpp"),
                                            ("singular_law.hpp", "singular_arc.cpp")])
def test_a_schedule_or_law_stamped_for_another_vehicle_does_not_compile(tmp_path, other_vehicle, header, source):
    fw, gen = tree(tmp_path)
    slocum = load_vehicle(REPO / "vehicles" / "slocum.toml")
    text = (gen / header).read_text()
    stamp = f"hash32 = 0x{slocum.sha256[:8]}u"
    assert stamp in text
    (gen / header).write_text(text.replace(stamp, f"hash32 = 0x{other_vehicle.sha256[:8]}u"))  # its stamp only
    p = compile_core(source, fw)
    assert p.returncode != 0 and f"{header} was generated for another vehicle file" in p.stderr
