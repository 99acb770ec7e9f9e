#pragma once

#include <deal.II/base/mpi.h>
#include <deal.II/base/parameter_handler.h>

#include <micropolar/core/run_control.h>
#include <micropolar/core/summary.h>
#include <micropolar/particles/magnetic_beads.h>

#include <string>

namespace micropolar::particles
{
  /**
   * A scene of paramagnetic beads in a Stokes fluid (set module = magnetic
   * beads) as its parameter file states it: the beads (a straight chain or
   * a random dilute placement), the fluid's viscosity and mobility (free
   * draining or Rotne-Prager), the contact stiffness, the field (constant
   * or rotating), time stepping, sampling and output. Declared, read and
   * checked in one place; a bad value raises InputError naming the entry
   * and the allowed values before anything runs.
   */
  struct BeadParameters
  {
    /// How the beads start.
    enum class Start
    {
      chain, ///< a straight chain through the origin at an angle to x
      random ///< uniformly in a square (cube) around the origin, without overlap
    };
    unsigned int         dimension = 2;
    std::string          scene_name;
    MagneticBeadSettings settings;
    Start                start           = Start::chain;
    unsigned int         count           = 4;
    double               initial_gap     = 0.; ///< between neighbours of the chain
    double               initial_angle   = 0.; ///< of the chain to x (radians)
    double               region          = 40.;
    std::uint64_t        seed            = 1;
    double               bond_gap        = 0.5;
    unsigned int         steps           = 1000;
    unsigned int         sample_start    = 0;
    unsigned int         sample_interval = 10;
    std::string          output_directory;
    bool                 replace_existing_output = true;
    bool                 progress                = true;
    unsigned int         snapshot_interval       = 0;
    std::string          parameter_file;
    CheckpointSettings   checkpoint;

    static void declare(dealii::ParameterHandler &prm);
    void        parse(dealii::ParameterHandler &prm);
  };

  /// Reads and checks a bead parameter file (and its output folder).
  BeadParameters read_bead_parameters(dealii::ParameterHandler &handler,
                                      const std::string        &file_name,
                                      bool                      resume = false);

  /**
   * Runs a bead scene on rank 0 of @p communicator: the steps with the
   * stability check after each, chains.csv and chain_lengths.csv (the
   * ChainSampler's), snapshots, parameters_used.prm and summary.json: the
   * Mason number, the chain measures, and for a chain start the lag that
   * the rigid chain of the same beads would have (free draining and
   * Rotne-Prager, at the measured bond length) and its critical Mason
   * number. Returns 0, 3 if the state went unstable (step, bead, position
   * named) or 4 if interrupted (checkpoint written: --resume continues).
   */
  int run_bead_job(const BeadParameters           &parameters,
                   const dealii::ParameterHandler &handler,
                   MPI_Comm                        communicator = MPI_COMM_SELF,
                   Summary                        *summary      = nullptr);
} // namespace micropolar::particles
