"""Firmware figures: ARM flash and static RAM, instructions per step under QEMU (-icount
shift=0: 1 instruction = 1 ns, SysTick at 25 MHz = 40 instructions a tick), host step time."""
import os
import re
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, os.path.dirname(__file__))
from common import report  # noqa: E402

REPO = Path(__file__).resolve().parents[1]


def main() -> None:
    subprocess.run(["make", "-s", "firmware", "firmware-arm"], cwd=REPO, check=True, capture_output=True)
    for image in ("fw", "selftest"):
        elf = REPO / "build" / "arm" / "platform" / "cortex_m" / f"gg_{image}.elf"
        text, data, bss = map(int, subprocess.run(["arm-none-eabi-size", str(elf)], capture_output=True, text=True,
                                                  check=True).stdout.splitlines()[1].split()[:3])
        report(f"gg_{image}.elf flash (text + data)", (text + data) / 1024, "KiB", goal="<= 64 KiB")
        report(f"gg_{image}.elf static RAM (data + bss)", (data + bss) / 1024, "KiB", goal="<= 16 KiB",
               extra="stack reserved separately: 8 KiB")
    elf = REPO / "build" / "arm" / "platform" / "cortex_m" / "gg_selftest.elf"
    p = subprocess.run(["qemu-system-arm", "-M", "mps2-an386", "-nographic", "-monitor", "none",
                        "-semihosting-config", "enable=on,target=native", "-icount", "shift=0,align=off,sleep=off",
                        "-kernel", str(elf)], capture_output=True, text=True, timeout=120)
    out = p.stdout + p.stderr
    mean = int(re.search(r"instructions_per_step_mean (\d+)", out).group(1))
    peak = int(re.search(r"instructions_per_step_max (\d+)", out).group(1))
    after_init = int(re.search(r"instructions_per_step_max_after_init (\d+)", out).group(1))
    report("guidance step on Cortex-M4 (QEMU icount), mean", mean, "inst", goal="<= 10000",
           extra="12000 steps of the flown self-test dive: identification, polar rebuilds, glides held short of and beyond the pitch limit")
    report("guidance step on Cortex-M4 (QEMU icount), worst", peak, "inst",
           extra="over it and 5000 steps of the floored dive (a tail current from the start: the pitch floor, then the held glide)")
    report("guidance step on Cortex-M4 (QEMU icount), worst after the first", after_init, "inst", goal="<= 20000",
           extra="includes the identified polar's rebuilds and the floor's steady-glide solves")
    fit_step = int(re.search(r"polar_fit_step_instructions_max (\d+)", out).group(1))
    report("polar fit, its dearest step on Cortex-M4 (QEMU icount)", fit_step, "inst",
           extra="added to the step that runs it: one residual evaluation of three glides, or the 6x6 solve and its posterior")
    held_sigma = int(re.search(r"held_sigma_instructions (\d+)", out).group(1))
    report("held glide's posterior alpha sigma on Cortex-M4 (QEMU icount)", held_sigma, "inst",
           extra="added to each step held on a flown polar fit: five steady sink rates")


if __name__ == "__main__":
    main()
