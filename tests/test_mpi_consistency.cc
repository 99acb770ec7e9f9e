// The same scene on 2 ranks (p4est, Trilinos) and on 1 rank gives the same
// errors to 1e-10 relative (measured: 5e-13 and below). Run under mpirun
// -np 2: every rank also runs the scene alone on MPI_COMM_SELF.
#include <gtest/gtest.h>

#include "test_support.h"

using namespace micropolar;
using micropolar::testing::run_scene;

namespace
{
  void expect_same(const Summary &a, const Summary &b, const std::vector<std::string> &names)
  {
    for (const auto &name : names)
      {
        EXPECT_GT(b.measure(name), 0.) << name;
        EXPECT_LE(std::abs(a.measure(name) - b.measure(name)), 1e-10 * b.measure(name)) << name;
      }
  }

  /// Runs @p prm_file on all (2) ranks and alone on each rank, and compares.
  void expect_same_on_one_and_two_ranks(const std::string                        &prm_file,
                                        const std::string                        &name,
                                        const std::map<std::string, std::string> &changes,
                                        const std::vector<std::string>           &measures)
  {
    const std::string rank = std::to_string(Utilities::MPI::this_mpi_process(MPI_COMM_WORLD));
    const Summary     two  = run_scene(prm_file, name + "_np2", changes, MPI_COMM_WORLD);
    const Summary     one  = run_scene(prm_file, name + "_np1_" + rank, changes, MPI_COMM_SELF);
    expect_same(two, one, measures);
  }
} // namespace

TEST(MpiConsistency, RunsOnTwoRanks)
{
  EXPECT_EQ(Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD), 2u);
}

TEST(MpiConsistency, PoiseuilleDirectSolver)
{
  // (the exact pressure is zero here: its error is round-off, not compared)
  expect_same_on_one_and_two_ranks(
    "prm/micropolar_poiseuille.prm",
    "mpi_poiseuille",
    {{"verification/convergence cycles", "4"}},
    {"velocity_l2_error", "spin_l2_error", "velocity_h1_error", "kinetic_energy"});
}

TEST(MpiConsistency, ManufacturedIterativeSolver)
{
  expect_same_on_one_and_two_ranks(
    "prm/manufactured_2d.prm",
    "mpi_manufactured",
    {{"verification/convergence cycles", "3"},
     {"linear solver/type", "fgmres"},
     {"linear solver/tolerance", "1e-14"},
     {"nonlinear solver/tolerance", "1e-14"}},
    {"velocity_l2_error", "spin_l2_error", "pressure_l2_error", "kinetic_energy"});
}

TEST(MpiConsistency, Manufactured3D)
{
  expect_same_on_one_and_two_ranks(
    "prm/manufactured_3d.prm",
    "mpi_manufactured_3d",
    {{"verification/convergence cycles", "2"},
     {"linear solver/tolerance", "1e-14"},
     {"nonlinear solver/tolerance", "1e-14"}},
    {"velocity_l2_error", "spin_l2_error", "pressure_l2_error", "kinetic_energy"});
}

TEST(MpiConsistency, FluctuationEnergyBothSolvers)
{
  // the conduction layer (prescribed base value) and the Fourier mode in time
  expect_same_on_one_and_two_ranks("prm/fluctuation_energy_layer.prm",
                                   "mpi_energy_layer",
                                   {{"geometry/global refinements", "3"}},
                                   {"fluctuation_energy_l2_error", "mean_fluctuation_energy"});
  expect_same_on_one_and_two_ranks("prm/fluctuation_energy_conduction.prm",
                                   "mpi_energy_conduction",
                                   {{"linear solver/type", "fgmres"},
                                    {"linear solver/tolerance", "1e-14"},
                                    {"time stepping/end time", "0.05"}},
                                   {"fluctuation_energy_l2_error", "mean_fluctuation_energy"});
}

TEST(MpiConsistency, FastRegimeSimpleShear)
{
  // the fast regime's assembly (automatic differentiation, ghost values of
  // the iterate) and its mass balance on 2 ranks: the perturbed shear
  expect_same_on_one_and_two_ranks(
    "prm/fast_simple_shear.prm",
    "mpi_fast_shear",
    {{"time stepping/end time", "1"}, {"output/vtu", "false"}},
    {"mass", "mean_pressure", "mean_shear_stress", "kinetic_energy"});
}

TEST(MpiConsistency, FastRegimeDilatationAndWallForces)
{
  // the imposed kinematics on ghost cells, the free-slip axis found on
  // every rank and the fast-state
  // errors on 2 ranks: the dilatation on 30 cells split along the column
  expect_same_on_one_and_two_ranks("prm/dilatation.prm",
                                   "mpi_dilatation",
                                   {{"geometry/generator arguments", "1,30 : 0,0 : 0.1,3 : true"},
                                    {"time stepping/time step", "0.5"},
                                    {"time stepping/end time", "10"},
                                    {"output/vtu", "false"}},
                                   {"mass",
                                    "mean_pressure",
                                    "fast_state_pressure_error",
                                    "fast_state_density_error",
                                    "fast_state_lid_pressure"});
}

TEST(MpiConsistency, FastRegimeWithFluctuationEnergy)
{
  // ln eps a field of the fast balances on 2 ranks
  expect_same_on_one_and_two_ranks("prm/fast_simple_shear_fluctuation.prm",
                                   "mpi_fast_fluctuation",
                                   {{"initial state/density", "rho_m*(1 + 0.2*cos(2*pi*y))"},
                                    {"time stepping/end time", "0.2"},
                                    {"output/vtu", "false"}},
                                   {"mass", "mean_pressure", "wall_force_x_3", "kinetic_energy"});
}

TEST(MpiConsistency, FastChuteIn3D)
{
  // the 3D fast chute (hexahedra, periodic in x and z, the basal no-slip
  // and the frictionless lid) split along its column on 2 ranks
  expect_same_on_one_and_two_ranks(
    "prm/chute_fast_3d.prm",
    "mpi_chute_fast_3d",
    {{"geometry/generator arguments", "1,16,1 : 0,0,0 : 0.0625,1,0.0625 : true"},
     {"time stepping/end time", "5"},
     {"output/vtu", "false"}},
    {"mass", "mean_pressure", "fast_state_pressure_error", "kinetic_energy"});
}

// A kept AMG hierarchy that stops converging is given up after 2 n_first +
// 10 iterations (n_first: the first solve's after its build), not after the
// whole iteration limit, and the solve is
// repeated with new hierarchies. The 3D fast chute of
// prm/chute_fast_fluctuation_3d.prm on 6 x 48 x 6 hexahedra (103,160
// unknowns) on 2 ranks, two steps at a Courant number of 1: the solves take
// 9, 8, 8, then 28 (the limit, given up) and 7 with new hierarchies, 7
// (measured); before the limit the fourth solve ran to 40 with the kept
// ones, and on 1,186,200 unknowns such a solve ran for 30 min (killed)
// towards the 20,000 of max iterations. The state is the one of
// hierarchies built for every solve (mean pressure to 1e-8, the Newton
// tolerance's budget as in test_fast_flow.cc).
TEST(MpiConsistency, KeptPreconditionerIsGivenUpWithinItsIterations)
{
  // C = 1 for the Q2 velocity on 48 cells deep
  const double dt  = 1. / 48 / 2 / micropolar::testing::fast_chute_lid_speed();
  const auto   run = [&](const bool reuse) {
    int           code = -1;
    const Summary s =
      run_scene("prm/chute_fast_fluctuation_3d.prm",
                std::string("mpi_chute_3d_kept_") + (reuse ? "reused" : "rebuilt"),
                {{"geometry/generator arguments", "6,48,6 : 0,0,0 : 0.125,1,0.125 : true"},
                 {"time stepping/time step", micropolar::testing::str(dt)},
                 {"time stepping/end time", micropolar::testing::str(2 * dt)},
                 {"linear solver/type", "fgmres"},
                 {"linear solver/max iterations", "20000"},
                 {"linear solver/reuse preconditioner", reuse ? "true" : "false"},
                 {"output/vtu", "false"},
                 {"output/profile", ""}},
                MPI_COMM_WORLD,
                &code);
    EXPECT_EQ(code, micropolar::exit_success);
    EXPECT_EQ(s.measure("steps"), 2);
    EXPECT_EQ(s.measure("step_cuts"), 0);
    return s;
  };
  const Summary kept = run(true), rebuilt = run(false);
  EXPECT_GE(kept.measure("kept_preconditioners_given_up"), 1);
  EXPECT_EQ(kept.measure("preconditioner_builds"),
            1 + kept.measure("kept_preconditioners_given_up"));
  EXPECT_EQ(rebuilt.measure("kept_preconditioners_given_up"), 0);
  EXPECT_EQ(rebuilt.measure("preconditioner_builds"), rebuilt.measure("nonlinear_iterations"));
  EXPECT_NEAR(kept.measure("mean_pressure"),
              rebuilt.measure("mean_pressure"),
              1e-8 * rebuilt.measure("mean_pressure"));
}
