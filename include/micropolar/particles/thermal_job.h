#pragma once

#include <deal.II/base/mpi.h>
#include <deal.II/base/parameter_handler.h>

#include <micropolar/core/run_control.h>
#include <micropolar/core/summary.h>
#include <micropolar/particles/thermal_sdpd.h>

#include <string>

namespace micropolar::particles
{
  /**
   * A non-isothermal SDPD scene (set module = thermal particles) as its
   * parameter file states it: the fluid and its equation of state, the
   * initial temperature field (uniform, a sinusoidal mode or two blocks of
   * different heat capacities), walls at prescribed temperatures, time
   * stepping, sampling and output. Declared, read and checked in one
   * place; a bad value raises InputError naming the entry and the allowed
   * values before anything runs.
   */
  struct ThermalParameters
  {
    /// The initial temperature field.
    enum class Start
    {
      uniform,   ///< T0 everywhere
      mode,      ///< T0 + amplitude sin(2 pi x / L_x)
      two_blocks ///< T0 and heat capacity C for x < L_x/2, the right ones beyond
    };
    unsigned int        dimension = 2;
    std::string         scene_name;
    ThermalSdpdSettings settings;
    std::string         equation_of_state_name = "ideal gas";
    double              heat_capacity          = 10.;
    Start               start                  = Start::uniform;
    double              initial_temperature    = 1.;
    double              amplitude              = 0.1;
    double              right_temperature      = 2.;
    double              right_heat_capacity    = 30.;
    unsigned int        steps                  = 1000;
    unsigned int        sample_start           = 0;
    unsigned int        sample_interval        = 10;
    unsigned int        bins                   = 20;
    std::string         output_directory;
    bool                replace_existing_output = true;
    bool                progress                = true;
    unsigned int        snapshot_interval       = 0;
    std::string         parameter_file;
    CheckpointSettings  checkpoint;

    static void declare(dealii::ParameterHandler &prm);
    void        parse(dealii::ParameterHandler &prm);
  };

  /// Reads and checks a non-isothermal SDPD parameter file (and its output folder).
  ThermalParameters read_thermal_parameters(dealii::ParameterHandler &handler,
                                            const std::string        &file_name,
                                            bool                      resume = false);

  /**
   * Runs a non-isothermal SDPD scene on rank 0 of @p communicator: the
   * steps with the stability check after each, samples.csv (energy,
   * entropy, mean temperature, the mode's amplitude, the walls' heat),
   * profile.csv (the window's mean temperature in slabs across y),
   * snapshots, parameters_used.prm and summary.json with the scene's
   * verification measures (energy conservation, entropy production, the
   * temperature variance against k_B T^2 / (C + k_B), the mode's decay
   * rate against kappa k^2 / (rho c_v), the conductivity measured between
   * walls, the blocks' final temperature). The
   * entropy reported with walls includes the reservoirs' (Q / T_wall). Returns 0, 3 if the state
   * went unstable (step, particle, position named) or 4 if interrupted (checkpoint written:
   * --resume continues).
   */
  int run_thermal_job(const ThermalParameters        &parameters,
                      const dealii::ParameterHandler &handler,
                      MPI_Comm                        communicator = MPI_COMM_SELF,
                      Summary                        *summary      = nullptr);
} // namespace micropolar::particles
