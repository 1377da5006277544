#include "dem/app/dem_parameters.h"

#include "common/parameter_file.h"

#include <deal.II/base/exceptions.h>

#include <cmath>
#include <fstream>
#include <sstream>

namespace cosserat::dem
{
using dealii::ParameterHandler;
using dealii::Patterns::Anything;
using dealii::Patterns::Bool;
using dealii::Patterns::Double;
using dealii::Patterns::Integer;
using dealii::Patterns::List;
using dealii::Patterns::Selection;

void declare_run_parameters(ParameterHandler& prm)
{
  prm.declare_entry("Dimension", "2", Integer(2, 3),
                    "2: disks of unit thickness; 3: spheres [-]");
  prm.declare_entry(
      "Test", "biaxial",
      Selection(
          "biaxial|biaxial stress boundary|simple shear|periodic shear|free motion"),
      "Test to run: biaxial (seed 2.2.1, servo walls), biaxial stress boundary "
      "(2.2.2, forces on boundary balls), simple shear (2.2.3, rotating side "
      "walls), periodic shear (a layer periodic along x (3D: and y) between rough "
      "layers of fixed particles, sheared at constant normal stress, as the FE "
      "problem of seed 6.4; profile.csv across the layer), free motion (particles "
      "from a CSV file, no loading)");
  prm.declare_entry("Threads", "2", Integer(1, 256), "Threads of the force loop [-]");
  std::ostringstream safety;
  safety << default_time_step_safety;
  prm.declare_entry(
      "Time step safety factor", safety.str(), Double(1e-4, 1.0),
      "Time step over the critical time step of eqs. 2.12-2.13 of one pair [-]; "
      "the default conserves energy in dense undamped packings (docs/dem.md); "
      "Hertz free motion also resolves an impact by 50 steps");

  prm.enter_subsection("Contact");
  using F = ContactSubModelFamily;
  prm.declare_entry(
      "Normal law", "linear", Selection(contact_sub_models(F::normal).selection()),
      "The normal contact model:" + contact_sub_models(F::normal).descriptions());
  prm.declare_entry(
      "Normal stiffness", "1e9", Double(0),
      "Linear normal stiffness k_n [N/m] (2D: per metre of disk thickness)");
  prm.declare_entry("Young's modulus", "70e9", Double(0),
                    "Particle Young's modulus for Hertz [Pa]");
  prm.declare_entry("Poisson's ratio", "0.25", Double(-0.99, 0.5),
                    "Particle Poisson ratio for Hertz [-]");
  prm.declare_entry(
      "Restitution coefficient", "0.5", Double(1e-6, 1.0),
      "Normal coefficient of restitution setting the dashpot; 1 = undamped [-]");
  prm.declare_entry("Tangential stiffness ratio", "0.5", Double(0),
                    "Tangential over normal stiffness [-]");
  prm.declare_entry(
      "Tangential model", "incremental",
      Selection(contact_sub_models(F::tangential).selection()),
      "The tangential contact model (the same results for the linear normal law):" +
          contact_sub_models(F::tangential).descriptions());
  prm.declare_entry("Friction coefficient", "0.577", Double(0),
                    "Particle-particle Coulomb friction [-]");
  prm.declare_entry("Wall friction coefficient", "0.0", Double(0),
                    "Particle-wall Coulomb friction [-]");
  prm.declare_entry(
      "Wall material", "rigid", Selection(contact_sub_models(F::wall).selection()),
      "What the walls are made of:" + contact_sub_models(F::wall).descriptions());
  prm.declare_entry("Wall Young's modulus", "200e9", Double(0),
                    "Wall material = own, Hertz: the walls' Young's modulus [Pa]");
  prm.declare_entry("Wall Poisson's ratio", "0.3", Double(-0.99, 0.5),
                    "Wall material = own, Hertz: the walls' Poisson ratio [-]");
  prm.declare_entry(
      "Wall normal stiffness", "1e9", Double(0),
      "Wall material = own, linear: the walls' spring k_w, in series with the "
      "particle's 2 k_n [N/m]");
  prm.declare_entry(
      "Wall restitution coefficient", "-1", Double(-1, 1.0),
      "Restitution of particle-wall contacts [-]; -1 = the particles' value");
  prm.declare_entry("Rolling stiffness ratio", "0.0", Double(0),
                    "Rolling over tangential stiffness (eqs. 2.9-2.10) [-]");
  prm.declare_entry("Rolling friction coefficient", "0.0", Double(0),
                    "Rolling resistance limit mu_r (quasi-force mu_r F_n) [-]; 0 = off");
  prm.declare_entry("Torsion stiffness ratio", "0.0", Double(0),
                    "Torsion over tangential stiffness (eq. 2.11, 3D) [-]");
  prm.declare_entry("Torsion friction coefficient", "0.0", Double(0),
                    "Torsion resistance limit mu_o [-]; 0 = off");
  prm.declare_entry("Density", "2650", Double(0), "Particle density [kg/m^3]");
  prm.declare_entry("Local damping", "0.7", Double(0, 1),
                    "Cundall's local (non-viscous) damping coefficient [-]; 0 = off");
  prm.leave_subsection();

  prm.enter_subsection("Sample");
  prm.declare_entry("Number of particles", "2000", Integer(1),
                    "Particles of the radius expansion [-]");
  prm.declare_entry("Mean radius", "0.5e-3", Double(0), "Mean particle radius [m]");
  prm.declare_entry("Radius ratio", "1.5", Double(1.0),
                    "Largest over smallest radius, uniform (seed: 3:2) [-]");
  prm.declare_entry("Pore ratio", "0.2", Double(0),
                    "Pore ratio reached by the radius expansion (seed 3D: 0.67; disks "
                    "jam near 0.2) [-]");
  prm.declare_entry("Aspect ratio", "2.0", Double(0), "Sample height over width [-]");
  prm.declare_entry(
      "Depth in diameters", "5", Double(0),
      "3D: sample depth between the plane-strain walls in mean diameters [-]");
  prm.declare_entry("Initial radius scale", "0.5", Double(0.01, 1.0),
                    "Radii at insertion over the final radii [-]");
  prm.declare_entry("Expansion stages", "20", Integer(1),
                    "Stages of the radius expansion [-]");
  prm.declare_entry("Steps per stage", "200", Integer(1),
                    "Time steps per expansion stage [-]");
  prm.declare_entry(
      "Unbalanced force threshold", "0.01", Double(0),
      "Static state: mean unbalanced over mean contact force below this [-]");
  prm.declare_entry("Kinetic energy threshold", "0.01", Double(0),
                    "Static state: kinetic over elastic energy below this [-]");
  prm.declare_entry("Maximum relaxation steps", "20000", Integer(0),
                    "Relaxation step limit [-]");
  prm.declare_entry("Generation friction", "0.0", Double(0),
                    "Friction during expansion and isotropic loading; low values give "
                    "dense samples [-]");
  prm.declare_entry(
      "Rough layer thickness", "1", Double(0.1, 10),
      "Periodic shear: the particles whose centres lie within this many mean "
      "diameters of the bottom or top wall become the rough layers (fixed) [-]");
  prm.declare_entry("Random seed", "12345", Integer(0),
                    "Seed of the random generator [-]");
  {
    std::ostringstream d;
    d << default_max_file_overlap;
    prm.declare_entry(
        "Maximum overlap", d.str(), Double(0, 0.99),
        "Free motion: largest overlap the particle file may hold, as a fraction of "
        "the smaller radius (particle-particle) or of the radius (particle-wall) "
        "[-]; the final state of a test at a high confining stress is a "
        "prestressed packing (3D biaxial at 6000 kPa: up to 17 %)");
  }
  prm.declare_entry(
      "Particle file", "", Anything(),
      "Free motion: CSV with x,y[,z],r,vx,vy[,vz],w (wx,wy,wz) in m, m/s, rad/s; "
      "a relative path is taken from the parameter file's directory");
  prm.leave_subsection();

  prm.enter_subsection("Loading");
  prm.declare_entry(
      "Confining pressure", "6000", Double(0),
      "Isotropic pressure, lateral pressure of the biaxial test and vertical pressure "
      "of simple shear and periodic shear, positive [kPa]");
  prm.declare_entry(
      "Servo relaxation factor", "0.3", Double(1e-6, 1.0),
      "alpha of eq. 2.14 [-]; the wall corrects this fraction of its stress error per "
      "step, larger values oscillate in loose 3D samples");
  prm.declare_entry(
      "Servo integral gain", "0.2", Double(0, 1),
      "Integral part of the servo: each step the wall's integral speed grows by this "
      "fraction of the speed of eq. 2.14, which removes the lag behind a dilating "
      "sample; 0 = the seed's proportional servo [-]");
  prm.declare_entry(
      "Axial start-up steps", "1000", Integer(0),
      "Biaxial test: the axial wall accelerates linearly from rest to its speed over "
      "this many steps, so that the lateral servo follows the first lateral "
      "expansion (a jump of the wall speed overshot the lateral stress by 1.2 % in "
      "3D); periodic shear: the top layer likewise; 0 = at once [-]");
  prm.declare_entry("Maximum wall velocity", "1.0", Double(0),
                    "Largest servo wall speed [m/s]");
  prm.declare_entry("Stress tolerance", "0.01", Double(0),
                    "Isotropic stage ends at this relative stress error [-]");
  prm.declare_entry("Maximum isotropic steps", "200000", Integer(1),
                    "Step limit of the isotropic stage [-]");
  prm.declare_entry(
      "Boundary ball force", "seed", Selection("seed|tributary area"),
      "Stress boundary: seed = F = P pi r^2 (3D), P 2r (2D) on the balls whose contacts "
      "all lie in their inner half (eq. 2.15); tributary area = the outermost ball over "
      "each half-diameter tile of the side carries P times the tile area");
  prm.declare_entry(
      "Strain rate", "5", Double(0),
      "Axial strain rate (biaxial) or shear strain rate (simple shear; periodic "
      "shear: the top layer's speed over the layer's height at the shear start) [1/s]");
  prm.declare_entry(
      "Shear local damping", "0", Double(0, 1),
      "Periodic shear: Cundall's local damping during the shear stage (the earlier "
      "stages use Contact/Local damping) [-]; it opposes the absolute velocities, so it "
      "drags the layer's flow towards rest and pins the shear next to the moving layer "
      "(0.7 did); 0 = only the contacts' dashpots");
  prm.declare_entry("Final strain", "0.1", Double(0, 1),
                    "Final axial or shear strain, magnitude (periodic shear: U/H) [-]");
  prm.leave_subsection();

  prm.enter_subsection("Free motion");
  prm.declare_entry("End time", "1e-3", Double(0), "Simulated time, > 0 [s]");
  prm.declare_entry("Gravity", "0, 0, 0", List(Double(), 2, 3), "Gravity vector [m/s^2]");
  prm.declare_entry("Box", "false", Bool(),
                    "Put walls on the faces of [Lower corner, Upper corner]");
  prm.declare_entry("Lower corner", "0, 0, 0", List(Double(), 2, 3),
                    "Box lower corner [m]");
  prm.declare_entry("Upper corner", "1, 1, 1", List(Double(), 2, 3),
                    "Box upper corner [m]");
  prm.declare_entry(
      "Walls", "", Anything(),
      "Planar walls, separated by ';': 'point : normal' or 'point : normal : "
      "velocity', each a comma-separated vector of Dimension components [m, -, m/s]; "
      "the normal points towards the particles, e.g. '0, 0 : 0, 1; 0.01, 0 : -1, 0 : "
      "-0.1, 0'");
  prm.declare_entry(
      "Time step", "0", Double(0),
      "Time step [s]; 0 = automatic (safety factor times critical; Hertz: also the "
      "contact duration over 55 steps); refused above the critical step");
  prm.declare_entry("Snapshots", "10", Integer(0), "VTU snapshots over the run [-]");
  prm.leave_subsection();

  prm.enter_subsection("Output");
  prm.declare_entry(
      "Directory", "results/dem_{Test}", Anything(),
      "Output directory, created; it must be absent or empty unless Overwrite is set. "
      "{Subsection/Entry} is replaced by that entry's value, e.g. "
      "results/dem_{Sample/Number of particles} (characters unsafe in file names become "
      "'_')");
  prm.declare_entry(
      "Overwrite", "false", Bool(),
      "Replace the results of an earlier run in Directory (same as --overwrite): the "
      "directory must hold a run_info.txt and is emptied first; a non-empty directory "
      "without run_info.txt is never emptied");
  prm.declare_entry(
      "Checkpoint every steps", "0", Integer(0),
      "Biaxial and simple shear: write checkpoint/checkpoint.bin in Directory at every "
      "step count that is a multiple of this, during the isotropic and loading stages "
      "(--restart continues from the last one); 0 = off [-]");
  prm.declare_entry(
      "Checkpoint every minutes", "30", Double(0),
      "Biaxial and simple shear: also write the checkpoint when this much wall time has "
      "passed since the last one; 0 = off [min]");
  prm.declare_entry("Row strain interval", "0.001", Double(0),
                    "Strain between CSV rows [-]");
  prm.declare_entry(
      "Dense row strain interval", "0.0001", Double(0),
      "Biaxial: strain between CSV rows at the start of loading, for the fit of "
      "E_i; 0 = the row strain interval throughout [-]");
  prm.declare_entry("Dense row strain range", "0.005", Double(0),
                    "Biaxial: axial strain up to which the dense rows are written [-]");
  prm.declare_entry(
      "Snapshot strain interval", "0.02", Double(0),
      "Strain between particle/contact VTU files; 0 = start and end only [-]");
  prm.declare_entry("Progress interval", "2", Double(0),
                    "Seconds between progress lines [s]");
  prm.declare_entry("Plots", "true", Bool(),
                    "Write PNG plots with gnuplot (when installed)");
  prm.declare_entry("VTU", "true", Bool(),
                    "Write VTU/PVD files of particles and contacts");
  prm.declare_entry(
      "Averaging study", "true", Bool(),
      "Biaxial: stress asymmetry for averaging diameters 1.2, 2, 4 d50 in and "
      "outside the band (Table 2.1)");
  prm.declare_entry(
      "Grid spacing", "4", Double(0),
      "Spacing of the grid the averages are mapped on, in mean diameters; 0 = off [-]");
  prm.declare_entry(
      "Grid averaging diameter", "4", Double(0),
      "Averaging circle/sphere diameter at the grid points, in mean diameters [-]");
  prm.declare_entry(
      "Map spacing", "2", Double(0),
      "Biaxial and simple shear: spacing of the regular grid of "
      "pore_ratio_map.csv (x,y,e of the prepared sample) and rotation_map_NNNN.csv "
      "(x,y,rotation at each snapshot), in mean diameters; x, y in mm from the "
      "sample's lower-left corner; 0 = off [-]");
  prm.declare_entry(
      "Map cell size", "4", Double(0),
      "Side of the square averaging cell centred on each map point (clipped to the "
      "sample), in mean diameters [-]");
  prm.declare_entry(
      "LAMMPS export", "false", Bool(),
      "Biaxial (servo walls): write the prepared sample (the end of the isotropic "
      "stage) into Directory/lammps as a LAMMPS data file and an input script of the "
      "same axial loading (contact law, walls, servo), to run at scale with "
      "'mpirun -np N lmp -in in.biaxial' there and to read back with 'cosserat-dem "
      "lammps DIR' (docs/dem.md)");
  prm.leave_subsection();

  prm.enter_subsection("Calibration");
  prm.declare_entry(
      "Enabled", "true", Bool(),
      "Biaxial: extract Table 3.1 quantities, calibrate C1..C4 and compare (Fig. 3.2)");
  prm.declare_entry(
      "Initial fraction", "0.3", Double(0.01, 1.0),
      "E_i and nu_i from the curve up to this fraction of the peak deviator, "
      "unless an initial strain range is given [-]");
  prm.declare_entry(
      "Initial strain range", "0", Double(0, 1),
      "> 0: E_i and nu_i by least squares over axial strains [0, this] of the "
      "loading; 0 = the initial fraction decides [-]");
  prm.declare_entry("Dilatancy window", "0.005", Double(0),
                    "Half width of the axial-strain window around the peak for psi [-]");
  prm.declare_entry("Internal length", "1.0", Double(0),
                    "Internal length of the material section, > 0 [mm]");
  prm.declare_entry(
      "Void ratio", "-1", Double(),
      "Initial void ratio of the material-point prediction; < 0: the DEM pore ratio [-]");
  prm.leave_subsection();
}

namespace
{
bool linear_law(const ContactParameters& c)
{
  return c.normal_law == NormalLaw::linear;
}

std::string trim(const std::string& s)
{
  const auto b = s.find_first_not_of(" \t");
  const auto e = s.find_last_not_of(" \t");
  return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

std::vector<std::string> split(const std::string& s, char sep)
{
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(s);
  while (std::getline(in, item, sep))
    out.push_back(trim(item));
  if (!s.empty() && s.back() == sep)
    out.push_back("");
  return out;
}

/// The 'Free motion/Walls' entry: "point : normal [: velocity]; ...".
std::vector<PlanarWallInput> parse_walls(const std::string& text, int dim,
                                         const std::string& file)
{
  std::vector<PlanarWallInput> walls;
  if (trim(text).empty())
    return walls;
  const auto items = split(text, ';');
  for (std::size_t w = 0; w < items.size(); ++w)
  {
    auto bad = [&](const std::string& why)
    {
      return InputError(
          file + ": entry 'Free motion/Walls', wall " + std::to_string(w + 1) + " ('" +
          items[w] + "'): " + why +
          "; allowed: 'point : normal' or 'point : normal : velocity', each " +
          std::to_string(dim) +
          " comma-separated finite numbers, walls "
          "separated by ';', the normal non-zero and pointing to the particles");
    };
    const auto parts = split(items[w], ':');
    if (parts.size() != 2 && parts.size() != 3)
      throw bad("expected 2 or 3 vectors separated by ':'");
    std::array<std::array<double, 3>, 3> v{};
    for (std::size_t k = 0; k < parts.size(); ++k)
    {
      const auto comps = split(parts[k], ',');
      if (static_cast<int>(comps.size()) != dim)
        throw bad("vector " + std::to_string(k + 1) + " has " +
                  std::to_string(comps.size()) + " components");
      for (int d = 0; d < dim; ++d)
      {
        std::size_t used = 0;
        double x = 0;
        try
        {
          x = std::stod(comps[d], &used);
        }
        catch (const std::exception&)
        {
          used = 0;
        }
        if (used == 0 || used != comps[d].size() || !std::isfinite(x))
          throw bad("'" + comps[d] + "' is not a finite number");
        v[k][d] = x;
      }
    }
    double n2 = 0;
    for (int d = 0; d < dim; ++d)
      n2 += v[1][d] * v[1][d];
    if (!(n2 > 0))
      throw bad("the normal is zero");
    walls.push_back({v[0], v[1], v[2]});
  }
  return walls;
}

std::array<double, 3> vec3(const std::string& s)
{
  std::array<double, 3> v{};
  std::istringstream in(s);
  std::string item;
  for (int k = 0; k < 3 && std::getline(in, item, ','); ++k)
    v[k] = std::stod(item);
  return v;
}
} // namespace

RunParameters parse_run_parameters(ParameterHandler& prm, const std::string& file)
{
  RunParameters r;
  auto bad = [&](const std::string& entry, const std::string& why)
  { return InputError(file + ": entry '" + entry + "': " + why); };
  r.dimension = static_cast<int>(prm.get_integer("Dimension"));
  r.test_name = prm.get("Test");
  r.test = r.test_name == "biaxial"                   ? TestKind::biaxial
           : r.test_name == "biaxial stress boundary" ? TestKind::biaxial_stress_boundary
           : r.test_name == "simple shear"            ? TestKind::simple_shear
           : r.test_name == "periodic shear"          ? TestKind::periodic_shear
                                                      : TestKind::free_motion;
  r.threads = static_cast<unsigned int>(prm.get_integer("Threads"));
  r.time_step_safety = prm.get_double("Time step safety factor");

  prm.enter_subsection("Contact");
  auto& c = r.contact;
  auto sub_model = [&](ContactSubModelFamily family, const std::string& entry)
  { return contact_sub_models(family).find(prm.get(entry))->id; };
  c.normal_law =
      static_cast<NormalLaw>(sub_model(ContactSubModelFamily::normal, "Normal law"));
  c.tangential_model = static_cast<TangentialModel>(
      sub_model(ContactSubModelFamily::tangential, "Tangential model"));
  c.normal_stiffness = prm.get_double("Normal stiffness");
  c.youngs_modulus = prm.get_double("Young's modulus");
  c.poisson_ratio = prm.get_double("Poisson's ratio");
  c.restitution = prm.get_double("Restitution coefficient");
  c.tangential_stiffness_ratio = prm.get_double("Tangential stiffness ratio");
  c.friction = prm.get_double("Friction coefficient");
  c.wall_friction = prm.get_double("Wall friction coefficient");
  c.wall_material =
      static_cast<WallMaterial>(sub_model(ContactSubModelFamily::wall, "Wall material"));
  c.wall_youngs_modulus = prm.get_double("Wall Young's modulus");
  c.wall_poisson_ratio = prm.get_double("Wall Poisson's ratio");
  c.wall_normal_stiffness = prm.get_double("Wall normal stiffness");
  c.wall_restitution = prm.get_double("Wall restitution coefficient");
  if (c.wall_restitution > -1 && c.wall_restitution <= 0)
    throw bad(
        "Contact/Wall restitution coefficient",
        "= " + prm.get("Wall restitution coefficient") +
            " is not allowed: it must be in (0, 1], or -1 for the particles' value");
  if (c.wall_material == WallMaterial::own)
  {
    if (!linear_law(c) && !(c.wall_youngs_modulus > 0))
      throw bad("Contact/Wall Young's modulus", "must be > 0 for Wall material = own");
    if (linear_law(c) && !(c.wall_normal_stiffness > 0))
      throw bad("Contact/Wall normal stiffness", "must be > 0 for Wall material = own");
  }
  c.rolling_stiffness_ratio = prm.get_double("Rolling stiffness ratio");
  c.rolling_friction = prm.get_double("Rolling friction coefficient");
  c.torsion_stiffness_ratio = prm.get_double("Torsion stiffness ratio");
  c.torsion_friction = prm.get_double("Torsion friction coefficient");
  c.density = prm.get_double("Density");
  c.local_damping = prm.get_double("Local damping");
  const bool linear = c.normal_law == NormalLaw::linear;
  if (linear && !(c.normal_stiffness > 0))
    throw bad("Contact/Normal stiffness", "must be positive for the linear law");
  if (!linear && !(c.youngs_modulus > 0))
    throw bad("Contact/Young's modulus", "must be positive for the Hertz law");
  if (!(c.density > 0))
    throw bad("Contact/Density", "must be positive");
  if (c.rolling_friction > 0 && !(c.rolling_stiffness_ratio > 0))
    throw bad("Contact/Rolling stiffness ratio",
              "must be positive when rolling friction is on");
  if (c.torsion_friction > 0 && !(c.torsion_stiffness_ratio > 0))
    throw bad("Contact/Torsion stiffness ratio",
              "must be positive when torsion friction is on");
  prm.leave_subsection();

  prm.enter_subsection("Sample");
  auto& g = r.experiment.generation;
  g.n_particles = static_cast<unsigned int>(prm.get_integer("Number of particles"));
  g.mean_radius = prm.get_double("Mean radius");
  g.radius_ratio = prm.get_double("Radius ratio");
  g.pore_ratio = prm.get_double("Pore ratio");
  g.initial_scale = prm.get_double("Initial radius scale");
  g.expansion_stages = static_cast<unsigned int>(prm.get_integer("Expansion stages"));
  g.steps_per_stage = static_cast<unsigned int>(prm.get_integer("Steps per stage"));
  g.unbalanced_force_threshold = prm.get_double("Unbalanced force threshold");
  g.kinetic_energy_threshold = prm.get_double("Kinetic energy threshold");
  g.max_relaxation_steps =
      static_cast<unsigned int>(prm.get_integer("Maximum relaxation steps"));
  g.seed = static_cast<std::uint64_t>(prm.get_integer("Random seed"));
  g.time_step_safety = r.time_step_safety;
  r.experiment.aspect_ratio = prm.get_double("Aspect ratio");
  r.experiment.depth_in_diameters = prm.get_double("Depth in diameters");
  r.experiment.generation_friction = prm.get_double("Generation friction");
  r.experiment.rough_layer_thickness = prm.get_double("Rough layer thickness");
  r.experiment.periodic_lateral = r.test == TestKind::periodic_shear;
  r.particle_file = prm.get("Particle file");
  r.max_file_overlap = prm.get_double("Maximum overlap");
  if (!(g.mean_radius > 0))
    throw bad("Sample/Mean radius", "must be positive");
  if (!(g.pore_ratio > 0))
    throw bad("Sample/Pore ratio", "must be positive");
  if (!(r.experiment.aspect_ratio > 0))
    throw bad("Sample/Aspect ratio", "must be positive");
  if (r.dimension == 3 && !(r.experiment.depth_in_diameters >= 1))
    throw bad("Sample/Depth in diameters", "must be at least 1 in 3D");
  if (r.test == TestKind::free_motion && r.particle_file.empty())
    throw bad("Sample/Particle file", "is required for Test = free motion");
  if (r.test == TestKind::periodic_shear)
  {
    // The periods (x; 3D also y) must hold a pair's reach twice over.
    const double d_mean = 2 * g.mean_radius, shortest = minimum_period(g);
    const auto refuse =
        [&](const std::string& axis, double length, const std::string& entries)
    {
      std::ostringstream s;
      s << "Test = periodic shear: the sample is " << length / d_mean
        << " mean diameters wide along " << axis << ", but a periodic axis must be at "
        << "least " << shortest / d_mean << " mean diameters wide (twice the reach "
        << "2 r_max + skin of the neighbour search for Radius ratio = " << g.radius_ratio
        << "): " << entries;
      return InputError(file + ": " + s.str());
    };
    if (r.dimension == 2)
    {
      const Vec<2> box = element_test_box<2>(r.experiment);
      if (box[0] < shortest)
        throw refuse("x", box[0],
                     "raise Sample/Number of particles or lower "
                     "Sample/Aspect ratio");
    }
    else
    {
      const Vec<3> box = element_test_box<3>(r.experiment);
      if (box[0] < shortest)
        throw refuse("x", box[0],
                     "raise Sample/Number of particles or lower "
                     "Sample/Aspect ratio or Sample/Depth in diameters");
      if (box[1] < shortest)
        throw refuse("y", box[1], "raise Sample/Depth in diameters");
    }
  }
  prm.leave_subsection();

  prm.enter_subsection("Loading");
  auto& e = r.experiment;
  e.confining_stress = 1e3 * prm.get_double("Confining pressure");
  e.servo_alpha = prm.get_double("Servo relaxation factor");
  e.servo_integral_gain = prm.get_double("Servo integral gain");
  e.axial_start_steps =
      static_cast<unsigned int>(prm.get_integer("Axial start-up steps"));
  e.max_wall_velocity = prm.get_double("Maximum wall velocity");
  e.stress_tolerance = prm.get_double("Stress tolerance");
  e.max_isotropic_steps =
      static_cast<unsigned int>(prm.get_integer("Maximum isotropic steps"));
  e.strain_rate = prm.get_double("Strain rate");
  e.boundary_force = prm.get("Boundary ball force") == "seed"
                         ? BoundaryForce::seed
                         : BoundaryForce::tributary_area;
  e.final_strain = prm.get_double("Final strain");
  e.shear_local_damping = prm.get_double("Shear local damping");
  if (r.test != TestKind::free_motion)
  {
    if (!(e.confining_stress > 0))
      throw bad("Loading/Confining pressure", "must be positive");
    if (!(e.strain_rate > 0))
      throw bad("Loading/Strain rate", "must be positive");
    if (!(e.final_strain > 0))
      throw bad("Loading/Final strain", "must be positive");
    if (!(e.max_wall_velocity > 0))
      throw bad("Loading/Maximum wall velocity", "must be positive");
  }
  prm.leave_subsection();

  prm.enter_subsection("Free motion");
  auto& fm = r.free_motion;
  fm.end_time = prm.get_double("End time");
  if (r.test == TestKind::free_motion && !(fm.end_time > 0))
    throw InputError(file + ": entry 'Free motion/End time' = " + prm.get("End time") +
                     " is not allowed: it must be > 0 [s] (a free-motion run of no time "
                     "does nothing)");
  fm.gravity = vec3(prm.get("Gravity"));
  fm.box = prm.get_bool("Box");
  fm.lower = vec3(prm.get("Lower corner"));
  fm.upper = vec3(prm.get("Upper corner"));
  fm.time_step = prm.get_double("Time step");
  fm.snapshots = static_cast<unsigned int>(prm.get_integer("Snapshots"));
  fm.walls = parse_walls(prm.get("Walls"), r.dimension, file);
  if (fm.box)
    for (int d = 0; d < r.dimension; ++d)
      if (!(fm.upper[d] > fm.lower[d]))
        throw bad("Free motion/Upper corner",
                  "must exceed the lower corner in every direction");
  prm.leave_subsection();

  prm.enter_subsection("Output");
  auto& o = r.output;
  o.directory = prm.get("Directory");
  o.overwrite = prm.get_bool("Overwrite");
  o.checkpoint_steps =
      static_cast<unsigned long long>(prm.get_integer("Checkpoint every steps"));
  o.checkpoint_minutes = prm.get_double("Checkpoint every minutes");
  e.output_strain_interval = prm.get_double("Row strain interval");
  e.dense_output_strain_interval = prm.get_double("Dense row strain interval");
  e.dense_output_strain = prm.get_double("Dense row strain range");
  e.snapshot_strain_interval = prm.get_double("Snapshot strain interval");
  e.progress_interval = prm.get_double("Progress interval");
  o.plots = prm.get_bool("Plots");
  o.vtu = prm.get_bool("VTU");
  o.averaging_study = prm.get_bool("Averaging study");
  o.grid_spacing = prm.get_double("Grid spacing");
  o.grid_averaging_diameter = prm.get_double("Grid averaging diameter");
  o.map_spacing = prm.get_double("Map spacing");
  o.map_cell = prm.get_double("Map cell size");
  o.lammps_export = prm.get_bool("LAMMPS export");
  if (o.lammps_export && r.test != TestKind::biaxial)
    throw bad(
        "Output/LAMMPS export",
        "= true is not allowed for Test = " + r.test_name +
            ": the export writes the biaxial test with servo walls (Test = biaxial)");
  if (o.map_spacing > 0 && !(o.map_cell > 0))
    throw bad("Output/Map cell size", "must be > 0 when the map spacing is > 0");
  if (o.directory.empty())
    throw bad("Output/Directory", "must not be empty");
  if (!(e.output_strain_interval > 0))
    throw bad("Output/Row strain interval", "must be positive");
  prm.leave_subsection();

  prm.enter_subsection("Calibration");
  auto& cal = r.calibration;
  cal.enabled = prm.get_bool("Enabled");
  cal.initial_fraction = prm.get_double("Initial fraction");
  cal.initial_strain_range = prm.get_double("Initial strain range");
  cal.dilatancy_window = prm.get_double("Dilatancy window");
  cal.internal_length = prm.get_double("Internal length");
  cal.void_ratio = prm.get_double("Void ratio");
  if (!(cal.internal_length > 0))
    throw InputError(
        file + ": entry 'Calibration/Internal length' = " + prm.get("Internal length") +
        " is not allowed: it must be > 0 [mm] (the law divides by l)");
  prm.leave_subsection();
  r.experiment.lateral_boundary = r.test == TestKind::biaxial_stress_boundary
                                      ? LateralBoundary::boundary_balls
                                      : LateralBoundary::servo_walls;
  return r;
}

RunParameters read_run_parameters(const std::string& file, ParameterHandler& prm,
                                  const std::vector<std::string>& overrides)
{
  declare_run_parameters(prm);
  parse_parameter_file(prm, file);
  apply_overrides(prm, overrides);
  try
  {
    return parse_run_parameters(prm, file);
  }
  catch (const InputError&)
  {
    throw;
  }
  catch (const std::exception& e)
  {
    throw InputError(file + ": " + deal_ii_message(e));
  }
}
} // namespace cosserat::dem
