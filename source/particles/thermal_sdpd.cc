#include <micropolar/core/binary_io.h>
#include <micropolar/particles/sdpd.h>
#include <micropolar/particles/thermal_sdpd.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace micropolar::particles
{
  double ThermalEquationOfState::mechanical_energy(const double V) const
  {
    if (type == Type::ideal_gas)
      return 0.;
    // Phi(V) = -int P dV with P = p_b + c^2 (m/V - rho0), zero at V_ref
    const double c2 = sound_speed * sound_speed;
    return -(background_pressure - c2 * reference_density) * (V - reference_volume) -
           c2 * mass * std::log(V / reference_volume);
  }

  double ThermalEquationOfState::temperature(const double C, const double S, const double V) const
  {
    if (type == Type::ideal_gas)
      return reference_temperature *
             std::exp((S - gas_constant * std::log(V / reference_volume)) / C);
    return reference_temperature * std::exp(S / C);
  }

  double ThermalEquationOfState::pressure(const double C, const double S, const double V) const
  {
    if (type == Type::ideal_gas)
      return gas_constant * temperature(C, S, V) / V;
    return background_pressure + sound_speed * sound_speed * (mass / V - reference_density);
  }

  double ThermalEquationOfState::energy(const double C, const double S, const double V) const
  {
    return mechanical_energy(V) + C * temperature(C, S, V);
  }

  double ThermalEquationOfState::entropy(const double C, const double E, const double V) const
  {
    const double thermal = E - mechanical_energy(V);
    if (!(thermal > 0.))
      return std::numeric_limits<double>::quiet_NaN();
    const double S = C * std::log(thermal / (C * reference_temperature));
    if (type == Type::ideal_gas)
      return S + gas_constant * std::log(V / reference_volume);
    return S;
  }

  double
  ThermalEquationOfState::sound_speed_at(const double C, const double S, const double V) const
  {
    if (type == Type::liquid)
      return sound_speed;
    // P = R T / V with T ~ V^(-R/C) at fixed S: dP/drho = (1 + R/C) P V / m
    return std::sqrt((1. + gas_constant / C) * pressure(C, S, V) * V / mass);
  }

  template <int dim>
  ThermalSdpdSystem<dim>::ThermalSdpdSystem(const ThermalSdpdSettings &s)
      : settings(s)
      , kernel(s.kernel, s.cutoff_ratio * s.spacing)
      , random(s.seed)
  {
    mass = s.equation_of_state.mass;
    if (s.walls)
      wall_thickness = std::ceil(kernel.cutoff() / s.spacing - 1e-12) * s.spacing;
    for (unsigned int d = 0; d < dim; ++d)
      {
        const double length = s.box_lengths[d] + (d == 1 ? 2. * wall_thickness : 0.);
        n_cells[d]          = static_cast<unsigned int>(std::floor(length / kernel.cutoff()));
        if (n_cells[d] < 3)
          throw std::invalid_argument("the box must be at least three kernel cut-offs long in "
                                      "every direction");
        cell_size[d] = length / n_cells[d];
      }
  }

  template <int dim>
  void ThermalSdpdSystem<dim>::initialize_lattice(
    const std::function<double(const double *)>         &temperature,
    const std::function<double(const double *)>         &capacity,
    const std::function<void(const double *, double *)> &initial_velocity)
  {
    std::array<unsigned int, dim> counts{};
    n_fluid = 1;
    for (unsigned int d = 0; d < dim; ++d)
      {
        counts[d] =
          static_cast<unsigned int>(std::lround(settings.box_lengths[d] / settings.spacing));
        n_fluid *= counts[d];
      }
    const unsigned int layers =
      static_cast<unsigned int>(std::lround(wall_thickness / settings.spacing));
    const unsigned int per_layer = n_fluid / counts[1];
    n                            = n_fluid + 2 * layers * per_layer;
    position.assign(dim * n, 0.);
    velocity.assign(dim * n, 0.);
    conservative_force.assign(dim * n_fluid, 0.);
    entropy.assign(n_fluid, 0.);
    density.assign(n, 0.);
    heat_capacity.assign(n_fluid, 0.);
    temperature_of.assign(n, 0.);
    pressure_over_d2.assign(n, 0.);
    energy_of.assign(n_fluid, 0.);
    for (unsigned int i = 0; i < n; ++i)
      {
        // fluid particles fill the box; wall layers below y = 0, then above y = L_y
        const bool         wall  = i >= n_fluid;
        const unsigned int k     = wall ? i - n_fluid : i;
        const unsigned int layer = wall ? k / per_layer : 0;
        unsigned int       rest  = wall ? k % per_layer : k;
        for (unsigned int d = 0; d < dim; ++d)
          {
            if (wall && d == 1)
              {
                position[dim * i + 1] =
                  layer >= layers
                    ? settings.box_lengths[1] + (layer - layers + 0.5) * settings.spacing
                    : -(layer + 0.5) * settings.spacing;
                continue;
              }
            position[dim * i + d] = (rest % counts[d] + 0.5) * settings.box_lengths[d] / counts[d];
            rest /= counts[d];
          }
      }
    for (unsigned int i = 0; i < n_fluid; ++i)
      {
        const double *x   = &position[dim * i];
        heat_capacity[i]  = capacity(x);
        temperature_of[i] = temperature(x);
        if (!(heat_capacity[i] > 0.) || !(temperature_of[i] > 0.))
          throw std::invalid_argument(
            "a particle's heat capacity and temperature must be positive");
        if (initial_velocity)
          initial_velocity(x, &velocity[dim * i]);
      }
    const double kB = settings.boltzmann_constant;
    if (kB > 0.)
      {
        // thermal velocities at each particle's temperature, zero total momentum
        std::array<double, dim> mean{};
        for (unsigned int i = 0; i < n_fluid; ++i)
          for (unsigned int d = 0; d < dim; ++d)
            {
              const double u = std::sqrt(kB * temperature_of[i] / mass) *
                               random.normal(~std::uint64_t(0), i, 0, d);
              velocity[dim * i + d] += u;
              mean[d] += u / n_fluid;
            }
        for (unsigned int i = 0; i < n_fluid; ++i)
          for (unsigned int d = 0; d < dim; ++d)
            velocity[dim * i + d] -= mean[d];
      }
    for (unsigned int i = n_fluid; i < n; ++i)
      temperature_of[i] = wall_temperature(i);
    step_count    = 0;
    wall_heat_sum = {};
    build_pairs();
    // the entropies of the initial temperatures at the lattice's volumes
    const auto &eos = settings.equation_of_state;
    for (unsigned int i = 0; i < n_fluid; ++i)
      {
        const double V = 1. / density[i];
        entropy[i]     = eos.entropy(
          heat_capacity[i], eos.mechanical_energy(V) + heat_capacity[i] * temperature_of[i], V);
      }
    compute_state();
    compute_conservative_forces();
  }

  template <int dim>
  double ThermalSdpdSystem<dim>::wall_temperature(const unsigned int j) const
  {
    return position[dim * j + 1] < 0. ? settings.lower_wall_temperature
                                      : settings.upper_wall_temperature;
  }

  template <int dim>
  void ThermalSdpdSystem<dim>::build_pairs()
  {
    // cell lists over the box (and the walls), then every fluid particle's
    // neighbours within the cut-off in the order of the cells around it
    unsigned int total = 1;
    for (unsigned int d = 0; d < dim; ++d)
      total *= n_cells[d];
    const double origin_y = -wall_thickness;
    auto         cell_of  = [&](const double *x, std::array<int, dim> &c) {
      for (unsigned int d = 0; d < dim; ++d)
        {
          const double y    = x[d] - (d == 1 ? origin_y : 0.);
          const double cell = std::isfinite(y) ? std::max(y, 0.) / cell_size[d] : 0.;
          c[d]              = static_cast<int>(std::min<double>(n_cells[d] - 1, cell));
        }
    };
    auto index_of = [&](const std::array<int, dim> &c) {
      unsigned int index = 0, stride = 1;
      for (unsigned int d = 0; d < dim; ++d)
        index += c[d] * stride, stride *= n_cells[d];
      return index;
    };
    std::vector<unsigned int> cell_index(n);
    cell_start.assign(total + 1, 0);
    for (unsigned int i = 0; i < n; ++i)
      {
        std::array<int, dim> c;
        cell_of(&position[dim * i], c);
        cell_index[i] = index_of(c);
        ++cell_start[cell_index[i] + 1];
      }
    std::partial_sum(cell_start.begin(), cell_start.end(), cell_start.begin());
    cell_particles.resize(n);
    std::vector<unsigned int> fill(cell_start.begin(), cell_start.end() - 1);
    for (unsigned int i = 0; i < n; ++i)
      cell_particles[fill[cell_index[i]]++] = i;

    const double h2       = kernel.cutoff() * kernel.cutoff();
    const bool   periodic = !settings.walls;
    // calls f(j, r, r2) for every neighbour j != i within the cut-off
    auto visit = [&](const unsigned int i, auto &&f) {
      std::array<int, dim> own;
      cell_of(&position[dim * i], own);
      const unsigned int around = dim == 2 ? 9 : 27;
      for (unsigned int m = 0; m < around; ++m)
        {
          std::array<int, dim> c;
          unsigned int         rest = m;
          bool                 skip = false;
          for (unsigned int d = 0; d < dim; ++d)
            {
              c[d] = own[d] + int(rest % 3) - 1;
              rest /= 3;
              const int count = n_cells[d];
              if (c[d] < 0 || c[d] >= count)
                {
                  if (d == 1 && !periodic)
                    skip = true;
                  c[d] = (c[d] + count) % count;
                }
            }
          if (skip)
            continue;
          const unsigned int cell = index_of(c);
          for (unsigned int k = cell_start[cell]; k < cell_start[cell + 1]; ++k)
            {
              const unsigned int j = cell_particles[k];
              if (j == i)
                continue;
              double r[dim], v[dim];
              internal::separation<dim>(&position[dim * i],
                                        &position[dim * j],
                                        &velocity[dim * i],
                                        &velocity[dim * j],
                                        settings.box_lengths,
                                        0.,
                                        0.,
                                        r,
                                        v,
                                        periodic);
              double r2 = 0.;
              for (unsigned int d = 0; d < dim; ++d)
                r2 += r[d] * r[d];
              if (r2 < h2)
                f(j, r, r2);
            }
        }
    };
    std::vector<unsigned int> count(n_fluid);
#pragma omp parallel for schedule(static) num_threads(settings.threads)
    for (unsigned int i = 0; i < n_fluid; ++i)
      {
        unsigned int c = 0;
        visit(i, [&](unsigned int, const double *, double) { ++c; });
        count[i] = c;
      }
    pair_start.assign(n_fluid + 1, 0);
    for (unsigned int i = 0; i < n_fluid; ++i)
      pair_start[i + 1] = pair_start[i] + count[i];
    partner.resize(pair_start.back());
    pair_r.resize(dim * pair_start.back());
    pair_F.resize(pair_start.back());
    // the densities in the same pass: a wall particle takes the density of
    // the fluid particle it meets, so the fluid's own sum includes the walls
    const double self = kernel.value(0.);
#pragma omp parallel for schedule(static) num_threads(settings.threads)
    for (unsigned int i = 0; i < n_fluid; ++i)
      {
        std::size_t k   = pair_start[i];
        double      sum = self;
        visit(i, [&](const unsigned int j, const double *r, const double r2) {
          const double distance = std::sqrt(r2);
          partner[k]            = j;
          for (unsigned int d = 0; d < dim; ++d)
            pair_r[dim * k + d] = r[d];
          pair_F[k] = kernel.gradient_factor(distance);
          sum += kernel.value(distance);
          ++k;
        });
        density[i] = sum;
      }
  }

  template <int dim>
  void ThermalSdpdSystem<dim>::compute_state()
  {
    const auto &eos = settings.equation_of_state;
#pragma omp parallel for schedule(static) num_threads(settings.threads)
    for (unsigned int i = 0; i < n_fluid; ++i)
      {
        const double V    = 1. / density[i];
        temperature_of[i] = eos.temperature(heat_capacity[i], entropy[i], V);
        pressure_over_d2[i] =
          eos.pressure(heat_capacity[i], entropy[i], V) / (density[i] * density[i]);
        energy_of[i] = eos.energy(heat_capacity[i], entropy[i], V);
      }
  }

  template <int dim>
  void ThermalSdpdSystem<dim>::compute_conservative_forces()
  {
    // sum_j (P_i/d_i^2 + P_j/d_j^2) F_ij r_ij; a wall particle takes the
    // pressure of the fluid particle it meets
#pragma omp parallel for schedule(static) num_threads(settings.threads)
    for (unsigned int i = 0; i < n_fluid; ++i)
      {
        double f[dim] = {};
        for (std::size_t k = pair_start[i]; k < pair_start[i + 1]; ++k)
          {
            const unsigned int j = partner[k];
            const double       c =
              (pressure_over_d2[i] + (j < n_fluid ? pressure_over_d2[j] : pressure_over_d2[i])) *
              pair_F[k];
            for (unsigned int d = 0; d < dim; ++d)
              f[d] += c * pair_r[dim * k + d];
          }
        for (unsigned int d = 0; d < dim; ++d)
          conservative_force[dim * i + d] = f[d];
      }
  }

  template <int dim>
  void ThermalSdpdSystem<dim>::exchange(const double dt)
  {
    // every pair's momentum and energy exchange over dt at the current
    // positions, velocities and temperatures; each particle sums its own
    // pairs (the pair's numbers are symmetric in i and j, bit for bit, so
    // the momentum and energy one gains the other loses)
    const double        D = dim, eta = settings.viscosity, kappa = settings.conductivity;
    const double        kB      = settings.boltzmann_constant;
    const double        a       = eta * (D + 2.) / D;
    const double        b       = eta * (D + 2.) * (D - 2.) / D;
    const double        noise_b = 2. * eta * (D + 2.) * (D - 2.) * (D - 1.) / D;
    std::vector<double> impulse(dim * n_fluid), heat(n_fluid);
    std::vector<double> to_walls(settings.walls ? 2 * n_fluid : 0); // each particle's share
#pragma omp parallel for schedule(static) num_threads(settings.threads)
    for (unsigned int i = 0; i < n_fluid; ++i)
      {
        double       p[dim] = {}, q = 0.;
        const double Ti = temperature_of[i], Ci = heat_capacity[i];
        for (std::size_t k = pair_start[i]; k < pair_start[i + 1]; ++k)
          {
            const unsigned int j     = partner[k];
            const bool         wall  = j >= n_fluid;
            const double       Tj    = temperature_of[j];
            const double       gamma = pair_F[k] / (density[i] * density[wall ? i : j]);
            const double      *r     = &pair_r[dim * k];
            double             r2 = 0., e[dim], vij[dim], ev = 0.;
            for (unsigned int d = 0; d < dim; ++d)
              r2 += r[d] * r[d];
            const double distance = std::sqrt(r2);
            for (unsigned int d = 0; d < dim; ++d)
              {
                e[d]   = r[d] / distance;
                vij[d] = velocity[dim * i + d] - velocity[dim * j + d];
                ev += e[d] * vij[d];
              }
            const std::uint64_t key = random.pair_key(step_count, std::min(i, j), std::max(i, j));
            double              dp[dim], traceless[dim] = {}, trace = 0.;
            // the random impulse at the pair's harmonic-mean temperature
            const double Th = 2. * Ti * Tj / (Ti + Tj);
            double       A = 0., B = 0.;
            if (kB > 0.)
              {
                internal::pair_noise<dim>(key, e, dt, traceless, trace);
                A = std::sqrt(4. * kB * Th * a * gamma);
                B = dim == 2 ? 0. : std::sqrt(noise_b * kB * Th * gamma);
              }
            double work = 0.;
            for (unsigned int d = 0; d < dim; ++d)
              {
                dp[d] = -gamma * (a * vij[d] + b * e[d] * ev) * dt + A * traceless[d] +
                        B * trace / D * e[d];
                p[d] += dp[d];
                work += dp[d] * vij[d];
              }
            // the kinetic energy the pair's impulse changes, to first
            // order, goes into the internal energies: half to each
            // particle, all of it to the fluid particle at a wall (at rest)
            q -= wall ? work : 0.5 * work;
            // conduction, 2 kappa gamma (T_j - T_i), with its noise and
            // the noise's Ito drift k_B dM/dq, M = 2 kappa gamma T_i T_j
            double conduction = 2. * kappa * gamma * (Tj - Ti) * dt;
            if (kB > 0.)
              {
                const double Cj = wall ? std::numeric_limits<double>::infinity() : heat_capacity[j];
                const double sign = i < j ? 1. : -1.;
                conduction += 2. * kB * kappa * gamma * (Tj / Ci - Ti / Cj) * dt +
                              sign * std::sqrt(4. * kB * kappa * gamma * Ti * Tj * dt) *
                                CounterRandom::centred(key, 20);
              }
            q += conduction;
            if (wall)
              to_walls[2 * i + (position[dim * j + 1] < 0. ? 0 : 1)] -= conduction;
          }
        for (unsigned int d = 0; d < dim; ++d)
          impulse[dim * i + d] = p[d];
        heat[i] = q;
      }
    const auto &eos = settings.equation_of_state;
#pragma omp parallel for schedule(static) num_threads(settings.threads)
    for (unsigned int i = 0; i < n_fluid; ++i)
      {
        // the second-order part of the kinetic energy change, |dp_i|^2 / 2m,
        // is the particle's own: total energy is conserved exactly
        double p2 = 0.;
        for (unsigned int d = 0; d < dim; ++d)
          {
            const double dp = impulse[dim * i + d];
            p2 += dp * dp;
            velocity[dim * i + d] += dp / mass;
          }
        const double E = energy_of[i] + heat[i] - 0.5 * p2 / mass;
        entropy[i]     = eos.entropy(heat_capacity[i], E, 1. / density[i]);
      }
    // the walls' heat in the order of the particles (any thread count)
    for (std::size_t k = 0; k < to_walls.size(); ++k)
      wall_heat_sum[k % 2] += to_walls[k];
  }

  template <int dim>
  void ThermalSdpdSystem<dim>::step()
  {
    const double dt = settings.time_step, half = 0.5 * dt / mass;
    // the irreversible exchange at x_n, then velocity Verlet of the
    // reversible part at the new entropies
    exchange(dt);
    compute_state();
    compute_conservative_forces();
    for (unsigned int k = 0; k < dim * n_fluid; ++k)
      velocity[k] += half * conservative_force[k];
    for (unsigned int i = 0; i < n_fluid; ++i)
      {
        double *x = &position[dim * i];
        for (unsigned int d = 0; d < dim; ++d)
          {
            x[d] += dt * velocity[dim * i + d];
            if (d == 1 && settings.walls)
              continue;
            const double l = settings.box_lengths[d];
            x[d] -= l * std::floor(x[d] / l);
            if (x[d] >= l)
              x[d] -= l;
          }
      }
    ++step_count;
    build_pairs();
    compute_state();
    compute_conservative_forces();
    for (unsigned int k = 0; k < dim * n_fluid; ++k)
      velocity[k] += half * conservative_force[k];
  }

  template <int dim>
  double ThermalSdpdSystem<dim>::kinetic_energy() const
  {
    double sum = 0.;
    for (unsigned int k = 0; k < dim * n_fluid; ++k)
      sum += velocity[k] * velocity[k];
    return 0.5 * mass * sum;
  }

  template <int dim>
  double ThermalSdpdSystem<dim>::internal_energy() const
  {
    return std::accumulate(energy_of.begin(), energy_of.end(), 0.);
  }

  template <int dim>
  double ThermalSdpdSystem<dim>::total_entropy() const
  {
    return std::accumulate(entropy.begin(), entropy.end(), 0.);
  }

  template <int dim>
  std::array<double, dim> ThermalSdpdSystem<dim>::total_momentum() const
  {
    std::array<double, dim> p{};
    for (unsigned int i = 0; i < n_fluid; ++i)
      for (unsigned int d = 0; d < dim; ++d)
        p[d] += mass * velocity[dim * i + d];
    return p;
  }

  template <int dim>
  double ThermalSdpdSystem<dim>::kinetic_temperature() const
  {
    const auto p   = total_momentum();
    double     sum = 0.;
    for (unsigned int i = 0; i < n_fluid; ++i)
      for (unsigned int d = 0; d < dim; ++d)
        {
          const double u = velocity[dim * i + d] - p[d] / (mass * n_fluid);
          sum += u * u;
        }
    return mass * sum / (dim * n_fluid * settings.boltzmann_constant);
  }

  template <int dim>
  double ThermalSdpdSystem<dim>::stable_time_step() const
  {
    const auto  &eos   = settings.equation_of_state;
    const double h     = kernel.cutoff();
    double       speed = 0., diffusivity = settings.viscosity / (mass * density[0]);
    for (unsigned int i = 0; i < n_fluid; ++i)
      {
        const double V = 1. / density[i];
        speed          = std::max(speed, eos.sound_speed_at(heat_capacity[i], entropy[i], V));
        if (settings.boltzmann_constant > 0.)
          speed =
            std::max(speed, std::sqrt(settings.boltzmann_constant * temperature_of[i] / mass));
        diffusivity = std::max(diffusivity, settings.viscosity / (mass * density[i]));
        // heat: kappa / (rho c_v), rho c_v = C d
        diffusivity =
          std::max(diffusivity, settings.conductivity / (heat_capacity[i] * density[i]));
      }
    return std::min(0.25 * h / speed, 0.06 * h * h / diffusivity);
  }

  template <int dim>
  std::string ThermalSdpdSystem<dim>::instability() const
  {
    for (unsigned int i = 0; i < n_fluid; ++i)
      {
        bool finite = std::isfinite(entropy[i]) && temperature_of[i] > 0.;
        for (unsigned int d = 0; d < dim; ++d)
          finite =
            finite && std::isfinite(position[dim * i + d]) && std::isfinite(velocity[dim * i + d]);
        if (finite)
          continue;
        std::ostringstream out;
        out << "step " << step_count << " (t = " << time() << "): particle " << i << " at (";
        for (unsigned int d = 0; d < dim; ++d)
          out << (d ? ", " : "") << position[dim * i + d];
        out << ") has "
            << (std::isfinite(entropy[i]) ? "a non-finite position or velocity"
                                          : "no temperature above zero (its internal energy "
                                            "fell to or below the energy of zero temperature)");
        return out.str();
      }
    return {};
  }

  template <int dim>
  void ThermalSdpdSystem<dim>::save(std::ostream &out) const
  {
    binary::write(out, step_count);
    binary::write(out, wall_heat_sum);
    binary::write(out, position);
    binary::write(out, velocity);
    binary::write(out, entropy);
    binary::write(out, heat_capacity);
  }

  template <int dim>
  void ThermalSdpdSystem<dim>::load(std::istream &in)
  {
    const std::size_t positions = position.size(), particles = entropy.size();
    binary::read(in, step_count);
    binary::read(in, wall_heat_sum);
    binary::read(in, position);
    binary::read(in, velocity);
    binary::read(in, entropy);
    binary::read(in, heat_capacity);
    if (position.size() != positions || entropy.size() != particles)
      throw std::runtime_error("checkpoint: the particle count differs from this scene's");
    build_pairs();
    compute_state();
    compute_conservative_forces();
  }

  template class ThermalSdpdSystem<2>;
  template class ThermalSdpdSystem<3>;
} // namespace micropolar::particles
