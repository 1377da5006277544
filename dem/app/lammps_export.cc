#include "dem/app/lammps_export.h"

#include "common/atomic_file.h"
#include "common/version.h"
#include "dem/engine/fixes.h"
#include "dem/engine/lammps_io.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace cosserat::dem
{
namespace
{
std::string num(double x)
{
  std::ostringstream s;
  s << std::setprecision(17) << x;
  return s.str();
}

const char* axis_name(int d)
{
  return d == 0 ? "x" : d == 1 ? "y" : "z";
}
} // namespace

template <int dim>
void export_lammps_biaxial(const std::string& dir, const RunParameters& rp,
                           const Simulation<dim>& sim)
{
  namespace fs = std::filesystem;
  {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec)
      throw WriteError("cannot create " + dir + ": " + ec.message());
  }
  const ExperimentParameters& p = rp.experiment;
  const BoxWalls<dim> box{sim};
  constexpr int a = dim - 1;
  const double xlo = box.lo(0), xhi = box.hi(0), bottom = box.lo(a), top = box.hi(a);
  const double h0 = top - bottom, w0 = xhi - xlo;
  const double depth = dim == 3 ? box.extent(1) : 1.0;
  double r_min = 1e300, solid = 0;
  for (double r : sim.radii())
  {
    r_min = std::min(r_min, r);
    solid += ball_volume<dim>(r);
  }
  // The LAMMPS box: room for the lateral walls to move out and the pilots.
  Vec<dim> lo, hi, centre;
  for (int d = 0; d < dim; ++d)
  {
    const double m = d == a ? 0.1 * h0 : 0.5 * box.extent(d);
    lo[d] = box.lo(d) - m;
    hi[d] = box.hi(d) + m;
    centre[d] = 0.5 * (box.lo(d) + box.hi(d));
  }
  // Type-2 pilot atoms carry the moving walls (their positions) and the
  // servo's integral parts (their offsets from the centre, over `scale`).
  const double scale = 0.2 * std::min(box.extent(0), h0) / p.max_wall_velocity;
  std::vector<Vec<dim>> pilots(5, centre);
  pilots[0][0] = xlo, pilots[1][0] = xhi, pilots[2][a] = top;
  const std::size_t n = sim.n_particles();
  const std::size_t id_xlo = n + 1, id_xhi = n + 2, id_top = n + 3, id_ilo = n + 4,
                    id_ihi = n + 5;
  {
    AtomicFile out(dir + "/data.sample");
    lammps::write_data_file<dim>(out, sim, lo, hi, pilots, 0.1 * r_min);
    out.commit();
  }
  const auto model = lammps::granular_model(sim.contact, dim);
  const ContactModel cm = ContactModel::compose(sim.contact, dim);
  const NormalCoefficients& wc = cm.particle_wall;
  const double dt = sim.time_step();
  // The loading: the ramp of the axial wall and the steps to the final strain.
  const double v_axial = p.strain_rate * h0;
  const unsigned long long ramp = p.axial_start_steps;
  const auto steps = static_cast<unsigned long long>(
      std::ceil(p.final_strain / (p.strain_rate * dt) + 0.5 * ramp + 1));
  const unsigned long long row_every = std::max<unsigned long long>(
      1, static_cast<unsigned long long>(std::llround(
             p.dense_output_strain_interval > 0
                 ? std::min(p.dense_output_strain_interval, p.output_strain_interval) /
                       (p.strain_rate * dt)
                 : p.output_strain_interval / (p.strain_rate * dt))));
  const unsigned long long dump_every =
      row_every * std::max<unsigned long long>(1, steps / row_every / 10);
  std::ostringstream s;
  s << std::setprecision(17);
  s << "# The axial loading of a cosserat-dem biaxial test (" << dim << "D), exported by "
    << version_text("cosserat-dem") << "\n"
    << "# from the state at the end of its isotropic stage (step " << sim.step_count
    << ", t = " << sim.time << " s).\n"
    << "# Run here: mpirun -np 2 lmp -in in.biaxial; read back: cosserat-dem lammps "
       "<this directory>\n"
    << "# Contact law: pair granular " << model.pair << "\n";
  for (const auto& what : model.not_exported)
    s << "# NOT EXPORTED (LAMMPS has no equivalent here): " << what << "\n";
  s << "units si\ndimension " << dim << "\natom_style sphere\natom_modify map array\n"
    << "boundary f f " << (dim == 2 ? "p" : "f") << "\ncomm_modify vel yes\n"
    << "newton off\nread_data data.sample\n"
    << "group grains type 1\ngroup pilots type 2\n"
    << "group p_xlo id " << id_xlo << "\ngroup p_xhi id " << id_xhi << "\ngroup p_top id "
    << id_top << "\ngroup i_xlo id " << id_ilo << "\ngroup i_xhi id " << id_ihi << "\n"
    << "neighbor " << 0.5 * r_min << " bin\n"
    << "neigh_modify delay 0 every 1 check yes exclude type 1 2 exclude type 2 2\n"
    << "pair_style granular\npair_coeff * * " << model.pair << "\n"
    << "timestep " << dt << "\n"
    << "fix integrate grains nve/sphere" << (dim == 2 ? " disc" : "") << "\n";
  if (dim == 2)
    s << "fix plane all enforce2d\n";
  s << "reset_timestep 0\n"
    << "# The walls: x lateral (servo), " << axis_name(a) << " axial"
    << (dim == 3 ? ", y plane strain (fixed)" : "") << ".\n"
    << "variable xlo equal x[" << id_xlo << "]\nvariable xhi equal x[" << id_xhi << "]\n"
    << "variable top equal " << axis_name(a) << "[" << id_top << "]\n"
    << "variable bottom equal " << bottom << "\n"
    << "variable dxlo equal v_xlo-(" << xlo << ")\nvariable dxhi equal v_xhi-(" << xhi
    << ")\nvariable dtop equal v_top-(" << top << ")\n";
  auto plane =
      [&](const std::string& name, int d, double at, int side, const std::string& move)
  {
    s << "region " << name << " plane";
    for (int e = 0; e < 3; ++e)
      s << ' ' << (e == d ? at : 0.0);
    for (int e = 0; e < 3; ++e)
      s << ' ' << (e == d ? side : 0);
    if (!move.empty())
    {
      s << " move";
      for (int e = 0; e < 3; ++e)
        s << ' ' << (e == d ? move : std::string("NULL"));
    }
    s << "\n";
  };
  plane("r_xlo", 0, xlo, 1, "v_dxlo");
  plane("r_xhi", 0, xhi, -1, "v_dxhi");
  plane("r_top", a, top, -1, "v_dtop");
  s << "fix w_xlo grains wall/gran/region granular " << model.wall
    << " region r_xlo contacts\n"
    << "fix w_xhi grains wall/gran/region granular " << model.wall
    << " region r_xhi contacts\n"
    << "fix w_top grains wall/gran/region granular " << model.wall
    << " region r_top contacts\n"
    << "fix w_bot grains wall/gran granular " << model.wall << ' ' << axis_name(a)
    << "plane " << bottom << " NULL contacts\n";
  if (dim == 3)
    s << "fix w_ylo grains wall/gran granular " << model.wall << " yplane " << box.lo(1)
      << " NULL contacts\n"
      << "fix w_yhi grains wall/gran granular " << model.wall << " yplane NULL "
      << box.hi(1) << " contacts\n";
  // The servo of eq. 2.14 on each lateral wall: the stiffness and dashpots of
  // its current contacts (per particle: flag times k and 2 zeta sqrt(m k)).
  const std::string area =
      dim == 3 ? "(v_top-v_bottom)*" + num(depth) : "(v_top-v_bottom)";
  s << "variable area equal " << area << "\n";
  for (const char* side : {"xlo", "xhi"})
  {
    const std::string w = std::string("w_") + side;
    const std::string sgn = std::string(side) == "xlo" ? "" : "-";
    std::string k_atom;
    if (wc.law == NormalLaw::linear)
      k_atom = num(wc.k_lin);
    else
      k_atom = num(2 * wc.e_star) + "*sqrt(radius*max(0,radius-" + sgn + "(x-v_" + side +
               ")))";
    s << "variable k_" << side << " atom f_" << w << "[1]*" << k_atom << "\n"
      << "variable b_" << side << " atom f_" << w << "[1]*" << num(2 * wc.zeta)
      << "*sqrt(mass*" << k_atom << ")\n"
      << "compute c_" << side << " grains reduce sum f_" << w << "[1] f_" << w
      << "[2] v_k_" << side << " v_b_" << side << "\n"
      << "variable s_" << side << " equal " << sgn << "c_c_" << side << "[2]/v_area\n"
      << "variable p_" << side << " equal (c_c_" << side << "[1]>0)*" << p.servo_alpha
      << "*v_area*(" << p.confining_stress << "-v_s_" << side << ")/(c_c_" << side
      << "[3]*" << dt << "+c_c_" << side << "[4]+(c_c_" << side << "[1]==0))\n"
      << "variable i_" << side << " equal (x[" << (side[1] == 'l' ? id_ilo : id_ihi)
      << "]-(" << centre[0] << "))/" << scale << "\n"
      << "variable w_" << side << " equal (c_c_" << side << "[1]>0)*(v_p_" << side
      << "+v_i_" << side << ")+(c_c_" << side << "[1]==0)*" << p.max_wall_velocity << "\n"
      << "variable vel_" << side << " equal (v_w_" << side << ">" << p.max_wall_velocity
      << ")*" << p.max_wall_velocity << "-(v_w_" << side << "<-" << p.max_wall_velocity
      << ")*" << p.max_wall_velocity << "+(v_w_" << side << ">=-" << p.max_wall_velocity
      << "&&v_w_" << side << "<=" << p.max_wall_velocity << ")*v_w_" << side << "\n"
      << "variable u_" << side << " equal " << sgn << "v_vel_" << side
      << "\n"
      // The integral part grows by g times the proportional part per step,
      // within +-v_max.
      << "variable g_" << side << " equal " << scale * p.servo_integral_gain / dt
      << "*v_p_" << side << "*((v_i_" << side << "<" << p.max_wall_velocity << ")*(v_p_"
      << side << ">0)+(v_i_" << side << ">-" << p.max_wall_velocity << ")*(v_p_" << side
      << "<0))\n"
      << "fix m_" << side << " p_" << side << " move variable NULL NULL NULL v_u_" << side
      << " NULL NULL\n"
      << "fix n_" << side << " i_" << side << " move variable NULL NULL NULL v_g_" << side
      << " NULL NULL\n";
  }
  // The axial wall: from rest to the strain rate over the start-up steps.
  s << "variable vel_top equal -" << v_axial;
  if (ramp > 0)
    s << "*((step<" << ramp << ")*step/" << ramp << "+(step>=" << ramp << "))";
  s << "\nfix m_top p_top move variable NULL NULL NULL "
    << (a == 1 ? "NULL v_vel_top NULL" : "NULL NULL v_vel_top") << "\n";
  // Output: the walls and the stress/atom sums every row, dumps every tenth.
  s << "compute c_top grains reduce sum f_w_top[1] f_w_top[" << 2 + a << "]\n"
    << "compute c_bot grains reduce sum f_w_bot[1] f_w_bot[" << 2 + a << "]\n";
  if (dim == 3)
    s << "compute c_ylo grains reduce sum f_w_ylo[1] f_w_ylo[3]\n"
      << "compute c_yhi grains reduce sum f_w_yhi[1] f_w_yhi[3]\n";
  s << "compute stress grains stress/atom NULL pair\n"
    << "compute stress_sum grains reduce sum c_stress[1] c_stress[2] c_stress[3] "
       "c_stress[4] c_stress[5] c_stress[6]\n"
    << "compute ke grains ke\ncompute rke grains erotate/sphere\n"
    << "variable ek equal c_ke+c_rke\n";
  s << "fix rows all print " << row_every
    << " \"$(step) $(time) ${xlo} ${xhi} ${bottom} ${top} ${s_xlo} ${s_xhi} "
       "$(c_c_top[2]) $(c_c_bot[2]) "
    << (dim == 3 ? "$(c_c_ylo[2]) $(c_c_yhi[2]) " : "0 0 ")
    << "$(c_c_xlo[1]) $(c_c_xhi[1]) $(c_c_top[1]) $(c_c_bot[1]) ${ek} "
       "$(c_stress_sum[1]) $(c_stress_sum[2]) $(c_stress_sum[3]) $(c_stress_sum[4]) "
       "$(c_stress_sum[5]) $(c_stress_sum[6])\" file walls.txt screen no title "
       "\"# step time xlo xhi bottom top sigma_xlo sigma_xhi f_top f_bottom f_ylo f_yhi "
       "n_xlo n_xhi n_top n_bottom kinetic_energy stress_xx stress_yy stress_zz "
       "stress_xy stress_xz stress_yz\"\n";
  std::string wall_columns;
  for (const char* w : {"w_xlo", "w_xhi", "w_bot", "w_top", "w_ylo", "w_yhi"})
  {
    if (dim == 2 && w[2] == 'y')
      continue;
    for (int c = 1; c <= 4; ++c)
      wall_columns += std::string(" f_") + w + "[" + std::to_string(c) + "]";
  }
  s << "dump atoms all custom " << dump_every
    << " dump.atoms.* id type x y z radius vx vy vz omegax omegay omegaz fx fy fz"
    << wall_columns << "\n"
    << "dump_modify atoms format float %.17g\n"
    << "compute pl grains pair/local dist fx fy fz p1 p2 p3\n"
    << "compute pp grains property/local patom1 patom2\n"
    << "dump pairs all local " << dump_every
    << " dump.pairs.* c_pp[1] c_pp[2] c_pl[1] c_pl[2] c_pl[3] c_pl[4] c_pl[5] c_pl[6] "
       "c_pl[7]\n"
    << "dump_modify pairs format float %.17g\n"
    << "thermo " << std::max<unsigned long long>(1, steps / 20) << "\n"
    << "thermo_style custom step time v_xlo v_xhi v_top v_s_xlo v_s_xhi\n"
    << "run " << steps << "\n";
  {
    AtomicFile out(dir + "/in.biaxial");
    out << s.str();
    out.commit();
  }
  std::ostringstream info;
  info << std::setprecision(17) << "dimension = " << dim << "\n"
       << "test = " << rp.test_name << "\n"
       << "confining_stress_Pa = " << p.confining_stress << "\n"
       << "h0 = " << h0 << "\nw0 = " << w0 << "\ndepth = " << depth << "\n"
       << "solid_volume = " << solid << "\n"
       << "strain_rate = " << p.strain_rate << "\nfinal_strain = " << p.final_strain
       << "\ntime_step = " << dt << "\nsteps = " << steps << "\n"
       << "particles = " << n << "\nplane_lo = " << (dim == 3 ? box.lo(1) : 0.0)
       << "\nplane_hi = " << (dim == 3 ? box.hi(1) : 0.0) << "\n"
       << "exported_by = " << version_text("cosserat-dem") << "\n";
  AtomicFile out(dir + "/cosserat_export.txt");
  out << info.str();
  out.commit();
}

std::map<std::string, std::string> read_export_info(const std::string& dir)
{
  std::ifstream in(dir + "/cosserat_export.txt");
  if (!in)
    throw std::runtime_error(dir + " holds no cosserat_export.txt: not a LAMMPS run "
                                   "exported by cosserat-dem ('Output/LAMMPS export')");
  std::map<std::string, std::string> m;
  for (std::string line; std::getline(in, line);)
  {
    const auto eq = line.find(" = ");
    if (eq != std::string::npos)
      m[line.substr(0, eq)] = line.substr(eq + 3);
  }
  return m;
}

template void export_lammps_biaxial<2>(const std::string&, const RunParameters&,
                                       const Simulation<2>&);
template void export_lammps_biaxial<3>(const std::string&, const RunParameters&,
                                       const Simulation<3>&);
} // namespace cosserat::dem
