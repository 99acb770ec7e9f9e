#include <deal.II/base/mpi.h>

#include <micropolar/core/binary_io.h>
#include <micropolar/core/input_error.h>
#include <micropolar/core/least_squares.h>
#include <micropolar/core/output_directory.h>
#include <micropolar/core/parameter_file.h>
#include <micropolar/core/run_control.h>
#include <micropolar/particles/run_support.h>
#include <micropolar/particles/thermal_job.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>

namespace micropolar::particles
{
  using namespace dealii;

  void ThermalParameters::declare(ParameterHandler &prm)
  {
    prm.declare_entry("module",
                      "thermal particles",
                      Patterns::Anything(),
                      "thermal particles: the non-isothermal SDPD module.");
    CheckpointSettings::declare(prm);
    prm.declare_entry("dimension", "2", Patterns::Anything(), "2 or 3.");
    prm.enter_subsection("scene");
    prm.declare_entry("name", "unnamed", Patterns::Anything(), "Name, reported in summary.json.");
    prm.leave_subsection();

    prm.enter_subsection("particles");
    run_support::declare_lattice(prm);
    prm.declare_entry("density",
                      "1",
                      Patterns::Anything(),
                      "Mass density of the lattice rho0 (> 0): a particle's mass is rho0 "
                      "spacing^dim; the liquid's reference density.");
    prm.declare_entry("viscosity", "1", Patterns::Anything(), "Shear viscosity eta (> 0).");
    prm.declare_entry(
      "conductivity", "1", Patterns::Anything(), "Thermal conductivity kappa (>= 0).");
    prm.declare_entry("boltzmann constant",
                      "0",
                      Patterns::Anything(),
                      "k_B (>= 0), the scale of the thermal fluctuations; 0: deterministic "
                      "(no noise).");
    prm.declare_entry("equation of state",
                      "ideal gas",
                      Patterns::Anything(),
                      "ideal gas (E = C T, P V = R T) or liquid (E = Phi(V) + C T, P = p_b + "
                      "c^2 (rho - rho0): no thermal expansion).");
    prm.declare_entry("heat capacity",
                      "10",
                      Patterns::Anything(),
                      "C, the heat capacity at constant volume of a particle (> 0; entropy in "
                      "the units of k_B: C / k_B is the number of degrees of freedom a "
                      "particle stands for, and its temperature fluctuates by sqrt(k_B / C)).");
    prm.declare_entry("gas constant",
                      "1",
                      Patterns::Anything(),
                      "R of the ideal gas per particle (> 0): P V = R T, adiabatic exponent 1 + "
                      "R / C.");
    prm.declare_entry("sound speed", "10", Patterns::Anything(), "c of the liquid (> 0).");
    prm.declare_entry("background pressure", "0", Patterns::Anything(), "p_b of the liquid.");
    prm.declare_entry("seed", "1", Patterns::Anything(), "Seed of the noise (0..2^63).");
    prm.declare_entry("threads", "1", Patterns::Anything(), "Threads over particles (1..256).");
    prm.declare_entry("max particles",
                      "2000000",
                      Patterns::Anything(),
                      "Largest lattice accepted (1..2e9): a scene with more particles is refused "
                      "at parse time.");
    prm.leave_subsection();

    prm.enter_subsection("temperature");
    prm.declare_entry("initial",
                      "uniform",
                      Patterns::Anything(),
                      "uniform (T0), mode (T0 + amplitude sin(2 pi x / L_x)) or two blocks (T0 "
                      "and the heat capacity for x < L_x/2, the right temperature and right "
                      "heat capacity beyond).");
    prm.declare_entry("value", "1", Patterns::Anything(), "T0 (> 0).");
    prm.declare_entry("amplitude", "0.1", Patterns::Anything(), "Of the mode (|amplitude| < T0).");
    prm.declare_entry(
      "right value", "2", Patterns::Anything(), "Temperature of the right block (> 0).");
    prm.declare_entry("right heat capacity",
                      "30",
                      Patterns::Anything(),
                      "Heat capacity of a particle of the right block (> 0).");
    prm.declare_entry("walls",
                      "false",
                      Patterns::Bool(),
                      "true: walls of frozen particles at rest (as thick as the cut-off) below "
                      "y = 0 and above y = L_y at the wall temperatures; y is then not "
                      "periodic.");
    prm.declare_entry("lower wall", "1", Patterns::Anything(), "Temperature of the lower wall.");
    prm.declare_entry("upper wall", "1", Patterns::Anything(), "Temperature of the upper wall.");
    prm.leave_subsection();

    prm.enter_subsection("time stepping");
    prm.declare_entry("time step",
                      "0.01",
                      Patterns::Anything(),
                      "dt (> 0, at most the sound-speed, viscous and conduction limits).");
    prm.declare_entry("steps", "1000", Patterns::Anything(), "Number of steps (1..1e9).");
    prm.leave_subsection();

    prm.enter_subsection("sampling");
    prm.declare_entry("start",
                      "0",
                      Patterns::Anything(),
                      "First step of the window of the averages (the variance, the wall heat "
                      "rates, the profile).");
    prm.declare_entry("interval", "10", Patterns::Anything(), "Steps between samples (>= 1).");
    prm.declare_entry(
      "bins", "20", Patterns::Anything(), "Slabs across y of profile.csv (1..10000).");
    prm.leave_subsection();

    prm.enter_subsection("output");
    run_support::declare_output(prm, "position, velocity, temperature, entropy, density");
    prm.leave_subsection();
  }

  void ThermalParameters::parse(ParameterHandler &prm)
  {
    dimension =
      read_module_and_dimension(prm, "thermal particles", "thermal particles in a thermal scene");
    checkpoint.parse(prm);
    prm.enter_subsection("scene");
    scene_name = get_name(prm, "scene/", "name");
    prm.leave_subsection();

    auto &s = settings;
    prm.enter_subsection("particles");
    s.spacing      = get_positive(prm, "particles/", "lattice spacing");
    s.kernel       = Kernel<3>::type_from_name(trim(prm.get("kernel")));
    s.cutoff_ratio = get_number(prm, "particles/", "cutoff");
    require(s.cutoff_ratio >= 1.5 && s.cutoff_ratio <= 6,
            "particles/cutoff",
            prm.get("cutoff"),
            "a number from 1.5 to 6");
    {
      const auto        parts = split_list(prm.get("box"), ',');
      const std::string allowed =
        std::to_string(dimension) +
        " lengths, multiples of the lattice spacing and at least three kernel cut-offs (" +
        to_text(3 * s.cutoff_ratio * s.spacing) + ")";
      require(parts.size() == dimension, "particles/box", prm.get("box"), allowed);
      double lattice = 1.;
      for (unsigned int d = 0; d < dimension; ++d)
        {
          const double length = parse_number(parts[d], "particles/box");
          const double cells  = length / s.spacing;
          require(length >= 3 * s.cutoff_ratio * s.spacing &&
                    std::abs(cells - std::round(cells)) < 1e-9 * cells,
                  "particles/box",
                  prm.get("box"),
                  allowed);
          s.box_lengths[d] = length;
          lattice *= std::round(cells);
        }
      const auto largest = get_count(prm, "particles/", "max particles", 1, 2000000000);
      require(lattice <= largest,
              "particles/box",
              prm.get("box"),
              "at most particles/max particles = " + std::to_string(largest) + " particles");
    }
    auto &eos             = s.equation_of_state;
    eos.reference_density = get_positive(prm, "particles/", "density");
    eos.mass              = eos.reference_density * std::pow(s.spacing, dimension);
    eos.reference_volume  = std::pow(s.spacing, dimension);
    s.viscosity           = get_positive(prm, "particles/", "viscosity");
    s.conductivity        = get_number(prm, "particles/", "conductivity");
    require(s.conductivity >= 0, "particles/conductivity", prm.get("conductivity"), ">= 0");
    s.boltzmann_constant = get_number(prm, "particles/", "boltzmann constant");
    require(s.boltzmann_constant >= 0,
            "particles/boltzmann constant",
            prm.get("boltzmann constant"),
            ">= 0 (0: no noise)");
    equation_of_state_name = trim(prm.get("equation of state"));
    require(equation_of_state_name == "ideal gas" || equation_of_state_name == "liquid",
            "particles/equation of state",
            equation_of_state_name,
            "ideal gas, liquid");
    eos.type         = equation_of_state_name == "liquid" ? ThermalEquationOfState::Type::liquid
                                                          : ThermalEquationOfState::Type::ideal_gas;
    heat_capacity    = get_positive(prm, "particles/", "heat capacity");
    eos.gas_constant = get_positive(prm, "particles/", "gas constant");
    eos.sound_speed  = get_positive(prm, "particles/", "sound speed");
    eos.background_pressure = get_number(prm, "particles/", "background pressure");
    s.seed                  = get_count(prm, "particles/", "seed", 0, 9223372036854775807UL);
    s.threads               = get_count(prm, "particles/", "threads", 1, 256);
    prm.leave_subsection();

    prm.enter_subsection("temperature");
    {
      const std::string initial = trim(prm.get("initial"));
      require(initial == "uniform" || initial == "mode" || initial == "two blocks",
              "temperature/initial",
              initial,
              "uniform, mode, two blocks");
      start = initial == "mode"         ? Start::mode
              : initial == "two blocks" ? Start::two_blocks
                                        : Start::uniform;
    }
    initial_temperature = get_positive(prm, "temperature/", "value");
    amplitude           = get_number(prm, "temperature/", "amplitude");
    require(std::abs(amplitude) < initial_temperature,
            "temperature/amplitude",
            prm.get("amplitude"),
            "a number of magnitude below temperature/value");
    right_temperature        = get_positive(prm, "temperature/", "right value");
    right_heat_capacity      = get_positive(prm, "temperature/", "right heat capacity");
    s.walls                  = prm.get_bool("walls");
    s.lower_wall_temperature = get_positive(prm, "temperature/", "lower wall");
    s.upper_wall_temperature = get_positive(prm, "temperature/", "upper wall");
    prm.leave_subsection();

    prm.enter_subsection("time stepping");
    s.time_step = get_positive(prm, "time stepping/", "time step");
    steps       = get_count(prm, "time stepping/", "steps", 1, 1000000000);
    prm.leave_subsection();

    prm.enter_subsection("sampling");
    run_support::parse_sampling_window(prm, steps, sample_start, sample_interval);
    bins = get_count(prm, "sampling/", "bins", 1, 10000);
    prm.leave_subsection();

    prm.enter_subsection("output");
    run_support::parse_output(
      prm, steps, output_directory, replace_existing_output, progress, snapshot_interval);
    prm.leave_subsection();
  }

  namespace
  {
    /// The initial temperature and heat capacity of a particle at @p x.
    std::pair<double, double> initial_state(const ThermalParameters &p, const double *x)
    {
      const double lx = p.settings.box_lengths[0];
      switch (p.start)
        {
          case ThermalParameters::Start::mode:
            return {p.initial_temperature + p.amplitude * std::sin(2. * M_PI * x[0] / lx),
                    p.heat_capacity};
          case ThermalParameters::Start::two_blocks:
            return x[0] < 0.5 * lx ? std::make_pair(p.initial_temperature, p.heat_capacity)
                                   : std::make_pair(p.right_temperature, p.right_heat_capacity);
          default:
            return {p.initial_temperature, p.heat_capacity};
        }
    }

    /// The state of the run besides the system: the start's totals and the samples.
    struct ThermalRecord
    {
      double              energy0 = 0., entropy0 = 0., largest_energy_error = 0.;
      double              smallest_entropy_change = 0., previous_entropy = 0.;
      double              window_time = 0., lower_heat0 = 0., upper_heat0 = 0.;
      bool                window_open = false;
      std::vector<double> time, energy, entropy, mean_temperature, mode, variance, kinetic,
        lower_heat, upper_heat;
      std::vector<double> profile_sum, profile_count; // window's T in slabs across y
      double              earlier_wall = 0.;

      template <typename Archive>
      void transfer(const Archive &archive)
      {
        archive(energy0,
                entropy0,
                largest_energy_error,
                smallest_entropy_change,
                previous_entropy,
                window_time,
                lower_heat0,
                upper_heat0,
                window_open,
                time,
                energy,
                entropy,
                mean_temperature,
                mode,
                variance,
                kinetic);
        archive(lower_heat, upper_heat, profile_sum, profile_count, earlier_wall);
      }
    };

    /// The amplitude of sin(2 pi x / L_x) in the particles' temperatures.
    template <int dim>
    double mode_amplitude(const ThermalSdpdSystem<dim> &system, const double lx)
    {
      double sum = 0.;
      for (unsigned int i = 0; i < system.n_particles(); ++i)
        sum += system.temperature(i) * std::sin(2. * M_PI * system.position[dim * i] / lx);
      return 2. * sum / system.n_particles();
    }

    /// The least-squares slope of y against x (the fit of y = c0 + c1 x).
    double slope_of(const std::vector<double> &x, const std::vector<double> &y)
    {
      std::vector<std::vector<double>> design;
      for (const double v : x)
        design.push_back({1., v});
      return fit_least_squares(design, y).coefficients[1];
    }

    /// The lattice of @p prm's initial temperatures and heat capacities.
    template <int dim>
    void initialize(const ThermalParameters &prm, ThermalSdpdSystem<dim> &system)
    {
      system.initialize_lattice([&](const double *x) { return initial_state(prm, x).first; },
                                [&](const double *x) { return initial_state(prm, x).second; });
    }

    /// InputError naming time stepping/time step if it exceeds the stable
    /// step of the initial state.
    template <int dim>
    void check_time_step(const ThermalParameters &prm)
    {
      ThermalSdpdSystem<dim> system(prm.settings);
      initialize(prm, system);
      const double limit = system.stable_time_step();
      require(prm.settings.time_step <= limit,
              "time stepping/time step",
              to_text(prm.settings.time_step),
              "at most " + to_text(limit) +
                " (the sound-speed, viscous and conduction limits of the initial state)");
    }

    template <int dim>
    std::string snapshot_vtu(const ThermalSdpdSystem<dim> &system)
    {
      const unsigned int                  n = system.n_particles();
      std::vector<run_support::PointData> data(3);
      data[0].name = "temperature", data[1].name = "entropy", data[2].name = "number_density";
      for (unsigned int i = 0; i < n; ++i)
        {
          data[0].values.push_back(system.temperature(i));
          data[1].values.push_back(system.entropy[i]);
          data[2].values.push_back(system.density[i]);
        }
      return run_support::points_vtu<dim>(system.position, system.velocity, data, n);
    }

    template <int dim>
    int run_dim(const ThermalParameters &prm, const std::string &dir, Summary &summary)
    {
      const ThermalSdpdSettings &s = prm.settings;
      ThermalSdpdSystem<dim>     system(s);
      initialize(prm, system);
      summary.set("n_particles", system.n_particles());
      summary.set_measure("stable_time_step", system.stable_time_step());
      const double lx = s.box_lengths[0], ly = s.box_lengths[1];

      ThermalRecord          record;
      run_support::Snapshots snapshots(dir);
      const auto             start   = std::chrono::steady_clock::now();
      auto                   elapsed = [&]() {
        return record.earlier_wall +
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      };
      auto save_checkpoint = [&]() {
        run_support::write_checkpoint(dir, [&](std::ostream &out) {
          system.save(out);
          snapshots.save(out);
          const double wall   = record.earlier_wall;
          record.earlier_wall = elapsed();
          record.transfer(binary::Writer{out});
          record.earlier_wall = wall;
        });
      };
      record.energy0 = system.total_energy(), record.entropy0 = system.total_entropy();
      record.previous_entropy        = record.entropy0;
      record.smallest_entropy_change = std::numeric_limits<double>::infinity();
      record.profile_sum.assign(prm.bins, 0.), record.profile_count.assign(prm.bins, 0.);
      const unsigned long first_step = run_support::first_step_after_checkpoint(
        dir, prm.checkpoint.resume, prm.progress, summary, [&](std::istream &in) {
          system.load(in);
          snapshots.load(in);
          record.transfer(binary::Reader{in});
          return system.steps();
        });
      auto open_window = [&]() {
        record.window_open = true;
        record.window_time = system.time();
        record.lower_heat0 = system.wall_heat(0), record.upper_heat0 = system.wall_heat(1);
      };
      if (prm.sample_start == 0 && !record.window_open)
        open_window();
      auto last_checkpoint = std::chrono::steady_clock::now();
      for (unsigned long step = first_step; step <= prm.steps; ++step)
        {
          system.step();
          if (const std::string where = system.instability(); !where.empty())
            return run_support::fail(summary,
                                     "the thermal SDPD state went unstable: " + where +
                                       "; lower time stepping/time step = " + to_text(s.time_step) +
                                       " or raise particles/heat capacity");
          // the walls are reservoirs: the heat Q they took adds Q / T_wall
          const double E = system.total_energy(),
                       S = system.total_entropy() + system.wall_heat(0) / s.lower_wall_temperature +
                           system.wall_heat(1) / s.upper_wall_temperature;
          record.largest_energy_error =
            std::max(record.largest_energy_error, std::abs(E - record.energy0));
          record.smallest_entropy_change =
            std::min(record.smallest_entropy_change, S - record.previous_entropy);
          record.previous_entropy = S;
          if (prm.snapshot_interval > 0 && step % prm.snapshot_interval == 0)
            snapshots.write(system.time(), snapshot_vtu(system));
          if (step == prm.sample_start)
            open_window();
          if (step % prm.sample_interval == 0)
            {
              const unsigned int n   = system.n_particles();
              double             sum = 0., squares = 0.;
              for (unsigned int i = 0; i < n; ++i)
                sum += system.temperature(i);
              const double mean = sum / n;
              for (unsigned int i = 0; i < n; ++i)
                squares += std::pow(system.temperature(i) - mean, 2);
              record.time.push_back(system.time());
              record.energy.push_back(E);
              record.entropy.push_back(S);
              record.mean_temperature.push_back(mean);
              record.mode.push_back(mode_amplitude(system, lx));
              record.variance.push_back(squares / (n - 1));
              record.kinetic.push_back(s.boltzmann_constant > 0 ? system.kinetic_temperature()
                                                                : 0.);
              record.lower_heat.push_back(system.wall_heat(0));
              record.upper_heat.push_back(system.wall_heat(1));
              if (step >= prm.sample_start)
                for (unsigned int i = 0; i < n; ++i)
                  {
                    const double y = system.position[dim * i + 1];
                    const auto   b =
                      std::min<unsigned int>(prm.bins - 1, std::max(0., y / ly) * prm.bins);
                    record.profile_sum[b] += system.temperature(i);
                    record.profile_count[b] += 1.;
                  }
              if (prm.progress && record.time.size() % 100 == 0)
                std::cout << "step " << step << "  t = " << system.time() << "  E = " << E
                          << "  S = " << S << "  <T> = " << mean << std::endl;
            }
          if (const int code = run_support::checkpoint_after_step(
                step, prm.steps, prm.checkpoint, last_checkpoint, save_checkpoint, summary, dir);
              code >= 0)
            return code;
        }
      const double wall = elapsed();
      snapshots.finish(summary);

      // samples.csv and profile.csv
      {
        std::ostringstream out;
        out.precision(12);
        out << "time,total_energy,total_entropy,mean_temperature,mode_amplitude,temperature_"
               "variance,kinetic_temperature,heat_to_lower_wall,heat_to_upper_wall\n";
        for (std::size_t k = 0; k < record.time.size(); ++k)
          out << record.time[k] << ',' << record.energy[k] << ',' << record.entropy[k] << ','
              << record.mean_temperature[k] << ',' << record.mode[k] << ',' << record.variance[k]
              << ',' << record.kinetic[k] << ',' << record.lower_heat[k] << ','
              << record.upper_heat[k] << '\n';
        write_file_atomically(dir + "/samples.csv", out.str());
        std::ostringstream profile;
        profile.precision(12);
        profile << "y,temperature\n";
        for (unsigned int b = 0; b < prm.bins; ++b)
          if (record.profile_count[b] > 0)
            profile << (b + 0.5) * ly / prm.bins << ','
                    << record.profile_sum[b] / record.profile_count[b] << '\n';
        write_file_atomically(dir + "/profile.csv", profile.str());
      }

      // the measures of every scene
      const double kB = s.boltzmann_constant;
      summary.set_measure("energy_change_over_energy",
                          record.largest_energy_error / record.energy0);
      // of the particles and, with walls, of the reservoirs
      summary.set_measure("entropy_change", record.previous_entropy - record.entropy0);
      if (kB == 0.)
        summary.set_measure("smallest_entropy_change_in_a_step", record.smallest_entropy_change);
      const auto momentum = system.total_momentum();
      double     p2       = 0.;
      for (const double p : momentum)
        p2 += p * p;
      summary.set_measure("total_momentum", std::sqrt(p2));
      // the window's samples
      std::vector<double> times, modes, variance, means, kinetic;
      for (std::size_t k = 0; k < record.time.size(); ++k)
        if (record.time[k] >= prm.sample_start * s.time_step - 1e-12)
          {
            times.push_back(record.time[k]);
            modes.push_back(record.mode[k]);
            variance.push_back(record.variance[k]);
            means.push_back(record.mean_temperature[k]);
            kinetic.push_back(record.kinetic[k]);
          }
      auto average = [](const std::vector<double> &v) {
        double sum = 0.;
        for (const double x : v)
          sum += x;
        return v.empty() ? 0. : sum / v.size();
      };
      summary.set_measure("mean_temperature", average(means));
      const unsigned int blocks = std::min<std::size_t>(10, means.size());
      if (kB > 0. && blocks >= 2 && prm.start == ThermalParameters::Start::uniform && !s.walls)
        {
          // Einstein's k_B T^2 / C; the particle's thermal energy is
          // Gamma-distributed, so exactly k_B <T>^2 / (C + k_B)
          const double T                = average(means);
          const auto [var, var_error]   = run_support::block_average(variance, blocks);
          const auto [kinetic_T, error] = run_support::block_average(kinetic, blocks);
          const double expected         = kB * T * T / (prm.heat_capacity + kB);
          summary.set_measure("temperature_variance", var);
          summary.set_measure("temperature_variance_error", var_error);
          summary.set_measure("expected_temperature_variance", expected);
          summary.set_measure("temperature_variance_relative_error", var / expected - 1.);
          summary.set_measure("kinetic_temperature", kinetic_T);
          summary.set_measure("kinetic_temperature_error", error);
          summary.set_measure("kinetic_temperature_relative_error", kinetic_T / T - 1.);
        }
      if (prm.start == ThermalParameters::Start::mode && modes.size() >= 2)
        {
          // ln A(t) against t over the window; the heat equation's rate kappa
          // k^2 / (rho c_v), rho c_v = C d (d the mean number density)
          std::vector<double> logs;
          bool                positive = true;
          for (const double a : modes)
            positive = positive && a > 0., logs.push_back(std::log(std::abs(a)));
          double d = 0.;
          for (unsigned int i = 0; i < system.n_particles(); ++i)
            d += system.density[i] / system.n_particles();
          const double k        = 2. * M_PI / lx;
          const double expected = s.conductivity * k * k / (prm.heat_capacity * d);
          const double rate     = -slope_of(times, logs);
          summary.set_measure("mode_decay_rate", rate);
          summary.set_measure("expected_mode_decay_rate", expected);
          summary.set_measure("mode_decay_rate_relative_error", rate / expected - 1.);
          if (!positive)
            summary.add_warning("the mode's amplitude changed sign in the window: its decay "
                                "rate is not measured there (noise larger than the mode)");
        }
      if (prm.start == ThermalParameters::Start::two_blocks)
        {
          const double C1 = prm.heat_capacity, C2 = prm.right_heat_capacity;
          const double expected =
            (C1 * prm.initial_temperature + C2 * prm.right_temperature) / (C1 + C2);
          double largest = 0.;
          for (unsigned int i = 0; i < system.n_particles(); ++i)
            largest = std::max(largest, std::abs(system.temperature(i) - expected));
          summary.set_measure("expected_final_temperature", expected);
          summary.set_measure("largest_temperature_deviation_over_difference",
                              largest / std::abs(prm.right_temperature - prm.initial_temperature));
        }
      if (s.walls && record.window_open)
        {
          // the heat rates into the walls over the window, per wall area,
          // and the least-squares slope of T(y) of the particles in the
          // middle half now: kappa = flux / slope
          const double window = system.time() - record.window_time;
          double       area   = 1.;
          for (unsigned int d = 0; d < dim; ++d)
            if (d != 1)
              area *= s.box_lengths[d];
          const double into_lower = (system.wall_heat(0) - record.lower_heat0) / window / area;
          const double from_upper = -(system.wall_heat(1) - record.upper_heat0) / window / area;
          std::vector<double> ys, temperatures;
          for (unsigned int i = 0; i < system.n_particles(); ++i)
            {
              const double y = system.position[dim * i + 1];
              if (y >= 0.25 * ly && y <= 0.75 * ly)
                ys.push_back(y), temperatures.push_back(system.temperature(i));
            }
          const double slope = slope_of(ys, temperatures);
          const double kappa = 0.5 * (into_lower + from_upper) / slope;
          summary.set_measure("heat_flux_into_lower_wall", into_lower);
          summary.set_measure("heat_flux_from_upper_wall", from_upper);
          summary.set_measure("temperature_gradient", slope);
          summary.set_measure("measured_conductivity", kappa);
          summary.set_measure("conductivity_relative_error", kappa / s.conductivity - 1.);
        }
      summary.set_measure("steps", prm.steps);
      summary.set_measure("time_step", s.time_step);
      summary.set_measure("run_time_s", wall);
      summary.set_measure("particle_steps_per_second",
                          system.n_particles() * double(prm.steps - first_step + 1) /
                            std::max(1e-9, wall - record.earlier_wall));
      summary.set_measure("peak_memory_mb", run_support::peak_memory_mb());
      return exit_success;
    }

    /// The entries a resumed run may change: they do not change its result.
    const std::set<std::string> free_entries = {"output/progress",
                                                "particles/threads",
                                                "checkpoint/interval steps",
                                                "checkpoint/interval seconds"};
  } // namespace

  ThermalParameters
  read_thermal_parameters(ParameterHandler &handler, const std::string &file, const bool resume)
  {
    return run_support::read_parameters<ThermalParameters>(
      handler, file, resume, [](const ThermalParameters &p) {
        if (p.dimension == 2)
          check_time_step<2>(p);
        else
          check_time_step<3>(p);
      });
  }

  int run_thermal_job(const ThermalParameters &prm,
                      const ParameterHandler  &handler,
                      MPI_Comm                 comm,
                      Summary                 *summary_out)
  {
    return run_support::run_scene(
      prm,
      "thermal particles",
      handler,
      free_entries,
      comm,
      summary_out,
      [&](Summary &summary) {
        summary.set("equation_of_state", prm.equation_of_state_name);
        summary.set("integrator",
                    "exchange step (explicit, energy-conserving), then velocity Verlet of the "
                    "reversible part at fixed entropies");
      },
      [&](const auto dim, const std::string &dir, Summary &summary) {
        return run_dim<decltype(dim)::value>(prm, dir, summary);
      });
  }
} // namespace micropolar::particles
