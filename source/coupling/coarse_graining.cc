#include <micropolar/coupling/coarse_graining.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace micropolar::coupling
{
  using dealii::Point;
  using dealii::Tensor;

  namespace
  {
    /**
     * A uniform grid of cells over the box with items binned by a point
     * each; a query visits the cells within a reach of a point (periodic
     * directions wrapped, the others clamped: items outside the box fall in
     * the edge cells). Across a Lees-Edwards boundary in y every x cell of
     * the row is visited.
     */
    template <int dim>
    class CellGrid
    {
    public:
      CellGrid(const ParticleSnapshot<dim> &s, const double reach)
          : snapshot(s)
      {
        cells = 1;
        for (unsigned int d = 0; d < dim; ++d)
          {
            count[d] = std::max(1, static_cast<int>(std::floor(s.box[d] / reach)));
            size[d]  = s.box[d] / count[d];
            cells *= count[d];
          }
      }

      void bin(const std::vector<Point<dim>> &where)
      {
        start.assign(cells + 1, 0);
        std::vector<unsigned int> of(where.size());
        for (std::size_t k = 0; k < where.size(); ++k)
          ++start[(of[k] = cell_of(where[k])) + 1];
        for (unsigned int c = 0; c < cells; ++c)
          start[c + 1] += start[c];
        items.resize(where.size());
        std::vector<unsigned int> next(start.begin(), start.end() - 1);
        for (std::size_t k = 0; k < where.size(); ++k)
          items[next[of[k]]++] = k;
      }

      /// Calls f(item) for the items of the cells around @p x.
      template <typename Function>
      void for_each_near(const Point<dim> &x, Function &&f) const
      {
        std::array<int, dim> centre;
        for (unsigned int d = 0; d < dim; ++d)
          centre[d] = index(x[d], d);
        const bool sheared = dim > 1 && snapshot.periodic[1] && snapshot.shear_offset != 0.;
        std::array<int, dim> offset;
        offset.fill(-1);
        while (true)
          {
            std::array<int, dim> c;
            bool                 inside = true, crossed = false;
            for (unsigned int d = 0; d < dim; ++d)
              {
                c[d] = centre[d] + offset[d];
                if (snapshot.periodic[d])
                  {
                    if (d == 1 && (c[d] < 0 || c[d] >= count[d]))
                      crossed = true;
                    c[d] = (c[d] % count[d] + count[d]) % count[d];
                  }
                else if (c[d] < 0 || c[d] >= count[d])
                  inside = false;
              }
            if (inside && !(count_duplicates(offset)))
              {
                if (sheared && crossed)
                  {
                    if (offset[0] == -1) // the whole row, once
                      for (int cx = 0; cx < count[0]; ++cx)
                        {
                          c[0] = cx;
                          visit(c, f);
                        }
                  }
                else
                  visit(c, f);
              }
            unsigned int d = 0;
            while (d < dim && ++offset[d] > 1)
              offset[d++] = -1;
            if (d == dim)
              break;
          }
      }

    private:
      /// With fewer than three cells along a direction, the offsets -1, 0, 1
      /// would visit a cell twice: only the distinct ones count.
      bool count_duplicates(const std::array<int, dim> &offset) const
      {
        for (unsigned int d = 0; d < dim; ++d)
          if ((count[d] == 1 && offset[d] != 0) || (count[d] == 2 && offset[d] == 1))
            return true;
        return false;
      }

      template <typename Function>
      void visit(const std::array<int, dim> &c, Function &f) const
      {
        unsigned int linear = 0;
        for (int d = dim - 1; d >= 0; --d)
          linear = linear * count[d] + c[d];
        for (unsigned int k = start[linear]; k < start[linear + 1]; ++k)
          f(items[k]);
      }

      int index(const double x, const unsigned int d) const
      {
        double y = x;
        if (snapshot.periodic[d])
          y -= snapshot.box[d] * std::floor(y / snapshot.box[d]);
        return std::clamp(static_cast<int>(std::floor(y / size[d])), 0, count[d] - 1);
      }

      unsigned int cell_of(const Point<dim> &x) const
      {
        unsigned int linear = 0;
        for (int d = dim - 1; d >= 0; --d)
          linear = linear * count[d] + index(x[d], d);
        return linear;
      }

      const ParticleSnapshot<dim> &snapshot;
      std::array<int, dim>         count{};
      std::array<double, dim>      size{};
      unsigned int                 cells = 1;
      std::vector<unsigned int>    start, items;
    };

    /// x - y with the minimum image; @p image gets the number of periods
    /// crossed in y (for the Lees-Edwards velocity jump).
    template <int dim>
    Tensor<1, dim> minimum_image(const ParticleSnapshot<dim> &s,
                                 const Point<dim>            &x,
                                 const Point<dim>            &y,
                                 int                         &image)
    {
      Tensor<1, dim> d = x - y;
      image            = 0;
      if (dim > 1 && s.periodic[1])
        {
          image = static_cast<int>(std::round(d[1] / s.box[1]));
          d[1] -= image * s.box[1];
          d[0] -= image * s.shear_offset;
        }
      for (unsigned int k = 0; k < dim; ++k)
        if (s.periodic[k] && k != 1)
          d[k] -= s.box[k] * std::round(d[k] / s.box[k]);
      return d;
    }

    // Gauss-Legendre, 6 points on [0, 1]
    constexpr double gauss_nodes[6]   = {0.0337652428984240,
                                         0.1693953067668677,
                                         0.3806904069584015,
                                         0.6193095930415985,
                                         0.8306046932331323,
                                         0.9662347571015760};
    constexpr double gauss_weights[6] = {0.0856622461895852,
                                         0.1803807865240693,
                                         0.2339569672863455,
                                         0.2339569672863455,
                                         0.1803807865240693,
                                         0.0856622461895852};
  } // namespace

  template <int dim>
  CoarseGraining<dim>::CoarseGraining(const double width)
      : support(width)
  {
    if (!(width > 0.))
      throw std::invalid_argument("the coarse-graining width must be positive");
    // int (1 + 3q)(1 - q)^3 dV over the unit ball: pi/5 (2D), 16 pi/105 (3D)
    normalization = (dim == 2   ? 5. / M_PI
                     : dim == 3 ? 105. / (16. * M_PI)
                                : 5. / 4.) /
                    std::pow(width, dim);
  }

  template <int dim>
  double CoarseGraining<dim>::kernel(const double r) const
  {
    const double q = r / support;
    if (q >= 1.)
      return 0.;
    const double p = 1. - q;
    return normalization * (1. + 3. * q) * p * p * p;
  }

  template <int dim>
  double CoarseGraining<dim>::line_kernel(const Tensor<1, dim> &a, const Tensor<1, dim> &r) const
  {
    // |a - s r|^2 = |a|^2 - 2 s a.r + s^2 |r|^2; breaks where it enters and
    // leaves the support and at the closest approach
    const double rr = r * r, ar = a * r, aa = a * a, w2 = support * support;
    if (rr == 0.)
      return kernel(std::sqrt(aa));
    std::vector<double> breaks{0., 1.};
    const double        closest = ar / rr;
    if (closest > 0. && closest < 1.)
      breaks.push_back(closest);
    const double discriminant = ar * ar - rr * (aa - w2);
    if (discriminant <= 0.)
      return 0.; // the line misses the support
    for (const double root :
         {(ar - std::sqrt(discriminant)) / rr, (ar + std::sqrt(discriminant)) / rr})
      if (root > 0. && root < 1.)
        breaks.push_back(root);
    std::sort(breaks.begin(), breaks.end());
    // each piece in three: the integrand phi(sqrt(quadratic)) has a
    // branch point near the real axis when the segment passes close to x
    double sum = 0.;
    for (std::size_t k = 0; k + 1 < breaks.size(); ++k)
      for (unsigned int part = 0; part < 3; ++part)
        {
          const double length = (breaks[k + 1] - breaks[k]) / 3., s0 = breaks[k] + part * length;
          if (length <= 0.)
            continue;
          for (unsigned int g = 0; g < 6; ++g)
            {
              const double t = s0 + gauss_nodes[g] * length;
              sum += gauss_weights[g] * length *
                     kernel(std::sqrt(std::max(0., aa - 2. * t * ar + t * t * rr)));
            }
        }
    return sum;
  }

  template <int dim>
  std::vector<CoarseGrainedFields<dim>>
  CoarseGraining<dim>::evaluate(const ParticleSnapshot<dim>   &s,
                                const std::vector<Point<dim>> &points) const
  {
    const std::size_t n = s.position.size();
    if (s.velocity.size() != n || s.mass.size() != n ||
        !(s.angular_momentum.empty() || s.angular_momentum.size() == n))
      throw std::invalid_argument("a particle snapshot with arrays of different lengths");
    std::vector<CoarseGrainedFields<dim>> fields(points.size());

    CellGrid<dim> particles(s, support);
    particles.bin(s.position);
    // contacts by the middle of their branch, searched within w + the longest half branch
    double                  half = 0.;
    std::vector<Point<dim>> middle(s.contacts.size());
    for (std::size_t k = 0; k < s.contacts.size(); ++k)
      {
        const auto &c = s.contacts[k];
        middle[k]     = s.position[c.i] - 0.5 * c.branch;
        // into the box across y with the Lees-Edwards shift, so that its
        // cell is the one near which its kernel reaches
        if (dim > 1 && s.periodic[1])
          {
            const double image = std::floor(middle[k][1] / s.box[1]);
            middle[k][1] -= image * s.box[1];
            middle[k][0] -= image * s.shear_offset;
          }
        half = std::max(half, 0.5 * c.branch.norm());
      }
    // one image of a particle's kernel and of a contact's segment reaches
    // a point: a periodic length of at least 2 w + the longest branch
    for (unsigned int d = 0; d < dim; ++d)
      if (s.periodic[d] && s.box[d] < 2. * (support + half))
        throw std::invalid_argument(
          "a periodic box length " + std::to_string(s.box[d]) +
          " below twice the coarse-graining width plus the longest contact branch (" +
          std::to_string(2. * (support + half)) + "): images would overlap");
    CellGrid<dim> contacts(s, support + half);
    contacts.bin(middle);

    for (std::size_t p = 0; p < points.size(); ++p)
      {
        auto       &f = fields[p];
        const auto &x = points[p];
        // g(i, phi, v_i) for the particles whose kernel reaches x, v_i with
        // the Lees-Edwards jump of the image
        auto each_particle = [&](auto &&g) {
          particles.for_each_near(x, [&](const unsigned int i) {
            int          image;
            const auto   d = minimum_image(s, x, s.position[i], image);
            const double w = kernel(d.norm());
            if (w == 0.)
              return;
            Tensor<1, dim> v = s.velocity[i];
            v[0] += image * s.velocity_jump;
            g(i, w, v);
          });
        };
        each_particle([&](const unsigned int i, const double w, const Tensor<1, dim> &v) {
          f.density += s.mass[i] * w;
          f.momentum += s.mass[i] * w * v;
          if (!s.angular_momentum.empty())
            f.spin_density += w * s.angular_momentum[i];
        });
        if (f.density > 0.)
          f.velocity = f.momentum / f.density;
        double fluctuation = 0.;
        each_particle([&](const unsigned int i, const double w, const Tensor<1, dim> &v) {
          const Tensor<1, dim> u = v - f.velocity;
          f.kinetic_stress -= s.mass[i] * w * outer_product(u, u);
          fluctuation += s.mass[i] * w * (u * u);
        });
        if (f.density > 0.)
          f.granular_temperature = fluctuation / (dim * f.density);
        contacts.for_each_near(x, [&](const unsigned int k) {
          const auto  &c = s.contacts[k];
          int          image;
          const auto   a   = minimum_image(s, x, s.position[c.i], image);
          const double psi = line_kernel(a, -c.branch); // x - x_i + s r_ij
          if (psi == 0.)
            return;
          f.contact_stress -= psi * outer_product(c.force, c.branch);
          const Tensor<1, 3> transfer = 0.5 * (c.torque_i - c.torque_j);
          for (unsigned int a = 0; a < 3; ++a)
            if (transfer[a] != 0.)
              for (unsigned int b = 0; b < dim; ++b)
                f.couple_stress[a][b] -= psi * transfer[a] * c.branch[b];
        });
      }
    return fields;
  }

  template class CoarseGraining<2>;
  template class CoarseGraining<3>;
} // namespace micropolar::coupling
