#pragma once
/**
 * @file
 * Parameters of the finite-element application `cosserat`: one struct per
 * subsection, each with declare_parameters/parse_parameters.
 */

#include <deal.II/base/parameter_handler.h>

#include <string>

namespace cosserat::solver
{
/// subsection Discretization
struct DiscretizationParameters
{
  unsigned int displacement_degree = 1;
  unsigned int rotation_degree = 1;
  bool bbar = true;
  static void declare_parameters(dealii::ParameterHandler& prm);
  void parse_parameters(dealii::ParameterHandler& prm);
};

/// subsection Newton
struct NewtonParameters
{
  unsigned int max_iterations = 15;
  double force_tolerance = 1e-6;
  double moment_tolerance = 1e-6;
  double correction_tolerance = 1e-4;
  double path_tolerance = 1e-6;
  unsigned int line_search_halvings = 4;
  bool freeze_substeps = true;
  double minimum_contraction = 0.5;
  static void declare_parameters(dealii::ParameterHandler& prm);
  void parse_parameters(dealii::ParameterHandler& prm);
};

/// subsection Linear solver
struct LinearSolverParameters
{
  std::string type = "direct"; ///< direct | amg
  std::string direct_solver = "Amesos_Mumps";
  double pivot_threshold = 0.01;
  bool reuse_analysis = true;
  double relative_tolerance = 1e-8;
  unsigned int max_iterations = 1000;
  bool reuse_preconditioner = true;
  double aggregation_threshold = 0.02;
  double rebuild_factor = 2.0;
  bool direct_fallback = true;
  static void declare_parameters(dealii::ParameterHandler& prm);
  void parse_parameters(dealii::ParameterHandler& prm);
};

/// subsection Step control
struct StepControlParameters
{
  double initial_increment = 0.01;
  double minimum_increment = 1e-5;
  double maximum_increment = 0.02;
  double cutback_factor = 0.25;
  double growth_factor = 1.5;
  unsigned int growth_iterations = 4;
  unsigned int max_cutbacks = 5;
  unsigned int max_steps = 0;
  bool stop_at_residual_state = true;
  double residual_stiffness_ratio = 0.1;
  double residual_interval = 0.1;
  static void declare_parameters(dealii::ParameterHandler& prm);
  void parse_parameters(dealii::ParameterHandler& prm);
};

/// subsection Path following
struct PathFollowingParameters
{
  std::string control = "displacement"; ///< displacement | arc length
  bool from_start = false;              ///< Start = from the start | at softening
  double switch_stiffness_ratio = 0.0;
  double minimum_path_factor = 1e-4;
  double maximum_path_factor = 4.0;
  static void declare_parameters(dealii::ParameterHandler& prm);
  void parse_parameters(dealii::ParameterHandler& prm);
};

/// subsection Parallel
struct ParallelParameters
{
  unsigned int threads_per_rank = 1;
  static void declare_parameters(dealii::ParameterHandler& prm);
  void parse_parameters(dealii::ParameterHandler& prm);
};

/// subsection Output
struct OutputParameters
{
  std::string directory = "results/biaxial";
  bool plot = true;
  bool overwrite = false;
  unsigned int checkpoint_every_steps = 0;
  double checkpoint_every_minutes = 30;
  static void declare_parameters(dealii::ParameterHandler& prm);
  void parse_parameters(dealii::ParameterHandler& prm);
};
} // namespace cosserat::solver
