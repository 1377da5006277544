// Paired CPU-time comparison of the DEM engine and LAMMPS (lmp with the
// GRANULAR package) on the same dense packings: the packing of
// dem_benchmark (benchmark_packing.h) is generated once per dimension and
// normal law, written as a LAMMPS data file with the same contact law
// (lammps_io.h), walls, time step and skin, and both codes step it from
// there, alternately, round after round. Our time is the CPU time of
// step(n); LAMMPS's is the CPU time of its process with `run n` minus that
// of the same input with `run 0` (reading the data file, setting up), for
// LAMMPS's pair style granular (the contact law of lammps_io.h) and for its
// classic gran/hooke/history, gran/hooke and gran/hertz/history (faster; a
// mass-proportional dashpot of the same size for the mean pair). Cases:
// 2D/3D x linear/Hertz x friction on/off on one thread against one rank,
// and 3D linear with friction on two threads against two MPI ranks (CPU
// and wall time). Where the time of ours goes: the force evaluations alone
// (n calls of compute_forces() on the packing, no list build) against the
// whole step(n), and the neighbour-list builds of step(n).
//
//   dem_lammps_paired [ROUNDS] [PARTICLES] [STEPS] [CSV]   (default 3 20000 2000,
//                                                           dem_lammps_paired.csv)
#include "dem/benchmarks/benchmark_packing.h"
#include "dem/engine/fixes.h"
#include "dem/engine/generation.h"
#include "dem/engine/lammps_io.h"
#include "dem/engine/simulation.h"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>
#include <string>
#include <vector>

using namespace cosserat::dem;
namespace fs = std::filesystem;

namespace
{
double process_cpu_seconds()
{
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

double wall_seconds()
{
  return std::chrono::duration<double>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

struct Usage
{
  double cpu = 0, wall = 0;
};

/// Run @p args (argv[0] the program) in @p dir; CPU time of it and of its
/// waited-for children (the MPI ranks of mpirun).
Usage run_child(const std::vector<std::string>& args, const fs::path& dir)
{
  const double w0 = wall_seconds();
  const pid_t pid = fork();
  if (pid == 0)
  {
    if (chdir(dir.c_str()) != 0)
      _exit(127);
    std::vector<char*> argv;
    for (const auto& a : args)
      argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execvp(argv[0], argv.data());
    _exit(127);
  }
  int status = 0;
  rusage ru{};
  wait4(pid, &status, 0, &ru);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
  {
    std::fprintf(stderr, "dem_lammps_paired: %s failed in %s\n", args[0].c_str(),
                 dir.c_str());
    std::exit(1);
  }
  Usage u;
  u.cpu = ru.ru_utime.tv_sec + 1e-6 * ru.ru_utime.tv_usec + ru.ru_stime.tv_sec +
          1e-6 * ru.ru_stime.tv_usec;
  u.wall = wall_seconds() - w0;
  return u;
}

struct Case
{
  int dim;
  NormalLaw law;
  bool friction;
  unsigned int threads;
};

std::string label(const Case& c)
{
  std::ostringstream s;
  s << c.dim << "D " << (c.law == NormalLaw::hertz ? "Hertz" : "linear")
    << (c.friction ? ", friction 0.5" : ", frictionless") << ", " << c.threads
    << (c.threads == 1 ? " thread / 1 rank" : " threads / 2 ranks");
  return s.str();
}

/// The benchmark's contact law without local damping (LAMMPS has none);
/// frictionless: no tangential spring.
ContactParameters contact_of(const Case& c)
{
  ContactParameters p = benchmark_packing::contact(c.law);
  p.local_damping = 0.0;
  if (!c.friction)
  {
    p.friction = 0.0;
    p.tangential_stiffness_ratio = 0.0;
  }
  return p;
}

/// The packing of dem_benchmark for @p law, generated with its own contact
/// law and settled for one step (the contact histories of our runs).
template <int dim>
Simulation<dim> packing(NormalLaw law, unsigned int n)
{
  Simulation<dim> gen(benchmark_packing::contact(law));
  gen.set_threads(1);
  Vec<dim> aspect;
  for (int d = 0; d < dim; ++d)
    aspect[d] = 1.0;
  generate_in_box<dim>(gen, benchmark_packing::generation<dim>(n), aspect);
  return gen;
}

template <int dim>
void run_case(const Case& c, Simulation<dim> gen, unsigned int steps, int rounds,
              const fs::path& work, std::FILE* csv)
{
  const std::size_t n = gen.n_particles();
  // Our runs start from a copy with the case's contact law.
  std::ostringstream state;
  gen.contact = contact_of(c);
  gen.step(1);
  gen.save_state(state);
  const std::string saved = state.str();
  const BoxWalls<dim> box{gen};
  Vec<dim> lo, hi;
  for (int d = 0; d < dim; ++d)
  {
    lo[d] = box.lo(d) - 0.05 * box.extent(d);
    hi[d] = box.hi(d) + 0.05 * box.extent(d);
  }
  const fs::path dir = work / ("case_" + std::to_string(dim) + "d_" +
                               (c.law == NormalLaw::hertz ? "hertz" : "linear") +
                               (c.friction ? "_mu" : "_smooth"));
  fs::create_directories(dir);
  {
    std::ofstream data(dir / "data.sample");
    lammps::write_data_file<dim>(data, gen, lo, hi);
  }
  double r_min = 1e300;
  for (double r : gen.radii())
    r_min = std::min(r_min, r);
  const auto model = lammps::granular_model(gen.contact, dim);
  // The classic pair styles gran/hooke(/history) and gran/hertz/history (the
  // fastest of LAMMPS's granular styles, with the same stiffness, friction
  // and a mass-proportional dashpot of the same size for the typical pair).
  const ContactModel cm = ContactModel::compose(gen.contact, dim);
  double m_mean = 0;
  for (double m : gen.masses())
    m_mean += m;
  m_mean /= std::max<std::size_t>(1, gen.n_particles());
  auto classic = [&](const NormalCoefficients& nc, double mu)
  {
    std::ostringstream s;
    s << std::setprecision(17);
    const double k = nc.law == NormalLaw::hertz ? 4.0 / 3.0 * nc.e_star : nc.k_lin;
    const double k_ref = nc.law == NormalLaw::hertz ? 1e-3 * r_min * k : k;
    const double gamma_n = 2 * nc.zeta * std::sqrt(k_ref / (0.5 * m_mean));
    const double kt = gen.contact.tangential_stiffness_ratio *
                      (nc.law == NormalLaw::hertz ? 2 * nc.e_star : nc.k_lin);
    if (nc.law == NormalLaw::linear && !(mu > 0))
      s << "gran/hooke " << k << " 0 " << gamma_n << " 0 0 0";
    else
      s << (nc.law == NormalLaw::hertz ? "gran/hertz/history " : "gran/hooke/history ")
        << k << ' ' << kt << ' ' << gamma_n << ' '
        << (gen.contact.tangential_damping ? 0.5 * gamma_n : 0.0) << ' ' << mu << " 1";
    return s.str();
  };
  const std::string classic_pair = classic(cm.particle_pair, gen.contact.friction);
  const std::string classic_walls = classic(cm.particle_wall, gen.contact.wall_friction);
  for (const std::string style : {"granular", "classic"})
    for (unsigned int run : {steps, 0u})
    {
      std::ofstream in(dir / ("in." + style + "." + std::to_string(run)));
      in << std::setprecision(17) << "units si\ndimension " << dim
         << "\natom_style sphere\nboundary f f " << (dim == 2 ? "p" : "f")
         << "\ncomm_modify vel yes\nread_data data.sample\n"
         << "neighbor " << 0.5 * r_min
         << " bin\nneigh_modify delay 0 every 1 check yes\n";
      if (style == "granular")
        in << "pair_style granular\npair_coeff * * " << model.pair << "\n";
      else
        in << "pair_style " << classic_pair << "\npair_coeff * *\n";
      in << "timestep " << gen.time_step() << "\n"
         << "fix integrate all nve/sphere" << (dim == 2 ? " disc" : "") << "\n";
      if (dim == 2)
        in << "fix plane all enforce2d\n";
      for (int d = 0; d < dim; ++d)
        in << "fix w" << d << " all wall/gran "
           << (style == "granular" ? "granular " + model.wall : classic_walls.substr(5))
           << ' '
           << (d == 0   ? "x"
               : d == 1 ? "y"
                        : "z")
           << "plane " << box.lo(d) << ' ' << box.hi(d) << "\n";
      in << "thermo " << std::max(1u, run) << "\nrun " << run << "\n";
    }
  std::vector<std::string> lmp = {"lmp", "-log", "none", "-screen", "none", "-in"};
  if (c.threads > 1)
    lmp.insert(lmp.begin(),
               {"mpirun", "--oversubscribe", "-np", std::to_string(c.threads)});
  std::vector<double> ours_cpu, ours_wall, granular_cpu, granular_wall, classic_cpu,
      classic_wall, forces_cpu;
  std::uint64_t builds = 0;
  for (int r = 0; r < rounds; ++r)
  {
    {
      Simulation<dim> sim;
      std::istringstream s(saved);
      sim.load_state(s);
      sim.set_threads(c.threads);
      const std::uint64_t b0 = sim.n_neighbour_builds();
      const double c0 = process_cpu_seconds(), w0 = wall_seconds();
      sim.step(steps);
      ours_cpu.push_back(process_cpu_seconds() - c0);
      ours_wall.push_back(wall_seconds() - w0);
      builds = sim.n_neighbour_builds() - b0;
    }
    {
      // The force evaluations alone, on the packing as loaded.
      Simulation<dim> sim;
      std::istringstream s(saved);
      sim.load_state(s);
      sim.set_threads(c.threads);
      sim.compute_forces();
      const double c0 = process_cpu_seconds();
      for (unsigned int k = 0; k < steps; ++k)
        sim.compute_forces();
      forces_cpu.push_back(process_cpu_seconds() - c0);
    }
    for (const std::string style : {"granular", "classic"})
    {
      auto args = lmp;
      args.push_back("in." + style + "." + std::to_string(steps));
      const Usage full = run_child(args, dir);
      args.back() = "in." + style + ".0";
      const Usage setup = run_child(args, dir);
      (style == "granular" ? granular_cpu : classic_cpu).push_back(full.cpu - setup.cpu);
      (style == "granular" ? granular_wall : classic_wall)
          .push_back(full.wall - setup.wall);
    }
  }
  auto median = [](std::vector<double> v)
  {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  const double oc = median(ours_cpu), ow = median(ours_wall), fc = median(forces_cpu);
  const double gc = median(granular_cpu), cc = median(classic_cpu);
  const double gw = median(granular_wall), cw = median(classic_wall);
  const double ps = static_cast<double>(n) * steps;
  std::printf(
      "%-44s ours %6.2f CPU s (%5.2f M p-steps/CPU s; forces alone %4.0f %%, %llu "
      "list builds) | LAMMPS granular %6.2f (%5.2f), classic gran/* %6.2f (%5.2f) "
      "| ours/LAMMPS CPU %.3f / %.3f, wall %.3f / %.3f\n",
      label(c).c_str(), oc, ps / oc / 1e6, 100 * fc / oc,
      static_cast<unsigned long long>(builds), gc, ps / gc / 1e6, cc, ps / cc / 1e6,
      oc / gc, oc / cc, ow / gw, ow / cw);
  std::fflush(stdout);
  std::fprintf(
      csv, "%d,%s,%d,%u,%zu,%u,%d,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%llu,%.4f,%.4f\n",
      c.dim, c.law == NormalLaw::hertz ? "hertz" : "linear", c.friction ? 1 : 0,
      c.threads, n, steps, rounds, oc, ow, fc, gc, gw, cc, cw,
      static_cast<unsigned long long>(builds), oc / gc, oc / cc);
  std::fflush(csv);
}
} // namespace

int main(int argc, char** argv)
{
  const int rounds = argc > 1 ? std::atoi(argv[1]) : 3;
  const unsigned int n = argc > 2 ? std::atoi(argv[2]) : 20000;
  const unsigned int steps = argc > 3 ? std::atoi(argv[3]) : 2000;
  const std::string csv_path = argc > 4 ? argv[4] : "dem_lammps_paired.csv";
  if (rounds < 1 || n < 100 || steps < 10)
  {
    std::fprintf(stderr, "usage: dem_lammps_paired [ROUNDS >= 1] [PARTICLES >= 100] "
                         "[STEPS >= 10] [CSV]\n");
    return 2;
  }
  // mpirun of the two-rank case, also as root (containers, CI).
  setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 0);
  setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 0);
  std::FILE* csv = std::fopen(csv_path.c_str(), "w");
  if (!csv)
  {
    std::fprintf(stderr, "dem_lammps_paired: cannot write '%s'\n", csv_path.c_str());
    return 2;
  }
  std::fprintf(csv, "# dem_lammps_paired: CPU and wall seconds of STEPS steps, medians "
                    "of ROUNDS alternated rounds\n"
                    "dim,law,friction,threads,particles,steps,rounds,ours_cpu,ours_wall,"
                    "ours_forces_cpu,granular_cpu,granular_wall,classic_cpu,classic_wall,"
                    "ours_list_builds,ratio_granular,ratio_classic\n");
  const fs::path work =
      fs::temp_directory_path() / ("dem_lammps_paired_" + std::to_string(getpid()));
  fs::create_directories(work);
  std::printf("%u particles, %u steps, %d alternated rounds (medians); CPU time of the "
              "stepping\n",
              n, steps, rounds);
  const std::vector<Case> cases = {
      {2, NormalLaw::linear, true, 1}, {2, NormalLaw::linear, false, 1},
      {2, NormalLaw::hertz, true, 1},  {2, NormalLaw::hertz, false, 1},
      {3, NormalLaw::linear, true, 1}, {3, NormalLaw::linear, false, 1},
      {3, NormalLaw::hertz, true, 1},  {3, NormalLaw::hertz, false, 1},
      {3, NormalLaw::linear, true, 2}};
  // One packing per dimension and law, generated when first needed.
  std::map<std::pair<int, int>, Simulation<2>> packings2;
  std::map<std::pair<int, int>, Simulation<3>> packings3;
  for (const auto& c : cases)
  {
    const auto key = std::make_pair(c.dim, static_cast<int>(c.law));
    if (c.dim == 2)
    {
      if (!packings2.count(key))
        packings2.emplace(key, packing<2>(c.law, n));
      run_case<2>(c, packings2.at(key), steps, rounds, work, csv);
    }
    else
    {
      if (!packings3.count(key))
        packings3.emplace(key, packing<3>(c.law, n));
      run_case<3>(c, packings3.at(key), steps, rounds, work, csv);
    }
  }
  std::fclose(csv);
  fs::remove_all(work);
  std::printf("wrote %s\n", csv_path.c_str());
  return 0;
}
