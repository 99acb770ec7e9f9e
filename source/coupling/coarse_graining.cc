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
    // int_0^1 phi(|a - s r|) ds in closed form. With u = s - s*, s* = a.r/|r|^2
    // the closest approach, Q = |a - s r|^2 = |r|^2 u^2 + D (D its squared
    // distance), and phi = N (1 - 6 Q/w^2 + 8 Q^(3/2)/w^3 - 3 Q^2/w^4)
    // inside the support: polynomials in u but for int (u^2 + k^2)^(3/2) du
    // = u (2u^2 + 5k^2) (u^2 + k^2)^(1/2) / 8 + 3k^4/8 asinh(u/k), k^2 = D/|r|^2.
    // Inside the support |r| |u| <= w and D <= w^2, so every term is at most
    // w^4 |u|: the round-off is 1e-16 w/|r| relative, and a segment shorter
    // than 1e-8 w is its midpoint's kernel (error (|r|/w)^2 / 24).
    const double rr = r * r, ar = a * r, aa = a * a, w2 = support * support;
    if (rr <= 1e-16 * w2)
      return rr == 0. ? kernel(std::sqrt(aa)) : kernel((a - 0.5 * r).norm());
    const double closest = ar / rr;
    const double D       = std::max(0., aa - ar * closest);
    if (D >= w2)
      return 0.; // the line misses the support
    const double half = std::sqrt((w2 - D) / rr);
    const double low  = std::max(0., closest - half) - closest,
                 high = std::min(1., closest + half) - closest;
    if (!(high > low))
      return 0.; // the segment ends before the support or starts after it
    const double k2 = D / rr, k = std::sqrt(k2), r3 = rr * std::sqrt(rr);
    const double w3 = w2 * support, w4 = w2 * w2;
    const auto   antiderivative = [&](const double u) {
      const double u2      = u * u;
      const double first   = rr * u2 * u / 3. + D * u;
      const double second  = rr * rr * u2 * u2 * u / 5. + 2. / 3. * rr * D * u2 * u + D * D * u;
      const double logpart = k > 1e-100 * support ? 3. / 8. * k2 * k2 * std::asinh(u / k) : 0.;
      const double odd     = r3 * (u * (2. * u2 + 5. * k2) * std::sqrt(u2 + k2) / 8. + logpart);
      return u - 6. * first / w2 + 8. * odd / w3 - 3. * second / w4;
    };
    return normalization * (antiderivative(high) - antiderivative(low));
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
