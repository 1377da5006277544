#!/usr/bin/env bash
# README command 1: install what is missing, build, and run the default job
# (the element test: triaxial compression with the Table 6.1 parameters).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/install_dependencies.sh"
bash "$root/scripts/build.sh"
cd "$root"
./build/apps/cosserat-point run parameters/triaxial_compression.prm
echo "Results: $root/results/triaxial_compression/ (response.csv, response.png, used_parameters.prm)"
