#include <micropolar/core/binary_io.h>
#include <micropolar/particles/sdpd.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace micropolar::particles
{
  double EquationOfState::pressure(const double rho) const
  {
    const double c2 = sound_speed * sound_speed;
    if (type == Type::linear)
      return background_pressure + c2 * (rho - reference_density);
    return background_pressure +
           reference_density * c2 / exponent * (std::pow(rho / reference_density, exponent) - 1.);
  }

  double MatrixViscosity::viscosity(const double eta0, const double rate) const
  {
    const double x = time_constant * rate;
    switch (type)
      {
        case Type::carreau:
          return infinite_shear_viscosity +
                 (eta0 - infinite_shear_viscosity) * std::pow(1. + x * x, 0.5 * (exponent - 1.));
        case Type::cross:
          return infinite_shear_viscosity +
                 (eta0 - infinite_shear_viscosity) / (1. + std::pow(x, exponent));
        default:
          return eta0;
      }
  }

  namespace
  {
    /// The number of the calling thread in an OpenMP team (0 without OpenMP).
    unsigned int thread_number()
    {
#ifdef _OPENMP
      return omp_get_thread_num();
#else
      return 0;
#endif
    }

    /**
     * The lists the threads of a static schedule filled, one chunk each in
     * the order of the items (thread t holds the items after thread t - 1's),
     * as one list: items i's entries at start[i] .. start[i + 1], count[i]
     * of them. The chunks are emptied (keeping their room for the next
     * step: memory that is freed and taken again is faulted in again).
     */
    template <typename T>
    void concatenate(std::vector<std::vector<T>>     &chunks,
                     const std::vector<unsigned int> &count,
                     std::vector<std::size_t>        &start,
                     std::vector<T>                  &list)
    {
      start.resize(count.size() + 1);
      start[0] = 0;
      for (std::size_t i = 0; i < count.size(); ++i)
        start[i + 1] = start[i] + count[i];
      list.resize(start.back());
      auto at = list.begin();
      for (auto &chunk : chunks)
        {
          at = std::copy(chunk.begin(), chunk.end(), at);
          chunk.clear();
        }
    }

    /// The least-squares slope du/dy of the points (y, u) added to it.
    struct SlopeFit
    {
      double count = 0., sy = 0., su = 0., syy = 0., syu = 0.;
      void   add(const double y, const double u)
      {
        count += 1.;
        sy += y, su += u, syy += y * y, syu += y * u;
      }
      double slope() const
      {
        const double spread = count * syy - sy * sy;
        return spread > 0 ? (count * syu - sy * su) / spread : 0.;
      }
    };
  } // namespace

  template <int dim>
  SdpdSystem<dim>::SdpdSystem(const SdpdSettings &s)
      : settings(s)
      , kernel(s.kernel, s.cutoff_ratio * s.spacing)
      , random(s.seed)
  {
    mass = s.equation_of_state.reference_density * std::pow(s.spacing, dim);
    if (s.walls)
      {
        wall_thickness = std::ceil(kernel.cutoff() / s.spacing - 1e-12) * s.spacing;
        cell_origin_y  = -wall_thickness;
      }
    // the skin in use: at most what keeps three cells of cut-off + skin
    // along every axis (the trajectory does not depend on it)
    skin_length = std::max(0., s.skin * s.spacing);
    for (unsigned int d = 0; d < dim; ++d)
      {
        const double length = s.box_lengths[d] + (d == 1 ? 2. * wall_thickness : 0.);
        if (std::floor(length / kernel.cutoff()) < 3)
          throw std::invalid_argument("the box must be at least three kernel cut-offs long in "
                                      "every direction");
        skin_length = std::min(skin_length, length / 3. - kernel.cutoff());
      }
    skin_length = std::max(0., skin_length);
    for (unsigned int d = 0; d < dim; ++d)
      {
        const double length = s.box_lengths[d] + (d == 1 ? 2. * wall_thickness : 0.);
        n_cells[d] =
          static_cast<unsigned int>(std::floor(length / (kernel.cutoff() + skin_length)));
        n_cells[d]   = std::max(3u, n_cells[d]);
        cell_size[d] = length / n_cells[d];
      }
  }

  template <int dim>
  double SdpdSystem<dim>::shear_offset() const
  {
    if (dim < 2 || settings.shear_rate == 0.)
      return 0.;
    const double lx     = settings.box_lengths[0];
    const double offset = std::fmod(settings.shear_rate * settings.box_lengths[1] * time(), lx);
    return offset < 0 ? offset + lx : offset;
  }

  template <int dim>
  void SdpdSystem<dim>::initialize_lattice()
  {
    std::array<unsigned int, dim> counts{};
    n = 1;
    for (unsigned int d = 0; d < dim; ++d)
      {
        counts[d] =
          static_cast<unsigned int>(std::lround(settings.box_lengths[d] / settings.spacing));
        n *= counts[d];
      }
    n_fluid = n;
    // walls: layers of frozen particles on the same lattice below y = 0
    // and above y = L_y, as thick as the cut-off
    const unsigned int layers =
      settings.walls ? static_cast<unsigned int>(std::lround(wall_thickness / settings.spacing))
                     : 0;
    const unsigned int per_layer = n_fluid / counts[1];
    n += 2 * layers * per_layer;
    position.assign(dim * n, 0.);
    velocity.assign(dim * n, 0.);
    force.assign(dim * n, 0.);
    density.assign(n, 0.);
    inverse_density.assign(n, 0.);
    pressure.assign(n, 0.);
    virial.assign(dim * dim * n, 0.);
    const double thermal = std::sqrt(settings.temperature / mass);
    for (unsigned int i = 0; i < n_fluid; ++i)
      {
        unsigned int rest = i;
        for (unsigned int d = 0; d < dim; ++d)
          {
            position[dim * i + d] = (rest % counts[d] + 0.5) * settings.box_lengths[d] / counts[d];
            rest /= counts[d];
            // counter ~0 is never a step: the initial velocities
            velocity[dim * i + d] = thermal * random.normal(~std::uint64_t(0), i, 0, d);
          }
      }
    for (unsigned int k = 0; k < n - n_fluid; ++k)
      {
        const unsigned int i        = n_fluid + k;
        const unsigned int layer    = k / per_layer;
        const unsigned int in_layer = k % per_layer;
        const bool         upper    = layer >= layers;
        const unsigned int depth    = upper ? layer - layers : layer;
        unsigned int       rest     = in_layer;
        for (unsigned int d = 0; d < dim; ++d)
          {
            if (d == 1)
              {
                position[dim * i + 1] =
                  upper ? settings.box_lengths[1] + (depth + 0.5) * settings.spacing
                        : -(depth + 0.5) * settings.spacing;
                continue;
              }
            position[dim * i + d] = (rest % counts[d] + 0.5) * settings.box_lengths[d] / counts[d];
            rest /= counts[d];
          }
        velocity[dim * i] = upper ? settings.wall_velocity : 0.;
      }
    // zero total momentum, then the shear profile
    for (unsigned int d = 0; d < dim; ++d)
      {
        double mean = 0.;
        for (unsigned int i = 0; i < n_fluid; ++i)
          mean += velocity[dim * i + d];
        mean /= n_fluid;
        for (unsigned int i = 0; i < n_fluid; ++i)
          velocity[dim * i + d] -= mean;
      }
    if (settings.shear_rate != 0.)
      for (unsigned int i = 0; i < n_fluid; ++i)
        velocity[dim * i] +=
          settings.shear_rate * (position[dim * i + 1] - 0.5 * settings.box_lengths[1]);
    // rigid bodies: the lattice particles inside (minimum image), moving
    // with the flow at the centre, not rotating
    body_of.assign(n, -1);
    centre_offset.assign(dim * n, 0.);
    member_jump.assign(n, 0.);
    bodies.clear();
    // the moving bodies, then the frozen ones of a rough base: touching the
    // lower wall and each other along x (and z)
    std::vector<std::array<double, 4>> specs  = settings.bodies;
    const std::size_t                  moving = specs.size();
    if (const double r = settings.base_roughness_radius; r > 0.)
      {
        const auto count = frozen_sphere_counts(settings.box_lengths, dim, r);
        for (unsigned int ix = 0; ix < count[0]; ++ix)
          for (unsigned int iz = 0; iz < count[1]; ++iz)
            specs.push_back({{(ix + 0.5) * settings.box_lengths[0] / count[0],
                              r,
                              dim == 3 ? (iz + 0.5) * settings.box_lengths[2] / count[1] : 0.,
                              r}});
      }
    for (const auto &spec : specs)
      {
        std::vector<unsigned int> inside;
        std::vector<double>       unwrapped;
        const double              radius = spec[3];
        for (unsigned int i = 0; i < n_fluid; ++i)
          {
            double r[dim], r2 = 0.;
            for (unsigned int d = 0; d < dim; ++d)
              {
                r[d] = position[dim * i + d] - spec[d];
                if (!(d == 1 && settings.walls))
                  r[d] -= settings.box_lengths[d] * std::round(r[d] / settings.box_lengths[d]);
                r2 += r[d] * r[d];
              }
            if (r2 < radius * radius && body_of[i] < 0)
              {
                body_of[i] = bodies.size();
                inside.push_back(i);
                for (unsigned int d = 0; d < dim; ++d)
                  unwrapped.push_back(spec[d] + r[d]);
              }
          }
        if (inside.size() < 2)
          throw std::invalid_argument("a rigid body has fewer than two lattice particles inside");
        RigidBody<dim> body;
        body.set_members(inside, unwrapped, mass);
        body.frozen = bodies.size() >= moving;
        if (settings.body_density_ratio != 1.)
          {
            // a denser (or lighter) solid in the members' place
            body.mass *= settings.body_density_ratio;
            for (double &x : body.inverse_inertia)
              x /= settings.body_density_ratio;
          }
        body.radius = radius;
        if (body.frozen) // where it was put (its members' centroid may be off by the lattice)
          for (unsigned int d = 0; d < dim; ++d)
            {
              for (std::size_t k = 0; k < body.members.size(); ++k)
                body.offsets[dim * k + d] += body.centre[d] - spec[d];
              body.centre[d] = spec[d];
            }
        else
          body.velocity[0] = settings.shear_rate * (body.centre[1] - 0.5 * settings.box_lengths[1]);
        wrap_body(body);
        place_body_members(body);
        bodies.push_back(body);
      }
    step_count = 0;
    contact_histories.assign(bodies.size() * bodies.size(), ContactHistory{});
    body_contact_force.assign(bodies.size(), Vector3{});
    body_contact_torque.assign(bodies.size(), Vector3{});
    body_plane_force.assign(bodies.size(), Vector3{});
    body_plane_torque.assign(bodies.size(), Vector3{});
    plane_histories.assign(2 * bodies.size(), ContactHistory{});
    rough_shift = {};
    if (planes_are_rough())
      {
        rough_count = settings.permeable_planes.rough_counts(settings.box_lengths, dim);
        for (unsigned int k = 0; k < 2; ++k)
          rough_spacing[k] = settings.box_lengths[2 * k] / rough_count[k];
        rough_histories.assign(bodies.size() * 2 * rough_count[0] * rough_count[1],
                               ContactHistory{});
      }
    plane_gap_now = settings.permeable_planes.enabled ? settings.permeable_planes.initial_gap : 0.;
    gap_rate      = 0.;
    averaged_plane_pressure = settings.permeable_planes.pressure; // the barostat starts at rest
    candidates_ok           = false;
    compute_density();
    compute_matrix_viscosity();
    compute_forces();
    compute_body_contacts();
    compute_plane_forces();
    compute_body_magnetic();
  }

  template <int dim>
  double SdpdSystem<dim>::wrap_position(double *x) const
  {
    double velocity_jump = 0.;
    if (settings.shear_rate != 0.)
      {
        const double ly = settings.box_lengths[1], jump = settings.shear_rate * ly;
        if (x[1] >= ly)
          x[1] -= ly, x[0] -= shear_offset(), velocity_jump = -jump;
        else if (x[1] < 0)
          x[1] += ly, x[0] += shear_offset(), velocity_jump = jump;
      }
    for (unsigned int d = 0; d < dim; ++d)
      {
        if (d == 1 && settings.walls)
          continue; // the walls hold the fluid in 0 < y < L_y
        const double l = settings.box_lengths[d];
        x[d] -= l * std::floor(x[d] / l);
        if (x[d] >= l) // round-off of the floor
          x[d] -= l;
      }
    return velocity_jump;
  }

  template <int dim>
  void SdpdSystem<dim>::wrap(const unsigned int i)
  {
    velocity[dim * i] += wrap_position(&position[dim * i]);
  }

  template <int dim>
  void SdpdSystem<dim>::build_cells()
  {
    unsigned int total = 1;
    for (unsigned int d = 0; d < dim; ++d)
      total *= n_cells[d];
    std::vector<unsigned int> cell_of(n);
    cell_start.assign(total + 1, 0);
    for (unsigned int i = 0; i < n; ++i)
      {
        unsigned int index = 0, stride = 1;
        for (unsigned int d = 0; d < dim; ++d)
          {
            const double y = position[dim * i + d] - (d == 1 ? cell_origin_y : 0.);
            // a position that is not finite (a run gone unstable) is put in
            // the first cell; instability() reports it after the step
            const double       cell = std::isfinite(y) ? std::max(y, 0.) / cell_size[d] : 0.;
            const unsigned int c =
              static_cast<unsigned int>(std::min<double>(n_cells[d] - 1, cell));
            index += c * stride;
            stride *= n_cells[d];
          }
        cell_of[i] = index;
        ++cell_start[index + 1];
      }
    std::partial_sum(cell_start.begin(), cell_start.end(), cell_start.begin());
    cell_particles.resize(n);
    std::vector<unsigned int> fill(cell_start.begin(), cell_start.end() - 1);
    for (unsigned int i = 0; i < n; ++i) // particles in increasing order in each cell
      cell_particles[fill[cell_of[i]]++] = i;
  }

  template <int dim>
  template <typename PairFunction>
  void SdpdSystem<dim>::for_each_neighbour(const unsigned int i, PairFunction &&f) const
  {
    const double        *x = &position[dim * i];
    std::array<int, dim> own{};
    for (unsigned int d = 0; d < dim; ++d)
      {
        const double y    = x[d] - (d == 1 ? cell_origin_y : 0.);
        const double cell = std::isfinite(y) ? std::max(y, 0.) / cell_size[d] : 0.;
        own[d]            = static_cast<int>(std::min<double>(n_cells[d] - 1, cell));
      }
    const double offset = shear_offset();
    const int    nx     = n_cells[0];

    auto visit_cell = [&](const unsigned int index) {
      for (unsigned int k = cell_start[index]; k < cell_start[index + 1]; ++k)
        {
          const unsigned int j = cell_particles[k];
          if (j != i)
            f(j);
        }
    };
    // layers along z (one in 2D), rows along y (across the sliding
    // boundary the x position to look at is shifted), columns along x
    const int ny = n_cells[1], nz = dim == 3 ? n_cells[dim - 1] : 1;
    const int layers = dim == 3 ? 1 : 0;
    for (int oz = -layers; oz <= layers; ++oz)
      {
        const int layer = dim == 3 ? (own[dim - 1] + oz + nz) % nz : 0;
        for (int oy = -1; oy <= 1; ++oy)
          {
            int    row = own[1] + oy;
            double xs  = x[0];
            if ((row < 0 || row >= ny) && settings.walls)
              continue; // walls: y is not periodic
            if (row < 0)
              row += ny, xs += offset;
            else if (row >= ny)
              row -= ny, xs -= offset;
            xs -= settings.box_lengths[0] * std::floor(xs / settings.box_lengths[0]);
            const int centre = std::min(nx - 1, static_cast<int>(xs / cell_size[0]));
            for (int ox = -1; ox <= 1; ++ox)
              visit_cell(((centre + ox + nx) % nx) + nx * (row + ny * layer));
          }
      }
  }

  using internal::separation;

  template <int dim>
  inline double SdpdSystem<dim>::pair_separation(const unsigned int i,
                                                 const unsigned int j,
                                                 const double       offset,
                                                 const double       jump,
                                                 double            *r,
                                                 double            *v) const
  {
    separation<dim>(&position[dim * i],
                    &position[dim * j],
                    &velocity[dim * i],
                    &velocity[dim * j],
                    settings.box_lengths,
                    offset,
                    jump,
                    r,
                    v,
                    !settings.walls);
    double r2 = 0.;
    for (unsigned int d = 0; d < dim; ++d)
      r2 += r[d] * r[d];
    return r2;
  }

  template <int dim>
  void SdpdSystem<dim>::build_candidates(const bool fresh)
  {
    // every fluid particle's partners within cut-off + skin whose pair it
    // computes (j > i), sorted by number: the pairs within the cut-off
    // are then summed in the same order whenever the list was built
    build_cells();
    const double reach = kernel.cutoff() + skin_length, reach2 = reach * reach;
    const double offset = shear_offset(), jump = settings.shear_rate * settings.box_lengths[1];
    candidate_count.resize(n_fluid);
    auto &chunks = partner_chunks;
    chunks.resize(settings.threads);
#pragma omp parallel num_threads(settings.threads)
    {
      std::vector<unsigned int> &mine = chunks[thread_number()];
#pragma omp for schedule(static)
      for (unsigned int i = 0; i < n_fluid; ++i)
        {
          const std::size_t first = mine.size();
          for_each_neighbour(i, [&](const unsigned int j) {
            if (j < i)
              return;
            double       r[dim], v[dim];
            const double r2 = pair_separation(i, j, offset, jump, r, v);
            if (r2 < reach2 && r2 > 0.)
              mine.push_back(j);
          });
          std::sort(mine.begin() + first, mine.end());
          candidate_count[i] = mine.size() - first;
        }
    }
    concatenate(chunks, candidate_count, candidate_start, candidate_list);
    // the candidates below each particle, in increasing order, with the
    // particle's position in the partner's list (walls have none)
    other_start.assign(n_fluid + 1, 0);
    for (const unsigned int j : candidate_list)
      if (j < n_fluid)
        ++other_start[j + 1];
    std::partial_sum(other_start.begin(), other_start.end(), other_start.begin());
    other_partner.resize(other_start[n_fluid]);
    other_slot.resize(other_start[n_fluid]);
    std::vector<std::size_t> fill(other_start.begin(), other_start.end() - 1);
    for (unsigned int i = 0; i < n_fluid; ++i)
      for (std::size_t k = candidate_start[i]; k < candidate_start[i + 1]; ++k)
        if (const unsigned int j = candidate_list[k]; j < n_fluid)
          {
            const std::size_t m = fill[j]++;
            other_partner[m]    = i;
            other_slot[m]       = k - candidate_start[i];
          }
    body_reach.assign(bodies.size(), 0.);
    for (unsigned int i = 0; i < n_fluid; ++i)
      if (body_of[i] >= 0)
        {
          double r2 = 0.;
          for (unsigned int d = 0; d < dim; ++d)
            r2 += centre_offset[dim * i + d] * centre_offset[dim * i + d];
          body_reach[body_of[i]] = std::max(body_reach[body_of[i]], std::sqrt(r2));
        }
    candidates_ok = true;
    if (!fresh)
      return;
    displacement.assign(dim * n_fluid, 0.);
    body_travel.assign(bodies.size(), 0.);
    built_step = step_count;
    ++builds;
  }

  template <int dim>
  bool SdpdSystem<dim>::candidates_are_stale() const
  {
    if (!candidates_ok)
      return true;
    double largest = 0.;
    for (unsigned int i = 0; i < n_fluid; ++i)
      if (body_of[i] < 0)
        {
          double s2 = 0.;
          for (unsigned int d = 0; d < dim; ++d)
            s2 += displacement[dim * i + d] * displacement[dim * i + d];
          largest = std::max(largest, s2);
        }
    largest = std::sqrt(largest);
    for (const double travel : body_travel)
      largest = std::max(largest, travel);
    // two particles approach by at most twice the largest displacement
    // relative to the shear flow; the flow itself moves a pair that may come
    // within the cut-off (|r_y| < cut-off + 2 largest) by at most
    // shear rate x time x that, across the sliding boundary too (the offset
    // moves with the flow)
    const double time_since = (step_count - built_step) * settings.time_step;
    const double sheared =
      std::abs(settings.shear_rate) * time_since * (kernel.cutoff() + 2. * largest);
    if (largest == 0. && sheared == 0.)
      return false; // nothing moved
    return 2. * largest + sheared >= skin_length;
  }

  template <int dim>
  template <typename PairFunction>
  inline void SdpdSystem<dim>::for_each_pair_in_order(const unsigned int i, PairFunction &&f) const
  {
    // the pairs its partners own (j < i), then those i owns (j > i), each
    // in increasing order of the partner: the order does not depend on the
    // skin
    for (std::size_t m = other_start[i]; m < other_start[i + 1]; ++m)
      {
        const unsigned int j = other_partner[m];
        const std::size_t  k = candidate_start[j] + other_slot[m];
        if (pair_kernel[k] > 0.)
          f(j, k, false);
      }
    for (std::size_t k = candidate_start[i]; k < candidate_start[i + 1]; ++k)
      if (pair_kernel[k] > 0.)
        f(candidate_list[k], k, true);
  }

  template <int dim>
  void SdpdSystem<dim>::compute_density()
  {
    // the pairs within the cut-off, each once: i keeps the kernel value of
    // each of its candidates j > i (0 beyond the cut-off). A particle's
    // density then sums its pairs in the order of the partners' numbers, as
    // do the forces.
    if (candidates_are_stale())
      build_candidates();
    const double offset = shear_offset(), jump = settings.shear_rate * settings.box_lengths[1];
    const double h2 = kernel.cutoff() * kernel.cutoff();
    pair_kernel.resize(candidate_list.size());
#pragma omp parallel for schedule(static) num_threads(settings.threads)
    for (unsigned int i = 0; i < n_fluid; ++i)
      for (std::size_t k = candidate_start[i]; k < candidate_start[i + 1]; ++k)
        {
          double       r[dim], v[dim];
          const double r2 = pair_separation(i, candidate_list[k], offset, jump, r, v);
          // inside the support the kernel is positive
          pair_kernel[k] = r2 < h2 && r2 > 0. ? kernel.value(std::sqrt(r2)) : 0.;
        }
    const double self = kernel.value(0.);
#pragma omp parallel for schedule(static) num_threads(settings.threads)
    for (unsigned int i = 0; i < n_fluid; ++i)
      {
        double sum = self;
        for_each_pair_in_order(
          i, [&](const unsigned int, const std::size_t k, const bool) { sum += pair_kernel[k]; });
        density[i]         = sum;
        inverse_density[i] = 1. / sum;
        // stored as p_i / d_i^2, the form the pair force uses
        pressure[i] = settings.equation_of_state.pressure(mass * sum) / (sum * sum);
      }
  }

  template <int dim>
  inline void SdpdSystem<dim>::pair_force(const unsigned int i,
                                          const unsigned int j,
                                          const double      *r,
                                          const double      *relative,
                                          const double       r2,
                                          double            *fp) const
  {
    const double dt = settings.time_step;
    // a thinning matrix: the mean of the two particles' viscosities (a wall
    // particle takes the fluid particle's)
    const double eta = matrix_viscosity.empty()
                         ? settings.viscosity
                         : 0.5 * (matrix_viscosity[i] + matrix_viscosity[j < n_fluid ? j : i]);
    const double kT  = settings.temperature;
    // viscous pair force -gamma (a v_ij + b e (e.v_ij)), gamma = F/(d_i d_j),
    // and the random force (A dW_sym_traceless + B tr(dW)/D) e / dt with
    // A^2 = 4 kT a gamma, B^2 = 2 kT gamma eta (D+2)(D-2)(D-1)/D (doc/sdpd.md).
    // Every factor is symmetric in i and j, so the force on j is exactly
    // minus this one (the pair is computed once).
    const double D        = dim;
    const bool   central  = settings.central_viscous_force;
    const double a        = central ? 0. : eta * (D + 2.) / D;
    const double b        = central ? 2. * (D + 2.) * eta : eta * (D + 2.) * (D - 2.) / D;
    const double noise_a  = 4. * kT * a,
                 noise_b  = 2. * kT * eta * (D + 2.) * (D - 2.) * (D - 1.) / D;
    const bool   wall     = j >= n_fluid;
    const double distance = std::sqrt(r2);
    const double F        = kernel.gradient_factor(distance);
    // a wall particle takes the density and pressure of the fluid particle
    // it meets, and (Morris et al. 1997) a velocity extrapolated across the
    // wall surface: v_ij = beta (v_i - v_wall), beta = 1 + d_wall /
    // max(d_fluid, dx/2) with the distances to the surface
    const double gamma = F * (inverse_density[i] * inverse_density[wall ? i : j]);
    const double beta  = wall ? wall_extrapolation(i, j) : 1.;
    double       v[dim];
    for (unsigned int d = 0; d < dim; ++d)
      v[d] = beta * relative[d];
    double e[dim], ev = 0.;
    for (unsigned int d = 0; d < dim; ++d)
      {
        e[d] = r[d] / distance;
        ev += e[d] * v[d];
      }
    // the Wiener increments of the pair (the same from both sides)
    const std::uint64_t key = random.pair_key(step_count, std::min(i, j), std::max(i, j));
    double              traceless[dim], trace;
    internal::pair_noise<dim>(key, e, dt, traceless, trace);
    double A = std::sqrt(noise_a * beta * gamma);
    double B = dim == 2 ? 0. : std::sqrt(noise_b * beta * gamma);
    if (central) // one scalar increment along e: variance 2 kT gamma b dt
      {
        A     = 0.;
        B     = std::sqrt(2. * kT * b * beta * gamma);
        trace = D * std::sqrt(dt) * CounterRandom::centred(key, 15);
      }
    const double conservative = (pressure[i] + (wall ? pressure[i] : pressure[j])) * F;
    for (unsigned int p = 0; p < dim; ++p)
      fp[p] = conservative * r[p] - gamma * (a * v[p] + b * e[p] * ev) +
              (A * traceless[p] + B * trace / D * e[p]) / dt;
  }

  template <int dim>
  double SdpdSystem<dim>::wall_extrapolation(const unsigned int i, const unsigned int j) const
  {
    const double ly = settings.box_lengths[1];
    const double yi = position[dim * i + 1], yj = position[dim * j + 1];
    const double fluid_distance = yj < 0 ? yi : ly - yi;
    const double wall_distance  = yj < 0 ? -yj : yj - ly;
    return 1. + wall_distance / std::max(fluid_distance, 0.5 * settings.spacing);
  }

  template <int dim>
  void SdpdSystem<dim>::compute_matrix_viscosity()
  {
    if (settings.matrix.newtonian())
      return;
    // grad v_i = sum_j (v_j - v_i) (x) grad_i W_ij / d_j = sum_j F_ij v_ij (x)
    // r_ij / d_j (exact for a linear field up to the lattice sum); a wall
    // particle takes the fluid particle's density and its own velocity
    matrix_viscosity.resize(n_fluid);
    shear_rate_of.resize(n_fluid);
    const double offset = shear_offset(), jump = settings.shear_rate * settings.box_lengths[1];
#pragma omp parallel for schedule(static) num_threads(settings.threads)
    for (unsigned int i = 0; i < n_fluid; ++i)
      {
        double G[dim][dim] = {};
        for_each_pair_in_order(i, [&](const unsigned int j, const std::size_t, const bool) {
          double       r[dim], v[dim];
          const double r2   = pair_separation(i, j, offset, jump, r, v);
          const bool   wall = j >= n_fluid;
          // the wall's velocity extrapolated as in the viscous force
          const double w = kernel.gradient_factor(std::sqrt(r2)) * inverse_density[wall ? i : j] *
                           (wall ? wall_extrapolation(i, j) : 1.);
          for (unsigned int p = 0; p < dim; ++p)
            for (unsigned int q = 0; q < dim; ++q)
              G[p][q] += w * v[p] * r[q];
        });
        // the deviatoric rate of strain D' and gamma_dot = sqrt(2 D':D')
        double trace = 0.;
        for (unsigned int p = 0; p < dim; ++p)
          trace += G[p][p];
        double dd = 0.;
        for (unsigned int p = 0; p < dim; ++p)
          for (unsigned int q = 0; q < dim; ++q)
            {
              const double d = 0.5 * (G[p][q] + G[q][p]) - (p == q ? trace / dim : 0.);
              dd += d * d;
            }
        shear_rate_of[i]    = std::sqrt(2. * dd);
        matrix_viscosity[i] = settings.matrix.viscosity(settings.viscosity, shear_rate_of[i]);
      }
  }

  template <int dim>
  void SdpdSystem<dim>::compute_forces(const bool keep_virial)
  {
    virial_kept = keep_virial;
    // each pair once, by the particle of the lower number; then every
    // particle sums its pairs in the order of the partners' numbers, taking
    // the force of a pair below it (minus it) from the partner. The sums do
    // not depend on the threads.
    pair_force_of.resize(dim * candidate_list.size());
    const double offset = shear_offset(), jump = settings.shear_rate * settings.box_lengths[1];
#pragma omp parallel for schedule(static) num_threads(settings.threads)
    for (unsigned int i = 0; i < n_fluid; ++i)
      {
        const int own = body_of[i];
        for (std::size_t k = candidate_start[i]; k < candidate_start[i + 1]; ++k)
          {
            const unsigned int j = candidate_list[k];
            // beyond the cut-off, or inside one rigid body (forces there do
            // nothing to it): not a pair of the force pass
            if (pair_kernel[k] == 0. || (own >= 0 && own == body_of[j]))
              continue;
            double       r[dim], v[dim];
            const double r2 = pair_separation(i, j, offset, jump, r, v);
            pair_force(i, j, r, v, r2, &pair_force_of[dim * k]);
          }
      }
#pragma omp parallel for schedule(static) num_threads(settings.threads)
    for (unsigned int i = 0; i < n_fluid; ++i)
      {
        double f[dim]              = {};
        f[0]                       = mass * settings.body_force;
        f[1]                       = mass * settings.body_force_y;
        double        w[dim * dim] = {};
        const int     own          = body_of[i];
        const double *ci           = &centre_offset[dim * i];
        // the molecular virial: a body counts at its centre (its rigid
        // constraint forces carry the rest of the stress); the arm is
        // exactly minus the partner's
        auto add = [&](const unsigned int j, const double *fp) {
          if (!keep_virial)
            {
              for (unsigned int p = 0; p < dim; ++p)
                f[p] += fp[p];
              return;
            }
          double r[dim], v[dim];
          pair_separation(i, j, offset, jump, r, v);
          const double *cj = &centre_offset[dim * j];
          for (unsigned int p = 0; p < dim; ++p)
            {
              f[p] += fp[p];
              for (unsigned int q = 0; q < dim; ++q)
                w[q * dim + p] += 0.5 * (r[q] + (cj[q] - ci[q])) * fp[p];
            }
        };
        for_each_pair_in_order(i, [&](const unsigned int j, const std::size_t k, const bool owned) {
          if (own >= 0 && own == body_of[j])
            return;
          const double *in = &pair_force_of[dim * k];
          double        fp[dim];
          for (unsigned int d = 0; d < dim; ++d)
            fp[d] = owned ? in[d] : -in[d];
          add(j, fp);
        });
        for (unsigned int d = 0; d < dim; ++d)
          force[dim * i + d] = f[d];
        if (keep_virial)
          for (unsigned int k = 0; k < dim * dim; ++k)
            virial[dim * dim * i + k] = w[k];
      }
  }

  template <int dim>
  void SdpdSystem<dim>::for_each_pair_force(
    const std::function<void(
      unsigned int, unsigned int, const double *, const double *, const double *, const double *)>
      &f) const
  {
    const double offset = shear_offset(), jump = settings.shear_rate * settings.box_lengths[1];
    for (unsigned int i = 0; i < n_fluid; ++i)
      {
        const int own = body_of[i];
        for (std::size_t k = candidate_start[i]; k < candidate_start[i + 1]; ++k)
          {
            const unsigned int j = candidate_list[k];
            // the pairs of the force pass (compute_forces), without the walls
            if (j >= n_fluid || pair_kernel[k] == 0. || (own >= 0 && own == body_of[j]))
              continue;
            double r[dim], v[dim];
            pair_separation(i, j, offset, jump, r, v);
            for (unsigned int d = 0; d < dim; ++d)
              r[d] += centre_offset[dim * j + d] - centre_offset[dim * i + d];
            f(i, j, r, &pair_force_of[dim * k], &centre_offset[dim * i], &centre_offset[dim * j]);
          }
      }
  }

  template <int dim>
  void SdpdSystem<dim>::lubricate(const double dt)
  {
    if (bodies.size() < 2)
      return;
    std::array<double, dim * dim> w{};
    const std::size_t             first_pair = lubrication_pairs.size();
    last_smallest_gap =
      std::min(last_smallest_gap,
               apply_lubrication<dim>(bodies,
                                      settings.lubrication,
                                      settings.viscosity,
                                      settings.box_lengths,
                                      shear_offset(),
                                      settings.shear_rate * settings.box_lengths[1],
                                      settings.walls,
                                      dt,
                                      w,
                                      &lubrication_pairs,
                                      &settings.matrix));
    if (!settings.lubrication.enabled)
      return; // only the smallest gap was measured: no impulse, nothing to update
    if (planes_are_rough())
      lubricate_on_rough_planes(dt);
    // two half steps: the mean force over the step is half the sum of J / (dt/2)
    for (unsigned int k = 0; k < dim * dim; ++k)
      lubrication_virial[k] += 0.5 * w[k];
    for (std::size_t k = first_pair; k < lubrication_pairs.size(); ++k)
      for (unsigned int d = 0; d < 3; ++d)
        {
          lubrication_pairs[k].force[d] *= 0.5;
          lubrication_pairs[k].torque_a[d] *= 0.5;
          lubrication_pairs[k].torque_b[d] *= 0.5;
        }
    for (const auto &body : bodies)
      set_member_velocities(body);
  }

  template <int dim>
  void SdpdSystem<dim>::step(const bool keep_virial)
  {
    const double dt = settings.time_step, half = 0.5 * dt / mass;
    // Strang splitting: the lubrication of the bodies over dt/2, the
    // velocity-Verlet step of the particles and bodies, the lubrication over
    // dt/2. Only the fluid moves; wall particles are frozen; body members
    // follow their body.
    lubrication_virial = {};
    lubrication_pairs.clear();
    last_smallest_gap         = std::numeric_limits<double>::infinity();
    rough_lubrication_impulse = {};
    lubricate(0.5 * dt);
    for (unsigned int k = 0; k < dim * n_fluid; ++k)
      velocity[k] += half * force[k]; // v(t + dt/2), the predictor of lambda = 1/2
    kick_bodies(0.5 * dt);
    // the displacements relative to the imposed shear flow (the flow
    // itself is taken into account by candidates_are_stale())
    const double rate = settings.shear_rate, middle = 0.5 * settings.box_lengths[1];
    for (unsigned int i = 0; i < n_fluid; ++i)
      for (unsigned int d = 0; d < dim; ++d)
        {
          const unsigned int k = dim * i + d;
          displacement[k] +=
            dt * (d == 0 ? velocity[k] - rate * (position[k + 1] - middle) : velocity[k]);
        }
    for (unsigned int k = 0; k < dim * n_fluid; ++k)
      position[k] += dt * velocity[k];
    ++step_count;
    for (auto &body : bodies)
      {
        // a member moves at most |V| + |omega| times its distance from the
        // centre (V relative to the imposed shear flow)
        const Vector3 &w     = body.angular_velocity;
        double         speed = 0.;
        for (unsigned int d = 0; d < dim; ++d)
          {
            const double u = body.velocity[d] - (d == 0 ? rate * (body.centre[1] - middle) : 0.);
            speed += u * u;
          }
        body_travel[&body - bodies.data()] +=
          dt * (std::sqrt(speed) + std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]) *
                                     body_reach[&body - bodies.data()]);
        for (unsigned int d = 0; d < dim; ++d)
          body.centre[d] += dt * body.velocity[d];
        body.rotate(dt);
        wrap_body(body);
        place_body_members(body);
      }
    for (unsigned int i = 0; i < n_fluid; ++i)
      if (body_of[i] < 0)
        wrap(i);
    if (const auto &planes = settings.permeable_planes; planes.enabled)
      {
        // the gap follows the planes' pressure averaged exponentially over
        // the averaging time (a few bodies touch the planes at a time: the
        // pressure of one step comes in spikes), at most 1e-3 of itself per
        // step
        averaged_plane_pressure +=
          std::min(1., dt / planes.averaging_time) * (plane_pressure_now - averaged_plane_pressure);
        const double change = std::clamp(
          dt * planes.barostat_rate * (averaged_plane_pressure - planes.pressure) / planes.pressure,
          -1e-3,
          1e-3);
        gap_rate = change * plane_gap_now / dt;
        plane_gap_now *= 1. + change;
        // the frozen spheres of rough planes travel with their plane, at
        // the imposed flow's -+ rate gap / 2
        for (unsigned int k = 0; k < 2; ++k)
          {
            const double lx = settings.box_lengths[0];
            rough_shift[k] += dt * settings.shear_rate * (k ? 0.5 : -0.5) * plane_gap_now;
            rough_shift[k] -= lx * std::floor(rough_shift[k] / lx);
          }
      }
    compute_density();
    compute_matrix_viscosity();
    compute_forces(keep_virial);
    compute_body_contacts();
    compute_plane_forces();
    compute_body_magnetic();
    add_magnetic_particle_forces();
    for (unsigned int k = 0; k < dim * n_fluid; ++k)
      velocity[k] += half * force[k];
    kick_bodies(0.5 * dt);
    lubricate(0.5 * dt);
    if (planes_are_rough())
      {
        // the lubrication of the bodies on the frozen spheres over the
        // step is part of the planes' push and drag
        plane_pressure_now += rough_lubrication_impulse[0] / (dt * 2. * plane_area());
        plane_shear_now += rough_lubrication_impulse[1] / (dt * 2. * plane_area());
      }
  }

  template <int dim>
  void SdpdSystem<dim>::lubricate_on_rough_planes(const double dt)
  {
    // the pair correction of apply_lubrication between a body and a frozen
    // sphere, whose mass is infinite: the body's relative velocity along
    // the line of centres and across it decays implicitly
    const LubricationSettings &lubrication = settings.lubrication;
    const double               middle      = 0.5 * settings.box_lengths[1],
                 radius                    = settings.permeable_planes.roughness_radius;
    for (auto &body : bodies)
      for (unsigned int k = 0; k < 2; ++k)
        {
          const double side = k ? 1. : -1., plane = middle + side * 0.5 * plane_gap_now;
          if (std::abs(plane - body.centre[1]) >= body.radius + radius + lubrication.cutoff_gap)
            continue;
          const Vector3 velocity_sphere = plane_velocity(side);
          for (unsigned int ix = 0; ix < rough_count[0]; ++ix)
            for (unsigned int iz = 0; iz < rough_count[1]; ++iz)
              {
                Vector3      n{}; // from the body to the sphere, once divided
                const double distance = std::sqrt(rough_separation(body, k, ix, iz, plane, n));
                const double gap      = distance - body.radius - radius;
                if (gap >= lubrication.cutoff_gap)
                  continue;
                for (auto &x : n)
                  x /= -distance;
                Vector3 arm{};
                for (unsigned int d = 0; d < 3; ++d)
                  arm[d] = (body.radius + 0.5 * gap) * n[d];
                auto surface_velocity = [&]() {
                  const Vector3 spin = cross(body.angular_velocity, arm);
                  Vector3       surface{};
                  for (unsigned int d = 0; d < 3; ++d)
                    surface[d] = (d < dim ? body.velocity[d] : 0.) + spin[d] - velocity_sphere[d];
                  return surface;
                };
                Vector3 relative{};
                for (unsigned int d = 0; d < dim; ++d)
                  relative[d] = body.velocity[d] - velocity_sphere[d];
                const Vector3 total = lubricate_pair<dim>(body,
                                                          nullptr,
                                                          radius,
                                                          gap,
                                                          lubrication,
                                                          settings.viscosity,
                                                          &settings.matrix,
                                                          relative,
                                                          surface_velocity,
                                                          n,
                                                          arm,
                                                          Vector3{},
                                                          dt);
                // as the contact forces: push and drag of the planes
                rough_lubrication_impulse[0] -= side * total[1];
                rough_lubrication_impulse[1] += side * total[0];
              }
        }
  }

  template <int dim>
  void SdpdSystem<dim>::compute_body_contacts()
  {
    contact_virial = {};
    contact_pairs.clear();
    current_overlap = 0.;
    contact_count = sliding_count = 0;
    if (!settings.body_contacts || bodies.size() < 2)
      return;
    const unsigned int n_b = bodies.size();
    for (unsigned int a = 0; a < n_b; ++a)
      body_contact_force[a] = body_contact_torque[a] = Vector3{};
    const double offset = shear_offset(), jump = settings.shear_rate * settings.box_lengths[1];
    // every pair once, in a fixed order (a few hundred bodies at most)
    for (unsigned int a = 0; a < n_b; ++a)
      for (unsigned int b = a + 1; b < n_b; ++b)
        {
          const auto &A = bodies[a], &B = bodies[b];
          double      r[dim], v[dim];
          body_separation(A, B, offset, jump, r, v);
          double d2 = 0.;
          for (unsigned int d = 0; d < dim; ++d)
            d2 += r[d] * r[d];
          if (A.frozen && B.frozen)
            continue; // the base's own bodies
          const double    reach   = A.radius + B.radius;
          ContactHistory &history = contact_histories[a * n_b + b];
          if (d2 >= reach * reach)
            {
              history = ContactHistory{}; // no contact: the spring goes
              continue;
            }
          // the relative velocity (with the Lees-Edwards jump) carried by a
          Vector3 separation{}, velocity_a{}, velocity_b{};
          for (unsigned int d = 0; d < dim; ++d)
            separation[d] = r[d], velocity_a[d] = v[d];
          // a frozen body (after the moving ones, so B) is of infinite mass
          const double       reduced = B.frozen ? A.mass : A.mass * B.mass / (A.mass + B.mass);
          const ContactForce f       = contact_force(settings.contact_law,
                                               separation,
                                               A.radius,
                                               B.radius,
                                               velocity_a,
                                               velocity_b,
                                               A.angular_velocity,
                                               B.angular_velocity,
                                               reduced,
                                               settings.time_step,
                                               history);
          for (unsigned int d = 0; d < 3; ++d)
            {
              body_contact_force[a][d] += f.force[d];
              body_contact_force[b][d] -= f.force[d];
              body_contact_torque[a][d] += f.torque_i[d];
              body_contact_torque[b][d] += f.torque_j[d];
            }
          for (unsigned int p = 0; p < dim; ++p)
            for (unsigned int q = 0; q < dim; ++q)
              contact_virial[p * dim + q] += r[p] * f.force[q];
          BodyPairForce pair;
          pair.a = a, pair.b = b, pair.force = f.force;
          pair.torque_a = f.torque_i, pair.torque_b = f.torque_j;
          for (unsigned int d = 0; d < dim; ++d)
            pair.branch[d] = r[d];
          contact_pairs.push_back(pair);
          ++contact_count;
          if (f.sliding)
            ++sliding_count;
          const double overlap = f.overlap / (2. * std::min(A.radius, B.radius));
          if (overlap > current_overlap)
            current_overlap = overlap, overlap_pair = {{a, b}};
        }
  }

  template <int dim>
  void SdpdSystem<dim>::compute_plane_forces()
  {
    plane_pressure_now = plane_shear_now = plane_overlap = 0.;
    if (!settings.permeable_planes.enabled)
      return;
    const double middle = 0.5 * settings.box_lengths[1];
    double       pushed = 0., dragged = 0.; // the planes' forces, both planes
    if (planes_are_rough())
      rough_plane_forces(pushed, dragged);
    else
      flat_plane_forces(pushed, dragged);
    // the fluid passes the planes along y but not along them: in a slab of
    // one spacing about each plane its velocity along x and z relaxes to
    // the plane's over the relaxation time; the fluid inside a rough
    // plane's frozen spheres relaxes along y too, to the sphere's velocity:
    // they are solid in the fluid, which would otherwise shear freely
    // between the plane and the bodies the spheres hold away from it
    const double relaxation = mass / settings.permeable_planes.fluid_relaxation_time;
    const bool   rough      = planes_are_rough();
    const double radius     = settings.permeable_planes.roughness_radius;
    for (unsigned int i = 0; i < n_fluid; ++i)
      if (body_of[i] < 0)
        for (unsigned int k = 0; k < 2; ++k)
          {
            const double  side = k ? 1. : -1., plane = middle + side * 0.5 * plane_gap_now;
            const Vector3 along     = plane_velocity(side);
            const double  height    = position[dim * i + 1] - plane;
            const bool    in_sphere = rough && std::abs(height) < radius &&
                                   inside_rough_sphere(&position[dim * i], k, height);
            if (!in_sphere && std::abs(height) >= 0.5 * settings.spacing)
              continue;
            const double drag_x = -relaxation * (velocity[dim * i] - along[0]);
            force[dim * i] += drag_x;
            if (in_sphere)
              force[dim * i + 1] -= relaxation * (velocity[dim * i + 1] - along[1]);
            if (dim == 3)
              force[dim * i + 2] -= relaxation * velocity[dim * i + 2];
            dragged += side * drag_x;
            break; // a particle is near one plane at most
          }
    plane_pressure_now = pushed / (2. * plane_area());
    plane_shear_now    = dragged / (2. * plane_area());
  }

  template <int dim>
  void SdpdSystem<dim>::flat_plane_forces(double &pushed, double &dragged)
  {
    // the contact law against a wall of infinite mass moving with the
    // imposed shear flow along x and at the barostat's speed along y
    const double middle = 0.5 * settings.box_lengths[1];
    for (unsigned int b = 0; b < bodies.size(); ++b)
      {
        const auto &body     = bodies[b];
        body_plane_force[b]  = Vector3{};
        body_plane_torque[b] = Vector3{};
        for (const double side : {-1., 1.}) // the lower plane, the upper one
          {
            const double    plane   = middle + side * 0.5 * plane_gap_now;
            ContactHistory &history = plane_histories[2 * b + (side > 0.)];
            // the centre's distance from the plane on the layer's side (a
            // centre through the plane keeps the normal: instability()
            // stops such a run)
            const double distance = side * (plane - body.centre[1]);
            if (distance >= body.radius)
              {
                history = ContactHistory{}; // no contact: the spring goes
                continue;
              }
            Vector3 velocity_body{};
            for (unsigned int d = 0; d < dim; ++d)
              velocity_body[d] = body.velocity[d];
            const Vector3 separation{{0., -side * std::max(distance, 1e-9 * body.radius), 0.}},
              velocity_plane     = plane_velocity(side), no_spin{};
            const ContactForce f = contact_force(settings.contact_law,
                                                 separation,
                                                 body.radius,
                                                 std::numeric_limits<double>::infinity(),
                                                 velocity_body,
                                                 velocity_plane,
                                                 body.angular_velocity,
                                                 no_spin,
                                                 body.mass,
                                                 settings.time_step,
                                                 history);
            for (unsigned int d = 0; d < 3; ++d)
              body_plane_force[b][d] += f.force[d], body_plane_torque[b][d] += f.torque_i[d];
            pushed -= side * f.force[1];
            dragged += side * f.force[0];
            const double overlap = (body.radius - distance) / (2. * body.radius);
            if (overlap > plane_overlap)
              plane_overlap = overlap, plane_overlap_body = b;
          }
      }
  }

  std::array<unsigned int, 2>
  PermeablePlanes::rough_counts(const std::array<double, 3> &box_lengths,
                                const unsigned int           dim) const
  {
    return frozen_sphere_counts(box_lengths, dim, roughness_radius);
  }

  std::array<unsigned int, 2> frozen_sphere_counts(const std::array<double, 3> &box_lengths,
                                                   const unsigned int           dim,
                                                   const double                 radius)
  {
    std::array<unsigned int, 2> counts{{1, 1}};
    for (unsigned int k = 0; k < (dim == 3 ? 2 : 1); ++k)
      counts[k] =
        std::max(1u, static_cast<unsigned int>(std::floor(box_lengths[2 * k] / (2. * radius))));
    return counts;
  }

  template <int dim>
  double SdpdSystem<dim>::rough_separation(const RigidBody<dim> &body,
                                           const unsigned int    side,
                                           const unsigned int    ix,
                                           const unsigned int    iz,
                                           const double          plane,
                                           Vector3              &separation) const
  {
    const double centre[3] = {
      rough_shift[side] + (ix + 0.5) * rough_spacing[0], plane, (iz + 0.5) * rough_spacing[1]};
    double r2 = 0.;
    for (unsigned int d = 0; d < dim; ++d)
      {
        double r = body.centre[d] - centre[d];
        if (d != 1) // periodic along x and z
          r -= settings.box_lengths[d] * std::round(r / settings.box_lengths[d]);
        separation[d] = r;
        r2 += r * r;
      }
    return r2;
  }

  template <int dim>
  void SdpdSystem<dim>::rough_plane_forces(double &pushed, double &dragged)
  {
    // the contact law against frozen spheres of infinite mass centred on
    // the planes, moving with them (the imposed shear flow along x, the
    // barostat's speed along y) and not spinning
    const double middle          = 0.5 * settings.box_lengths[1],
                 radius          = settings.permeable_planes.roughness_radius;
    const unsigned int per_plane = rough_count[0] * rough_count[1];
    for (unsigned int b = 0; b < bodies.size(); ++b)
      {
        const auto &body     = bodies[b];
        body_plane_force[b]  = Vector3{};
        body_plane_torque[b] = Vector3{};
        const double reach   = body.radius + radius;
        for (unsigned int k = 0; k < 2; ++k) // the lower plane, the upper one
          {
            const double side = k ? 1. : -1., plane = middle + side * 0.5 * plane_gap_now;
            // a centre on the far side of its plane has passed the spheres:
            // reported as an overlap larger than any allowed
            const double distance = side * (plane - body.centre[1]);
            if (distance < 0.)
              {
                const double through = 0.5 + std::min(-distance, body.radius) / (2. * body.radius);
                if (through > plane_overlap)
                  plane_overlap = through, plane_overlap_body = b;
              }
            ContactHistory *history = &rough_histories[(b * 2 + k) * per_plane];
            if (std::abs(distance) >= reach)
              {
                for (unsigned int q = 0; q < per_plane; ++q)
                  history[q] = ContactHistory{}; // no contact: the springs go
                continue;
              }
            const Vector3 velocity_sphere = plane_velocity(side), no_spin{};
            Vector3       velocity_body{};
            for (unsigned int d = 0; d < dim; ++d)
              velocity_body[d] = body.velocity[d];
            for (unsigned int ix = 0; ix < rough_count[0]; ++ix)
              for (unsigned int iz = 0; iz < rough_count[1]; ++iz)
                {
                  ContactHistory &h = history[ix * rough_count[1] + iz];
                  Vector3         separation{};
                  const double    d2 = rough_separation(body, k, ix, iz, plane, separation);
                  if (d2 >= reach * reach)
                    {
                      h = ContactHistory{};
                      continue;
                    }
                  const ContactForce f = contact_force(settings.contact_law,
                                                       separation,
                                                       body.radius,
                                                       radius,
                                                       velocity_body,
                                                       velocity_sphere,
                                                       body.angular_velocity,
                                                       no_spin,
                                                       body.mass,
                                                       settings.time_step,
                                                       h);
                  for (unsigned int d = 0; d < 3; ++d)
                    body_plane_force[b][d] += f.force[d], body_plane_torque[b][d] += f.torque_i[d];
                  pushed -= side * f.force[1];
                  dragged += side * f.force[0];
                  const double overlap = f.overlap / (2. * std::min(body.radius, radius));
                  if (overlap > plane_overlap)
                    plane_overlap = overlap, plane_overlap_body = b;
                }
          }
      }
  }

  template <int dim>
  bool SdpdSystem<dim>::inside_rough_sphere(const double      *point,
                                            const unsigned int side,
                                            const double       height) const
  {
    // the spheres' spacing is at least their diameter: only the nearest
    // one along x (and z) can hold the point
    double r2 = height * height;
    for (unsigned int d = 0; d < dim; d += 2)
      {
        const unsigned int k      = d / 2;
        const double       offset = point[d] - (d == 0 ? rough_shift[side] : 0.);
        double r = offset - (std::floor(offset / rough_spacing[k]) + 0.5) * rough_spacing[k];
        r2 += r * r;
      }
    return r2 <
           settings.permeable_planes.roughness_radius * settings.permeable_planes.roughness_radius;
  }

  template <int dim>
  double SdpdSystem<dim>::outside_shear_rate(const double margin) const
  {
    // the fluid below the lower plane and, shifted down by L_y with the
    // Lees-Edwards velocity jump, the fluid above the upper one: one
    // continuous Couette flow across y = 0
    const double ly = settings.box_lengths[1], middle = 0.5 * ly,
                 half = 0.5 * plane_gap_now + margin;
    SlopeFit fit;
    for (unsigned int i = 0; i < n_fluid; ++i)
      {
        double y = position[dim * i + 1];
        double u = velocity[dim * i];
        if (std::abs(y - middle) <= half)
          continue;
        if (y > middle)
          y -= ly, u -= settings.shear_rate * ly;
        fit.add(y, u);
      }
    return fit.slope();
  }

  template <int dim>
  double SdpdSystem<dim>::layer_solid_fraction() const
  {
    if (!settings.permeable_planes.enabled)
      return solid_fraction();
    double box = 1.;
    for (unsigned int d = 0; d < dim; ++d)
      box *= settings.box_lengths[d];
    std::size_t members = 0;
    for (const auto &b : bodies)
      members += b.members.size();
    return members * (box / n_fluid) / (box / settings.box_lengths[1] * plane_gap_now);
  }

  template <int dim>
  std::array<double, 2> SdpdSystem<dim>::layer_core(const double fraction) const
  {
    const double middle = 0.5 * settings.box_lengths[1],
                 half =
                   0.5 * fraction *
                   (settings.permeable_planes.enabled ? plane_gap_now : settings.box_lengths[1]);
    SlopeFit fit;
    double   members = 0.;
    for (unsigned int i = 0; i < n_fluid; ++i)
      {
        const double y = position[dim * i + 1] - middle;
        if (std::abs(y) >= half)
          continue;
        members += body_of[i] >= 0;
        fit.add(y, velocity[dim * i]);
      }
    return {{fit.count > 0 ? members / fit.count : 0., fit.slope()}};
  }

  template <int dim>
  void SdpdSystem<dim>::body_separation(const RigidBody<dim> &A,
                                        const RigidBody<dim> &B,
                                        const double          offset,
                                        const double          jump,
                                        double               *r,
                                        double               *v) const
  {
    internal::separation<dim>(A.centre.data(),
                              B.centre.data(),
                              A.velocity.data(),
                              B.velocity.data(),
                              settings.box_lengths,
                              offset,
                              jump,
                              r,
                              v,
                              !settings.walls);
  }

  template <int dim>
  void SdpdSystem<dim>::compute_body_magnetic()
  {
    const auto &magnetic = settings.magnetic;
    if (!magnetic.enabled || bodies.size() < 2)
      {
        body_magnetic_force.clear();
        return;
      }
    const unsigned int n_b = bodies.size();
    body_magnetic_force.assign(n_b, Vector3{});
    const double  offset = shear_offset(), jump = settings.shear_rate * settings.box_lengths[1];
    const Vector3 b = magnetic.direction(time());
    const double  cutoff2 =
      magnetic.cutoff > 0. ? magnetic.cutoff * magnetic.cutoff : std::numeric_limits<double>::max();
    // every pair once, in a fixed order, at its minimum image
    for (unsigned int i = 0; i < n_b; ++i)
      for (unsigned int j = i + 1; j < n_b; ++j)
        {
          const auto &A = bodies[i], &B = bodies[j];
          double      r[dim], v[dim];
          body_separation(A, B, offset, jump, r, v);
          Vector3 separation{};
          double  r2 = 0.;
          for (unsigned int d = 0; d < dim; ++d)
            separation[d] = r[d], r2 += r[d] * r[d];
          if (r2 >= cutoff2)
            continue;
          Vector3 m_i{}, m_j{};
          for (unsigned int d = 0; d < 3; ++d)
            m_i[d] = magnetic.moment(A.radius) * b[d], m_j[d] = magnetic.moment(B.radius) * b[d];
          const Vector3 f = dipole_pair_force(m_i, m_j, separation, magnetic.permeability);
          for (unsigned int d = 0; d < 3; ++d)
            body_magnetic_force[i][d] += f[d], body_magnetic_force[j][d] -= f[d];
        }
  }

  template <int dim>
  void SdpdSystem<dim>::set_magnetic_particles(const std::vector<unsigned int> &indices,
                                               const double                     radius)
  {
    for (const unsigned int i : indices)
      if (i >= n_fluid || body_of[i] >= 0)
        throw std::invalid_argument("SdpdSystem::set_magnetic_particles: particle " +
                                    std::to_string(i) + " is not a fluid particle");
    if (!(radius > 0.))
      throw std::invalid_argument("SdpdSystem::set_magnetic_particles: the radius must be > 0");
    magnetic_members = indices;
    magnetic_radius  = radius;
    magnetic_histories.assign(indices.size() * indices.size(), ContactHistory{});
    add_magnetic_particle_forces();
  }

  template <int dim>
  void SdpdSystem<dim>::add_magnetic_particle_forces()
  {
    magnetic_overlap        = 0.;
    const std::size_t count = magnetic_members.size();
    if (!settings.magnetic.enabled || count < 2)
      return;
    const auto   &magnetic = settings.magnetic;
    const double  offset = shear_offset(), jump = settings.shear_rate * settings.box_lengths[1];
    const Vector3 b      = magnetic.direction(time());
    const double  moment = magnetic.moment(magnetic_radius);
    const Vector3 m{{moment * b[0], moment * b[1], moment * b[2]}};
    const double  cutoff2 =
      magnetic.cutoff > 0. ? magnetic.cutoff * magnetic.cutoff : std::numeric_limits<double>::max();
    const Vector3 no_spin{};
    // every pair once, in a fixed order, at its minimum image
    for (std::size_t a = 0; a < count; ++a)
      for (std::size_t c = a + 1; c < count; ++c)
        {
          const unsigned int i = magnetic_members[a], j = magnetic_members[c];
          double             r[dim], v[dim];
          const double       r2 = pair_separation(i, j, offset, jump, r, v);
          Vector3            separation{}, relative{};
          for (unsigned int d = 0; d < dim; ++d)
            separation[d] = r[d], relative[d] = v[d];
          Vector3 f{};
          if (r2 < cutoff2)
            f = dipole_pair_force(m, m, separation, magnetic.permeability);
          ContactHistory &history = magnetic_histories[a * count + c];
          if (settings.body_contacts && r2 < 4. * magnetic_radius * magnetic_radius)
            {
              const ContactForce contact = contact_force(settings.contact_law,
                                                         separation,
                                                         magnetic_radius,
                                                         magnetic_radius,
                                                         relative,
                                                         Vector3{},
                                                         no_spin,
                                                         no_spin,
                                                         0.5 * mass,
                                                         settings.time_step,
                                                         history);
              for (unsigned int d = 0; d < 3; ++d)
                f[d] += contact.force[d];
              const double overlap = contact.overlap / (2. * magnetic_radius);
              if (overlap > magnetic_overlap)
                magnetic_overlap = overlap, magnetic_overlap_pair = {{i, j}};
            }
          else
            history = ContactHistory{}; // no contact: the spring goes
          for (unsigned int d = 0; d < dim; ++d)
            force[dim * i + d] += f[d], force[dim * j + d] -= f[d];
        }
  }

  template <int dim>
  std::array<std::array<double, dim>, dim> SdpdSystem<dim>::contact_pressure() const
  {
    return box_average(contact_virial);
  }

  template <int dim>
  std::array<std::array<double, dim>, dim> SdpdSystem<dim>::lubrication_pressure() const
  {
    return box_average(lubrication_virial);
  }

  template <int dim>
  std::array<std::array<double, dim>, dim>
  SdpdSystem<dim>::box_average(const std::array<double, dim * dim> &sum) const
  {
    double volume = 1.;
    for (unsigned int d = 0; d < dim; ++d)
      volume *= settings.box_lengths[d];
    std::array<std::array<double, dim>, dim> P{};
    for (unsigned int p = 0; p < dim; ++p)
      for (unsigned int q = 0; q < dim; ++q)
        P[p][q] = sum[p * dim + q] / volume;
    return P;
  }

  template <int dim>
  void SdpdSystem<dim>::wrap_body(RigidBody<dim> &body)
  {
    body.velocity[0] += wrap_position(body.centre.data());
  }

  template <int dim>
  void SdpdSystem<dim>::place_body_members(RigidBody<dim> &body)
  {
    // members at centre + R o, each wrapped into the box like a fluid
    // particle (a Lees-Edwards image carries the velocity jump)
    for (std::size_t k = 0; k < body.members.size(); ++k)
      {
        const unsigned int i   = body.members[k];
        const Vector3      arm = body.arm(k);
        double            *x   = &position[dim * i];
        for (unsigned int d = 0; d < dim; ++d)
          {
            x[d]                       = body.centre[d] + arm[d];
            centre_offset[dim * i + d] = arm[d];
          }
        member_jump[i] = wrap_position(x);
      }
    set_member_velocities(body);
  }

  template <int dim>
  void SdpdSystem<dim>::set_member_velocities(const RigidBody<dim> &body)
  {
    const Vector3 &w = body.angular_velocity;
    for (std::size_t k = 0; k < body.members.size(); ++k)
      {
        const unsigned int i  = body.members[k];
        const double      *r  = &centre_offset[dim * i];
        double             rz = dim == 3 ? r[dim - 1] : 0.;
        // v = V + omega x r
        const double spin[3] = {
          w[1] * rz - w[2] * r[1], w[2] * r[0] - w[0] * rz, w[0] * r[1] - w[1] * r[0]};
        for (unsigned int d = 0; d < dim; ++d)
          velocity[dim * i + d] = body.velocity[d] + spin[d];
        velocity[dim * i] += member_jump[i];
      }
  }

  template <int dim>
  void SdpdSystem<dim>::kick_bodies(const double dt)
  {
    // force and torque from the members' forces, then the members'
    // velocities from the body's (the velocity-Verlet half kick)
    for (auto &body : bodies)
      {
        if (body.frozen)
          {
            set_member_velocities(body); // at rest, whatever pushes it
            continue;
          }
        Vector3 total{}, torque{};
        for (std::size_t k = 0; k < body.members.size(); ++k)
          {
            const unsigned int i = body.members[k];
            const double      *r = &centre_offset[dim * i];
            Vector3            f{};
            for (unsigned int d = 0; d < dim; ++d)
              f[d] = force[dim * i + d], total[d] += f[d];
            const double rz = dim == 3 ? r[dim - 1] : 0.;
            torque[0] += r[1] * f[2] - rz * f[1];
            torque[1] += rz * f[0] - r[0] * f[2];
            torque[2] += r[0] * f[1] - r[1] * f[0];
          }
        if (settings.body_contacts)
          {
            const std::size_t b = &body - bodies.data();
            for (unsigned int d = 0; d < 3; ++d)
              total[d] += body_contact_force[b][d], torque[d] += body_contact_torque[b][d];
          }
        if (!body_magnetic_force.empty())
          {
            const std::size_t b = &body - bodies.data();
            for (unsigned int d = 0; d < 3; ++d)
              total[d] += body_magnetic_force[b][d];
          }
        if (settings.permeable_planes.enabled)
          {
            const std::size_t b = &body - bodies.data();
            for (unsigned int d = 0; d < 3; ++d)
              total[d] += body_plane_force[b][d], torque[d] += body_plane_torque[b][d];
          }
        if (settings.body_density_ratio != 1.)
          {
            // the members carry the body force of their own mass; the
            // rest of the body's (at its centre: no torque)
            const double extra = body.mass - mass * body.members.size();
            total[0] += extra * settings.body_force;
            total[1] += extra * settings.body_force_y;
          }
        for (unsigned int d = 0; d < dim; ++d)
          body.velocity[d] += dt * total[d] / body.mass;
        for (unsigned int d = 0; d < 3; ++d)
          body.angular_momentum[d] += dt * torque[d];
        body.update_angular_velocity();
        set_member_velocities(body);
      }
  }

  template <int dim>
  double SdpdSystem<dim>::mean_neighbours() const
  {
    // the pairs within the cut-off of the last density pass, without those
    // inside one rigid body
    double total = 0.;
    for (unsigned int i = 0; i < n_fluid; ++i)
      for (std::size_t k = candidate_start[i]; k < candidate_start[i + 1]; ++k)
        {
          const unsigned int j = candidate_list[k];
          if (pair_kernel[k] == 0.)
            continue;
          // a pair of fluid particles counts for both
          if (body_of[i] < 0 || body_of[i] != body_of[j])
            total += j < n_fluid ? 2. : 1.;
        }
    return total / n_fluid;
  }

  template <int dim>
  std::array<double, dim> SdpdSystem<dim>::total_momentum() const
  {
    std::array<double, dim> p{};
    for (unsigned int i = 0; i < n_fluid; ++i)
      for (unsigned int d = 0; d < dim; ++d)
        p[d] +=
          mass *
          (velocity[dim * i + d] -
           (d == 0 ? settings.shear_rate * (position[dim * i + 1] - 0.5 * settings.box_lengths[1])
                   : 0.));
    // a body's members move with it: their momentum is its velocity times
    // their mass; a denser body carries the rest
    for (const auto &body : bodies)
      for (unsigned int d = 0; d < dim; ++d)
        p[d] +=
          (body.mass - mass * body.members.size()) *
          (body.velocity[d] -
           (d == 0 ? settings.shear_rate * (body.centre[1] - 0.5 * settings.box_lengths[1]) : 0.));
    return p;
  }

  template <int dim>
  std::array<std::array<double, dim>, dim>
  SdpdSystem<dim>::pressure_tensor(const bool kinetic_only) const
  {
    if (!kinetic_only && !virial_kept)
      throw std::logic_error("SdpdSystem::pressure_tensor: the last step did not keep the "
                             "pairs' virial (step(true) keeps it)");
    double volume = 1.;
    for (unsigned int d = 0; d < dim; ++d)
      volume *= settings.box_lengths[d];
    std::array<std::array<double, dim>, dim> P{};
    for (unsigned int i = 0; i < n_fluid; ++i)
      {
        double u[dim];
        for (unsigned int d = 0; d < dim; ++d)
          u[d] = velocity[dim * i + d];
        u[0] -= settings.shear_rate * (position[dim * i + 1] - 0.5 * settings.box_lengths[1]);
        const double m = body_of[i] < 0 ? mass : 0.; // bodies: at their centres below
        for (unsigned int p = 0; p < dim; ++p)
          for (unsigned int q = 0; q < dim; ++q)
            P[p][q] += m * u[p] * u[q] + (kinetic_only ? 0. : virial[dim * dim * i + p * dim + q]);
      }
    if (!kinetic_only)
      for (unsigned int p = 0; p < dim; ++p)
        for (unsigned int q = 0; q < dim; ++q)
          P[p][q] += lubrication_virial[p * dim + q] + contact_virial[p * dim + q];
    for (const auto &body : bodies)
      {
        double u[dim];
        for (unsigned int d = 0; d < dim; ++d)
          u[d] = body.velocity[d];
        u[0] -= settings.shear_rate * (body.centre[1] - 0.5 * settings.box_lengths[1]);
        for (unsigned int p = 0; p < dim; ++p)
          for (unsigned int q = 0; q < dim; ++q)
            P[p][q] += body.mass * u[p] * u[q];
      }
    for (auto &row : P)
      for (auto &entry : row)
        entry /= volume;
    return P;
  }

  template <int dim>
  std::array<double, dim> SdpdSystem<dim>::temperature_ratio() const
  {
    double volume = 1.;
    for (unsigned int d = 0; d < dim; ++d)
      volume *= settings.box_lengths[d];
    const auto              P = pressure_tensor(true);
    std::array<double, dim> ratio{};
    // N - 1 degrees of freedom per component (the total momentum is fixed),
    // a rigid body counting as one translating particle
    double free = n_fluid + bodies.size();
    for (const auto &b : bodies)
      free -= b.members.size();
    for (unsigned int d = 0; d < dim; ++d)
      ratio[d] =
        settings.temperature > 0 ? P[d][d] * volume / ((free - 1.) * settings.temperature) : 0.;
    return ratio;
  }

  double stable_time_step(const SdpdSettings &settings, const unsigned int dim)
  {
    const double h       = settings.cutoff_ratio * settings.spacing;
    const double rho     = settings.equation_of_state.reference_density;
    const double mass    = rho * std::pow(settings.spacing, dim);
    const double thermal = std::sqrt(settings.temperature / mass);
    // the fastest imposed flow: the Lees-Edwards profile at y = 0, L_y, a wall
    const double flow = std::max(std::abs(settings.shear_rate) * 0.5 * settings.box_lengths[1],
                                 std::abs(settings.wall_velocity));
    const double sound =
      0.25 * h / std::max({settings.equation_of_state.sound_speed, thermal, flow});
    // measured (doc/sdpd.md): velocity Verlet loses stability at 0.08 to 0.09
    // h^2 rho / eta (Lucy, cut-off 3), 0.09 to 0.1 (Wendland, cut-off 2)
    const double viscous = 0.06 * h * h * rho / settings.viscosity;
    return std::min(sound, viscous);
  }

  template <int dim>
  double SdpdSystem<dim>::stable_time_step() const
  {
    return particles::stable_time_step(settings, dim);
  }

  template <int dim>
  double SdpdSystem<dim>::force_time_step() const
  {
    double largest = 0.;
    for (unsigned int i = 0; i < n_fluid; ++i)
      {
        double f2 = 0.;
        for (unsigned int d = 0; d < dim; ++d)
          f2 += force[dim * i + d] * force[dim * i + d];
        largest = std::max(largest, f2);
      }
    largest = std::sqrt(largest);
    return largest > 0 ? 0.25 * std::sqrt(kernel.cutoff() * mass / largest)
                       : std::numeric_limits<double>::infinity();
  }

  template <int dim>
  std::string SdpdSystem<dim>::instability() const
  {
    // the largest peculiar speed (relative to the imposed shear profile and
    // the mean velocity): a particle that jumps a whole cut-off in one step
    // has left its neighbourhood unresolved; a runaway passes there long
    // before it overflows (thermal speeds at the sound-speed limit move
    // 0.25 cut-offs per step)
    std::array<double, dim> mean{};
    for (unsigned int i = 0; i < n_fluid; ++i)
      for (unsigned int d = 0; d < dim; ++d)
        mean[d] += velocity[dim * i + d] / n_fluid;
    double       fastest = 0.;
    unsigned int where   = 0;
    for (unsigned int i = 0; i < n_fluid; ++i)
      {
        double u2 = 0.;
        for (unsigned int d = 0; d < dim; ++d)
          {
            double u = velocity[dim * i + d] - mean[d];
            if (d == 0)
              u -= settings.shear_rate * (position[dim * i + 1] - 0.5 * settings.box_lengths[1]);
            u2 += u * u;
          }
        if (!(u2 <= fastest * fastest)) // also NaN
          {
            fastest = std::sqrt(u2), where = i;
            if (!std::isfinite(fastest))
              break;
          }
      }
    const double moved = fastest * settings.time_step / kernel.cutoff();
    if (current_overlap > maximum_overlap)
      {
        // a contact force that blew up: the bodies are interpenetrating
        std::ostringstream m;
        m << "rigid bodies " << overlap_pair[0] << " and " << overlap_pair[1] << " at (";
        for (unsigned int d = 0; d < dim; ++d)
          m << (d ? ", " : "") << bodies[overlap_pair[0]].centre[d];
        m << ") and (";
        for (unsigned int d = 0; d < dim; ++d)
          m << (d ? ", " : "") << bodies[overlap_pair[1]].centre[d];
        m << ") overlap by " << current_overlap << " of the smaller diameter (at most "
          << maximum_overlap
          << " allowed): the contact force blew up; stiffen contact/normal stiffness";
        return m.str();
      }
    if (plane_overlap > maximum_overlap)
      {
        std::ostringstream m;
        m << "rigid body " << plane_overlap_body << " at (";
        for (unsigned int d = 0; d < dim; ++d)
          m << (d ? ", " : "") << bodies[plane_overlap_body].centre[d];
        m << (planes_are_rough() ? ") overlaps a frozen sphere of a rough permeable plane, or "
                                   "crosses the plane, by "
                                 : ") crosses a permeable plane by ")
          << plane_overlap << " of its diameter (at most " << maximum_overlap
          << " allowed): the plane force blew up; stiffen contact/normal stiffness or lower "
             "particle pressure/pressure";
        return m.str();
      }
    if (magnetic_overlap > maximum_overlap)
      {
        std::ostringstream m;
        m << "paramagnetic particles " << magnetic_overlap_pair[0] << " and "
          << magnetic_overlap_pair[1] << " at (";
        for (unsigned int d = 0; d < dim; ++d)
          m << (d ? ", " : "") << position[dim * magnetic_overlap_pair[0] + d];
        m << ") overlap by " << magnetic_overlap << " of their diameter (at most "
          << maximum_overlap << " allowed): stiffen contact/normal stiffness";
        return m.str();
      }
    if (std::isfinite(moved) && moved <= 1.)
      return "";
    std::ostringstream m;
    m << "particle " << where << " at (";
    for (unsigned int d = 0; d < dim; ++d)
      m << (d ? ", " : "") << position[dim * where + d];
    m << ") moves " << moved << " kernel cut-offs per step (peculiar speed " << fastest
      << "; at most 1 allowed)";
    return m.str();
  }

  template <int dim>
  std::string SdpdSystem<dim>::layer_failure() const
  {
    if (!settings.permeable_planes.enabled ||
        plane_gap_now <= settings.box_lengths[1] - kernel.cutoff())
      return "";
    std::ostringstream m;
    m << "the permeable planes are " << plane_gap_now
      << " apart, within a kernel cut-off of the box height " << settings.box_lengths[1]
      << ": the layer of bodies fills the box, the imposed particle pressure "
      << settings.permeable_planes.pressure
      << " does not hold it together; raise particle pressure/pressure or the box height "
         "(particles/box)";
    return m.str();
  }

  template <int dim>
  std::vector<double>
  SdpdSystem<dim>::slab_means(const unsigned int                         bins,
                              const std::function<double(unsigned int)> &value) const
  {
    std::vector<double> sum(bins, 0.), count(bins, 0.);
    const double        ly = settings.box_lengths[1];
    for (unsigned int i = 0; i < n_fluid; ++i)
      {
        const double y = position[dim * i + 1];
        if (y < 0 || y >= ly)
          continue;
        const unsigned int b = std::min(bins - 1, static_cast<unsigned int>(y / ly * bins));
        sum[b] += value(i);
        count[b] += 1.;
      }
    for (unsigned int b = 0; b < bins; ++b)
      sum[b] = count[b] > 0 ? sum[b] / count[b] : 0.;
    return sum;
  }

  template <int dim>
  std::vector<double> SdpdSystem<dim>::velocity_profile(const unsigned int bins) const
  {
    return slab_means(bins, [this](const unsigned int i) { return velocity[dim * i]; });
  }

  template <int dim>
  std::vector<double> SdpdSystem<dim>::solid_fraction_profile(const unsigned int bins) const
  {
    return slab_means(bins, [this](const unsigned int i) {
      return body_of[i] >= 0 && !bodies[body_of[i]].frozen ? 1. : 0.;
    });
  }

  template <int dim>
  template <typename Self, typename Archive>
  void SdpdSystem<dim>::transfer_state(Self &self, const Archive &archive)
  {
    // the sizes first: a checkpoint of another scene is refused
    std::uint64_t particles = self.n, n_bodies = self.bodies.size();
    archive(particles, n_bodies);
    if (particles != self.n || n_bodies != self.bodies.size())
      throw std::runtime_error("checkpoint: " + std::to_string(particles) + " particles and " +
                               std::to_string(n_bodies) + " rigid bodies, the scene has " +
                               std::to_string(self.n) + " and " +
                               std::to_string(self.bodies.size()));
    archive(self.displacement, self.body_travel, self.built_step, self.builds);
    archive(self.step_count,
            self.position,
            self.velocity,
            self.force,
            self.density,
            self.pressure,
            self.inverse_density,
            self.virial,
            self.centre_offset,
            self.member_jump,
            self.lubrication_virial,
            self.last_smallest_gap,
            self.contact_histories,
            self.body_contact_force,
            self.body_contact_torque,
            self.contact_virial,
            self.current_overlap,
            self.overlap_pair,
            self.contact_count,
            self.sliding_count,
            self.magnetic_members,
            self.magnetic_radius,
            self.magnetic_histories,
            self.magnetic_overlap,
            self.magnetic_overlap_pair,
            self.plane_gap_now,
            self.gap_rate,
            self.plane_pressure_now,
            self.averaged_plane_pressure,
            self.plane_shear_now,
            self.body_plane_force,
            self.body_plane_torque,
            self.plane_histories,
            self.plane_overlap,
            self.plane_overlap_body,
            self.rough_shift,
            self.rough_histories);
    for (auto &b : self.bodies)
      archive(b.centre, b.velocity, b.angular_momentum, b.angular_velocity, b.rotation);
  }

  template <int dim>
  void SdpdSystem<dim>::save(std::ostream &out) const
  {
    transfer_state(*this, binary::Writer{out});
  }

  template <int dim>
  void SdpdSystem<dim>::load(std::istream &in)
  {
    transfer_state(*this, binary::Reader{in});
    // listed again from the loaded positions (the same pairs in the same
    // order as the run that wrote the checkpoint: its density comes back
    // bit for bit)
    // the displacements since the last build come back with the state, so
    // the next builds fall at the steps of the run that wrote it
    build_candidates(false);
    compute_density();
    compute_matrix_viscosity();
    compute_body_magnetic();
  }

  template class SdpdSystem<2>;
  template class SdpdSystem<3>;
} // namespace micropolar::particles
