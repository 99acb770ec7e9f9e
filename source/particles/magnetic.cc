#include <micropolar/particles/magnetic.h>

#include <algorithm>
#include <limits>
#include <numeric>

namespace micropolar::particles
{
  std::array<double, 3> minimum_image(const std::array<double, 3> &a,
                                      const std::array<double, 3> &b,
                                      const std::array<double, 3> &box,
                                      const unsigned int           dim,
                                      const bool                   walls)
  {
    std::array<double, 3> r{};
    for (unsigned int d = 0; d < dim; ++d)
      {
        r[d] = a[d] - b[d];
        if (box[d] > 0. && !(d == 1 && walls))
          r[d] -= box[d] * std::round(r[d] / box[d]);
      }
    return r;
  }

  std::vector<unsigned int> body_clusters(const std::vector<std::array<double, 3>> &centres,
                                          const std::vector<double>                &radii,
                                          const std::array<double, 3>              &box,
                                          const unsigned int                        dim,
                                          const bool                                walls,
                                          const double                              bond_gap)
  {
    const std::size_t         n = centres.size();
    std::vector<unsigned int> parent(n);
    std::iota(parent.begin(), parent.end(), 0u);
    auto root = [&](unsigned int i) {
      while (parent[i] != i)
        i = parent[i] = parent[parent[i]];
      return i;
    };
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j)
        {
          const auto   r        = minimum_image(centres[i], centres[j], box, dim, walls);
          const double distance = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
          if (distance - radii[i] - radii[j] < bond_gap)
            {
              const unsigned int a = root(i), b = root(j);
              parent[std::max(a, b)] = std::min(a, b);
            }
        }
    // number the clusters in the order of their lowest body
    std::vector<unsigned int> number(n, n), cluster(n);
    unsigned int              next = 0;
    for (std::size_t i = 0; i < n; ++i)
      {
        const unsigned int r = root(i);
        if (number[r] == n)
          number[r] = next++;
        cluster[i] = number[r];
      }
    return cluster;
  }

  std::array<double, 2> cluster_orientation(const std::vector<std::array<double, 3>> &centres,
                                            const std::vector<unsigned int>          &members,
                                            const std::array<double, 3>              &box,
                                            const unsigned int                        dim,
                                            const bool                                walls)
  {
    if (members.size() < 2)
      return {{0., 0.}};
    // unwrapped member by member: each next the one nearest (minimum image)
    // to one already placed, at that one's position plus the minimum image
    // (a chain longer than half the box stays whole)
    const std::size_t                  size = members.size();
    std::vector<std::array<double, 2>> x(size);
    std::vector<bool>                  placed(size, false);
    placed[0] = true;
    x[0]      = {{0., 0.}};
    for (std::size_t count = 1; count < size; ++count)
      {
        double                best = std::numeric_limits<double>::max();
        std::size_t           next = 0;
        std::array<double, 2> at{};
        for (std::size_t k = 0; k < size; ++k)
          if (!placed[k])
            for (std::size_t q = 0; q < size; ++q)
              if (placed[q])
                {
                  const auto r =
                    minimum_image(centres[members[k]], centres[members[q]], box, dim, walls);
                  const double r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
                  if (r2 < best)
                    best = r2, next = k, at = {{x[q][0] + r[0], x[q][1] + r[1]}};
                }
        placed[next] = true;
        x[next]      = at;
      }
    double mx = 0., my = 0.;
    for (const auto &p : x)
      mx += p[0] / x.size(), my += p[1] / x.size();
    double sxx = 0., syy = 0., sxy = 0.;
    for (const auto &p : x)
      {
        sxx += (p[0] - mx) * (p[0] - mx);
        syy += (p[1] - my) * (p[1] - my);
        sxy += (p[0] - mx) * (p[1] - my);
      }
    double principal = 0.5 * std::atan2(2. * sxy, sxx - syy);
    if (principal < 0.)
      principal += M_PI;
    // the bodies in the order along the axis; the two either side of the middle
    const double              ex = std::cos(principal), ey = std::sin(principal);
    std::vector<unsigned int> order(x.size());
    std::iota(order.begin(), order.end(), 0u);
    std::sort(order.begin(), order.end(), [&](const unsigned int a, const unsigned int b) {
      return x[a][0] * ex + x[a][1] * ey < x[b][0] * ex + x[b][1] * ey;
    });
    const std::size_t low  = size % 2 == 0 ? size / 2 - 1 : size / 2 - (size > 2 ? 1 : 0);
    const std::size_t high = size % 2 == 0 ? size / 2 : std::min(size - 1, size / 2 + 1);
    const auto       &a = x[order[low]], &b = x[order[high]];
    double            middle = std::atan2(b[1] - a[1], b[0] - a[0]);
    middle                   = std::fmod(middle + 2. * M_PI, M_PI);
    return {{principal, middle}};
  }
} // namespace micropolar::particles
