#pragma once
/**
 * @file
 * Particle input (CSV) and output for ParaView (VTU files and PVD series)
 * of the particles and of the contact network.
 */

#include "dem/engine/simulation.h"

#include <array>
#include <string>
#include <utility>
#include <vector>

namespace cosserat::dem
{
/// Cells of one CSV line, with surrounding blanks removed.
std::vector<std::string> split_csv_line(const std::string& line);

/// One particle of a particle file, with the line it was read from.
template <int dim>
struct ParticleRecord
{
  Vec<dim> x{}, v{};
  Spin<dim> w{};
  double r = 0;
  std::size_t line = 0;
};

/// Default largest overlap a particle file may hold, as a fraction of the
/// smaller radius (particle-particle) or of the radius (particle-wall) [-]:
/// the final state of a test at a high confining stress is read back (3D
/// biaxial at 6000 kPa: up to 17 %), two particles put on one spot are not.
inline constexpr double default_max_file_overlap = 0.5;

/**
 * Read the particles of a CSV file. Columns (comma separated, one particle
 * per line, an optional header line, '#' comments):
 *   2D: x, y, r, vx, vy, w
 *   3D: x, y, z, r, vx, vy, vz, wx, wy, wz
 * in m, m/s and rad/s. A missing file, a directory, a value that is not a finite number,
 * a wrong number of columns or a radius <= 0 raise an InputError naming the
 * file and the line.
 */
template <int dim>
std::vector<ParticleRecord<dim>> read_particle_records(const std::string& path);

/**
 * Refuse (InputError naming the file and the lines) two particles that
 * coincide or overlap by more than @p max_overlap of the smaller radius,
 * and a particle whose centre lies behind one of @p walls or which overlaps
 * a wall by more than @p max_overlap of its radius.
 */
template <int dim>
void check_particle_records(const std::string& path,
                            const std::vector<ParticleRecord<dim>>& particles,
                            Span<const Wall<dim>> walls,
                            double max_overlap = default_max_file_overlap);

/**
 * Read, check against the walls already in @p sim, and add the particles of
 * a CSV file to @p sim (see read_particle_records, check_particle_records).
 * @return number of particles read
 */
template <int dim>
std::size_t read_particles_csv(const std::string& path, Simulation<dim>& sim,
                               double max_overlap = default_max_file_overlap);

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

/// A PVD time series, rewritten (through a temporary file and a rename)
/// after each added file, so it names only complete files.
class PvdSeries
{
public:
  explicit PvdSeries(std::string path) : path(std::move(path)) {}
  /// Add @p file (a name relative to the PVD's directory) at @p time.
  void add(double time, const std::string& file);
  /// The files so far, with their times.
  const std::vector<std::pair<double, std::string>>& files() const { return entries; }
  /// Replace the files (a resumed run) and rewrite the PVD.
  void restore(const std::vector<std::pair<double, std::string>>& files);

private:
  std::string path;
  std::vector<std::pair<double, std::string>> entries;
};
} // namespace cosserat::dem
