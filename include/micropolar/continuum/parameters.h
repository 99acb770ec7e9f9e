#pragma once

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/types.h>

#include <micropolar/continuum/constitutive_law.h>
#include <micropolar/core/parameter_file.h>
#include <micropolar/core/run_control.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

namespace micropolar
{
  using namespace dealii;

  /// What a run does with its scene.
  enum class Job
  {
    run,                  ///< one run of the scene (steady or in time)
    convergence_study,    ///< the scene on refined meshes, errors against an exact solution
    angle_of_repose,      ///< sweep and bisection on the slope angle: the critical angle of a layer
    plane_shear_stability ///< growth rates of plane waves in uniform plane shear (fast regime)
  };

  /// The balance laws a scene solves.
  enum class Equations
  {
    momentum,          ///< mass, momentum and angular momentum (the slow, incompressible regime)
    fast_flow,         ///< the same with a varying density and the law's pressure (model.md 2, 4.7)
    fluctuation_energy ///< the fluctuation-energy equation alone, in a prescribed flow (model.md
                       ///< 3, 4.7)
  };

  enum class TimeScheme
  {
    steady,
    bdf1,
    bdf2
  };

  enum class NonlinearMethod
  {
    newton,
    picard
  };

  enum class LinearSolverType
  {
    direct,          ///< sparse direct (MUMPS through Trilinos Amesos)
    fgmres_block_amg ///< FGMRES, block triangular preconditioner, AMG on the velocity-spin block
  };

  enum class VelocityCondition
  {
    no_slip,
    prescribed,
    exact,
    traction_free,
    free_slip ///< zero normal velocity, no tangential traction (a plane normal to an axis)
  };

  enum class SpinCondition
  {
    no_spin,
    prescribed,
    exact,
    couple_traction_free
  };

  enum class ExactSolutionKind
  {
    none,
    poiseuille,
    manufactured,
    expressions ///< velocity, spin and pressure given as expressions
  };

  /// The exact fast-regime state a fast scene is measured against (model.md 4.4, 4.6).
  enum class FastStateKind
  {
    none,
    chute,        ///< the steady fast chute of model.md 4.6
    dilated_layer ///< the thermally dilated layer of model.md 4.4 (under a lid)
  };

  /// One pair of periodic boundaries: ids and the direction (0 = x, 1 = y, 2 = z).
  struct PeriodicPair
  {
    types::boundary_id first;
    types::boundary_id second;
    unsigned int       direction;
  };

  /// Subsection "scene": what runs.
  struct SceneParameters
  {
    std::string scene_name;
    Job         job       = Job::run;
    Equations   equations = Equations::momentum;
    bool        spin      = true;

    /// Declares the entries of the subsection with defaults and documentation.
    static void declare(ParameterHandler &prm);
    /// Reads and checks them; InputError names the entry.
    void parse(ParameterHandler &prm);
  };

  /// Subsection "material": density, grain radius and the constitutive law.
  struct MaterialParameters
  {
    double                           density      = 1.;
    double                           grain_radius = 0.1;
    std::string                      law_name;
    std::shared_ptr<ConstitutiveLaw> law;
    bool                             convective_inertia  = true;
    double                           rotational_coupling = 1.;

    /// Declares the entries of the subsection with defaults and documentation.
    static void declare(ParameterHandler &prm);
    /// Reads and checks them; InputError names the entry.
    void parse(ParameterHandler &prm);
  };

  /// Subsection "discretization".
  struct DiscretizationParameters
  {
    unsigned int  pressure_degree = 1;
    unsigned long max_unknowns    = 4000000; ///< a larger scene is refused at parse time

    /// Declares the entries of the subsection with defaults and documentation.
    static void declare(ParameterHandler &prm);
    /// Reads and checks them; InputError names the entry.
    void parse(ParameterHandler &prm);
  };

  /// Subsection "geometry": the mesh (a file name is relative to the parameter file).
  struct GeometryParameters
  {
    std::string  mesh_source; // "generator" or "gmsh"
    std::string  generator_name;
    std::string  generator_arguments;
    std::string  mesh_file;
    unsigned int global_refinements = 0;

    /// Declares the entries of the subsection with defaults and documentation.
    static void declare(ParameterHandler &prm);
    /// Reads and checks them; InputError names the entry.
    void parse(ParameterHandler &prm, const std::string &parameter_file);
  };

  /// Subsection "boundary conditions".
  struct BoundaryParameters
  {
    std::vector<PeriodicPair>                       periodic_pairs;
    std::map<types::boundary_id, VelocityCondition> velocity_conditions;
    std::map<types::boundary_id, SpinCondition>     spin_conditions;
    std::string                                     prescribed_velocity;
    std::string                                     prescribed_spin;
    /// a velocity component imposed in the whole domain (-1: none), its
    /// expression, and an imposed spin (empty: none): the kinematics of
    /// the seed's dilatation test (model.md 4.4)
    int         imposed_velocity_component = -1;
    std::string imposed_velocity;
    std::string imposed_spin;
    bool        pin_pressure   = false; // derived: no boundary lets the pressure level float
    double      pressure_level = 0.;    ///< the value of the pinned pressure unknown

    /// Declares the entries of the subsection with defaults and documentation.
    static void declare(ParameterHandler &prm);
    /// Reads and checks them; InputError names the entry.
    void parse(ParameterHandler &prm, unsigned int dimension, bool spin);
  };

  /// Subsection "loads": body force and couple, and the constants of every expression.
  struct LoadParameters
  {
    std::string                   body_force;
    std::string                   body_couple;
    std::map<std::string, double> function_constants; // name -> value, for all expressions
    /// the part of the body force that an interstitial fluid's hydrostatic
    /// pressure balances (empty: none) and that fluid's density: the load
    /// is rho b - rho_f b_h, and the pressure unknown the excess over the
    /// fluid's (a submerged layer's particle pressure)
    std::string hydrostatic_body_force;
    double      hydrostatic_density = 0.;

    /// Declares the entries of the subsection with defaults and documentation.
    static void declare(ParameterHandler &prm);
    /// Reads and checks them; InputError names the entry.
    void parse(ParameterHandler &prm);
  };

  /// Subsection "initial state".
  struct InitialStateParameters
  {
    std::string initial_velocity;
    std::string initial_spin;
    std::string initial_pressure;
    std::string initial_density; ///< the fast regime's (empty: material/density)

    /// Declares the entries of the subsection with defaults and documentation.
    static void declare(ParameterHandler &prm);
    /// Reads and checks them; InputError names the entry.
    void parse(ParameterHandler &prm);
  };

  /// Subsection "time stepping".
  struct TimeSteppingParameters
  {
    TimeScheme   time_scheme     = TimeScheme::steady;
    double       time_step       = 0.1;
    double       end_time        = 1.;
    unsigned int max_step_cuts   = 5;
    double       step_cut_factor = 0.5;
    /// cap of dt |v|max / h on every step (0: off)
    double       max_courant_number = 0.;
    unsigned int max_steps          = 1000000; ///< a longer run is refused at parse time

    /// Declares the entries of the subsection with defaults and documentation.
    static void declare(ParameterHandler &prm);
    /// Reads and checks them; InputError names the entry.
    void parse(ParameterHandler &prm);
  };

  /// Subsection "nonlinear solver".
  struct NonlinearSolverParameters
  {
    NonlinearMethod nonlinear_method         = NonlinearMethod::newton;
    double          nonlinear_tolerance      = 1e-10;
    unsigned int    max_nonlinear_iterations = 30;
    bool            line_search              = true;
    bool            nonlinear_verbose        = false;
    bool            check_jacobian           = false;

    /// Declares the entries of the subsection with defaults and documentation.
    static void declare(ParameterHandler &prm);
    /// Reads and checks them; InputError names the entry.
    void parse(ParameterHandler &prm);
  };

  /// Subsection "linear solver".
  struct LinearSolverParameters
  {
    LinearSolverType linear_solver         = LinearSolverType::direct;
    double           linear_tolerance      = 1e-10;
    unsigned int     max_linear_iterations = 1000;
    unsigned int     krylov_restart        = 200;
    /// the fast regime: keep the AMG hierarchies of the block preconditioner
    /// over Newton iterations and time steps while they still work
    bool reuse_preconditioner = true;

    /// Declares the entries of the subsection with defaults and documentation.
    static void declare(ParameterHandler &prm);
    /// Reads and checks them; InputError names the entry.
    void parse(ParameterHandler &prm);
  };

  /// Subsection "output": folder, VTU, progress, the profile line.
  struct OutputParameters
  {
    std::string         output_directory;
    bool                replace_existing_output = true;
    unsigned int        vtu_interval            = 1; // 0: final state only
    bool                write_vtu               = true;
    bool                progress                = true;
    bool                print_timings           = true;
    std::vector<double> profile_start, profile_end; // line of the profile output
    unsigned int        profile_points   = 0;       // 0: no profile
    unsigned long       max_output_files = 100000;  // a scene writing more is refused

    /// Declares the entries of the subsection with defaults and documentation.
    static void declare(ParameterHandler &prm);
    /// Reads and checks them; InputError names the entry.
    void parse(ParameterHandler &prm, unsigned int dimension);
  };

  /// Subsection "measures": the slab y > slab_level (y normal to the slope of a chute).
  struct MeasureParameters
  {
    bool   slab_measures           = false;
    double slab_level              = 0.5;
    double parallel_flow_tolerance = 1e-6; // max |v_y| / max |v| a layer may reach (0: no check)

    /// Declares the entries of the subsection with defaults and documentation.
    static void declare(ParameterHandler &prm);
    /// Reads and checks them; InputError names the entry.
    void parse(ParameterHandler &prm);
  };

  /// Subsection "angle of repose": the sweep, the bisection and the acceleration run.
  struct AngleOfReposeParameters
  {
    std::string         angle_constant = "theta_deg"; // function constant varied
    std::vector<double> angle_sweep;                  // angles of the sweep, in degrees
    double              angle_tolerance           = 0.01;
    double              flowing_threshold         = 1e-4; // slab acceleration / |b|
    double              acceleration_angle_offset = 5.;   // degrees above the critical angle
    std::string         acceleration_initial_velocity, acceleration_initial_spin; // empty: scene's
    TimeScheme          acceleration_time_scheme = TimeScheme::bdf2;
    double              acceleration_time_step   = 0.05;
    double              acceleration_end_time    = 1.;

    /// Declares the entries of the subsection with defaults and documentation.
    static void declare(ParameterHandler &prm);
    /// Reads and checks them; InputError names the entry.
    void parse(ParameterHandler &prm);
  };

  /**
   * Subsection "plane shear stability": the job that linearizes the fast
   * regime about uniform plane shear and reports the growth rates of plane
   * waves (plane_shear_stability.h). The density and grain radius are the
   * material's, kappa and lambda those of subsection "fluctuation energy".
   */
  struct StabilityParameters
  {
    double              stability_shear_rate = 10.;
    std::vector<double> stability_wave_numbers; ///< |k|, increasing
    unsigned int        stability_angles = 360; ///< directions of k in [0, 180) degrees

    static void declare(ParameterHandler &prm);
    void        parse(ParameterHandler &prm);
  };

  /// Subsection "verification": exact solutions and convergence studies.
  struct VerificationParameters
  {
    ExactSolutionKind exact_solution            = ExactSolutionKind::none;
    unsigned int      convergence_cycles        = 5;
    double            poiseuille_force          = 1.;
    bool              manufactured_sine_in_time = false;
    double            poiseuille_half_width     = 1.;
    std::string       exact_velocity, exact_spin, exact_pressure; // expressions
    FastStateKind     fast_state = FastStateKind::none;
    /// the band fast_state_from < y < fast_state_to where the fast state's errors are measured
    double fast_state_from = 0., fast_state_to = 0.;

    /// Declares the entries of the subsection with defaults and documentation.
    static void declare(ParameterHandler &prm);
    /// Reads and checks them; InputError names the entry.
    void parse(ParameterHandler &prm);
  };

  /**
   * Subsection "fluctuation energy": the closures and conditions of
   *   rho D eps/Dt = -p div v + div(kappa grad eps) - rho lambda (eps - eps_eq)
   * (model.md section 3), and, for scene/equations = fluctuation energy,
   * the prescribed flow it is solved in. Boundaries without a condition
   * are adiabatic (no flux).
   */
  struct FluctuationEnergyParameters
  {
    double       conductivity    = 0.; ///< kappa >= 0
    double       relaxation_rate = 0.; ///< lambda >= 0
    unsigned int energy_degree   = 1;  ///< degree of the continuous Lagrange element of eps
    bool         lumped_mass     = true;
    std::string  flow_velocity, flow_spin; ///< the prescribed flow (expressions in x, y, z, t)
    std::string  initial_energy;           ///< eps at t = 0
    std::string  exact_energy;             ///< exact eps(x, t) (empty: no errors)
    std::map<types::boundary_id, std::string> energy_values; ///< Dirichlet: eps = g
    std::map<types::boundary_id, std::string> energy_fluxes; ///< kappa d eps/dn = q (inflow)

    static void declare(ParameterHandler &prm);
    void        parse(ParameterHandler &prm);
  };

  /**
   * Every parameter of a continuum scene: one struct per subsection, each
   * declaring and parsing its own entries, and the checks of combinations
   * across subsections. The parameter file uses deal.II's ParameterHandler
   * syntax; every value is checked when it is read, and a bad value raises
   * InputError naming the parameter and the allowed values. Nothing is
   * computed and no file is written before the checks have passed.
   */
  struct Parameters : SceneParameters,
                      MaterialParameters,
                      DiscretizationParameters,
                      GeometryParameters,
                      BoundaryParameters,
                      LoadParameters,
                      InitialStateParameters,
                      TimeSteppingParameters,
                      NonlinearSolverParameters,
                      LinearSolverParameters,
                      OutputParameters,
                      MeasureParameters,
                      AngleOfReposeParameters,
                      VerificationParameters,
                      FluctuationEnergyParameters,
                      StabilityParameters
  {
    unsigned int       dimension = 2;
    std::string        parameter_file;
    CheckpointSettings checkpoint;

    /// Declares every entry with its default, pattern and documentation.
    static void declare(ParameterHandler &prm);

    /// Reads and checks every entry; throws InputError on bad values.
    void parse(ParameterHandler &prm);

    /// Checks the mesh (generator arguments or file) by building it once.
    void check_mesh();

    unsigned int n_spin_components() const { return spin ? (dimension == 2 ? 1 : 3) : 0; }

  private:
    /// The checks that involve more than one subsection.
    void check_combinations() const;
    /// verification/fast state = chute: throws InputError if the slope needs a
    /// density at or beyond close packing (no steady fast chute exists).
    void check_fast_chute_exists() const;
  };

} // namespace micropolar
