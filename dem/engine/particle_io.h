#pragma once
/**
 * @file
 * Particle input (CSV) and output for ParaView (VTU files and PVD series)
 * of the particles and of the contact network.
 */

#include "dem/engine/simulation.h"

#include <string>
#include <utility>
#include <vector>

namespace cosserat::dem
{
/// Cells of one CSV line, with surrounding blanks removed.
std::vector<std::string> split_csv_line(const std::string& line);

/**
 * Add the particles of a CSV file to @p sim. Columns (comma separated, one
 * particle per line, an optional header line, '#' comments):
 *   2D: x, y, r, vx, vy, w
 *   3D: x, y, z, r, vx, vy, vz, wx, wy, wz
 * in m, m/s and rad/s. Throws std::runtime_error naming the file and line.
 * @return number of particles read
 */
template <int dim>
std::size_t read_particles_csv(const std::string& path, Simulation<dim>& sim);

/// Write the particles as a CSV file in the format read_particles_csv reads.
template <int dim>
void write_particles_csv(const std::string& path, const Simulation<dim>& sim);

/// Number of touching contacts of each particle (walls included).
template <int dim>
std::vector<unsigned int> coordination_numbers(const Simulation<dim>& sim);

/// Particles as VTK vertices with radius, velocity, spin and coordination number.
template <int dim>
void write_particles_vtu(const std::string& path, const Simulation<dim>& sim);

/// Contact network: one line per contact (particle centre to particle centre,
/// or to the contact point on a wall) with normal and tangential force.
template <int dim>
void write_contacts_vtu(const std::string& path, const Simulation<dim>& sim);

/// A PVD time series, rewritten after each added file.
class PvdSeries
{
public:
  explicit PvdSeries(std::string path) : path(std::move(path)) {}
  /// Add @p file (a name relative to the PVD's directory) at @p time.
  void add(double time, const std::string& file);

private:
  std::string path;
  std::vector<std::pair<double, std::string>> entries;
};
} // namespace cosserat::dem
