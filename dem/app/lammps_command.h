#pragma once
/**
 * @file
 * `cosserat-dem lammps DIR [OUTPUT_DIR] [--no-calibration] [--overwrite]`:
 * read back a LAMMPS run of an exported biaxial test (lammps_export.h): its
 * walls.txt becomes lammps_biaxial.csv (the columns of dem_biaxial.csv), its
 * dumps the averaged stress of every dump (checked against LAMMPS's own
 * compute stress/atom, lammps_stress_check.csv), the averages on a grid and
 * the pore-ratio and rotation maps (the first and the last dump), and the
 * curve is calibrated as `cosserat-dem calibrate` does.
 */

#include <string>

namespace cosserat::dem
{
/// The command of argv[1] = "lammps"; returns the exit status.
int run_lammps_command(int argc, char** argv, const std::string& usage);
} // namespace cosserat::dem
