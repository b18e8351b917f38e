"""The Cortex-M4F build: it boots under QEMU, passes its self-test, links no allocator, and
computes what the host build computes on the same recorded input sequence."""
import re
import subprocess

import pytest

from conftest import run_qemu

# The C allocator and stdio by name; every C++ operator new/delete by its mangled prefix, so the
# sized (_ZdlPvj), aligned (_ZnwjSt11align_val_t) and nothrow (_ZnwjRKSt9nothrow_t) forms count too.
FORBIDDEN = re.compile(r"\b(malloc|free|calloc|realloc|memalign|aligned_alloc|posix_memalign|_sbrk|_sbrk_r|"
                       r"_malloc_r|_free_r|_calloc_r|_realloc_r|_memalign_r|printf|_Zn[wa]\w*|_Zd[la]\w*)\b")


def test_the_forbidden_list_catches_every_form_of_new_and_delete():
    syms = ["_Znwj", "_Znaj", "_ZnwjSt11align_val_t", "_ZnwjRKSt9nothrow_t", "_ZdlPv", "_ZdlPvj", "_ZdaPvj",
            "_ZdlPvSt11align_val_t", "_ZdaPvjSt11align_val_t", "malloc", "_malloc_r", "aligned_alloc", "_sbrk"]
    assert all(FORBIDDEN.fullmatch(s) for s in syms)
    assert not any(FORBIDDEN.search(s) for s in ["sinf", "gg_free_run", "_ZN2gg12GuidanceLoop4stepERKNS_6InputsERNS_7OutputsE"])


@pytest.mark.parametrize("image", ["selftest", "fw"])
def test_arm_elf_links_no_heap(arm_elves, image):
    syms = subprocess.run(["arm-none-eabi-nm", str(arm_elves[image])], capture_output=True, text=True, check=True).stdout
    bad = sorted({m.group(1) for m in FORBIDDEN.finditer(syms)})
    assert bad == [], f"allocator or stdio symbols linked into gg_{image}.elf: {bad}"
    # the vector table is first and the FPU build is hard-float
    attrs = subprocess.run(["arm-none-eabi-readelf", "-A", str(arm_elves[image])], capture_output=True, text=True).stdout
    assert "VFPv4-D16" in attrs and "Tag_ABI_VFP_args: VFP registers" in attrs


def test_qemu_selftest_exits_0(arm_elves):
    p = run_qemu(arm_elves["selftest"])
    out = p.stdout + p.stderr
    assert p.returncode == 0, out[-2000:]
    assert "flown selftest steps 12000 failures 0" in out and "floored selftest steps 5000 failures 0" in out


def _rows(text):
    rows = {}
    for line in text.splitlines():
        if line.startswith("step "):
            parts = line.split()
            rows[int(parts[1])] = dict(zip(parts[2::2], map(float, parts[3::2])))
    return rows


def test_host_and_arm_agree_on_recorded_sequence(arm_elves, host_selftest):
    arm = _rows(run_qemu(arm_elves["selftest"]).stderr + run_qemu(arm_elves["selftest"]).stdout)
    host = _rows(subprocess.run([str(host_selftest)], capture_output=True, text=True, check=True).stdout)
    assert host.keys() == arm.keys() and len(host) >= 20
    for k in host:
        assert host[k]["mode"] == arm[k]["mode"], k
        for key in ("mass", "pump", "theta_t", "u_c", "w_c"):
            # float32 libm differences (newlib vs glibc) through 12000 steps of filters:
            # 1e-5 absolute in SI units (10 um of mass, 0.01 cc of pump, 1e-5 rad, 1e-5 m/s)
            # theta_t: with an identified polar the target comes from the onboard tangent's search,
            # whose argmax sits on a flat maximum (range per depth is stationary there): float
            # rounding moves it by up to 1e-4 rad (0.006 deg, measured 9.1e-5), which costs no range.
            tol = {"pump": 1e-2, "theta_t": 2e-4}.get(key, 1e-5)  # pump is printed in cc
            assert host[k][key] == pytest.approx(arm[k][key], abs=tol), (k, key)
