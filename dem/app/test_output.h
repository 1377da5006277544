#pragma once
/**
 * @file
 * The output files of the element tests: the VTU/PVD series of particles
 * and contacts, the rows of the main CSVs, the summary of their curves and
 * the gnuplot script of their plot.
 */

#include "dem/engine/experiments.h"
#include "dem/engine/particle_io.h"

#include <ostream>
#include <string>

namespace cosserat::dem
{
/// "particles_0003.vtu" for @p kind "particles" and @p k 3.
std::string snapshot_name(const std::string& kind, unsigned int k);

/// VTU/PVD writer of particles and contacts.
template <int dim>
struct Snapshots
{
  std::string dir;
  bool enabled;
  PvdSeries particles{dir + "/particles.pvd"}, contacts{dir + "/contacts.pvd"};
  unsigned int count = 0;
  void write(const Simulation<dim>& sim)
  {
    if (!enabled)
      return;
    const std::string p = snapshot_name("particles", count),
                      c = snapshot_name("contacts", count);
    write_particles_vtu<dim>(dir + "/" + p, sim);
    write_contacts_vtu<dim>(dir + "/" + c, sim);
    particles.add(sim.time, p);
    contacts.add(sim.time, c);
    ++count;
  }
};

/// Header and rows of dem_biaxial.csv (@p test names the biaxial variant).
void write_biaxial_header(std::ostream& out, int dim, const std::string& test);
void write_biaxial_row(std::ostream& out, const TestRow& r);
/// Header and rows of dem_simple_shear.csv (dem_periodic_shear.csv with
/// @p periodic).
void write_shear_header(std::ostream& out, int dim, bool periodic = false);
void write_shear_row(std::ostream& out, const TestRow& r);
/// profile.gp and, with gnuplot, profile.png of the periodic shear test's
/// profile.csv in @p dir (rotation and velocity across the layer).
void plot_profile(const std::string& dir);
/// stress_strain.gp and, with gnuplot, stress_strain.png of @p csv in @p dir.
void plot_biaxial(const std::string& dir, const std::string& csv, bool shear);
/// Peak and residual values for the summary: the peak over every step of
/// the loading from @p summary, the largest row and the last row of @p csv.
std::string curve_summary(const std::string& csv, bool shear,
                          const ExperimentSummary& summary);
} // namespace cosserat::dem
