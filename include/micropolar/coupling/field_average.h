#pragma once

#include <micropolar/coupling/coarse_graining.h>

#include <vector>

namespace micropolar::coupling
{
  /**
   * Time or ensemble averages of coarse-grained fields at a fixed set of
   * points, with standard errors: each add() is one sample (a snapshot in
   * time, or one member of an ensemble of runs); the mean of every field
   * component over the samples, the means over contiguous blocks of them,
   * and the standard error of the mean from the spread of the block means
   * (blocks = samples for independent ensemble members; fewer, longer
   * blocks for correlated samples of a time series).
   */
  template <int dim>
  class FieldAverage
  {
  public:
    /// An average of fields at @p n_points points.
    explicit FieldAverage(unsigned int n_points);

    /// Adds one sample: the fields at every point (in the order of the points).
    void add(const std::vector<CoarseGrainedFields<dim>> &fields);

    unsigned int n_samples() const { return samples.size(); }
    unsigned int n_points() const { return points; }

    /// The mean over all samples at point @p k.
    CoarseGrainedFields<dim> mean(unsigned int k) const;

    /// The mean over block @p b of @p blocks (samples b n / blocks to (b + 1) n / blocks - 1).
    CoarseGrainedFields<dim> block_mean(unsigned int k, unsigned int b, unsigned int blocks) const;

    /**
     * The standard error of the mean at point @p k, component by component:
     * the standard deviation of the @p blocks block means over sqrt(blocks)
     * (2 <= blocks <= samples; samples beyond a whole number per block are
     * left out of the blocks).
     */
    CoarseGrainedFields<dim> standard_error(unsigned int k, unsigned int blocks) const;

  private:
    static constexpr unsigned int   n_values = 2 + 2 * dim + 2 * dim * dim + 3;
    static void                     flatten(const CoarseGrainedFields<dim> &f, double *values);
    static CoarseGrainedFields<dim> unflatten(const double *values);
    /// the mean of each value over samples [first, last) at point k
    void mean_over(unsigned int k, unsigned int first, unsigned int last, double *values) const;

    unsigned int                     points;
    std::vector<std::vector<double>> samples; ///< per sample: n_points x n_values
  };
} // namespace micropolar::coupling
