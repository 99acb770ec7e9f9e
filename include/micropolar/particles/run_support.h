#pragma once

#include <deal.II/base/mpi.h>
#include <deal.II/base/parameter_handler.h>

#include <micropolar/core/output_directory.h>
#include <micropolar/core/parameter_file.h>
#include <micropolar/core/run_control.h>
#include <micropolar/core/summary.h>

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <istream>
#include <ostream>
#include <set>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace micropolar::particles
{
  /**
   * What the particle runs (SDPD and grains) share: the failure report, the
   * parameter record of a resumable run, and point snapshots for ParaView.
   */
  namespace run_support
  {
    /**
     * The mean of @p values and its standard error from @p blocks block
     * means (the block length should exceed the correlation time: the
     * errors of a too short run are too small; state the blocks). Values
     * beyond the last whole block are left out.
     */
    std::pair<double, double> block_average(const std::vector<double> &values, unsigned int blocks);

    /**
     * The drift of @p values over a run: the mean of the second half of
     * its @p blocks (blocks / 2 each, by block_average) minus that of the
     * first, in their combined standard errors (0 if both are exact); the
     * steadiness criterion of the calibration jobs.
     */
    double drift_between_halves(const std::vector<double> &values, unsigned int blocks);

    /**
     * The ratio of the means of two series @p a and @p b sampled together,
     * and its standard error from @p blocks block means, to first order in
     * the errors of both and their covariance (a ratio of each block's
     * means is heavy-tailed where a block's denominator comes near zero);
     * the error is 0 with fewer than 2 samples per block.
     */
    std::array<double, 2>
    ratio_of_means(const std::vector<double> &a, const std::vector<double> &b, unsigned int blocks);

    /// The peak resident memory of this process in MB (VmHWM), 0 if unknown.
    double peak_memory_mb();

    /// Fails the run: status and message in summary.json, the message on
    /// stderr; returns exit_numerical_failure.
    int fail(Summary &summary, const std::string &message);

    /**
     * The end of a run stopped by SIGTERM or SIGINT after @p step, its
     * checkpoint written in @p dir: status, message and steps_done in the
     * summary, the message on stderr; returns exit_interrupted.
     */
    int interrupted(Summary &summary, unsigned long step, const std::string &dir);

    /**
     * The parameters of a run in @p dir: a new run records them (in
     * dir/checkpoint/parameters.txt, with @p extra appended); a resumed one
     * refuses (InputError naming the entry) parameters other than the
     * recorded ones, except @p free entries. Writes parameters_used.prm.
     */
    void record_parameters(const dealii::ParameterHandler &handler,
                           const std::string              &dir,
                           bool                            resume,
                           const std::set<std::string>    &free,
                           const std::string              &extra = "");

    /**
     * A single-rank particle run of @p communicator's rank 0 into @p target:
     * the staging folder begun (kept with @p resume), @p header's entries and
     * status success set, the parameters of @p handler recorded (@p free may
     * change on resume), @p body run in the staging folder, then the wall
     * time, summary.json and the folder committed. An InputError is thrown
     * on after the folder is finished; any other exception fails the run
     * (status failed, exit 1). Returns @p body's exit code on every rank and
     * the summary in @p summary_out.
     */
    int run_on_rank_zero(const std::string                                        &target,
                         bool                                                      resume,
                         const dealii::ParameterHandler                           &handler,
                         const std::set<std::string>                              &free,
                         MPI_Comm                                                  communicator,
                         Summary                                                  *summary_out,
                         const std::function<void(Summary &)>                     &header,
                         const std::function<int(const std::string &, Summary &)> &body);

    /**
     * run_on_rank_zero for the parameters @p prm of a single-rank scene
     * (their output folder, resume flag, scene name, file and dimension go
     * into the summary's header with @p module and @p header's entries),
     * running run_dim<2> or run_dim<3> of @p body (called as body(dim
     * tag, folder, summary), the tag a std::integral_constant<int, dim>).
     */
    template <typename Parameters, typename Body>
    int run_scene(const Parameters                     &prm,
                  const std::string                    &module,
                  const dealii::ParameterHandler       &handler,
                  const std::set<std::string>          &free,
                  MPI_Comm                              communicator,
                  Summary                              *summary_out,
                  const std::function<void(Summary &)> &header,
                  const Body                           &body)
    {
      return run_on_rank_zero(
        prm.output_directory,
        prm.checkpoint.resume,
        handler,
        free,
        communicator,
        summary_out,
        [&](Summary &summary) {
          summary.set("scene", prm.scene_name);
          summary.set("parameter_file", prm.parameter_file);
          summary.set("module", module);
          summary.set("dimension", prm.dimension);
          header(summary);
        },
        [&](const std::string &dir, Summary &summary) {
          return prm.dimension == 2 ? body(std::integral_constant<int, 2>(), dir, summary)
                                    : body(std::integral_constant<int, 3>(), dir, summary);
        });
    }

    /**
     * The checkpoints of a step loop after step @p step of @p steps: on
     * SIGTERM or SIGINT @p save and the end of an interrupted run
     * (interrupted(): its exit code is returned); else @p save when a
     * checkpoint is due (@p last its time). Returns -1 to go on.
     */
    int checkpoint_after_step(unsigned long                          step,
                              unsigned long                          steps,
                              const CheckpointSettings              &checkpoint,
                              std::chrono::steady_clock::time_point &last,
                              const std::function<void()>           &save,
                              Summary                               &summary,
                              const std::string                     &dir);

    /**
     * Declares, in the current (output) subsection, what every particle
     * run's output has: directory, replace existing output, progress, and
     * snapshot interval, whose documentation names @p snapshots (what a
     * particles_NNNN.vtu holds).
     */
    void declare_output(dealii::ParameterHandler &prm, const std::string &snapshots);

    /// Reads those entries (in the output subsection); with @p steps > 0 the
    /// snapshot interval must write at most 100000 snapshots in that many steps.
    void parse_output(dealii::ParameterHandler &prm,
                      unsigned long             steps,
                      std::string              &directory,
                      bool                     &replace_existing_output,
                      bool                     &progress,
                      unsigned int             &snapshot_interval);

    /**
     * A particle run's parameters from @p file: declared into @p handler,
     * read and parsed; then @p check (checks that need the parsed
     * parameters, e.g. a stable time step) and the output folder's check
     * (OutputDirectory::check). Each raises InputError naming the entry.
     */
    template <typename Parameters>
    Parameters read_parameters(dealii::ParameterHandler                      &handler,
                               const std::string                             &file,
                               const bool                                     resume,
                               const std::function<void(const Parameters &)> &check = {})
    {
      Parameters::declare(handler);
      read_parameter_file(handler, file);
      Parameters p;
      p.parameter_file = file;
      p.parse(handler);
      p.checkpoint.resume = resume;
      if (check)
        check(p);
      OutputDirectory::check(p.output_directory, p.replace_existing_output, resume);
      return p;
    }

    /**
     * Reads, in the sampling subsection, the window of a run of @p steps
     * steps: its first step @p start (before the last step) and the steps
     * @p interval between samples (>= 1).
     */
    void parse_sampling_window(dealii::ParameterHandler &prm,
                               unsigned long             steps,
                               unsigned int             &start,
                               unsigned int             &interval);

    /// Writes the checkpoint of the run in @p dir (dir/checkpoint/state.bin,
    /// atomically): what @p write puts into its stream.
    void write_checkpoint(const std::string &dir, const std::function<void(std::ostream &)> &write);

    /**
     * The first step of a run in @p dir: 1, or with @p resume and a
     * checkpoint there, the step after the one it holds. @p read reads the
     * checkpoint's stream and returns the steps done it held; the resumed
     * step goes into summary.json (resumed_at_step) and, with @p progress,
     * to standard output.
     */
    unsigned long
    first_step_after_checkpoint(const std::string                                  &dir,
                                bool                                                resume,
                                bool                                                progress,
                                Summary                                            &summary,
                                const std::function<std::uint64_t(std::istream &)> &read);

    /// Declares the lattice of an SDPD scene in the current subsection:
    /// box, lattice spacing, kernel, cutoff.
    void declare_lattice(dealii::ParameterHandler &prm);

    /// One named scalar per point of a snapshot.
    struct PointData
    {
      std::string         name;
      std::vector<double> values;
    };

    /**
     * Points at @p positions (dim per point) with a vector @p velocity (dim
     * per point) and the scalars @p data, as a compressed VTU of vertices
     * (deal.II's DataOutBase), without a date so that a resumed run writes
     * the same bytes.
     */
    template <int dim>
    std::string points_vtu(const std::vector<double>    &positions,
                           const std::vector<double>    &velocity,
                           const std::vector<PointData> &data,
                           unsigned int                  n_points);

    /// The snapshots of a run (particles_NNNN.vtu) and their PVD record.
    class Snapshots
    {
    public:
      explicit Snapshots(const std::string &dir);

      /// Writes the next particles_NNNN.vtu with @p vtu at @p time.
      void write(double time, const std::string &vtu);

      std::size_t size() const { return list.size(); }
      void        save(std::ostream &out) const;
      void        load(std::istream &in);

      /// particles.pvd and the count in summary.json (if there were any).
      void finish(Summary &summary) const;

    private:
      const std::string                           dir;
      std::vector<std::pair<double, std::string>> list; // time, file
    };
  } // namespace run_support
} // namespace micropolar::particles
