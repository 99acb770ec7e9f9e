#include <micropolar/core/input_error.h>
#include <micropolar/coupling/particle_snapshots.h>
#include <micropolar/coupling/shear_state_coarse_graining.h>
#include <micropolar/particles/run_support.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

namespace micropolar::coupling
{
  namespace
  {
    /// The lattice points: the product of the coordinates along each axis.
    template <int dim>
    std::vector<dealii::Point<dim>> product(const std::array<std::vector<double>, dim> &axes)
    {
      std::vector<dealii::Point<dim>> points(1);
      for (unsigned int d = 0; d < dim; ++d)
        {
          std::vector<dealii::Point<dim>> next;
          for (const auto &p : points)
            for (const double x : axes[d])
              {
                dealii::Point<dim> q = p;
                q[d]                 = x;
                next.push_back(q);
              }
          points = std::move(next);
        }
      return points;
    }

    /**
     * The stress of @p f at @p point with its kinetic part taken about the
     * mean flow of a Lees-Edwards box, u = (rate (y - middle), 0, 0),
     * instead of about the local velocity V: -sum m (v - u) (x) (v - u) phi =
     * kinetic stress - rho (V - u) (x) (V - u). The time average of this is
     * the kinetic stress of the averaged state; about V, a kernel holding a
     * grain or two leaves out the kernel-scale velocity fluctuations
     * (measured: the stress ratio 0.3 to 2.5 % high from I = 0.05 to 0.4).
     */
    template <int dim>
    dealii::Tensor<2, dim> stress_about_mean_flow(const CoarseGrainedFields<dim> &f,
                                                  const dealii::Point<dim>       &point,
                                                  const double                    rate,
                                                  const double                    middle)
    {
      dealii::Tensor<1, dim> slip = f.velocity;
      slip[0] -= rate * (point[1] - middle);
      return f.stress() - f.density * dealii::outer_product(slip, slip);
    }

    /// The snapshot of the bodies of @p all (the last of its particles)
    /// with the pair forces between them of @p pairs (lubrication,
    /// contacts), renumbered.
    template <int dim>
    ParticleSnapshot<dim> bodies_of(const ParticleSnapshot<dim>                      &all,
                                    const unsigned int                                n_bodies,
                                    const std::vector<const ParticleSnapshot<dim> *> &pairs)
    {
      ParticleSnapshot<dim> b;
      const unsigned int    free = all.position.size() - n_bodies;
      b.position.assign(all.position.begin() + free, all.position.end());
      b.velocity.assign(all.velocity.begin() + free, all.velocity.end());
      b.mass.assign(all.mass.begin() + free, all.mass.end());
      b.angular_momentum.assign(all.angular_momentum.begin() + free, all.angular_momentum.end());
      b.box           = all.box;
      b.periodic      = all.periodic;
      b.shear_offset  = all.shear_offset;
      b.velocity_jump = all.velocity_jump;
      for (const auto *p : pairs)
        for (auto c : p->contacts)
          if (c.i >= free && c.j >= free)
            {
              c.i -= free, c.j -= free;
              b.contacts.push_back(c);
            }
      return b;
    }
  } // namespace

  ShearStateCoarseGraining::ShearStateCoarseGraining(const double       widths,
                                                     const double       diameter,
                                                     const unsigned int stride,
                                                     const unsigned int blocks)
      : widths(widths)
      , diameter(diameter)
      , width(widths * diameter)
      , stride(stride)
      , blocks(blocks)
  {
    AssertThrow(width > 0. && stride >= 1 && blocks >= 2,
                dealii::ExcMessage("a coarse-graining needs a width > 0, a stride >= 1 and at "
                                   "least 2 blocks"));
  }

  void ShearStateCoarseGraining::start()
  {
    sampled_steps = 0;
    points        = 0.;
    solid_fraction.clear();
    shear_stress.clear();
    normal_stress.clear();
    shear_rate.clear();
    body_pressure.clear();
  }

  std::vector<double>
  ShearStateCoarseGraining::lattice(const double low, const double high, const unsigned int count)
  {
    std::vector<double> x(count);
    for (unsigned int k = 0; k < count; ++k)
      x[k] = low + (k + 0.5) * (high - low) / count;
    return x;
  }

  unsigned int ShearStateCoarseGraining::points_over(const double length,
                                                     const double per_width) const
  {
    return std::max(1u, static_cast<unsigned int>(std::ceil(per_width * length / width - 1e-12)));
  }

  template <int dim>
  void ShearStateCoarseGraining::check_fits(const ParticleSnapshot<dim> &snapshot) const
  {
    double longest = 0., shortest = std::numeric_limits<double>::max();
    for (const auto &c : snapshot.contacts)
      longest = std::max(longest, c.branch.norm());
    for (unsigned int d = 0; d < dim; ++d)
      if (snapshot.periodic[d])
        shortest = std::min(shortest, snapshot.box[d]);
    if (shortest < 2. * width + longest)
      throw InputError("calibration/coarse-graining width",
                       std::to_string(widths),
                       "at most " + std::to_string((shortest - longest) / (2. * diameter)) +
                         " particle diameters for this scene (twice the kernel's support and the "
                         "longest branch of a pair force, " +
                         std::to_string(longest) + ", within its shortest periodic length, " +
                         std::to_string(shortest) + ")");
  }

  template <int dim>
  void ShearStateCoarseGraining::sample_grains(const particles::GranularSystem<dim> &system)
  {
    if (sampled_steps++ % stride != 0)
      return;
    const ParticleSnapshot<dim> snapshot = snapshot_of(system);
    check_fits(snapshot);
    std::array<std::vector<double>, dim> axes;
    for (unsigned int d = 0; d < dim; ++d)
      axes[d] = lattice(0., snapshot.box[d], points_over(snapshot.box[d], 2.));
    const auto   at     = product<dim>(axes);
    const auto   fields = CoarseGraining<dim>(width).evaluate(snapshot, at);
    const double rate = system.get_settings().shear_rate, middle = 0.5 * snapshot.box[1];
    double       rho = 0., xy = 0., yy = 0.;
    for (unsigned int k = 0; k < at.size(); ++k)
      {
        const auto &f     = fields[k];
        const auto  sigma = stress_about_mean_flow(f, at[k], rate, middle);
        rho += f.density;
        xy += sigma[0][1];
        yy -= sigma[1][1];
      }
    const double n = fields.size();
    points += n;
    solid_fraction.push_back(rho / n / system.get_settings().grain_density);
    shear_stress.push_back(xy / n);
    normal_stress.push_back(yy / n);
  }

  template <int dim>
  void ShearStateCoarseGraining::sample_suspension(const particles::SdpdSystem<dim> &system)
  {
    if (sampled_steps++ % stride != 0)
      return;
    const particles::SdpdSettings &s = system.get_settings();
    suspension                       = true;
    layer                            = s.permeable_planes.enabled;
    viscosity                        = s.viscosity;
    imposed_shear_rate               = s.shear_rate;
    const auto all                   = snapshot_of(system, SdpdStressPart::all);
    const auto lubrication           = snapshot_of(system, SdpdStressPart::lubrication);
    const auto contacts              = snapshot_of(system, SdpdStressPart::contacts);
    const auto bodies = bodies_of<dim>(all, system.n_bodies(), {&lubrication, &contacts});
    check_fits(all);
    // each body's lattice volume at its centre: the module's solid fraction
    double box_volume = 1.;
    for (unsigned int d = 0; d < dim; ++d)
      box_volume *= s.box_lengths[d];
    ParticleSnapshot<dim> volumes = bodies;
    volumes.contacts.clear();
    for (unsigned int b = 0; b < system.n_bodies(); ++b)
      volumes.mass[b] = system.body(b).members.size() * box_volume / system.n_particles();

    // the lattice: the box, or the layer's core about y = L_y / 2; a
    // spacing of w across x and z (the state is homogeneous there: any
    // points average without bias), of w / 2 across y
    const double height = s.box_lengths[1];
    const double low    = layer ? 0.5 * height - 0.25 * system.plane_gap() : 0.;
    const double high   = layer ? 0.5 * height + 0.25 * system.plane_gap() : height;
    std::array<std::vector<double>, dim> axes;
    for (unsigned int d = 0; d < dim; ++d)
      axes[d] = d == 1 ? lattice(low, high, points_over(high - low, 2.))
                       : lattice(0., s.box_lengths[d], points_over(s.box_lengths[d], 1.));
    const auto                at = product<dim>(axes);
    const CoarseGraining<dim> coarse(width);
    const auto                fields = coarse.evaluate(all, at);
    const auto                parts  = coarse.evaluate(bodies, at);
    const auto                phi    = coarse.evaluate(volumes, at);
    const double              n      = at.size();
    points += n;
    double fraction = 0., xy = 0., yy = 0., pairs = 0., bodies_yy = 0.;
    // the slope of V_x over y: least squares over the points
    double y_mean = 0., u_mean = 0., y_square = 0., yu = 0.;
    for (unsigned int k = 0; k < at.size(); ++k)
      {
        fraction += phi[k].density / n;
        // the box's kinetic stress about its mean flow; the layer's about
        // the local velocity (its mean flow is not known before the end;
        // the fluid's thermal velocities carry no shear stress either way)
        const auto sigma = layer
                             ? fields[k].stress()
                             : stress_about_mean_flow(fields[k], at[k], s.shear_rate, 0.5 * height);
        xy += sigma[0][1] / n;
        yy += fields[k].stress()[1][1] / n;
        bodies_yy -= parts[k].stress()[1][1] / n;
        for (unsigned int d = 0; d < dim; ++d)
          pairs -= parts[k].contact_stress[d][d] / (dim * n);
        const double y = at[k][1], u = fields[k].velocity[0];
        y_mean += y / n, u_mean += u / n, y_square += y * y / n, yu += y * u / n;
      }
    solid_fraction.push_back(fraction);
    shear_stress.push_back(xy);
    if (layer)
      {
        // the particle pressure from the mixture's y momentum: the planes
        // are the only y force between the pure fluid outside (the row at
        // y = 0, farthest from both planes) and the core, so the total
        // normal stress jumps there by their pressure
        axes[1]            = {0.};
        const auto row     = product<dim>(axes);
        const auto outer   = coarse.evaluate(all, row);
        double     outside = 0.;
        for (const auto &f : outer)
          outside += f.stress()[1][1] / outer.size();
        normal_stress.push_back(outside - yy);
        body_pressure.push_back(bodies_yy);
        const double spread = y_square - y_mean * y_mean;
        shear_rate.push_back(spread > 0. ? (yu - y_mean * u_mean) / spread : 0.);
      }
    else
      {
        normal_stress.push_back(pairs);
        shear_rate.push_back(imposed_shear_rate);
      }
  }

  void ShearStateCoarseGraining::sample(const particles::GranularSystem<2> &system)
  {
    sample_grains(system);
  }
  void ShearStateCoarseGraining::sample(const particles::GranularSystem<3> &system)
  {
    sample_grains(system);
  }
  void ShearStateCoarseGraining::sample(const particles::SdpdSystem<2> &system)
  {
    sample_suspension(system);
  }
  void ShearStateCoarseGraining::sample(const particles::SdpdSystem<3> &system)
  {
    sample_suspension(system);
  }

  void ShearStateCoarseGraining::report(Summary &summary) const
  {
    if (solid_fraction.size() < 2 * blocks)
      return;
    namespace run  = particles::run_support;
    const auto set = [&](const std::string &name, const double mean, const double error) {
      summary.set_measure("coarse_grained_" + name, mean);
      summary.set_measure("coarse_grained_" + name + "_block_error", error);
    };
    const auto series = [&](const std::string &name, const std::vector<double> &values) {
      const auto [mean, error] = run::block_average(values, blocks);
      set(name, mean, error);
    };
    summary.set_measure("coarse_graining_width", width);
    summary.set_measure("coarse_grained_samples", solid_fraction.size());
    summary.set_measure("coarse_graining_points", points / solid_fraction.size());
    series("solid_fraction", solid_fraction);
    series("shear_stress", shear_stress);
    const auto ratio =
      [&](const std::string &name, const std::vector<double> &a, const std::vector<double> &b) {
        const auto r = run::ratio_of_means(a, b, blocks);
        set(name, r[0], r[1]);
      };
    if (!suspension)
      {
        series("normal_stress", normal_stress);
        ratio("stress_ratio", shear_stress, normal_stress);
        return;
      }
    series("particle_pressure", normal_stress);
    std::vector<double> viscous_stress(shear_rate); // eta_f gamma_dot
    for (double &x : viscous_stress)
      x *= viscosity;
    if (layer)
      {
        // J and mu at the planes' pressure as the module measures it over
        // every sample (the mixture's balance gives Pi too, but through the
        // difference of two fluid pressures: far noisier); the errors of
        // the two means combined as if independent
        series("shear_rate", shear_rate);
        series("body_pressure", body_pressure);
        if (!summary.has_measure("plane_pressure"))
          return;
        const double pressure       = summary.measure("plane_pressure"),
                     pressure_error = summary.measure("plane_pressure_block_error");
        const auto at_planes = [&](const std::string &name, const std::vector<double> &values) {
          const auto [mean, error] = run::block_average(values, blocks);
          const auto r             = at_plane_pressure({{mean, error}}, pressure, pressure_error);
          set(name, r[0], r[1]);
        };
        at_planes("macroscopic_friction", shear_stress);
        at_planes("viscous_number", viscous_stress);
        return;
      }
    const auto [mean, error] = run::block_average(shear_stress, blocks);
    set("relative_viscosity",
        mean / (viscosity * imposed_shear_rate),
        error / (viscosity * imposed_shear_rate));
    if (run::block_average(normal_stress, blocks).first > 0.)
      {
        ratio("macroscopic_friction", shear_stress, normal_stress);
        ratio("viscous_number", viscous_stress, normal_stress);
      }
  }

  std::array<double, 2> at_plane_pressure(const std::array<double, 2> &mean,
                                          const double                 pressure,
                                          const double                 pressure_error)
  {
    const double ratio = mean[0] / pressure;
    return {{ratio, std::abs(ratio) * std::hypot(mean[1] / mean[0], pressure_error / pressure)}};
  }

  CoarseGrainedMeasures coarse_grained_measures(const Summary &summary, const std::string &suffix)
  {
    const std::string     prefix = "coarse_grained_";
    CoarseGrainedMeasures m;
    const auto            ends_with = [](const std::string &name, const std::string &end) {
      return name.size() >= end.size() &&
             name.compare(name.size() - end.size(), end.size(), end) == 0;
    };
    for (const auto &[name, value] : summary.all_measures())
      if (name.rfind(prefix, 0) == 0 && !ends_with(name, "_block_error") &&
          !ends_with(name, "_standard_error") && summary.has_measure(name + suffix))
        m[name.substr(prefix.size())] = {{value, summary.measure(name + suffix)}};
    return m;
  }

  CoarseGrainedMeasures combine_runs(const std::vector<CoarseGrainedMeasures> &runs)
  {
    if (runs.size() == 1)
      return runs[0];
    CoarseGrainedMeasures m;
    const double          n = runs.size();
    for (const auto &[name, first] : runs[0])
      {
        double sum = 0., square = 0.;
        bool   everywhere = true;
        for (const auto &r : runs)
          if (const auto it = r.find(name); it != r.end())
            sum += it->second[0], square += it->second[0] * it->second[0];
          else
            everywhere = false;
        if (!everywhere)
          continue;
        const double mean = sum / n;
        m[name]           = {{mean, std::sqrt(std::max(square / n - mean * mean, 0.) / (n - 1.))}};
      }
    return m;
  }

  void write_measures(const CoarseGrainedMeasures &measures, Summary &state_file)
  {
    for (const auto &[name, value] : measures)
      {
        state_file.set_measure("coarse_grained_" + name, value[0]);
        state_file.set_measure("coarse_grained_" + name + "_standard_error", value[1]);
      }
  }
} // namespace micropolar::coupling
