#pragma once

#include <deal.II/base/parameter_handler.h>

#include <micropolar/core/summary.h>
#include <micropolar/particles/magnetic.h>

#include <array>
#include <istream>
#include <ostream>
#include <string>
#include <vector>

namespace micropolar::particles
{
  /**
   * The chains of paramagnetic bodies or beads of a run: at every sample
   * the clusters of bodies whose surfaces are closer than the bond gap, and
   * of the largest the angle of its principal axis, its lag behind the
   * field and the angle between the field and the chain at its centre (the
   * slides' breakup criterion: above arccos(1/sqrt 3) the middle pair
   * repels); the bond order <cos 2 (theta_bond - theta_B)> and the mean
   * centre distance of all bonded pairs, the mean cluster size and the
   * number of clusters of every size (the chain-length statistics of a
   * suspension chaining up). Writes chains.csv and chain_lengths.csv and
   * reports into summary.json. The same for an SDPD run (its rigid bodies)
   * and for Stokesian beads.
   */
  template <int dim>
  class ChainSampler
  {
  public:
    /// @p box: the periodic lengths (0: not periodic), y not periodic
    /// with @p walls.
    ChainSampler(const MagneticSettings      &magnetic,
                 const std::array<double, 3> &box,
                 bool                         walls,
                 double                       bond_gap);

    /// A sample of the bodies at @p centres (3 each) and @p radii at time @p t.
    void record(double                                    t,
                const std::vector<std::array<double, 3>> &centres,
                const std::vector<double>                &radii);

    void write(const std::string &dir) const;

    /// Means over the samples from @p window_start (time) with block errors;
    /// the cluster counts at the end; when the largest chain first broke.
    void report(double window_start, Summary &summary) const;

    /// Samples so far.
    std::size_t size() const { return time.size(); }
    /// The clusters of every size (index: size - 1) at the last sample.
    const std::vector<unsigned int> &last_cluster_sizes() const { return sizes; }

    void save(std::ostream &out) const;
    void load(std::istream &in);

  private:
    /// The sampled state, one list for save (a Writer) and load (a Reader).
    template <typename Self, typename Archive>
    static void transfer(Self &self, const Archive &archive);

    MagneticSettings      magnetic;
    std::array<double, 3> box;
    bool                  walls;
    double                bond_gap;
    std::vector<double>   time, field_angle, clusters, largest, lag, centre_angle, bond_order,
      bond_length;
    std::vector<std::vector<unsigned int>> histogram; ///< clusters of each size, per sample
    std::vector<unsigned int>              sizes;     ///< of the last sample
    double first_break  = -1.;                        ///< time the initial single chain first broke
    double total_bodies = 0.;
  };

  /// Declares the field entries of the magnetic subsection (in it): field,
  /// angular frequency, susceptibility, permeability, cutoff, bond gap.
  void declare_magnetic_field(dealii::ParameterHandler &prm);

  /// Reads them (in the magnetic subsection) into @p magnetic and @p bond_gap;
  /// InputError naming the entry if one is out of range.
  void
  parse_magnetic_field(dealii::ParameterHandler &prm, MagneticSettings &magnetic, double &bond_gap);
} // namespace micropolar::particles
