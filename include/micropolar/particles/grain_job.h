#pragma once

#include <deal.II/base/mpi.h>
#include <deal.II/base/parameter_handler.h>

#include <micropolar/core/run_control.h>
#include <micropolar/core/summary.h>
#include <micropolar/particles/contact_parameters.h>
#include <micropolar/particles/grains.h>
#include <micropolar/particles/sample_observer.h>

#include <string>

namespace micropolar::particles
{
  /**
   * A dry-grain scene (set module = grains) as its parameter file states
   * it: the grains (count, size distribution, material density, initial
   * random placement), the contact law, the simple shear (Lees-Edwards at
   * a shear rate or an inertial number, optionally at an imposed normal
   * stress through the barostat) or the chute (slope, rough base), time
   * stepping, sampling and output.
   * Declared, read and checked in one place; a bad value raises InputError
   * naming the entry and the allowed values before anything runs.
   */
  struct GrainParameters
  {
    /// What the scene does.
    enum class Job
    {
      shear, ///< simple shear of a periodic packing (Lees-Edwards, optional barostat)
      chute  ///< a layer on a rough base under inclined gravity, free surface
    };
    Job job = Job::shear;
    /// the chute: slope (degrees), rough base of frozen grains
    double angle = 24., base_diameter = 1., base_coverage = 0.6;
    double base_top       = 0.; ///< the top of the base layer (its grains touch the wall at y = 0)
    bool   settled_base   = false; ///< the base cut from a settled packing (else one random layer)
    double base_thickness = 2.;    ///< of the settled base's cut, in base diameters
    bool   lattice = false; ///< a dense start on a lattice (chute) instead of random placement
    bool   initial_state_file = false; ///< write initial_state.data (LAMMPS data format)
    /// The spacing of the lattice start: 1.001 times the largest diameter.
    double        lattice_spacing() const { return 1.001 * diameter * (1. + 0.5 * polydispersity); }
    unsigned int  dimension = 2;
    std::string   scene_name;
    GrainSettings settings;
    unsigned int  count                  = 400;
    double        diameter               = 1.;  ///< mean diameter d
    double        polydispersity         = 0.2; ///< diameters uniform in d (1 +- p/2)
    double        initial_solid_fraction = 0.3;
    std::uint64_t seed                   = 1;
    double        inertial_number        = 0.; ///< I = gamma_dot d / sqrt(p / rho_s), 0: not set
    ContactParameters  contact; ///< the contact subsection (its law is also settings.law)
    unsigned int       steps           = 10000;
    unsigned int       sample_start    = 5000;
    unsigned int       sample_interval = 10;
    unsigned int       blocks          = 10; ///< block averages for the standard errors
    std::string        output_directory;
    bool               replace_existing_output = true;
    bool               progress                = true;
    unsigned int       snapshot_interval       = 0;
    std::string        parameter_file;
    CheckpointSettings checkpoint;

    static void declare(dealii::ParameterHandler &prm);
    void        parse(dealii::ParameterHandler &prm);
  };

  /// Reads and checks a grain parameter file (and its output folder).
  GrainParameters read_grain_parameters(dealii::ParameterHandler &handler,
                                        const std::string        &file_name,
                                        bool                      resume = false);

  /**
   * Runs a grain scene on rank 0 of @p communicator: places the grains,
   * shears them, samples the stress, solid fraction, spin, granular
   * temperature and contacts; writes samples.csv, profile.csv, snapshots
   * (particles_NNNN.vtu, particles.pvd), parameters_used.prm and
   * summary.json (block-averaged means with standard errors). Returns 0,
   * or 3 if the state blew up (the message names step, grain and position),
   * or 4 if interrupted (checkpoint written: --resume continues). An
   * @p observer, if given, reads every sampled state and adds its measures
   * to summary.json.
   */
  int run_grain_job(const GrainParameters          &parameters,
                    const dealii::ParameterHandler &handler,
                    MPI_Comm                        communicator = MPI_COMM_SELF,
                    Summary                        *summary      = nullptr,
                    SampleObserver                 *observer     = nullptr);
} // namespace micropolar::particles
