#include <micropolar/core/binary_io.h>
#include <micropolar/particles/grains.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <type_traits>

namespace micropolar::particles
{
  namespace
  {
    /**
     * The minimum image r_ij = x_i - x_j of two grains inside a periodic
     * (Lees-Edwards along y) box, with the box copied into the object so
     * that a pair loop keeps it in registers.
     */
    template <int dim>
    struct MinimumImage
    {
      MinimumImage(const GrainSettings &settings, const double offset)
          : lengths(settings.box_lengths)
          , half_lengths{{0.5 * lengths[0], 0.5 * lengths[1], 0.5 * lengths[2]}}
          , offset(offset)
          , periodic_y(settings.periodic_y)
      {
      }

      /// Writes r_ij; returns the image of j across the sliding boundary
      /// (+1 above, -1 below, 0). Grains are inside the box, so there is
      /// one period at most, except along x across the sliding boundary.
      [[gnu::always_inline]] int operator()(const double *x_i, const double *x_j, Vector3 &r) const
      {
        r[2] = 0.;
        for (unsigned int d = 0; d < dim; ++d)
          r[d] = x_i[d] - x_j[d];
        int image = 0;
        if (periodic_y)
          {
            if (r[1] > half_lengths[1])
              {
                r[1] -= lengths[1];
                r[0] -= offset;
                image = 1;
              }
            else if (r[1] < -half_lengths[1])
              {
                r[1] += lengths[1];
                r[0] += offset;
                image = -1;
              }
          }
        for (unsigned int d = 0; d < dim; ++d)
          if (d != 1)
            {
              if (d == 0 && image != 0)
                r[d] -= lengths[d] * std::round(r[d] / lengths[d]);
              else if (r[d] > half_lengths[d])
                r[d] -= lengths[d];
              else if (r[d] < -half_lengths[d])
                r[d] += lengths[d];
            }
        return image;
      }

      std::array<double, 3> lengths, half_lengths;
      double                offset;
      bool                  periodic_y;
    };
  } // namespace

  template <int dim>
  GranularSystem<dim>::GranularSystem(const GrainSettings &settings)
      : settings(settings)
  {
    if (settings.shear_rate != 0. && !settings.periodic_y)
      throw std::invalid_argument("grains: Lees-Edwards shear needs a periodic y");
  }

  template <int dim>
  unsigned int GranularSystem<dim>::add_grain(const std::array<double, dim> &x,
                                              const double                   r,
                                              const std::array<double, dim> &v,
                                              const Vector3                 &w,
                                              const bool                     is_frozen)
  {
    const unsigned int index = radius.size();
    for (unsigned int d = 0; d < dim; ++d)
      {
        position.push_back(x[d]);
        velocity.push_back(v[d]);
        displacement.push_back(0.);
        force.push_back(0.);
      }
    spin.push_back(w);
    torque.push_back({});
    radius.push_back(r);
    const double m = dim == 2 ? settings.grain_density * M_PI * r * r
                              : settings.grain_density * 4. / 3. * M_PI * r * r * r;
    mass.push_back(m);
    inverse_inertia.push_back(1. / ((dim == 2 ? 0.5 : 0.4) * m * r * r));
    frozen.push_back(is_frozen);
    id.push_back(index);
    if (!is_frozen)
      ++moving;
    largest_radius = std::max(largest_radius, r);
    for (unsigned int w = 0; w < 2; ++w)
      {
        wall_history[w].emplace_back();
      }
    wrap(index);
    return index;
  }

  template <int dim>
  double GranularSystem<dim>::normal_pressure() const
  {
    return -stress()[1][1];
  }

  template <int dim>
  [[gnu::always_inline]] inline void GranularSystem<dim>::wrap(const unsigned int i)
  {
    double *x = &position[dim * i];
    double *v = &velocity[dim * i];
    if (settings.periodic_y)
      {
        const double Ly = settings.box_lengths[1];
        if (x[1] >= Ly || x[1] < 0.)
          {
            const double images = std::floor(x[1] / Ly);
            x[1] -= images * Ly;
            x[0] -= images * shear_offset();
            v[0] -= images * settings.shear_rate * Ly;
          }
      }
    for (unsigned int d = 0; d < dim; ++d)
      if (d != 1 || settings.periodic_y)
        {
          const double L = settings.box_lengths[d];
          if (x[d] >= 0. && x[d] < L)
            continue;
          x[d] -= L * std::floor(x[d] / L);
          if (x[d] >= L) // round-off at the upper face
            x[d] = 0.;
        }
  }

  template <int dim>
  [[gnu::always_inline]] inline int
  GranularSystem<dim>::branch(const unsigned int i, const unsigned int j, Vector3 &r) const
  {
    return MinimumImage<dim>(settings, offset)(&position[dim * i], &position[dim * j], r);
  }

  template <int dim>
  void GranularSystem<dim>::separation(const unsigned int i,
                                       const unsigned int j,
                                       Vector3           &r,
                                       Vector3           &v) const
  {
    const int image = branch(i, j, r);
    v               = {};
    for (unsigned int d = 0; d < dim; ++d)
      v[d] = velocity[dim * i + d] - velocity[dim * j + d];
    v[0] -= image * settings.shear_rate * settings.box_lengths[1];
  }

  template <int dim>
  void GranularSystem<dim>::renumber(const std::vector<unsigned int> &order)
  {
    const unsigned int        n = n_grains();
    std::vector<unsigned int> new_index(n);
    for (unsigned int p = 0; p < n; ++p)
      new_index[order[p]] = p;
    auto permute = [&](auto &values, const unsigned int width) {
      auto old = values;
      for (unsigned int p = 0; p < n; ++p)
        for (unsigned int c = 0; c < width; ++c)
          values[width * p + c] = old[width * order[p] + c];
    };
    permute(position, dim);
    permute(velocity, dim);
    permute(displacement, dim);
    permute(force, dim);
    permute(spin, 1);
    permute(torque, 1);
    permute(radius, 1);
    permute(mass, 1);
    permute(inverse_inertia, 1);
    permute(frozen, 1);
    permute(id, 1);
    permute(wall_history[0], 1);
    permute(wall_history[1], 1);
    // the pairs in the new numbers, i < j: a pair turned round keeps its
    // spring with the sign of the new i's side
    for (auto &p : pairs)
      {
        p.i = new_index[p.i];
        p.j = new_index[p.j];
        if (p.i > p.j)
          {
            std::swap(p.i, p.j);
            for (auto &x : p.history.displacement)
              x = -x;
          }
      }
    std::sort(pairs.begin(), pairs.end(), [](const GrainPair &a, const GrainPair &b) {
      return a.i < b.i || (a.i == b.i && a.j < b.j);
    });
  }

  template <int dim>
  unsigned int GranularSystem<dim>::cell_of(const CellBins       &bins,
                                            const unsigned int    i,
                                            std::array<int, dim> &c) const
  {
    unsigned int index = 0, stride = 1;
    for (unsigned int d = 0; d < dim; ++d)
      {
        const double x = position[dim * i + d];
        const double k = std::isfinite(x) ? std::max(x, 0.) / bins.size[d] : 0.;
        c[d]           = static_cast<int>(std::min<double>(bins.cells[d] - 1, k));
        index += c[d] * stride;
        stride *= bins.cells[d];
      }
    return index;
  }

  template <int dim>
  typename GranularSystem<dim>::CellBins GranularSystem<dim>::bin_grains(const double width) const
  {
    const unsigned int n = n_grains();
    CellBins           bins;
    unsigned int       total = 1;
    for (unsigned int d = 0; d < dim; ++d)
      {
        bins.cells[d] = std::max(1u, static_cast<unsigned int>(settings.box_lengths[d] / width));
        bins.size[d]  = settings.box_lengths[d] / bins.cells[d];
        total *= bins.cells[d];
      }
    std::vector<unsigned int> of(n);
    std::array<int, dim>      c;
    bins.start.assign(total + 1, 0);
    for (unsigned int i = 0; i < n; ++i)
      {
        of[i] = cell_of(bins, i, c);
        ++bins.start[of[i] + 1];
      }
    std::partial_sum(bins.start.begin(), bins.start.end(), bins.start.begin());
    bins.members.resize(n);
    std::vector<unsigned int> fill(bins.start.begin(), bins.start.end() - 1);
    for (unsigned int i = 0; i < n; ++i)
      bins.members[fill[of[i]]++] = i;
    return bins;
  }

  template <int dim>
  void GranularSystem<dim>::build_neighbour_list(const bool sort)
  {
    // renumbered in the order of cells of one largest diameter (not the
    // list's cut-off, which the skin sets)
    if (sort)
      renumber(bin_grains(2. * largest_radius).members);
    const unsigned int n = n_grains();
    // cells of at least the cut-off along each axis
    const double                     cutoff  = 2. * largest_radius * (1. + settings.skin);
    const CellBins                   bins    = bin_grains(cutoff);
    const auto                      &cells   = bins.cells;
    const std::vector<unsigned int> &start   = bins.start;
    const std::vector<unsigned int> &members = bins.members;
    std::array<int, dim>             c;

    // the candidate partners j > i of every i, sorted; across a sliding
    // (Lees-Edwards) y boundary the whole row of the image is searched
    std::vector<std::vector<unsigned int>> partners(n);
    const double                           reach2 = cutoff * cutoff;
#pragma omp parallel for num_threads(threads_now()) schedule(dynamic, 64) private(c)
    for (unsigned int i = 0; i < n; ++i)
      {
        cell_of(bins, i, c);
        std::vector<unsigned int> &mine = partners[i];
        std::array<int, 3>         lo{}, hi{};
        for (unsigned int d = 0; d < dim; ++d)
          {
            lo[d] = c[d] - 1;
            hi[d] = c[d] + 1;
            if (cells[d] < 3) // a short axis: every cell once
              lo[d] = 0, hi[d] = cells[d] - 1;
          }
        if (settings.shear_rate != 0. && cells[1] < 3) // every row is an image row
          lo[0] = 0, hi[0] = cells[0] - 1;
        auto visit = [&](const unsigned int cell) {
          for (unsigned int k = start[cell]; k < start[cell + 1]; ++k)
            {
              const unsigned int j = members[k];
              if (j <= i || (frozen[i] && frozen[j]))
                continue;
              Vector3 r, v;
              separation(i, j, r, v);
              if (r[0] * r[0] + r[1] * r[1] + r[2] * r[2] < reach2)
                mine.push_back(j);
            }
        };
        for (int z = (dim == 3 ? lo[2] : 0); z <= (dim == 3 ? hi[2] : 0); ++z)
          for (int y = lo[1]; y <= hi[1]; ++y)
            {
              const bool across = y < 0 || y >= int(cells[1]);
              if (across && !settings.periodic_y)
                continue;
              const int yy = (y + cells[1]) % cells[1];
              const int zz = dim == 3 ? (z + cells[dim - 1]) % cells[dim - 1] : 0;
              if (across && settings.shear_rate != 0.)
                {
                  for (unsigned int x = 0; x < cells[0]; ++x)
                    visit(x + cells[0] * (yy + cells[1] * zz));
                }
              else
                for (int x = lo[0]; x <= hi[0]; ++x)
                  {
                    const int xx = (x + cells[0]) % cells[0];
                    visit(xx + cells[0] * (yy + cells[1] * zz));
                  }
            }
        std::sort(mine.begin(), mine.end());
        mine.erase(std::unique(mine.begin(), mine.end()), mine.end());
      }

    // the new list, sorted by (i, j), keeping the histories of pairs that were listed
    std::vector<GrainPair> fresh;
    fresh.reserve(pairs.size() + n);
    std::size_t old = 0;
    for (unsigned int i = 0; i < n; ++i)
      for (const unsigned int j : partners[i])
        {
          GrainPair p;
          p.i = i;
          p.j = j;
          while (old < pairs.size() &&
                 (pairs[old].i < i || (pairs[old].i == i && pairs[old].j < j)))
            ++old;
          if (old < pairs.size() && pairs[old].i == i && pairs[old].j == j)
            {
              p.history = pairs[old].history;
            }
          fresh.push_back(p);
        }
    pairs.swap(fresh);
    index_pairs();
    std::fill(displacement.begin(), displacement.end(), 0.);
    built_offset = shear_offset();
    ++builds;
  }

  template <int dim>
  void GranularSystem<dim>::index_pairs()
  {
    const unsigned int n = n_grains();
    pair_force.assign(pairs.size(), ContactForce{});
    if (n >= in_contact)
      throw std::length_error("grains: at most 2^31 - 1 grains");
    pair_key.resize(pairs.size());
    for (std::size_t k = 0; k < pairs.size(); ++k)
      pair_key[k] = {pairs[k].i, pairs[k].j | (pairs[k].history.active ? in_contact : 0u)};
    // the pairs of each grain as i, and for each grain the pairs whose i
    // lies in an earlier block, in the list's order
    row_start.assign(n + 1, 0);
    for (const auto &p : pairs)
      ++row_start[p.i + 1];
    std::partial_sum(row_start.begin(), row_start.end(), row_start.begin());
    foreign_start.assign(n + 1, 0);
    const unsigned int block = block_size();
    for (const auto &p : pairs)
      if (p.i / block != p.j / block)
        ++foreign_start[p.j + 1];
    std::partial_sum(foreign_start.begin(), foreign_start.end(), foreign_start.begin());
    foreign_share.assign(foreign_start.back(), ForeignShare{});
    foreign_slot.assign(pairs.size(), 0);
    std::vector<unsigned int> fill(foreign_start.begin(), foreign_start.end() - 1);
    for (unsigned int k = 0; k < pairs.size(); ++k)
      if (pairs[k].i / block != pairs[k].j / block)
        foreign_slot[k] = fill[pairs[k].j]++;
  }

  template <int dim>
  double GranularSystem<dim>::largest_displacement_squared() const
  {
    double largest = 0.;
    for (unsigned int i = 0; i < n_grains(); ++i)
      {
        double s = 0.;
        for (unsigned int d = 0; d < dim; ++d)
          s += displacement[dim * i + d] * displacement[dim * i + d];
        largest = std::max(largest, s);
      }
    return largest;
  }

  template <int dim>
  bool GranularSystem<dim>::list_is_stale(const double largest) const
  {
    // two grains approach by at most twice the largest displacement; across
    // the sliding boundary the images moved by the change of the offset too
    double shift = 0.;
    if (settings.shear_rate != 0.)
      {
        const double L = settings.box_lengths[0];
        shift          = std::abs(shear_offset() - built_offset);
        shift          = std::min(shift, L - shift);
      }
    return 2. * std::sqrt(largest) + shift > 2. * largest_radius * settings.skin;
  }

  template <int dim>
  void GranularSystem<dim>::initialize()
  {
    build_neighbour_list();
    compute_forces(false);
  }

  template <int dim>
  void GranularSystem<dim>::compute_forces(const bool second_kick)
  {
    std::vector<BlockTotals> totals(n_blocks());
    touching_of_block.resize(totals.size());
    // (default(shared) is OpenMP's default; written out, it keeps clang-format
    // 14 from taking the pragma for a declaration)
#pragma omp parallel default(shared) num_threads(threads_now())
    force_loops(second_kick, totals);
    finish_forces(totals);
  }

  template <int dim>
  void GranularSystem<dim>::force_loops(const bool second_kick, std::vector<BlockTotals> &totals)
  {
    pair_force_loop(totals);
    completion_loop(second_kick, totals);
  }

  template <int dim>
  void GranularSystem<dim>::pair_force_loop(std::vector<BlockTotals> &totals)
  {
    const double       dt       = settings.time_step;
    const unsigned int n        = n_grains();
    const unsigned int block    = block_size();
    const unsigned int n_blocks = totals.size();
    // pair forces, each once, block by block of grains (pairs sorted by i):
    // a pair adds its force to i and, if j is in the same block, to j at
    // once, in the list's order; a pair whose j lies in a later block is
    // added to j after every block is done (foreign). Each grain's sums
    // then have one order whatever the threads.
    // the contact virial, for the stress: in the steps that keep the contact
    // forces, and in every step under the barostat
    const bool keep_virial          = record_contact_forces || settings.target_pressure > 0.;
    double *const __restrict f_all  = force.data();
    Vector3 *const __restrict t_all = torque.data();
    // the loop reads the state through local pointers and the box through
    // local values: written through pairs and forces, members would be read
    // again for every pair
    const double *const __restrict x_all  = position.data();
    const double *const __restrict v_all  = velocity.data();
    const Vector3 *const __restrict w_all = spin.data();
    const double *const __restrict r_all  = radius.data();
    const double *const __restrict m_all  = mass.data();
    const char *const __restrict still    = frozen.data();
    GrainPair *const __restrict pair_all  = pairs.data();
    PairKey *const __restrict key_all     = pair_key.data();
    const MinimumImage<dim> images(settings, offset);
    const ContactLaw        law        = settings.law;
    const double            wall_speed = settings.shear_rate * settings.box_lengths[1];
    // static, as the drift and completion loops: each thread keeps one
    // contiguous run of blocks in all three, so a grain's state stays in
    // the cache of one core (scheduled dynamically, the blocks moved between
    // the cores every step: 2 threads were 1.2 times one on 2e4 grains,
    // benchmarks/grains_vs_lammps)
#pragma omp for schedule(static)
    for (unsigned int b = 0; b < n_blocks; ++b)
      {
        const unsigned int lo = b * block, hi = std::min(n, lo + block);
        for (unsigned int i = lo; i < hi; ++i)
          {
            for (unsigned int d = 0; d < dim; ++d)
              f_all[dim * i + d] = 0.;
            t_all[i] = {};
          }
        std::array<double, dim * dim> virial{};
        double                        largest  = 0.;
        unsigned int                  touching = 0, sliding = 0;
        // first the pairs that touch, in the list's order (a short loop over
        // positions and radii); then their forces
        std::vector<unsigned int> &touching_pairs = touching_of_block[b];
        touching_pairs.clear();
        // (the scan reads the pairs' keys, 8 bytes a pair, not their
        // 40-byte records)
        for (unsigned int k = row_start[lo]; k < row_start[hi]; ++k)
          {
            const unsigned int i = key_all[k].i, j = key_all[k].j & ~in_contact;
            Vector3            r;
            images(&x_all[dim * i], &x_all[dim * j], r);
            const double reach = r_all[i] + r_all[j];
            if (r[0] * r[0] + r[1] * r[1] + r[2] * r[2] < reach * reach)
              touching_pairs.push_back(k);
            else if (key_all[k].j & in_contact) // the contact ended: its spring and force go
              {
                key_all[k].j        = j;
                pair_all[k].history = ContactHistory{};
                if (j >= hi)
                  foreign_share[foreign_slot[k]] = {};
              }
          }
        for (const unsigned int k : touching_pairs)
          {
            GrainPair         &p = pair_all[k];
            const unsigned int i = p.i, j = p.j;
            Vector3            r;
            const int          image = images(&x_all[dim * i], &x_all[dim * j], r);
            // the relative velocity carried by i (j at rest in the frame)
            Vector3 vi{}, vj{};
            for (unsigned int d = 0; d < dim; ++d)
              vi[d] = v_all[dim * i + d] - v_all[dim * j + d];
            vi[0] -= image * wall_speed;
            const double       reduced = still[i]   ? m_all[j]
                                         : still[j] ? m_all[i]
                                                    : m_all[i] * m_all[j] / (m_all[i] + m_all[j]);
            const ContactForce c       = contact_force(
              law, r, r_all[i], r_all[j], vi, vj, w_all[i], w_all[j], reduced, dt, p.history);
            key_all[k].j |= in_contact;
            if (record_contact_forces)
              pair_force[k] = c;
            for (unsigned int d = 0; d < dim; ++d)
              f_all[dim * i + d] += c.force[d];
            for (unsigned int d = 0; d < 3; ++d)
              t_all[i][d] += c.torque_i[d];
            if (j < hi)
              {
                for (unsigned int d = 0; d < dim; ++d)
                  f_all[dim * j + d] -= c.force[d];
                for (unsigned int d = 0; d < 3; ++d)
                  t_all[j][d] += c.torque_j[d];
              }
            else // j's share, in j's order of the foreign pairs
              foreign_share[foreign_slot[k]] = {c.force, c.torque_j};
            if (keep_virial)
              for (unsigned int x = 0; x < dim; ++x)
                for (unsigned int y = 0; y < dim; ++y)
                  virial[x * dim + y] += r[x] * c.force[y];
            ++touching;
            if (c.sliding)
              ++sliding;
            const double diameter = 2. * std::min(r_all[i], r_all[j]);
            if (c.overlap > largest * diameter) // a division only for a new largest
              largest = c.overlap / diameter;
          }
        totals[b].virial   = virial;
        totals[b].largest  = largest;
        totals[b].touching = touching;
        totals[b].sliding  = sliding;
      }
  }

  template <int dim>
  void GranularSystem<dim>::completion_loop(const bool                second_kick,
                                            std::vector<BlockTotals> &totals)
  {
    const double       dt                = settings.time_step;
    const unsigned int n                 = n_grains();
    const unsigned int block             = block_size();
    const unsigned int n_blocks          = totals.size();
    double *const __restrict f_all       = force.data();
    Vector3 *const __restrict t_all      = torque.data();
    const double *const __restrict x_all = position.data();
    const double *const __restrict m_all = mass.data();
    const char *const __restrict still   = frozen.data();
    // grains add their foreign pairs, walls and gravity, block by block (the
    // walls' totals in the blocks' order)
    const bool   wall_on[2] = {settings.bottom_wall && !settings.periodic_y,
                               settings.top_wall && !settings.periodic_y};
    const double Ly         = settings.box_lengths[1];
    const double half       = 0.5 * dt;
    // a grain that touched a wall in the last step is now within a radius of
    // it plus what it moved in one step, which is below a radius in any run
    // that does not stop (an overlap beyond half a diameter stops it)
    const double near_wall                = 2. * largest_radius * (1. + 2. * settings.skin);
    double *const __restrict velocity_all = velocity.data();
    Vector3 *const __restrict spin_all    = spin.data();
    const double *const __restrict inverse_inertia_all = inverse_inertia.data();
#pragma omp for schedule(static)
    for (unsigned int b = 0; b < n_blocks; ++b)
      {
        // the loop's constants as locals of the block, which the stores
        // through the force and velocity pointers cannot change
        const Vector3 gravity = settings.gravity;
        const bool    bottom = wall_on[0], top = wall_on[1];
        // the block's totals as locals (in registers: written through a
        // reference, they would be stored at every grain), kept at its end
        BlockTotals sums;
        // the finite-value probe (0 times every new velocity and spin: NaN
        // if one is not finite) apart from sums, which the wall lambda
        // takes by reference: in sums it was stored to the stack at every
        // addition, a chain through memory that was most of this loop
        double probe = 0.;
        // the contact of grain i with wall w at a distance gap
        auto wall_contact = [&](const unsigned int i, const unsigned int w, const double gap) {
          if (gap >= radius[i])
            {
              if (wall_history[w][i].active) // the contact ended
                wall_history[w][i] = ContactHistory{};
              return;
            }
          Vector3 r{}, vi{}, vw{}, none{};
          r[1] = w == 0 ? gap : -gap;
          for (unsigned int d = 0; d < dim; ++d)
            vi[d] = velocity[dim * i + d];
          if (w == 1)
            vw[0] = settings.top_wall_velocity;
          const ContactForce c = contact_force(settings.law,
                                               r,
                                               radius[i],
                                               std::numeric_limits<double>::infinity(),
                                               vi,
                                               vw,
                                               spin[i],
                                               none,
                                               mass[i],
                                               dt,
                                               wall_history[w][i]);
          ++sums.wall_touching;
          if (c.sliding)
            ++sums.wall_sliding;
          sums.wall_largest = std::max(sums.wall_largest, (radius[i] - gap) / (2. * radius[i]));
          for (unsigned int d = 0; d < dim; ++d)
            f_all[dim * i + d] += c.force[d];
          for (unsigned int d = 0; d < 3; ++d)
            t_all[i][d] += c.torque_i[d];
          for (unsigned int d = 0; d < 3; ++d) // the force on the grain
            sums.walls[w][d] += c.force[d];
        };
        const unsigned int lo = b * block, hi = std::min(n, lo + block);
        for (unsigned int i = lo; i < hi; ++i)
          {
            double *const __restrict f = f_all + std::size_t(dim) * i;
            Vector3 &t                 = t_all[i];
            for (unsigned int e = foreign_start[i]; e < foreign_start[i + 1]; ++e)
              {
                const ForeignShare &c = foreign_share[e];
                for (unsigned int d = 0; d < dim; ++d)
                  f[d] -= c.force[d];
                for (unsigned int d = 0; d < 3; ++d)
                  t[d] += c.torque[d];
              }
            // a frozen grain keeps its velocity: its force is the one the
            // others exert on it (the base force of a chute), without gravity
            if (still[i])
              {
                for (unsigned int d = 0; d < dim; ++d)
                  sums.frozen[d] += f[d];
                continue;
              }
            const double m_i = m_all[i];
            for (unsigned int d = 0; d < dim; ++d)
              f[d] += m_i * gravity[d];
            // flat walls: a wall is a grain of infinite mass and radius; only
            // a grain within near_wall of a wall is looked at
            const double y = x_all[dim * i + 1];
            if (bottom && y < near_wall)
              wall_contact(i, 0, y);
            if (top && Ly - y < near_wall)
              wall_contact(i, 1, Ly - y);
            if (second_kick) // the half kick that ends the step
              {
                const double a               = half / m_i;
                double *const __restrict v_i = velocity_all + std::size_t(dim) * i;
                // the grain's own probe, added to the block's once: one
                // dependent addition a grain, not one a component
                double grain_probe = 0.;
                for (unsigned int d = 0; d < dim; ++d)
                  {
                    v_i[d] += a * f[d];
                    grain_probe += 0. * v_i[d];
                  }
                const double c = half * inverse_inertia_all[i];
                for (unsigned int d = 0; d < 3; ++d)
                  {
                    spin_all[i][d] += c * t[d];
                    grain_probe += 0. * spin_all[i][d];
                  }
                probe += grain_probe;
              }
          }
        // (the pair loop's fields of the block stay)
        BlockTotals &kept  = totals[b];
        kept.walls         = sums.walls;
        kept.frozen        = sums.frozen;
        kept.wall_largest  = sums.wall_largest;
        kept.probe         = probe;
        kept.wall_touching = sums.wall_touching;
        kept.wall_sliding  = sums.wall_sliding;
      }
  }

  template <int dim>
  void GranularSystem<dim>::finish_forces(const std::vector<BlockTotals> &totals)
  {
    // the totals in the blocks' order
    BlockTotals all;
    for (const BlockTotals &b : totals)
      {
        for (unsigned int e = 0; e < dim * dim; ++e)
          all.virial[e] += b.virial[e];
        for (unsigned int w = 0; w < 2; ++w)
          for (unsigned int d = 0; d < 3; ++d)
            all.walls[w][d] += b.walls[w][d];
        for (unsigned int d = 0; d < 3; ++d)
          all.frozen[d] += b.frozen[d];
        all.largest      = std::max(all.largest, b.largest);
        all.wall_largest = std::max(all.wall_largest, b.wall_largest);
        all.probe += b.probe;
        all.touching += b.touching;
        all.sliding += b.sliding;
        all.wall_touching += b.wall_touching;
        all.wall_sliding += b.wall_sliding;
      }
    velocities_finite    = all.probe == 0.;
    last_frozen_force    = all.frozen;
    last_largest_overlap = std::max(all.largest, all.wall_largest);
    last_contacts        = all.touching + all.wall_touching;
    last_sliding         = all.sliding + all.wall_sliding;
    last_wall_force      = all.walls;
    contact_virial       = all.virial;
  }


  template <int dim>
  void GranularSystem<dim>::drift_loop(std::vector<double> &block_largest)
  {
    const double       dt    = settings.time_step;
    const unsigned int n     = n_grains();
    const unsigned int block = block_size();
    // the first half kick and the drift; without the barostat the grains
    // are wrapped into the box and their largest displacement found in the
    // same pass
    const bool barostat                    = settings.target_pressure > 0.;
    double *const __restrict x             = position.data();
    double *const __restrict moved         = displacement.data();
    double *const __restrict v             = velocity.data();
    Vector3 *const __restrict w            = spin.data();
    const double *const __restrict f       = force.data();
    const Vector3 *const __restrict t      = torque.data();
    const double *const __restrict m       = mass.data();
    const double *const __restrict j       = inverse_inertia.data();
    const char *const __restrict still     = frozen.data();
    const double                half       = 0.5 * dt;
    const std::array<double, 3> box        = settings.box_lengths;
    const bool                  periodic_y = settings.periodic_y;
#pragma omp for schedule(static)
    for (unsigned int b = 0; b < block_largest.size(); ++b)
      {
        double largest = 0.;
        for (unsigned int i = b * block; i < std::min(n, (b + 1) * block); ++i)
          {
            // (the grain's values through pointers of its own, the box as
            // locals: a grain inside it needs no wrap)
            double *const __restrict x_i     = x + std::size_t(dim) * i;
            double *const __restrict v_i     = v + std::size_t(dim) * i;
            double *const __restrict moved_i = moved + std::size_t(dim) * i;
            if (!still[i]) // the first half kick
              {
                const double  a   = half / m[i];
                const double *f_i = f + std::size_t(dim) * i;
                for (unsigned int d = 0; d < dim; ++d)
                  v_i[d] += a * f_i[d];
                const double c = half * j[i];
                for (unsigned int d = 0; d < 3; ++d)
                  w[i][d] += c * t[i][d];
              }
            double s      = 0.;
            bool   inside = true;
            for (unsigned int d = 0; d < dim; ++d)
              {
                const double step_d = dt * v_i[d];
                x_i[d] += step_d;
                moved_i[d] += step_d;
                s += moved_i[d] * moved_i[d];
                inside = inside && ((d == 1 && !periodic_y) || (x_i[d] >= 0. && x_i[d] < box[d]));
              }
            largest = std::max(largest, s);
            if (!barostat && !inside)
              wrap(i);
          }
        block_largest[b] = largest;
      }
  }

  template <int dim>
  void GranularSystem<dim>::drift_then_forces(const bool                forces_allowed,
                                              std::vector<double>      &block_largest,
                                              std::vector<BlockTotals> &totals)
  {
    drift_loop(block_largest);
    // (after the drift loop's barrier every thread finds the same answer,
    // so all of them take the same branch)
    if (forces_allowed && !list_is_stale(largest_of_blocks(block_largest)))
      force_loops(true, totals);
  }

  template <int dim>
  double GranularSystem<dim>::largest_of_blocks(const std::vector<double> &block_largest)
  {
    return block_largest.empty() ? 0.
                                 : *std::max_element(block_largest.begin(), block_largest.end());
  }

  template <int dim>
  void GranularSystem<dim>::step(const bool record)
  {
    record_contact_forces = record;
    const double       dt = settings.time_step;
    const unsigned int n  = n_grains();
    ++step_count;
    if (settings.shear_rate != 0.)
      {
        const double L = settings.box_lengths[0];
        offset += settings.shear_rate * settings.box_lengths[1] * dt;
        offset -= L * std::floor(offset / L);
      }
    const bool barostat = settings.target_pressure > 0.;
    const bool sort     = settings.sort_interval > 0 && step_count % settings.sort_interval == 0;
    // one parallel region a step: the drift, and, unless the box changes or
    // the list must be rebuilt, the forces and the closing half kick (every
    // thread finds the same largest displacement, so all take one branch)
    std::vector<double>      block_largest(n_blocks());
    std::vector<BlockTotals> totals(n_blocks());
    touching_of_block.resize(totals.size());
#pragma omp parallel default(shared) num_threads(threads_now())
    drift_then_forces(!barostat && !sort, block_largest, totals);
    double largest = largest_of_blocks(block_largest);
    if (!barostat && !sort && !list_is_stale(largest))
      {
        finish_forces(totals);
        return;
      }
    if (barostat)
      {
        // the box height follows the normal stress of the last step, at most
        // 1e-3 of itself per step
        const double change =
          std::clamp(dt * settings.barostat_rate * (normal_pressure() - settings.target_pressure) /
                       settings.target_pressure,
                     -1e-3,
                     1e-3);
        const double factor = 1. + change;
        settings.box_lengths[1] *= factor;
        for (unsigned int i = 0; i < n; ++i)
          if (!frozen[i])
            {
              const double y = position[dim * i + 1];
              position[dim * i + 1] *= factor;
              displacement[dim * i + 1] += position[dim * i + 1] - y;
            }
        for (unsigned int i = 0; i < n; ++i)
          wrap(i);
        largest = largest_displacement_squared();
      }
    if (sort || list_is_stale(largest))
      build_neighbour_list(sort);
    compute_forces(true);
  }

  template <int dim>
  double GranularSystem<dim>::kinetic_energy() const
  {
    double e = 0.;
    for (unsigned int i = 0; i < n_grains(); ++i)
      if (!frozen[i])
        {
          for (unsigned int d = 0; d < dim; ++d)
            e += 0.5 * mass[i] * velocity[dim * i + d] * velocity[dim * i + d];
          for (unsigned int d = 0; d < 3; ++d)
            e += 0.5 * spin[i][d] * spin[i][d] / inverse_inertia[i];
        }
    return e;
  }

  template <int dim>
  double GranularSystem<dim>::elastic_energy() const
  {
    const ContactLaw &law = settings.law;
    auto              spring =
      [&](const double overlap, const double effective_radius, const ContactHistory &h) {
        const double xi2 = h.displacement[0] * h.displacement[0] +
                           h.displacement[1] * h.displacement[1] +
                           h.displacement[2] * h.displacement[2];
        if (law.type == ContactLaw::Type::linear)
          return 0.5 * law.normal_stiffness * overlap * overlap +
                 0.5 * law.tangential_stiffness * xi2;
        const double root = std::sqrt(overlap * effective_radius);
        return 0.4 * law.normal_stiffness * root * overlap * overlap +
               0.5 * law.tangential_stiffness * root * xi2;
      };
    double e = 0.;
    for (const auto &p : pairs)
      {
        Vector3 r, v;
        separation(p.i, p.j, r, v);
        const double overlap =
          radius[p.i] + radius[p.j] - std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
        if (overlap > 0.)
          e += spring(overlap, radius[p.i] * radius[p.j] / (radius[p.i] + radius[p.j]), p.history);
      }
    for (unsigned int w = 0; w < 2; ++w)
      for (unsigned int i = 0; i < n_grains(); ++i)
        if (wall_history[w][i].active)
          {
            const double y       = position[dim * i + 1];
            const double overlap = radius[i] - (w == 0 ? y : settings.box_lengths[1] - y);
            if (overlap > 0.)
              e += spring(overlap, radius[i], wall_history[w][i]);
          }
    return e;
  }

  template <int dim>
  double GranularSystem<dim>::gravitational_energy() const
  {
    double e = 0.;
    for (unsigned int i = 0; i < n_grains(); ++i)
      if (!frozen[i])
        for (unsigned int d = 0; d < dim; ++d)
          e -= mass[i] * settings.gravity[d] * position[dim * i + d];
    return e;
  }

  template <int dim>
  std::array<std::array<double, dim>, dim>
  GranularSystem<dim>::stress(const bool kinetic_only) const
  {
    std::array<std::array<double, dim>, dim> s{};
    double                                   volume = 1.;
    for (unsigned int d = 0; d < dim; ++d)
      volume *= settings.box_lengths[d];
    for (unsigned int i = 0; i < n_grains(); ++i)
      if (!frozen[i])
        {
          std::array<double, dim> u;
          for (unsigned int d = 0; d < dim; ++d)
            u[d] = velocity[dim * i + d];
          u[0] -= settings.shear_rate * (position[dim * i + 1] - 0.5 * settings.box_lengths[1]);
          for (unsigned int a = 0; a < dim; ++a)
            for (unsigned int b = 0; b < dim; ++b)
              s[a][b] -= mass[i] * u[a] * u[b] / volume;
        }
    if (!kinetic_only && !record_contact_forces && settings.target_pressure == 0.)
      throw std::logic_error("GranularSystem::stress: the last step was taken without keeping "
                             "its contact forces, so the contact stress is not known");
    if (!kinetic_only)
      for (unsigned int a = 0; a < dim; ++a)
        for (unsigned int b = 0; b < dim; ++b)
          s[a][b] -= contact_virial[a * dim + b] / volume;
    return s;
  }

  template <int dim>
  double GranularSystem<dim>::solid_fraction() const
  {
    double solid = 0., volume = 1.;
    for (unsigned int i = 0; i < n_grains(); ++i)
      if (!frozen[i])
        solid += dim == 2 ? M_PI * radius[i] * radius[i] : 4. / 3. * M_PI * std::pow(radius[i], 3);
    for (unsigned int d = 0; d < dim; ++d)
      volume *= settings.box_lengths[d];
    return solid / volume;
  }

  template <int dim>
  std::string GranularSystem<dim>::instability() const
  {
    // a value that is not finite in a position or a force reaches the
    // velocities in the kick that ends the step, which checks them
    for (unsigned int i = 0; i < (velocities_finite ? 0 : n_grains()); ++i)
      {
        bool finite =
          std::isfinite(spin[i][0]) && std::isfinite(spin[i][1]) && std::isfinite(spin[i][2]);
        for (unsigned int d = 0; d < dim; ++d)
          finite = finite && std::isfinite(position[dim * i + d]) &&
                   std::isfinite(velocity[dim * i + d]) && std::isfinite(force[dim * i + d]);
        if (!finite)
          {
            std::ostringstream m;
            m << "grain " << id[i] << " has a value that is not finite (position";
            for (unsigned int d = 0; d < dim; ++d)
              m << (d ? ", " : " ") << position[dim * i + d];
            m << ")";
            return m.str();
          }
      }
    if (last_largest_overlap > 0.5)
      {
        // name the grain of the deepest overlap
        double       worst = 0.;
        unsigned int who   = 0;
        for (unsigned int k = 0; k < pairs.size(); ++k)
          if (pairs[k].history.active)
            {
              Vector3 r, v;
              separation(pairs[k].i, pairs[k].j, r, v);
              const double o = (radius[pairs[k].i] + radius[pairs[k].j] -
                                std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2])) /
                               (2. * std::min(radius[pairs[k].i], radius[pairs[k].j]));
              if (o > worst)
                worst = o, who = pairs[k].i;
            }
        std::ostringstream m;
        m << "the contact force blew up: grain " << id[who] << " at (";
        for (unsigned int d = 0; d < dim; ++d)
          m << (d ? ", " : "") << position[dim * who + d];
        m << ") overlaps by " << last_largest_overlap
          << " of the diameter (beyond 0.5: the contacts are too soft or the time step too large)";
        return m.str();
      }
    return "";
  }

  template <int dim>
  template <typename Self, typename Archive>
  void GranularSystem<dim>::transfer_state(Self &self, const Archive &archive)
  {
    // the pairs as their keys, histories and flags
    std::vector<std::array<unsigned int, 2>> keys;
    std::vector<ContactHistory>              histories;
    for (const auto &p : self.pairs)
      {
        keys.push_back({{p.i, p.j}});
        histories.push_back(p.history);
      }
    archive(self.step_count,
            self.offset,
            self.settings.box_lengths,
            self.position,
            self.velocity,
            self.spin,
            self.id, // the renumbering's order of the grains and their constants
            self.radius,
            self.mass,
            self.inverse_inertia,
            self.frozen,
            self.force,
            self.torque,
            self.displacement,
            self.built_offset,
            self.builds,
            self.contact_virial,
            self.record_contact_forces,
            keys,
            histories,
            self.wall_history[0],
            self.wall_history[1]);
    if constexpr (!std::is_const_v<Self>)
      {
        self.pairs.clear();
        for (std::size_t k = 0; k < keys.size(); ++k)
          {
            GrainPair p;
            p.i       = keys[k][0];
            p.j       = keys[k][1];
            p.history = histories[k];
            self.pairs.push_back(p);
          }
        self.index_pairs();
      }
  }

  template <int dim>
  void GranularSystem<dim>::save(std::ostream &out) const
  {
    transfer_state(*this, binary::Writer{out});
  }

  template <int dim>
  void GranularSystem<dim>::load(std::istream &in)
  {
    transfer_state(*this, binary::Reader{in});
  }

  template class GranularSystem<2>;
  template class GranularSystem<3>;
} // namespace micropolar::particles
