#include <micropolar/core/binary_io.h>
#include <micropolar/core/input_error.h>
#include <micropolar/core/parameter_file.h>
#include <micropolar/core/summary.h>
#include <micropolar/particles/chain_sampler.h>
#include <micropolar/particles/run_support.h>

#include <algorithm>
#include <cmath>

namespace micropolar::particles
{
  template <int dim>
  ChainSampler<dim>::ChainSampler(const MagneticSettings      &magnetic,
                                  const std::array<double, 3> &box,
                                  const bool                   walls,
                                  const double                 bond_gap)
      : magnetic(magnetic)
      , box(box)
      , walls(walls)
      , bond_gap(bond_gap)
  {
  }

  template <int dim>
  void ChainSampler<dim>::record(const double                              t,
                                 const std::vector<std::array<double, 3>> &centres,
                                 const std::vector<double>                &radii)
  {
    const unsigned int        n       = centres.size();
    const auto                cluster = body_clusters(centres, radii, box, dim, walls, bond_gap);
    const unsigned int        count = n ? *std::max_element(cluster.begin(), cluster.end()) + 1 : 0;
    std::vector<unsigned int> size(count, 0);
    for (const unsigned int c : cluster)
      ++size[c];
    const unsigned int biggest =
      count ? std::max_element(size.begin(), size.end()) - size.begin() : 0;
    std::vector<unsigned int> members;
    for (unsigned int b = 0; b < n; ++b)
      if (cluster[b] == biggest)
        members.push_back(b);
    const double B     = magnetic.field_angle(t);
    const auto   angle = cluster_orientation(centres, members, box, dim, walls);
    // the bond order and length of every bonded pair (its axis against the field's)
    double       order = 0., length = 0.;
    unsigned int bonds = 0;
    for (unsigned int a = 0; a < n; ++a)
      for (unsigned int b = a + 1; b < n; ++b)
        {
          const auto   r        = minimum_image(centres[a], centres[b], box, dim, walls);
          const double distance = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
          if (distance - radii[a] - radii[b] >= bond_gap)
            continue; // not bonded (maybe in one cluster through others)
          order += std::cos(2. * (std::atan2(r[1], r[0]) - B));
          length += distance;
          ++bonds;
        }
    sizes.assign(n, 0);
    for (const unsigned int s : size)
      ++sizes[s - 1];
    total_bodies = n;
    time.push_back(t);
    field_angle.push_back(B);
    clusters.push_back(count);
    largest.push_back(count ? size[biggest] : 0);
    lag.push_back(axis_lag(B, angle[0]));
    centre_angle.push_back(axis_angle(B, angle[1]));
    bond_order.push_back(bonds ? order / bonds : 0.);
    bond_length.push_back(bonds ? length / bonds : 0.);
    histogram.push_back(sizes);
    if (first_break < 0. && clusters.front() == 1 && count > 1)
      first_break = t;
  }

  template <int dim>
  void ChainSampler<dim>::write(const std::string &dir) const
  {
    std::ostringstream out;
    out.precision(10);
    out << "time,field_angle,clusters,largest_cluster,mean_cluster_size,lag_of_largest,"
           "centre_angle_of_largest,bond_order\n";
    const double bodies = total_bodies;
    for (std::size_t k = 0; k < time.size(); ++k)
      out << time[k] << ',' << field_angle[k] << ',' << clusters[k] << ',' << largest[k] << ','
          << bodies / clusters[k] << ',' << lag[k] << ',' << centre_angle[k] << ',' << bond_order[k]
          << '\n';
    write_file_atomically(dir + "/chains.csv", out.str());
    // the chain-length distribution: the clusters of each size at every sample
    std::ostringstream lengths;
    lengths << "time";
    for (unsigned int k = 1; k <= total_bodies; ++k)
      lengths << ",clusters_of_" << k;
    lengths << '\n';
    for (std::size_t k = 0; k < time.size(); ++k)
      {
        lengths << time[k];
        for (const unsigned int c : histogram[k])
          lengths << ',' << c;
        lengths << '\n';
      }
    write_file_atomically(dir + "/chain_lengths.csv", lengths.str());
  }

  template <int dim>
  void ChainSampler<dim>::report(const double window_start, Summary &summary) const
  {
    if (time.empty())
      return;
    summary.set_measure("clusters_end", clusters.back());
    summary.set_measure("largest_cluster_end", largest.back());
    summary.set_measure("bond_order_end", bond_order.back());
    summary.set_measure("clusters_start", clusters.front());
    summary.set_measure("mean_cluster_size_start", total_bodies / clusters.front());
    summary.set_measure("mean_cluster_size_end", total_bodies / clusters.back());
    if (first_break >= 0.)
      summary.set_measure("first_break_time", first_break);
    // the mean and the weight-average chain length at the end: sum s^2 n_s / sum s n_s
    double weighted = 0.;
    for (std::size_t k = 0; k < sizes.size(); ++k)
      weighted += (k + 1.) * (k + 1.) * sizes[k];
    summary.set_measure("weight_average_cluster_size_end", weighted / total_bodies);
    std::vector<double> window_lag, window_centre, window_order, window_length;
    double              largest_centre = 0.;
    double              smallest_lag = M_PI, largest_lag = -M_PI;
    for (std::size_t k = 0; k < time.size(); ++k)
      if (time[k] >= window_start - 1e-12)
        {
          window_lag.push_back(lag[k]);
          window_centre.push_back(centre_angle[k]);
          window_order.push_back(bond_order[k]);
          window_length.push_back(bond_length[k]);
          largest_centre = std::max(largest_centre, centre_angle[k]);
          smallest_lag   = std::min(smallest_lag, lag[k]);
          largest_lag    = std::max(largest_lag, lag[k]);
        }
    constexpr unsigned int blocks = 8;
    if (window_lag.size() >= 2 * blocks)
      {
        const auto [lag_mean, lag_error]       = run_support::block_average(window_lag, blocks);
        const auto [centre_mean, centre_error] = run_support::block_average(window_centre, blocks);
        const auto [order_mean, order_error]   = run_support::block_average(window_order, blocks);
        summary.set_measure("lag_angle", lag_mean);
        summary.set_measure("lag_angle_error", lag_error);
        summary.set_measure("centre_angle", centre_mean);
        summary.set_measure("centre_angle_error", centre_error);
        summary.set_measure("bond_order", order_mean);
        summary.set_measure("bond_order_error", order_error);
        summary.set_measure("bond_length", run_support::block_average(window_length, blocks).first);
      }
    summary.set_measure("largest_centre_angle", largest_centre);
    if (largest_lag >= smallest_lag)
      {
        summary.set_measure("smallest_lag_angle", smallest_lag);
        summary.set_measure("largest_lag_angle", largest_lag);
      }
  }

  template <int dim>
  template <typename Self, typename Archive>
  void ChainSampler<dim>::transfer(Self &self, const Archive &archive)
  {
    archive(self.time,
            self.field_angle,
            self.clusters,
            self.largest,
            self.lag,
            self.centre_angle,
            self.bond_order,
            self.bond_length,
            self.histogram,
            self.sizes,
            self.first_break,
            self.total_bodies);
  }

  template <int dim>
  void ChainSampler<dim>::save(std::ostream &out) const
  {
    transfer(*this, binary::Writer{out});
  }

  template <int dim>
  void ChainSampler<dim>::load(std::istream &in)
  {
    transfer(*this, binary::Reader{in});
  }

  void declare_magnetic_field(dealii::ParameterHandler &prm)
  {
    using dealii::Patterns::Anything;
    prm.declare_entry("field", "1", Anything(), "B0 (> 0).");
    prm.declare_entry("angular frequency",
                      "0",
                      Anything(),
                      "w: B = B0 (cos w t, sin w t, 0); 0: a constant field along x.");
    prm.declare_entry("susceptibility", "1", Anything(), "Delta chi (> 0).");
    prm.declare_entry("permeability", "1", Anything(), "mu0 (> 0).");
    prm.declare_entry("cutoff",
                      "0",
                      Anything(),
                      "Pairs farther apart (centre to centre) are left out (>= 0; 0: every "
                      "pair, at its minimum image in a periodic box). A pair at the cut-off r_c "
                      "feels (2a / r_c)^4 of the force between touching beads of radius a.");
    prm.declare_entry("bond gap",
                      "0.5",
                      Anything(),
                      "Bodies whose surfaces are closer than this belong to one chain (> 0): "
                      "chains.csv, chain_lengths.csv and the chain measures of summary.json.");
  }

  void parse_magnetic_field(dealii::ParameterHandler &prm, MagneticSettings &m, double &bond_gap)
  {
    m.field             = get_positive(prm, "magnetic/", "field");
    m.angular_frequency = get_number(prm, "magnetic/", "angular frequency");
    m.susceptibility    = get_positive(prm, "magnetic/", "susceptibility");
    m.permeability      = get_positive(prm, "magnetic/", "permeability");
    m.cutoff            = get_number(prm, "magnetic/", "cutoff");
    require(m.cutoff >= 0., "magnetic/cutoff", prm.get("cutoff"), ">= 0 (0: every pair)");
    bond_gap = get_positive(prm, "magnetic/", "bond gap");
  }

  template class ChainSampler<2>;
  template class ChainSampler<3>;
} // namespace micropolar::particles
