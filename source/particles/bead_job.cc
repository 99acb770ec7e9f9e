#include <deal.II/base/mpi.h>

#include <micropolar/core/binary_io.h>
#include <micropolar/core/input_error.h>
#include <micropolar/core/output_directory.h>
#include <micropolar/core/parameter_file.h>
#include <micropolar/core/run_control.h>
#include <micropolar/particles/bead_job.h>
#include <micropolar/particles/chain_sampler.h>
#include <micropolar/particles/random.h>
#include <micropolar/particles/run_support.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numeric>
#include <set>
#include <sstream>

namespace micropolar::particles
{
  using namespace dealii;

  void BeadParameters::declare(ParameterHandler &prm)
  {
    prm.declare_entry("module",
                      "magnetic beads",
                      Patterns::Anything(),
                      "magnetic beads: paramagnetic beads in a Stokes fluid (no inertia).");
    CheckpointSettings::declare(prm);
    prm.declare_entry("dimension",
                      "2",
                      Patterns::Anything(),
                      "2 (the centres stay in the plane z = 0: a monolayer of spheres in a 3D "
                      "fluid) or 3.");
    prm.enter_subsection("scene");
    prm.declare_entry("name", "unnamed", Patterns::Anything(), "Name, reported in summary.json.");
    prm.leave_subsection();

    prm.enter_subsection("beads");
    prm.declare_entry("start",
                      "chain",
                      Patterns::Anything(),
                      "chain (a straight chain through the origin) or random (uniformly in a "
                      "square or cube of side region around the origin, surfaces at least a "
                      "tenth of a radius apart).");
    prm.declare_entry("count", "4", Patterns::Anything(), "Number of beads (1..2000).");
    prm.declare_entry("radius", "1", Patterns::Anything(), "Bead radius a (> 0).");
    prm.declare_entry("initial gap",
                      "0",
                      Patterns::Anything(),
                      "Chain: the gap between neighbouring surfaces (>= 0).");
    prm.declare_entry(
      "initial angle", "0", Patterns::Anything(), "Chain: its angle to x, in degrees.");
    prm.declare_entry("region",
                      "40",
                      Patterns::Anything(),
                      "Random: the side of the square (cube) of the centres (> 0, room for the "
                      "beads at most a third of it filled).");
    prm.declare_entry("seed", "1", Patterns::Anything(), "Seed of the random placement.");
    prm.leave_subsection();

    prm.enter_subsection("fluid");
    prm.declare_entry("viscosity", "1", Patterns::Anything(), "eta (> 0).");
    prm.declare_entry("mobility",
                      "free draining",
                      Patterns::Anything(),
                      "free draining (each bead dragged by 6 pi eta a alone) or rotne prager "
                      "(the Rotne-Prager-Yamakawa tensor: the hydrodynamic interactions of the "
                      "beads to the far-field order).");
    prm.leave_subsection();

    prm.enter_subsection("contact");
    prm.declare_entry("stiffness",
                      "100",
                      Patterns::Anything(),
                      "k of the repulsion k (2a - r) between overlapping beads (> 0). Two "
                      "touching beads along the field overlap by 6 mu0 m^2 / (64 pi a^4 k).");
    prm.leave_subsection();

    prm.enter_subsection("magnetic");
    declare_magnetic_field(prm);
    prm.leave_subsection();

    prm.enter_subsection("time stepping");
    prm.declare_entry("time step",
                      "0.001",
                      Patterns::Anything(),
                      "dt (> 0, at most the contacts' 6 pi eta a / (4 k)).");
    prm.declare_entry("steps", "1000", Patterns::Anything(), "Number of steps (1..1e9).");
    prm.leave_subsection();

    prm.enter_subsection("sampling");
    prm.declare_entry(
      "start", "0", Patterns::Anything(), "First step of the window of the averages.");
    prm.declare_entry("interval", "10", Patterns::Anything(), "Steps between samples (>= 1).");
    prm.leave_subsection();

    prm.enter_subsection("output");
    run_support::declare_output(prm, "the beads' position, velocity, radius and cluster");
    prm.leave_subsection();
  }

  void BeadParameters::parse(ParameterHandler &prm)
  {
    dimension = read_module_and_dimension(prm, "magnetic beads", "magnetic beads in a bead scene");
    checkpoint.parse(prm);
    prm.enter_subsection("scene");
    scene_name = get_name(prm, "scene/", "name");
    prm.leave_subsection();

    auto &s = settings;
    prm.enter_subsection("beads");
    {
      const std::string name = trim(prm.get("start"));
      require(name == "chain" || name == "random", "beads/start", name, "chain, random");
      start = name == "random" ? Start::random : Start::chain;
    }
    count       = get_count(prm, "beads/", "count", 1, 2000);
    s.radius    = get_positive(prm, "beads/", "radius");
    initial_gap = get_number(prm, "beads/", "initial gap");
    require(initial_gap >= 0., "beads/initial gap", prm.get("initial gap"), ">= 0");
    initial_angle = get_number(prm, "beads/", "initial angle") * M_PI / 180.;
    region        = get_positive(prm, "beads/", "region");
    seed          = get_count(prm, "beads/", "seed", 0, 9223372036854775807UL);
    if (start == Start::random)
      {
        // the beads' volume (area of their sections) at most a third of the region's
        const double a = s.radius;
        const double solid =
          dimension == 2 ? count * M_PI * a * a : count * 4. / 3. * M_PI * a * a * a;
        require(solid <= std::pow(region, dimension) / 3.,
                "beads/region",
                prm.get("region"),
                "a side whose square (cube) holds the beads at most a third full (at least " +
                  to_text(std::pow(3. * solid, 1. / dimension)) + ")");
      }
    prm.leave_subsection();

    prm.enter_subsection("fluid");
    s.viscosity = get_positive(prm, "fluid/", "viscosity");
    {
      const std::string name = trim(prm.get("mobility"));
      require(name == "free draining" || name == "rotne prager",
              "fluid/mobility",
              name,
              "free draining, rotne prager");
      s.mobility = name == "rotne prager" ? MagneticBeadSettings::Mobility::rotne_prager
                                          : MagneticBeadSettings::Mobility::free_draining;
    }
    prm.leave_subsection();

    prm.enter_subsection("contact");
    s.contact_stiffness = get_positive(prm, "contact/", "stiffness");
    prm.leave_subsection();

    prm.enter_subsection("magnetic");
    s.magnetic.enabled = true;
    parse_magnetic_field(prm, s.magnetic, bond_gap);
    prm.leave_subsection();

    prm.enter_subsection("time stepping");
    s.time_step = get_positive(prm, "time stepping/", "time step");
    require(s.time_step <= s.contact_time_step() * (1. + 1e-12),
            "time stepping/time step",
            prm.get("time step"),
            "at most 6 pi eta a / (4 k) = " + to_text(s.contact_time_step()) +
              " (the contacts' limit; lower it or contact/stiffness)");
    steps = get_count(prm, "time stepping/", "steps", 1, 1000000000);
    prm.leave_subsection();

    prm.enter_subsection("sampling");
    run_support::parse_sampling_window(prm, steps, sample_start, sample_interval);
    prm.leave_subsection();

    prm.enter_subsection("output");
    run_support::parse_output(
      prm, steps, output_directory, replace_existing_output, progress, snapshot_interval);
    prm.leave_subsection();
  }

  namespace
  {
    /// The beads of @p prm's start.
    template <int dim>
    void place_beads(const BeadParameters &prm, MagneticBeads<dim> &beads)
    {
      const double a = prm.settings.radius;
      if (prm.start == BeadParameters::Start::chain)
        {
          const double spacing = 2. * a + prm.initial_gap;
          for (unsigned int k = 0; k < prm.count; ++k)
            {
              const double            s = spacing * (k - 0.5 * (prm.count - 1.));
              std::array<double, dim> x{};
              x[0] = s * std::cos(prm.initial_angle), x[1] = s * std::sin(prm.initial_angle);
              beads.add_bead(x);
            }
          return;
        }
      const CounterRandom random(prm.seed);
      std::uint64_t       attempt = 0;
      while (beads.n_beads() < prm.count)
        {
          if (attempt > 1000000ULL * prm.count)
            throw InputError("beads/region",
                             to_text(prm.region),
                             "a region with room for beads/count beads (the random placement "
                             "found no free place)");
          std::array<double, dim> x{};
          for (unsigned int d = 0; d < dim; ++d)
            x[d] = prm.region * (random.uniform(attempt, beads.n_beads(), d, 0) - 0.5);
          ++attempt;
          bool free = true;
          for (unsigned int j = 0; j < beads.n_beads() && free; ++j)
            {
              double r2 = 0.;
              for (unsigned int d = 0; d < dim; ++d)
                r2 += std::pow(x[d] - beads.position[dim * j + d], 2);
              free = r2 >= std::pow(2.1 * a, 2);
            }
          if (free)
            beads.add_bead(x);
        }
    }

    template <int dim>
    std::string snapshot_vtu(const MagneticBeads<dim>        &beads,
                             const std::vector<unsigned int> &cluster)
    {
      const unsigned int                  n = beads.n_beads();
      std::vector<run_support::PointData> data(2);
      data[0].name = "radius", data[1].name = "cluster";
      for (unsigned int i = 0; i < n; ++i)
        {
          data[0].values.push_back(beads.get_settings().radius);
          data[1].values.push_back(cluster[i]);
        }
      return run_support::points_vtu<dim>(beads.position, beads.velocities(), data, n);
    }

    template <int dim>
    int run_dim(const BeadParameters &prm, const std::string &dir, Summary &summary)
    {
      const MagneticBeadSettings &s = prm.settings;
      MagneticBeads<dim>          beads(s);
      place_beads(prm, beads);
      const std::vector<double> radii(beads.n_beads(), s.radius);
      summary.set("n_beads", beads.n_beads());
      summary.set_measure("mason_number", s.magnetic.mason_number(s.viscosity));
      summary.set_measure("dipole_moment", s.magnetic.moment(s.radius));
      summary.set_measure("contact_time_step", s.contact_time_step());
      summary.set_measure("contact_overlap_of_a_pair_along_the_field",
                          6. * s.magnetic.permeability * std::pow(s.magnetic.moment(s.radius), 2) /
                            (64. * M_PI * std::pow(s.radius, 4) * s.contact_stiffness) /
                            (2. * s.radius));

      ChainSampler<dim>      chains(s.magnetic, {{0., 0., 0.}}, false, prm.bond_gap);
      run_support::Snapshots snapshots(dir);
      double                 largest_overlap = 0., earlier_wall = 0.;
      const auto             start   = std::chrono::steady_clock::now();
      auto                   elapsed = [&]() {
        return earlier_wall +
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      };
      auto save_checkpoint = [&]() {
        run_support::write_checkpoint(dir, [&](std::ostream &out) {
          beads.save(out);
          snapshots.save(out);
          chains.save(out);
          binary::Writer{out}(largest_overlap, elapsed());
        });
      };
      const unsigned long first_step = run_support::first_step_after_checkpoint(
        dir, prm.checkpoint.resume, prm.progress, summary, [&](std::istream &in) {
          beads.load(in);
          snapshots.load(in);
          chains.load(in);
          binary::Reader{in}(largest_overlap, earlier_wall);
          return beads.steps();
        });
      if (first_step == 1)
        chains.record(beads.time(), beads.centres(), radii);
      auto last_checkpoint = std::chrono::steady_clock::now();
      for (unsigned long step = first_step; step <= prm.steps; ++step)
        {
          beads.step();
          if (const std::string where = beads.instability(); !where.empty())
            return run_support::fail(summary,
                                     "the beads went unstable: " + where +
                                       "; lower time stepping/time step = " + to_text(s.time_step) +
                                       " or raise contact/stiffness");
          largest_overlap = std::max(largest_overlap, beads.largest_overlap());
          if (step % prm.sample_interval == 0)
            {
              chains.record(beads.time(), beads.centres(), radii);
              if (prm.progress && chains.size() % 100 == 0)
                std::cout << "step " << step << "  t = " << beads.time() << "  clusters "
                          << std::accumulate(chains.last_cluster_sizes().begin(),
                                             chains.last_cluster_sizes().end(),
                                             0u)
                          << std::endl;
            }
          if (prm.snapshot_interval > 0 && step % prm.snapshot_interval == 0)
            snapshots.write(
              beads.time(),
              snapshot_vtu(
                beads,
                body_clusters(beads.centres(), radii, {{0., 0., 0.}}, dim, false, prm.bond_gap)));
          if (const int code = run_support::checkpoint_after_step(
                step, prm.steps, prm.checkpoint, last_checkpoint, save_checkpoint, summary, dir);
              code >= 0)
            return code;
        }
      const double wall = elapsed();
      snapshots.finish(summary);
      chains.write(dir);
      chains.report(prm.sample_start * s.time_step, summary);
      summary.set_measure("largest_overlap_over_diameter", largest_overlap);

      if (prm.start == BeadParameters::Start::chain && prm.count >= 2)
        {
          // the rigid chain of the same beads at the measured bond length:
          // its lag (free draining and Rotne-Prager) and critical Mason number
          const auto  &m     = summary.all_measures();
          const auto   found = m.find("bond_length");
          const double spacing =
            found != m.end() && found->second > 0. ? found->second : 2. * s.radius;
          MagneticBeadSettings free_draining = s, interacting = s;
          free_draining.mobility = MagneticBeadSettings::Mobility::free_draining;
          interacting.mobility   = MagneticBeadSettings::Mobility::rotne_prager;
          summary.set_measure("rigid_chain_spacing", spacing);
          summary.set_measure("free_draining_sin_twice_lag",
                              rigid_chain_sin_twice_lag(free_draining, prm.count, spacing));
          summary.set_measure("rotne_prager_sin_twice_lag",
                              rigid_chain_sin_twice_lag(interacting, prm.count, spacing));
          summary.set_measure("free_draining_critical_mason_number",
                              rigid_chain_critical_mason_number(free_draining, prm.count, spacing));
          summary.set_measure("rotne_prager_critical_mason_number",
                              rigid_chain_critical_mason_number(interacting, prm.count, spacing));
          const auto lag = m.find("lag_angle");
          if (lag != m.end())
            summary.set_measure("sin_twice_lag", std::sin(2. * lag->second));
          // it follows the field if it stayed whole, turning at a steady lag
          // (within 0.1 rad over the window; a chain that slips turns sweeps
          // through every lag)
          const bool whole = chains.last_cluster_sizes().back() == 1;
          const auto low = m.find("smallest_lag_angle"), high = m.find("largest_lag_angle");
          const bool follows = whole && low != m.end() && high != m.end() && low->second > 0. &&
                               high->second < 0.5 * M_PI && high->second - low->second < 0.1;
          summary.set_measure("follows_field", follows ? 1. : 0.);
        }
      summary.set_measure("steps", prm.steps);
      summary.set_measure("time_step", s.time_step);
      summary.set_measure("run_time_s", wall);
      return exit_success;
    }

    /// The entries a resumed run may change: they do not change its result.
    const std::set<std::string> free_entries = {
      "output/progress", "checkpoint/interval steps", "checkpoint/interval seconds"};
  } // namespace

  BeadParameters
  read_bead_parameters(ParameterHandler &handler, const std::string &file, const bool resume)
  {
    return run_support::read_parameters<BeadParameters>(handler, file, resume);
  }

  int run_bead_job(const BeadParameters   &prm,
                   const ParameterHandler &handler,
                   MPI_Comm                comm,
                   Summary                *summary_out)
  {
    return run_support::run_scene(
      prm,
      "magnetic beads",
      handler,
      free_entries,
      comm,
      summary_out,
      [&](Summary &summary) {
        summary.set("mobility",
                    prm.settings.mobility == MagneticBeadSettings::Mobility::rotne_prager
                      ? "rotne prager"
                      : "free draining");
        summary.set("integrator", "Heun (explicit trapezoidal rule) of dx/dt = M(x) F(x, t)");
      },
      [&](const auto dim, const std::string &dir, Summary &summary) {
        return run_dim<decltype(dim)::value>(prm, dir, summary);
      });
  }
} // namespace micropolar::particles
