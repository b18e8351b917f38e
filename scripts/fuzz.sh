#!/usr/bin/env bash
# libFuzzer (clang, with ASan and UBSan) on the firmware's input paths: the lockstep frame path
# (decoder, CRC, counters, tick, guidance), mission uploads, the SLCAN parser and the can_batch_t decoder.
#   scripts/fuzz.sh SECONDS_PER_TARGET [TARGET ...]   (default: all four)
#   FUZZ_RUNS=N scripts/fuzz.sh ...   runs N inputs per target instead (no time limit): the issue's
#   10 M executions per target are `make fuzz FUZZ_RUNS=10000000` (about 20 min on this machine)
# Seeds are committed in firmware/fuzz/corpus/TARGET; what a run finds stays in build/fuzz/.
# Prints "TARGET: N execs, K crashes" per target; exits 1 on any crash (its input is kept).
set -euo pipefail
cd "$(dirname "$0")/.."
secs=${1:-30}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(fuzz_lockstep fuzz_mission fuzz_slcan fuzz_batch)
need=()
command -v clang++ >/dev/null || need+=(clang)
dpkg-query -W -f='${Status}' libclang-rt-14-dev 2>/dev/null | grep -q "install ok installed" || need+=(libclang-rt-14-dev)
if [ ${#need[@]} -gt 0 ]; then
  if [ "$(id -u)" -ne 0 ]; then echo "fuzz: needs ${need[*]} (apt-get install ${need[*]})" >&2; exit 1; fi
  echo "fuzz: installing ${need[*]}"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${need[@]}" >/dev/null
fi
lcm_inc=$(.venv/bin/python -c 'import lcm, os; print(os.path.join(os.path.dirname(os.path.dirname(lcm.__file__)), "include"))')  # the wheel's include/
out=build/fuzz
mkdir -p "$out"
fw=firmware
flags=(-std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
       -DEIGEN_NO_MALLOC -I$fw/core -I$fw/bus -I$fw/generated -I$fw/platform/common -isystem /usr/include/eigen3)
core=($fw/core/*.cpp $fw/bus/frames.cpp $fw/bus/crc8.cpp $fw/bus/crc16.cpp $fw/bus/mission_upload.cpp $fw/bus/slcan.cpp)
clang -c -O1 -g -fsanitize=address,undefined -I$fw/generated $fw/generated/glider.c -o $out/glider.o
build() {  # target, extra sources/flags
  local t=$1; shift
  clang++ "${flags[@]}" "$@" "$fw/fuzz/$t.cpp" -o "$out/$t"
}
build fuzz_lockstep "${core[@]}" $fw/platform/common/lockstep.cpp $out/glider.o
build fuzz_mission "${core[@]}" $fw/platform/common/lockstep.cpp $out/glider.o
build fuzz_slcan $fw/bus/slcan.cpp
build fuzz_batch -I"$fw/generated/lcm" -isystem "$lcm_inc"
status=0
for t in "${targets[@]}"; do
  work=$out/corpus_$t
  mkdir -p "$work"
  cp -n $fw/fuzz/corpus/$t/* "$work"/ 2>/dev/null || true
  log=$out/$t.log
  if [ -n "${FUZZ_RUNS:-}" ]; then limit=(-runs="$FUZZ_RUNS"); else limit=(-max_total_time="$secs"); fi
  if (cd "$out" && "./$t" "${limit[@]}" -print_final_stats=1 "corpus_$t" > "$t.log" 2>&1); then crashes=0; else crashes=1; status=1; fi
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
  echo "$t: ${execs:-0} execs, $crashes crashes"
  [ $crashes -eq 0 ] || { grep -m3 -E "ERROR|SUMMARY|crash-" "$log" >&2 || true; }
done
exit $status
