#pragma once

#include <micropolar/core/summary.h>
#include <micropolar/particles/sdpd.h>

#include <istream>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

namespace micropolar::particles
{
  /**
   * The chains of paramagnetic bodies of an SDPD run: at every sample the
   * clusters of bodies whose surfaces are closer than the bond gap, and of
   * the largest the angle of its principal axis, its lag behind the field
   * and the angle between the field and the chain at its centre (the
   * slides' breakup criterion: above arccos(1/sqrt 3) the middle pair
   * repels); the bond order <cos 2 (theta_bond - theta_B)> of all bonded
   * pairs, and the mean cluster size (the chain-length statistics of a
   * suspension chaining up). Writes chains.csv and reports into summary.json.
   */
  template <int dim>
  class ChainSampler
  {
  public:
    ChainSampler(const SdpdSettings &settings, double bond_gap);

    void record(const SdpdSystem<dim> &system);

    void write(const std::string &dir) const;

    /// Means over the samples from @p window_start (time) with block errors;
    /// the cluster counts at the end; when the largest chain first broke.
    void report(const SdpdSystem<dim> &system, double window_start, Summary &summary) const;

    void save(std::ostream &out) const;
    void load(std::istream &in);

  private:
    const SdpdSettings &settings;
    double              bond_gap;
    std::vector<double> time, field_angle, clusters, largest, lag, centre_angle, bond_order;
    double              first_break  = -1.; ///< time the initial single chain first broke
    double              total_bodies = 0.;
  };
} // namespace micropolar::particles
