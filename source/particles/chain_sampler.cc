#include <micropolar/core/binary_io.h>
#include <micropolar/core/summary.h>
#include <micropolar/particles/chain_sampler.h>
#include <micropolar/particles/run_support.h>

#include <algorithm>
#include <cmath>

namespace micropolar::particles
{
  template <int dim>
  ChainSampler<dim>::ChainSampler(const SdpdSettings &settings, const double bond_gap)
      : settings(settings)
      , bond_gap(bond_gap)
  {
  }

  template <int dim>
  void ChainSampler<dim>::record(const SdpdSystem<dim> &system)
  {
    const unsigned int                 n = system.n_bodies();
    std::vector<std::array<double, 3>> centres(n);
    std::vector<double>                radii(n);
    for (unsigned int b = 0; b < n; ++b)
      {
        for (unsigned int d = 0; d < dim; ++d)
          centres[b][d] = system.body(b).centre[d];
        radii[b] = system.body(b).radius;
      }
    const auto cluster =
      body_clusters(centres, radii, settings.box_lengths, dim, settings.walls, bond_gap);
    const unsigned int        count = n ? *std::max_element(cluster.begin(), cluster.end()) + 1 : 0;
    std::vector<unsigned int> size(count, 0);
    for (const unsigned int c : cluster)
      ++size[c];
    const unsigned int        biggest = std::max_element(size.begin(), size.end()) - size.begin();
    std::vector<unsigned int> members;
    for (unsigned int b = 0; b < n; ++b)
      if (cluster[b] == biggest)
        members.push_back(b);
    const double B = settings.magnetic.field_angle(system.time());
    const auto   angle =
      cluster_orientation(centres, members, settings.box_lengths, dim, settings.walls);
    // the bond order of every bonded pair (its axis against the field's)
    double       order = 0.;
    unsigned int bonds = 0;
    for (unsigned int a = 0; a < n; ++a)
      for (unsigned int b = a + 1; b < n; ++b)
        {
          const auto r =
            minimum_image(centres[a], centres[b], settings.box_lengths, dim, settings.walls);
          if (std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]) - radii[a] - radii[b] >= bond_gap)
            continue; // not bonded (maybe in one cluster through others)
          order += std::cos(2. * (std::atan2(r[1], r[0]) - B));
          ++bonds;
        }
    total_bodies = n;
    time.push_back(system.time());
    field_angle.push_back(B);
    clusters.push_back(count);
    largest.push_back(size[biggest]);
    lag.push_back(axis_lag(B, angle[0]));
    centre_angle.push_back(axis_angle(B, angle[1]));
    bond_order.push_back(bonds ? order / bonds : 0.);
    if (first_break < 0. && clusters.front() == 1 && count > 1)
      first_break = system.time();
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
  }

  template <int dim>
  void ChainSampler<dim>::report(const SdpdSystem<dim> &system,
                                 const double           window_start,
                                 Summary               &summary) const
  {
    const auto &m = settings.magnetic;
    summary.set_measure("mason_number", m.mason_number(settings.viscosity));
    summary.set_measure("dipole_moment", system.n_bodies() ? m.moment(system.body(0).radius) : 0.);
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
    std::vector<double> window_lag, window_centre, window_order;
    double              largest_centre = 0.;
    for (std::size_t k = 0; k < time.size(); ++k)
      if (time[k] >= window_start - 1e-12)
        {
          window_lag.push_back(lag[k]);
          window_centre.push_back(centre_angle[k]);
          window_order.push_back(bond_order[k]);
          largest_centre = std::max(largest_centre, centre_angle[k]);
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
      }
    summary.set_measure("largest_centre_angle", largest_centre);
  }

  template <int dim>
  void ChainSampler<dim>::save(std::ostream &out) const
  {
    binary::Writer{out}(time,
                        field_angle,
                        clusters,
                        largest,
                        lag,
                        centre_angle,
                        bond_order,
                        first_break,
                        total_bodies);
  }

  template <int dim>
  void ChainSampler<dim>::load(std::istream &in)
  {
    binary::Reader{in}(time,
                       field_angle,
                       clusters,
                       largest,
                       lag,
                       centre_angle,
                       bond_order,
                       first_break,
                       total_bodies);
  }

  template class ChainSampler<2>;
  template class ChainSampler<3>;
} // namespace micropolar::particles
