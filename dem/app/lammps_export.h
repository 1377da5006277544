#pragma once
/**
 * @file
 * The biaxial test of cosserat-dem as a LAMMPS run (issue: a link to LAMMPS
 * for samples that outgrow one machine): the prepared sample (the state at
 * the end of the isotropic stage) as a data file, and an input script of the
 * same axial loading: the contact law (lammps_io.h), the walls as `fix
 * wall/gran` planes, the lateral walls driven by the servo of eq. 2.14 with
 * its integral part, the axial wall at the strain rate after the same
 * start-up, and the output that `cosserat-dem lammps DIR` reads back
 * (walls.txt, dump.atoms.*, dump.pairs.*).
 *
 * In the run directory: data.sample, in.biaxial, cosserat_export.txt (the
 * reference sizes and what the reader needs); run there with
 * `mpirun -np N lmp -in in.biaxial`.
 */

#include "dem/app/dem_parameters.h"

#include <map>
#include <string>

namespace cosserat::dem
{
/// Write the export of the prepared sample @p sim into @p lammps_dir.
template <int dim>
void export_lammps_biaxial(const std::string& lammps_dir, const RunParameters& rp,
                           const Simulation<dim>& sim);

/// cosserat_export.txt of an exported run: "key = value" lines.
std::map<std::string, std::string> read_export_info(const std::string& lammps_dir);
} // namespace cosserat::dem
