#pragma once

#include <deal.II/base/conditional_ostream.h>
#include <deal.II/base/index_set.h>
#include <deal.II/base/timer.h>
#include <deal.II/distributed/tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/trilinos_block_sparse_matrix.h>
#include <deal.II/lac/trilinos_parallel_block_vector.h>
#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>

#include <micropolar/continuum/exact_solution.h>
#include <micropolar/continuum/fields.h>
#include <micropolar/continuum/parameters.h>

#include <Epetra_MultiVector.h>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace micropolar
{
  using namespace dealii;

  /// Errors of a discrete solution against the exact one (absolute and relative).
  struct SolutionErrors
  {
    double velocity_l2 = 0., velocity_h1 = 0., spin_l2 = 0., pressure_l2 = 0.;
    double velocity_l2_norm = 0., velocity_h1_norm = 0., spin_l2_norm = 0., pressure_l2_norm = 0.;
  };

  /**
   * Integral measures of the state after a step. With the discrete solution
   * itself as test function the weak form gives, to solver tolerance,
   *   external_power = inertial_power + dissipation - pressure_power,
   * the discrete power balance; pressure_power vanishes with the discrete
   * continuity equation.
   */
  struct FlowMeasures
  {
    double slab_mean_velocity  = 0.; ///< mean of v_x over y > slab level
    double external_power      = 0.; ///< int rho (b.v + l.w)
    double inertial_power      = 0.; ///< int rho (dv/dt).v + 2/5 a^2 rho (dw/dt).w, as discretized
    double dissipation         = 0.; ///< int chi omega_hat^2
    double plastic_dissipation = 0.; ///< int sqrt(6) mu p_+ omega_hat (frictional law only)
    double pressure_power      = 0.; ///< int p div v
    /// forward Euler limit: min over cells of rho h^2 / (2 chi) and 2/5 a^2 rho / chi
    /// (h: smallest vertex distance over the velocity degree)
    double explicit_time_step = 0.;
    /// Courant limit: min over the quadrature points of h / |v| (the same h);
    /// time step / this is the largest Courant number
    double advective_time_step = 0.;
    double max_normal_velocity = 0.; ///< max |v_y| at the quadrature points
    double max_velocity        = 0.; ///< max |v| at the quadrature points
    double mass                = 0.; ///< int rho
    double mean_density        = 0.; ///< int rho / volume
    double min_density         = 0.; ///< at the quadrature points
    double max_density         = 0.;
    double mean_pressure = 0.; ///< volume means of p, T_xy = chi (3/10 E_xy - c/2 r_z), d v_x/dy
    double mean_shear_stress = 0.;
    double mean_shear_rate   = 0.;
    /// relative L2 error of eps against fluctuation energy/exact value (fast
    /// regime; negative without one)
    double fluctuation_energy_error = -1.;
  };

  /**
   * The errors of a fast-regime solution against the exact fast state of
   * its scene (verification/fast state), relative L2 norms over the band
   * from < y < to of the density, the pressure and the shear rate d v_x/dy
   * (and of the fluctuation energy, for the chute of the law
   * collisional-fluctuation), with the exact state's own figures.
   */
  struct FastStateErrors
  {
    bool   measured         = false;
    double density_error    = 0.;
    double pressure_error   = 0.;
    double shear_rate_error = 0.;
    /// the chute of the law collisional-fluctuation: eps against eps_eq = 3/100 T_e a^2 gamma_dot^2
    /// of the exact state (negative: not measured)
    double fluctuation_energy_error = -1.;
    double exact_density            = 0.; ///< chute: the uniform density; layer: at the base
    double exact_depth              = 0.; ///< chute: h = M / rho; layer: h0 = M / rho0
    double lid_pressure             = 0.; ///< the mean pressure on the top row of quadrature points
    double band_from = 0., band_to = 0.;
  };

  /// What a run of the time loop (or the steady solve) did.
  struct RunStatistics
  {
    bool         success = true;
    std::string  message;
    unsigned int steps                 = 0;
    unsigned int step_cuts             = 0;
    unsigned int nonlinear_iterations  = 0;
    unsigned int linear_iterations     = 0;
    unsigned int max_linear_iterations = 0;
    double       final_time            = 0.;
    double       kinetic_energy        = 0.;
    double       spin_l2_norm          = 0.;
    double       setup_time            = 0.;
    double       assembly_time         = 0.;
    double       solve_time            = 0.;
    double       preconditioner_time   = 0.; ///< of solve_time: the fast regime's AMG builds
    double       output_time           = 0.;
    double       jacobian_difference   = 0.;
    unsigned int preconditioner_builds = 0; ///< AMG set-ups of the fast regime's fgmres
    /// solves with kept AMG hierarchies that did not converge within 2 n_first
    /// + 10 iterations (n_first: the first solve's after their build), repeated
    /// with new ones
    unsigned int kept_preconditioners_given_up = 0;
    FlowMeasures measures;                ///< after the last step
    double       initial_mass       = 0.; ///< int rho of the initial state (or of the resumed one)
    double max_mass_relative_change = 0.; ///< the largest |mass - initial| / initial over the steps
    double slab_acceleration        = 0.; ///< d/dt slab_mean_velocity over the last step
    /// the largest dt / advective_time_step of the accepted steps (0: none)
    double max_courant_number = 0.;
    /// what the user should know of a successful run (TimeStepper::warnings())
    std::vector<std::string> warnings;
    bool                     interrupted = false; ///< stopped by SIGTERM/SIGINT, checkpoint written
    FastStateErrors          fast_state;          ///< against verification/fast state, if set
    /// the fast regime: the force per unit of out-of-plane length (2D) on
    /// each wall with a velocity condition, from the residual of the last
    /// Newton iterate (the reaction of the constrained velocity unknowns)
    std::map<unsigned int, std::array<double, 3>> wall_forces;
  };

  /**
   * The finite-element problem of a continuum scene: mesh, the fields its
   * FieldLayout declares (velocity, spin if the scene has it, pressure),
   * the Newton or Picard iteration on
   * the weak form of model.md section 2 with the chosen constitutive law,
   * BDF1/BDF2 time stepping with step cuts on failure, linear solvers and
   * output. Distributed with p4est and Trilinos; the same code serves
   * dim = 2 (plane flow, scalar spin) and dim = 3.
   */
  template <int dim>
  class MicropolarProblem
  {
  public:
    MicropolarProblem(const Parameters &parameters, MPI_Comm communicator);
    ~MicropolarProblem();

    /// Builds the mesh with the file's refinements plus @p extra_refinements.
    void make_mesh(unsigned int extra_refinements);

    /// The mesh of a checkpoint folder: the coarse mesh, then p4est's
    /// saved refinement and partition (call setup_system() after it).
    void load_mesh(const std::string &checkpoint_folder);

    /// Distributes degrees of freedom, builds constraints and matrices.
    void setup_system();

    /**
     * Runs the scene: a steady solve or the time loop to the end time.
     * Writes VTU/PVTU, PVD and the per-step CSV into @p output_directory
     * when it is not empty.
     */
    RunStatistics run(const std::string &output_directory);

    /**
     * The same, with checkpoints into @p checkpoint_folder when
     * prm.checkpoint says so and on SIGTERM/SIGINT (the run then stops
     * with RunStatistics::interrupted); with prm.checkpoint.resume it
     * continues from the checkpoint there (after load_mesh()).
     */
    RunStatistics run(const std::string &output_directory, const std::string &checkpoint_folder);

    /// Errors against the exact solution at the current time.
    SolutionErrors compute_errors() const;

    types::global_dof_index n_dofs() const;
    double                  mesh_size() const;
    unsigned int            n_cells() const;

  private:
    struct StepResult
    {
      bool         converged = false;
      std::string  reason;
      unsigned int nonlinear_iterations = 0;
      unsigned int linear_iterations    = 0;
    };

    /// Boundary-value constraints at @p time and, if asked, the homogeneous ones.
    void make_coarse_mesh();
    void setup_constraints(double time, bool with_homogeneous = true);
    /// Adds the imposed velocity component and spin of the whole domain to @p c.
    void impose_in_domain(AffineConstraints<double> &c, bool homogeneous, double time) const;
    void apply_boundary_values(double time, TrilinosWrappers::MPI::BlockVector &owned);
    void set_initial_state();

    /// Assembles the residual (as its negative, the right-hand side) and,
    /// if @p with_matrix, the Jacobian (Newton) or Picard matrix.
    void assemble(const TrilinosWrappers::MPI::BlockVector &iterate,
                  bool                                      with_matrix,
                  double                                    time,
                  double                                    dt,
                  const std::array<double, 3>              &bdf);

    /// The same for the fast regime (scene/equations = fast): pressure from
    /// the mass balance, density from the law; the tangent by automatic
    /// differentiation (problem_assembly_fast.cc).
    void assemble_fast(const TrilinosWrappers::MPI::BlockVector &iterate,
                       bool                                      with_matrix,
                       double                                    time,
                       double                                    dt,
                       const std::array<double, 3>              &bdf);

    /// Sets the pressure of @p owned to the law's p(rho0(x), omega_hat^2)
    /// of its flow, rho0 the initial density (the initial state of the fast regime).
    void set_equation_of_state_pressure(TrilinosWrappers::MPI::BlockVector &owned) const;

    /// Solves the assembled system for newton_update; returns iterations.
    unsigned int solve_linear_system();

    /// Relative difference of the assembled Jacobian and a finite difference.
    double check_jacobian(const TrilinosWrappers::MPI::BlockVector &iterate,
                          double                                    time,
                          double                                    dt,
                          const std::array<double, 3>              &bdf);

    StepResult solve_step(double time, double dt, const std::array<double, 3> &bdf);

    /// Measures of the current solution after a step to @p time of size @p dt.
    FlowMeasures compute_flow_measures(double time, double dt, const std::array<double, 3> &bdf);

    /// Errors of the current solution against the scene's exact fast state
    /// (problem_fast_state.cc); @p initial_mass fixes the state's mass.
    FastStateErrors compute_fast_state_errors(double initial_mass) const;

    double kinetic_energy() const;
    double spin_norm() const;
    void   output_results(const std::string &directory, unsigned int index, double time);
    void   write_profile(const std::string &directory, unsigned int index, double time) const;

    /// Writes the mesh, the three solution vectors and @p state (rank 0)
    /// into @p folder, replacing the checkpoint there only once complete.
    void save_checkpoint(const std::string &folder, const std::string &state);
    /// Reads the vectors of the checkpoint in @p folder; returns its state.
    std::string load_checkpoint(const std::string &folder);

    const Parameters  &prm;
    MPI_Comm           mpi_communicator;
    ConditionalOStream pcout;

    parallel::distributed::Triangulation<dim> triangulation;
    /// the fields of the scene; the FESystem, blocks, masks and names follow from it
    const FieldLayout<dim>         layout;
    std::unique_ptr<FESystem<dim>> fe;
    DoFHandler<dim>                dof_handler;
    const unsigned int             n_spin;             ///< components of the spin (0: none)
    const unsigned int             spin_component;     ///< first spin component (if any)
    const unsigned int             pressure_component; ///< the pressure component

    std::vector<IndexSet>   owned_partitioning, relevant_partitioning;
    IndexSet                locally_owned_dofs, locally_relevant_dofs;
    types::global_dof_index pinned_pressure_dof;

    AffineConstraints<double> zero_constraints, boundary_value_constraints;

    TrilinosWrappers::BlockSparseMatrix block_matrix;      // fgmres
    TrilinosWrappers::SparseMatrix      monolithic_matrix; // direct
    /// the matrix of the iterative solver's approximation of the pressure
    /// Schur complement
    TrilinosWrappers::BlockSparseMatrix preconditioner_matrix;

    /**
     * The fast regime's AMG hierarchies (velocity-spin block, pressure
     * Schur approximation, ln eps block), kept over Newton iterations and
     * time steps: their set-up (the incomplete factorization of the finest
     * level) costs more than the FGMRES iterations they serve, most of all
     * in 3D. Built again when a solve fails or slows down (see
     * solve_linear_system), and dropped when the matrices are set up anew.
     */
    struct FastPreconditioners
    {
      /// the velocity-spin block's constant modes, which ML reads while the
      /// hierarchy lives (declared first, so destroyed after it)
      std::unique_ptr<Epetra_MultiVector> velocity_constant_modes;
      TrilinosWrappers::PreconditionAMG   velocity, schur, energy;
      bool                                with_energy = false;
      /// FGMRES iterations of the first solve after the build (0: none yet;
      /// a kept hierarchy that needs more than twice these plus 10 is built again)
      unsigned int first_iterations = 0;
    };
    std::unique_ptr<FastPreconditioners> fast_preconditioners;
    unsigned int                         preconditioner_builds         = 0;
    unsigned int                         kept_preconditioners_given_up = 0;

    TrilinosWrappers::MPI::BlockVector solution, old_solution, older_solution;
    TrilinosWrappers::MPI::BlockVector system_rhs, newton_update;

    std::unique_ptr<ExactSolution<dim>> exact_solution;
    std::unique_ptr<Function<dim>>      body_force, body_couple, initial_values, prescribed_values;
    /// b_h of loads/hydrostatic body force (null: none)
    std::unique_ptr<Function<dim>> hydrostatic_force;

    TimerOutput timer;
    double      residual_norm = 0.;
    double      current_time  = 0.;
    std::string non_finite_location; // first cell with a NaN in the last assembly
    double      jacobian_difference = 0.;
    std::vector<std::pair<double, std::string>> vtu_records;
    /// the velocity unknowns on each wall with a velocity condition (fast regime)
    std::map<types::boundary_id, IndexSet> wall_velocity_dofs;
    /// the reaction force on each of these walls at the last assembly
    std::map<types::boundary_id, Tensor<1, dim>> wall_forces;
  };
} // namespace micropolar
