#pragma once

#include <deal.II/base/mpi.h>
#include <deal.II/base/parameter_handler.h>

#include <micropolar/core/summary.h>

#include <string>
#include <vector>

namespace micropolar::coupling
{
  /**
   * A particle-to-continuum calibration job (set module = calibration) of
   * one of two closures: mu(I) and a linear phi(I) (model.md 3b) from a
   * grain scene of simple shear at imposed pressure run at a list of
   * inertial numbers; or eta_r(phi) from an SDPD suspension of rigid bodies
   * in Lees-Edwards shear run at a list of solid fractions; or mu(J) and
   * phi(J) from the same suspension at imposed solid fractions or at
   * imposed particle pressures. Every state runs
   * to a detected steady state; the fit of the closure with its
   * uncertainties; calibrated.prm, the law ready to be included by a
   * continuum scene; and the continuum Couette cell run with that law on
   * every state, compared with the particles. Declared, read and checked in
   * one place; a bad value raises InputError naming the entry.
   */
  struct CalibrationParameters
  {
    std::string         parameter_file;    ///< this file
    std::string         particle_scene;    ///< the grain shear scene (path as resolved)
    std::string         continuum_scene;   ///< the Couette cell of the inertial law
    std::string         closure = "mu(I)"; ///< mu(I) (grains), eta_r(phi) or mu(J) (suspensions)
    std::vector<double> inertial_numbers;  ///< the states of mu(I)
    std::vector<double> solid_fractions;   ///< the states of eta_r(phi) and mu(J)
    /// mu(J): the states are imposed solid fractions ("solid fraction", the
    /// scene in Lees-Edwards shear) or imposed particle pressures ("particle
    /// pressure", the scene sheared between the permeable planes of its
    /// particle pressure section)
    std::string         state_variable = "solid fraction";
    std::vector<double> particle_pressures; ///< mu(J) at imposed particle pressure: the states
    /// mu(J): the contact part fitted, "constant" (mu_c) or "full" (mu_1, mu_2, J_0)
    std::string friction_form = "constant";
    /// The states at imposed particle pressure.
    bool imposed_pressure() const { return state_variable == "particle pressure"; }
    /// The imposed value of state @p k: its solid fraction or its particle pressure.
    double state_value(const unsigned int k) const
    {
      return imposed_pressure() ? particle_pressures[k] : solid_fractions[k];
    }
    unsigned int  seeds_per_state = 1;        ///< eta_r(phi): placements per state (an ensemble)
    std::string   dilatancy_form  = "linear"; ///< mu(I): the phi(I) fitted, linear or power
    std::uint64_t seed            = 1;
    /// a state is steady when the means of stress ratio and solid fraction
    /// over the two halves of its sampled window differ by at most this
    /// many combined standard errors
    double       steady_criterion = 3.;
    unsigned int max_extensions = 2; ///< doublings of a state's run before it is declared unsteady
    /// every this many sampled steps a state is coarse-grained (0: never),
    /// with a kernel support of this many particle diameters
    unsigned int coarse_graining_interval = 10;
    double       coarse_graining_width    = 0.75;
    /// what the closure is fitted to (and the continuum compared with):
    /// "particle module" (the module's own measures of a state) or
    /// "homogenization interface" (its coarse-grained measures)
    std::string fitted_measures = "particle module";
    /// The fits stand on the coarse-grained measures.
    bool fits_coarse_grained() const { return fitted_measures == "homogenization interface"; }
    std::string output_directory;
    bool        replace_existing_output = true;
    bool        progress                = true;
    bool        resume                  = false;

    static void declare(dealii::ParameterHandler &prm);
    void        parse(dealii::ParameterHandler &prm);
  };

  /// Reads and checks a calibration file (its particle and continuum scenes too).
  CalibrationParameters read_calibration_parameters(dealii::ParameterHandler &handler,
                                                    const std::string        &file_name,
                                                    bool                      resume = false);

  /**
   * Runs the calibration: the states spread over the ranks of
   * @p communicator (one grain run per rank at a time, MPI_COMM_SELF), each
   * state's result kept in state_NN.json (with --resume, states already
   * done are read back, not run again); the fit, calibrated.prm,
   * calibration.csv and summary.json on rank 0. Returns an ExitCode: 3 if
   * a state does not reach a steady state or the closure does not fit.
   */
  int run_calibration_job(const CalibrationParameters &parameters,
                          MPI_Comm                     communicator,
                          Summary                     *summary = nullptr);

  /// The eta_r(phi) job of run_calibration_job (suspension_calibration.cc).
  int run_suspension_calibration(const CalibrationParameters &parameters,
                                 MPI_Comm                     communicator,
                                 Summary                     *summary = nullptr);

  /// Checks that @p parameters' particle and continuum scenes are those of eta_r(phi).
  void check_suspension_scenes(const CalibrationParameters &parameters);

  /// The number of states of the job's closure.
  unsigned int n_states(const CalibrationParameters &parameters);
} // namespace micropolar::coupling
