#!/usr/bin/env bash
# Builds the scene-parser fuzzer with clang (libFuzzer + ASan + UBSan) and runs it, seeded with
# the scenes in data/ and the inputs in tests/fuzz/regressions. With SECONDS (default 20, as in
# CI) the run is reproducible: a fixed seed and a fixed number of inputs (20000 per second asked
# for) unless the time runs out first. A longer, random hunt: tests/fuzz/run_fuzzer.sh 3600 DIR
# random. Exits non-zero on any crash, hang or sanitizer report.
set -euo pipefail
seconds=${1:-20}
root=$(cd "$(dirname "$0")/../.." && pwd)
out=${2:-$root/build/fuzz}
mkdir -p "$out/corpus"
cp "$root"/data/scenes/*.toml "$out/corpus/"
# The inputs that once crashed toml++ 3.3 (non-ASCII text, a [?x] header), replayed every run.
cp "$root"/tests/fuzz/regressions/* "$out/corpus/"
# -DNDEBUG, as the shipped build: toml++ 3.3 has debug-only internal assertions that malformed
# input can reach (parse_key, parse_value; README, "Known issues"); under g++ with NDEBUG they
# compile to nothing. What the fuzzer hunts is what ships: memory errors (ASan), undefined
# behaviour such as a reachable __builtin_unreachable (UBSan), crashes and hangs.
clang++ -std=c++20 -O1 -g -DNDEBUG -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
  -I"$root/md/scene" "$root"/md/scene/*.cpp "$root/tests/fuzz/fuzz_scene.cpp" -lfmt -o "$out/fuzz_scene"
seed_flags="-seed=1 -runs=$((seconds * 20000))"
[ "${3:-}" = random ] && seed_flags=""
cd "$out"
# shellcheck disable=SC2086
./fuzz_scene $seed_flags -max_total_time="$seconds" -timeout=5 -rss_limit_mb=2048 -print_final_stats=1 corpus > fuzz.log 2>&1 || {
  grep -E "ERROR|SUMMARY|runtime error|#[0-9]+ 0x" fuzz.log | head -30
  echo "fuzz: FAILED (log: $out/fuzz.log)"
  exit 1
}
grep -E "stat::number_of_executed_units|stat::new_units_added" fuzz.log
echo "fuzz: no crash, hang or sanitizer report"
