#pragma once

#include <deal.II/base/mpi.h>
#include <deal.II/base/parameter_handler.h>

#include <micropolar/core/run_control.h>
#include <micropolar/core/summary.h>
#include <micropolar/particles/contact_parameters.h>
#include <micropolar/particles/sample_observer.h>
#include <micropolar/particles/sdpd.h>

#include <string>
#include <vector>

namespace micropolar::particles
{
  /**
   * A particle scene as its parameter file states it: the SDPD settings in
   * 2D or 3D, how long to run, when to sample, where to write. Declared,
   * read and checked in one place; a bad value raises InputError naming
   * the entry and the allowed values before anything runs.
   */
  struct ParticleParameters
  {
    unsigned int        dimension = 2;
    std::string         scene_name;
    SdpdSettings        settings;
    std::string         kernel_name            = "lucy";
    std::string         equation_of_state_name = "linear";
    unsigned int        steps                  = 1000;
    unsigned int        sample_start           = 100;
    unsigned int        sample_interval        = 10;
    std::vector<double> profile_times; ///< times of the velocity profiles (profile_NNNN.csv)
    unsigned int        states = 1;    ///< independent states (seeds seed, seed + 1, ...)
    std::string         output_directory;
    bool                replace_existing_output = true;
    bool                progress                = true;
    unsigned int        snapshot_interval       = 0; ///< steps between particles_NNNN.vtu, 0: none
    unsigned long       max_particles           = 10000000; ///< refused above (parse time)
    unsigned long       max_output_files        = 100000;   ///< refused above (parse time)
    std::string         parameter_file;
    CheckpointSettings  checkpoint;
    double              body_fraction = 0.; ///< > 0: bodies placed at random
    double              body_radius   = 3.;
    /// > 0: the random bodies fill a layer of this height on the lower wall
    /// (on the rough base's tops) instead of the whole box
    double            body_layer_height = 0.;
    ContactParameters contact; ///< the contact subsection (its law is also settings.contact_law)
    double bond_gap = 0.5;     ///< magnetic/bond gap: surfaces closer than this are one chain
    /// magnetic/particles: the fluid particles nearest these points carry
    /// dipoles (3 coordinates, the third 0 in 2D); magnetic/particle radius
    std::vector<std::array<double, 3>> magnetic_points;
    double                             magnetic_radius = 0.5;

    static void declare(dealii::ParameterHandler &prm);
    void        parse(dealii::ParameterHandler &prm);

    /// The random placement of body_fraction (given as @p text for the
    /// message) from @p seed; InputError naming particles/rigid body
    /// fraction if the bodies cannot be separated.
    std::vector<std::array<double, 4>> place_bodies(const std::string &text,
                                                    std::uint64_t      seed) const;
  };

  /**
   * Builds the initial state of @p parameters and checks the time step
   * against its force limit (InputError naming time stepping/time step);
   * read_particle_parameters calls it, so --check finds it too.
   */
  void check_initial_state(const ParticleParameters &parameters);

  /// Reads and checks a particle parameter file.
  ParticleParameters read_particle_parameters(dealii::ParameterHandler &handler,
                                              const std::string        &file_name,
                                              bool                      resume = false);

  /**
   * Runs a particle scene: creates the output folder, writes
   * parameters_used.prm, runs the SDPD state, samples the temperature and
   * the pressure tensor over the window, writes samples.csv and
   * summary.json. Returns 0, or 3 if the state became unstable. With
   * particles/states = n > 1 the n independent states (seeds seed ..
   * seed + n - 1) are spread round-robin over the ranks of
   * @p communicator, each writes into state_K/, and summary.json holds the
   * mean of every measure over the states and its standard error. An
   * @p observer, if given, reads every sampled state of every state this
   * rank runs and adds its measures to that state's summary.
   */
  int run_particle_job(const ParticleParameters       &parameters,
                       const dealii::ParameterHandler &handler,
                       MPI_Comm                        communicator = MPI_COMM_SELF,
                       Summary                        *summary      = nullptr,
                       SampleObserver                 *observer     = nullptr);
} // namespace micropolar::particles
