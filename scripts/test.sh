#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds, and runs every test (the README's second
# command; .ci/run calls it). Builds the release preset and runs its whole suite, then
# proves the deployment preset (no Bullet, no OSMesa) configures, builds and passes too.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
for preset in release deploy; do
  echo "== build ($preset)"
  bash scripts/build.sh "$preset"
  echo "== test ($preset)"
  ctest --preset "$preset" --output-on-failure
done
