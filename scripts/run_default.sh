#!/usr/bin/env bash
# README command 1: install what is missing, build, and run the default job
# (the biaxial test of section 6.2 on 2 MPI ranks).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/install_dependencies.sh"
bash "$root/scripts/build.sh"
cd "$root"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
ranks=$(( $(nproc) >= 2 ? 2 : 1 ))
mpirun -np "$ranks" ./build/apps/cosserat parameters/biaxial.prm --overwrite
/usr/bin/python3 scripts/plot_field.py results/biaxial/solution.pvd --field omega \
  -o results/biaxial/omega.png || echo "(no omega.png: python3-matplotlib missing)"
echo "Results: $root/results/biaxial/ — open solution.pvd in ParaView; response.png shows the curves"
