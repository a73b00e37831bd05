#!/usr/bin/env bash
# Builds the libFuzzer targets of the file readers (the fuzz preset: clang, AddressSanitizer
# and UBSan) and runs each for SECONDS (default 30) from its seed corpus in tests/fuzz/corpus/,
# on a scratch copy of it (build/fuzz/corpus/). A finding (a crash, a sanitizer report, a
# timeout, an exception other than InputError) stops that target, leaves its input in
# build/fuzz/artifacts/ and makes the script exit non-zero after the others ran.
# Usage: scripts/fuzz.sh [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-30}
targets=(track_csv_fuzz command_csv_fuzz dataset_csv_fuzz race_yaml_fuzz gp_model_fuzz)
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz --target "${targets[@]}"
mkdir -p build/fuzz/artifacts
status=0
for target in "${targets[@]}"; do
  corpus=build/fuzz/corpus/$target
  mkdir -p "$corpus"
  cp -n tests/fuzz/corpus/"$target"/* "$corpus"/
  echo "== $target: ${seconds} s"
  if ! build/fuzz/tests/fuzz/"$target" "$corpus" -max_total_time="$seconds" -timeout=10 \
      -rss_limit_mb=4096 -max_len=65536 -print_final_stats=1 \
      -artifact_prefix=build/fuzz/artifacts/"$target"- 2>build/fuzz/"$target".log; then
    echo "$target: FINDING (build/fuzz/$target.log, build/fuzz/artifacts/$target-*)"
    tail -30 build/fuzz/"$target".log
    status=1
  else
    grep -E "stat::number_of_executed_units|cov:" build/fuzz/"$target".log | tail -2
  fi
done
exit $status
