#!/usr/bin/env bash
# ASan + UBSan builds of the firmware: the GoogleTest suite, then two whole SIL missions (the
# default one and a waypoint mission) flown by the sanitized glider_fw. UBSan's vptr check is off: it reports an invalid vptr inside
# LCM's own header (lcm-cpp-impl.hpp:98, LCMMHUntypedSubscription::cb_func) at the first datagram,
# before any of our code runs; everything else is on and fatal.
set -euo pipefail
cd "$(dirname "$0")/.."
lcm_prefix=$(.venv/bin/python -c 'import lcm, os; print(os.path.dirname(lcm.__file__))')
san="-fsanitize=address,undefined -fno-sanitize=vptr -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
cmake -S firmware -B build/asan -G Ninja -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS="$san" -DCMAKE_C_FLAGS="$san" \
      -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" -DGG_WITH_LCM=ON -DGG_LCM_PREFIX="$lcm_prefix" >/dev/null
cmake --build build/asan -j "${JOBS:-2}" >/dev/null
(cd build/asan && ctest --output-on-failure | tail -3)
bash scripts/netns.sh .venv/bin/python - <<'PY'
import sys, tempfile
from pathlib import Path
from glider_sil.runner import run
from glider_sil.scenario import load_scenario
failed = False
for name in ("default.toml", "waypoint_short.toml"):  # the vertical plane, and a waypoint mission (navigation)
    out = Path(tempfile.mkdtemp())
    r = run(load_scenario(name), out, firmware=Path("build/asan/platform/host/glider_fw"), step_timeout_s=30)
    log = (out / "firmware.log").read_text()
    bad = log.count("ERROR: AddressSanitizer") + log.count("runtime error")
    print(f"sanitized SIL mission {name}: {r.steps} steps, ended {r.ended}, {bad} sanitizer reports")
    failed = failed or bool(bad) or r.ended != "mission over"
sys.exit(1 if failed else 0)
PY
