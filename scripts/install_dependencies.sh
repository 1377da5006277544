#!/usr/bin/env bash
# Install the Debian 12 packages the project needs (run as root). Does
# nothing when they are all present.
set -euo pipefail
packages=(
  cmake g++ make
  libdeal.ii-dev          # deal.II 9.4 with Trilinos, PETSc, p4est, MPI
  libeigen3-dev
  googletest libgtest-dev libbenchmark-dev
  libcgal-dev             # Delaunay tessellation of the DEM averaging
  zlib1g-dev              # compressed VTU files of the DEM
  gnuplot-nox             # PNG plots
  numdiff ccache
  gfortran                # the Fortran test UMATs of tests/abaqus
  clang-format            # scripts/check_format.sh
  python3-matplotlib      # scripts/plot_field.py
  paraview python3-paraview  # the test that opens the outputs in ParaView (pvbatch)
  xvfb xauth              # a display for pvbatch, which renders through X
  lammps                  # the DEM link to LAMMPS and its paired benchmark (lmp)
)
missing=()
for p in "${packages[@]}"; do
  dpkg -s "$p" > /dev/null 2>&1 || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_dependencies: all packages present"
  exit 0
fi
if [ "$(id -u)" -ne 0 ]; then
  echo "install_dependencies: missing packages: ${missing[*]}" >&2
  echo "run this script as root, or: sudo apt-get install -y ${missing[*]}" >&2
  exit 1
fi
echo "install_dependencies: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}" > /dev/null
echo "install_dependencies: done"
