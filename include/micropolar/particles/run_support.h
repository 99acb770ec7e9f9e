#pragma once

#include <deal.II/base/parameter_handler.h>

#include <micropolar/core/summary.h>

#include <istream>
#include <ostream>
#include <set>
#include <string>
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
