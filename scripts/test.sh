#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds, and runs every test (the README's second
# command; .ci/run calls it):
#  1. the release preset and its whole suite (unit, end-to-end CLI and ROS tests);
#  2. the deployment preset (no Bullet, no OSMesa): it configures, builds and passes too;
#  3. the asan preset (AddressSanitizer + UBSan): the unit tests (the end-to-end CLI and
#     ROS tests, which run the release binaries' jobs again, stay release-only);
#  4. the libFuzzer targets of the file readers, 30 s each from their seed corpora
#     (scripts/fuzz.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
for preset in release deploy asan; do
  echo "== build ($preset)"
  bash scripts/build.sh "$preset"
  echo "== test ($preset)"
  if [ "$preset" = asan ]; then
    ctest --preset asan --output-on-failure -j2 -E '^(cli_|ros_)'
  else
    # Two at a time; the ROS test, which starts its own roscore, runs alone (RUN_SERIAL).
    ctest --preset "$preset" --output-on-failure -j2
  fi
done
echo "== fuzz"
bash scripts/fuzz.sh 30
