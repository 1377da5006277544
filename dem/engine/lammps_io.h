#pragma once
/**
 * @file
 * The link to LAMMPS (GRANULAR package, 2021 and later): the contact law of
 * a run as LAMMPS `pair_style granular` / `fix wall/gran granular` model
 * arguments, particles as a LAMMPS data file (atom_style sphere), and the
 * reading of LAMMPS dumps (`dump custom` of the atoms, `dump local` of
 * `compute pair/local` and `compute property/local`) into particle
 * snapshots for the averaging and the maps.
 *
 * The mapping of the contact law (verified against LAMMPS 29 Sep 2021 by
 * impacts and the tests of test_lammps.cc):
 *  - linear: `hooke k_n e_L`, damping `tsuji` (undamped: `velocity` with a
 *    zero coefficient), whose normal dashpot is
 *    alpha(e_L) sqrt(m* k_n) with LAMMPS's polynomial alpha(e): e_L is chosen
 *    so that alpha(e_L) = 2 zeta, our dashpot 2 zeta sqrt(m* k_n);
 *  - Hertz: `hertz 4/3 E* e_L`, F = 4/3 E* a delta with a = sqrt(R* delta),
 *    the Tsuji dashpot alpha sqrt(m* 4/3 E* a), alpha = 2 zeta sqrt(3/2);
 *  - tangential: `linear_history k_t x_t mu` (linear) or `mindlin_rescale
 *    ratio 2 E* x_t mu` (Hertz: k_t = ratio 2 E* a, the stored force scaled
 *    when a shrinks, as our incremental model), x_t = sqrt(ratio) (our
 *    tangential dashpot uses the same zeta with k_t), 0 without it;
 *  - walls: the same with the walls' stiffness (linear: our k of the wall
 *    material; Hertz: 4/3 E* of the wall material, R* = R), restitution and
 *    friction.
 * What differs: LAMMPS uses the full radii as lever arms (we use r - delta/2)
 * and does not spin the tangential history about the normal; it has no
 * Cundall local damping (runs to compare set Local damping = 0); rolling and
 * torsion resistance are not exported.
 */

#include "dem/engine/particle_snapshot.h"

#include <map>
#include <ostream>
#include <string>
#include <vector>

namespace cosserat::dem::lammps
{
/// LAMMPS's Tsuji damping factor alpha(e) (the polynomial of pair granular).
double tsuji_alpha(double e);
/// The restitution to give LAMMPS's Tsuji damping for the factor @p alpha
/// (its inverse, by bisection on [0, 1]).
double tsuji_restitution(double alpha);

/// The model arguments of `pair_coeff * *` and of `fix wall/gran granular`.
struct GranularModel
{
  std::string pair, wall;
  /// What is not exported (rolling, torsion, local damping), for a comment.
  std::vector<std::string> not_exported;
};
GranularModel granular_model(const ContactParameters& p, int dim);

/**
 * A LAMMPS data file (atom_style sphere) of the particles of @p sim in the
 * box [lo, hi] (2D: z in [-r_max, r_max], for a periodic z), type 1, with
 * their velocities and spins; @p extra atoms of type 2 (e.g. the pilots of
 * moving walls, radius @p extra_radius). 2D disks of unit thickness get the
 * density 3 rho/(4 r) of a sphere of their mass. Ids are particle index + 1.
 */
template <int dim>
void write_data_file(std::ostream& out, const Simulation<dim>& sim, const Vec<dim>& lo,
                     const Vec<dim>& hi, const std::vector<Vec<dim>>& extra = {},
                     double extra_radius = 0);

/// One frame of a LAMMPS dump (atoms of `dump custom` or entries of `dump
/// local`): the step, the box, the column names and the values.
struct DumpFrame
{
  std::uint64_t step = 0;
  double box[3][2] = {{0, 0}, {0, 0}, {0, 0}};
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  /// The index of column @p name; throws std::runtime_error naming the file
  /// and the columns there are.
  std::size_t column(const std::string& name) const;
  std::string source; ///< the file, for messages
};

/// All frames of a dump file (ITEM: TIMESTEP ... format, text); throws
/// std::runtime_error naming the file and the line of a malformed frame.
std::vector<DumpFrame> read_dump(const std::string& path);

/// A planar wall of the LAMMPS run: its position along its axis and its
/// normal direction (+1: the particles are on the high side).
struct DumpWall
{
  int axis = 0;
  double position = 0;
  int side = 1;
  /// The `contacts` columns of its fix in the atoms dump: flag, fx, fy, fz
  /// (the force on the particle), e.g. "f_wxlo[1]" ... "f_wxlo[4]".
  std::string flag, fx, fy, fz;
};

/**
 * The snapshot of @p atoms (columns id, x, y[, z], radius and, if there,
 * vx vy vz, omegax omegay omegaz) with the particle-particle contacts of @p
 * pairs (entries patom1, patom2, dist, the normal force components on
 * patom1 and its tangential force p1, p2, p3 of pair/local; column names as
 * @p pair_columns says) and the wall contacts of @p walls (from the atoms'
 * contact columns). Atoms of a type other than 1 are left out. Contacts
 * follow our conventions: normal from j to i, the point at r_i - delta/2
 * from i (r_i - delta on a wall), the force on i.
 */
struct PairColumns
{
  std::string atom1 = "c_pp[1]", atom2 = "c_pp[2]", dist = "c_pl[1]";
  std::string fx = "c_pl[2]", fy = "c_pl[3]", fz = "c_pl[4]";
  std::string tx = "c_pl[5]", ty = "c_pl[6]", tz = "c_pl[7]";
};
template <int dim>
ParticleSnapshot<dim> snapshot_from_dumps(const DumpFrame& atoms, const DumpFrame* pairs,
                                          const std::vector<DumpWall>& walls,
                                          const PairColumns& pair_columns = {});
} // namespace cosserat::dem::lammps
