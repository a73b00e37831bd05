#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds, and runs the main job (the README's first
# command). Today the main job describes the default track and computes its
# minimum-curvature reference line into results/; the full simulation study of the paper
# (collect, train, race both controllers, report, render) joins it as those parts land.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh release
kart=build/release/experiments/kart
mkdir -p results
"$kart" track info --track tracks/indoor180.csv
"$kart" track raceline --track tracks/indoor180.csv --out results/indoor180_raceline.csv
echo "results are in $(pwd)/results"
