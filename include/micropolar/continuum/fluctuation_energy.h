#pragma once

#include <deal.II/base/conditional_ostream.h>
#include <deal.II/base/function_parser.h>
#include <deal.II/distributed/tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/trilinos_vector.h>

#include <micropolar/continuum/parameters.h>

#include <array>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace micropolar
{
  using namespace dealii;

  /// What a run of the fluctuation-energy equation did, and its measures.
  struct FluctuationEnergyStatistics
  {
    bool         success = true;
    std::string  message;
    unsigned int steps                 = 0;
    unsigned int step_cuts             = 0;
    unsigned int linear_iterations     = 0; ///< over the run (0 per solve with the direct solver)
    unsigned int max_linear_iterations = 0; ///< of one solve
    double       final_time            = 0.;
    /// smallest eps at the quadrature points over the initial and every accepted state
    double minimum_energy          = std::numeric_limits<double>::infinity();
    double mean_energy             = 0.; ///< of the final state, over the domain
    double mean_equilibrium_energy = 0.; ///< mean of eps_eq of the flow at the final time
    double l2_error                = 0.; ///< ||eps - exact|| at the final time (0: no exact value)
    double l2_norm                 = 0.; ///< ||exact|| at the final time
    double max_relative_l2_error   = 0.; ///< the largest ||eps - exact|| / ||exact|| over the steps
    double setup_time = 0., assembly_time = 0., solve_time = 0., output_time = 0.;
    std::vector<std::string> warnings;
  };

  /**
   * The fluctuation-energy equation of the fast regime (model.md section 3)
   *   rho D eps/Dt = -p div v + div(kappa grad eps) - rho lambda (eps - eps_eq),
   * p = 2 rho0 rho eps / (rho0 - rho), eps_eq = T_e a^2 omega_hat^2 / 5 (law
   * collisional-fluctuation), as a continuous Lagrange field of its own,
   * in a flow given by expressions (velocity and spin; the density of
   * material/density). It is linear in eps: one linear solve per step, the
   * relaxation and compression terms implicit, so that any lambda dt is
   * stable and lambda dt -> infinity gives eps = eps_eq (asymptotic
   * preserving). Boundaries: prescribed value, inflow (kappa d eps/dn = q)
   * or adiabatic. Every accepted state has eps >= 0 at every quadrature
   * point: by construction for degree 1, lumped mass and BDF1 (an M-matrix
   * on meshes of rectangles), checked otherwise, a negative value failing
   * the step so that the time stepper cuts it.
   */
  template <int dim>
  class FluctuationEnergyProblem
  {
  public:
    FluctuationEnergyProblem(const Parameters &parameters, MPI_Comm communicator);
    ~FluctuationEnergyProblem();

    /// The scene's mesh with its refinements plus @p extra_refinements.
    void make_mesh(unsigned int extra_refinements);

    /// Distributes the degrees of freedom and builds the sparsity.
    void setup_system();

    /// Runs the scene (steady solve or time loop); output into @p output_directory if not empty.
    FluctuationEnergyStatistics run(const std::string &output_directory);

    types::global_dof_index n_dofs() const;
    /// The largest cell diameter divided by sqrt(dim) (the edge of a square cell).
    double mesh_size() const;

    /// The prescribed flow at a point: omega_hat^2, div v and v.
    struct FlowPoint
    {
      double         omega_hat_squared = 0.;
      double         divergence        = 0.;
      Tensor<1, dim> velocity;
    };
    FlowPoint flow_at(const Point<dim> &point) const;

    /// The velocity of the flow alone (no difference quotients).
    Tensor<1, dim> velocity_at(const Point<dim> &point) const;

  private:
    void setup_constraints(double time);
    /// The linear system of a step of size @p dt to @p time (bdf all zero: steady).
    void         assemble(double time, double dt, const std::array<double, 3> &bdf);
    unsigned int solve_linear_system();
    /// The smallest eps at the quadrature points and where it is (over all ranks).
    std::pair<double, Point<dim>> minimum_at_quadrature_points() const;
    /// Mean of eps, mean of eps_eq, squared L2 error and squared L2 norm of the exact value.
    std::array<double, 4> integrals(double time) const;
    void output_results(const std::string &directory, unsigned int index, double time);

    const Parameters  &prm;
    MPI_Comm           mpi_communicator;
    ConditionalOStream pcout;

    parallel::distributed::Triangulation<dim> triangulation;
    FE_Q<dim>                                 fe;
    DoFHandler<dim>                           dof_handler;
    IndexSet                                  locally_owned_dofs, locally_relevant_dofs;
    AffineConstraints<double>                 constraints;
    TrilinosWrappers::SparseMatrix            system_matrix;
    TrilinosWrappers::MPI::Vector             solution, old_solution, older_solution, system_rhs;
    /// ghosted copies of the current, old and older states for the cell loops
    TrilinosWrappers::MPI::Vector relevant, old_relevant, older_relevant;

    std::unique_ptr<FunctionParser<dim>> flow_velocity, flow_spin, initial_value, exact_value;
    std::map<types::boundary_id, std::unique_ptr<FunctionParser<dim>>> prescribed, inflow;
    double                                                             volume = 0.;
    std::vector<std::pair<double, std::string>>                        vtu_records;
    FluctuationEnergyStatistics                                        stats;
  };
} // namespace micropolar
