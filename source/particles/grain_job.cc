#include <deal.II/base/data_out_base.h>
#include <deal.II/base/mpi.h>
#include <deal.II/base/utilities.h>

#include <micropolar/core/binary_io.h>
#include <micropolar/core/input_error.h>
#include <micropolar/core/output_directory.h>
#include <micropolar/core/parameter_file.h>
#include <micropolar/core/run_control.h>
#include <micropolar/particles/grain_job.h>
#include <micropolar/particles/run_support.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <set>
#include <sstream>

namespace micropolar::particles
{
  using namespace dealii;

  namespace
  {
    std::string text_of(const double x)
    {
      std::ostringstream s;
      s << x;
      return s.str();
    }

    /// The volume (3D) or area (2D) of a grain of diameter @p d.
    double grain_volume(const unsigned int dim, const double d)
    {
      return dim == 2 ? M_PI * d * d / 4. : M_PI * d * d * d / 6.;
    }

    /// The mass of a grain of diameter @p d (per unit thickness in 2D).
    double grain_mass(const GrainParameters &p, const double d)
    {
      return p.settings.grain_density * grain_volume(p.dimension, d);
    }

    /// The shortest contact time of the scene: the pair of two smallest grains.
    double shortest_contact_time(const GrainParameters &p)
    {
      const double smallest = p.diameter * (1. - 0.5 * p.polydispersity);
      return p.settings.law.contact_time(0.5 * grain_mass(p, smallest));
    }
  } // namespace

  void GrainParameters::declare(ParameterHandler &prm)
  {
    prm.declare_entry("module", "grains", Patterns::Anything(), "grains: dry grains (DEM).");
    CheckpointSettings::declare(prm);
    prm.declare_entry("dimension", "2", Patterns::Anything(), "2 (disks) or 3 (spheres).");
    prm.enter_subsection("scene");
    prm.declare_entry("name", "unnamed", Patterns::Anything(), "Name, reported in summary.json.");
    prm.declare_entry("job",
                      "shear",
                      Patterns::Anything(),
                      "shear: simple shear of a periodic packing (Lees-Edwards).");
    prm.leave_subsection();

    prm.enter_subsection("grains");
    prm.declare_entry("count", "400", Patterns::Anything(), "Number of grains (2..1e7).");
    prm.declare_entry("diameter", "1", Patterns::Anything(), "Mean diameter d (> 0).");
    prm.declare_entry("polydispersity",
                      "0.2",
                      Patterns::Anything(),
                      "p in [0, 1): diameters uniform in d (1 - p/2, 1 + p/2) (2D packings of "
                      "equal disks crystallize: use p >= 0.2 there).");
    prm.declare_entry("grain density",
                      "1",
                      Patterns::Anything(),
                      "rho_s (> 0): the mass of a grain is rho_s pi d^2/4 (2D, per unit "
                      "thickness) or rho_s pi d^3/6 (3D).");
    prm.declare_entry("initial solid fraction",
                      "0.3",
                      Patterns::Anything(),
                      "The solid fraction of the random initial placement, which sets the "
                      "cubic box (0 < phi <= 0.5 in 2D, 0.3 in 3D: random sequential "
                      "placement jams above); the barostat then compacts the packing.");
    prm.declare_entry("seed", "1", Patterns::Anything(), "Seed of the placement (0..2^63).");
    prm.declare_entry("threads", "1", Patterns::Anything(), "Threads over grains (1..256).");
    prm.declare_entry("skin",
                      "0.2",
                      Patterns::Anything(),
                      "Neighbour-list skin over the largest diameter (0 < skin <= 2).");
    prm.leave_subsection();

    prm.enter_subsection("contact");
    prm.declare_entry("law", "linear", Patterns::Anything(), "linear (Hooke) or hertz (Mindlin).");
    prm.declare_entry("normal stiffness", "2e5", Patterns::Anything(), "k_n (> 0).");
    prm.declare_entry("normal damping",
                      "50",
                      Patterns::Anything(),
                      "gamma_n (>= 0): the damping force gamma_n m_eff v_n (LAMMPS's gamma_n); "
                      "summary.json reports the restitution e_n it gives.");
    prm.declare_entry("tangential stiffness",
                      "",
                      Patterns::Anything(),
                      "k_t (>= 0); empty: 2/7 k_n (3D) or 1/3 k_n (2D), which give the "
                      "tangential oscillation of a contact the normal one's period.");
    prm.declare_entry("tangential damping",
                      "",
                      Patterns::Anything(),
                      "gamma_t (>= 0); empty: gamma_n / 2 (LAMMPS's default).");
    prm.declare_entry("friction", "0.5", Patterns::Anything(), "mu_p (>= 0), Coulomb's cap.");
    prm.declare_entry("rolling friction",
                      "0",
                      Patterns::Anything(),
                      "mu_r (>= 0): a rolling torque up to mu_r R_eff |f_n| (0: none).");
    prm.declare_entry("steps per contact",
                      "50",
                      Patterns::Anything(),
                      "The least t_c / dt accepted (>= 10), t_c the contact time of two of "
                      "the smallest grains.");
    prm.leave_subsection();

    prm.enter_subsection("shear");
    prm.declare_entry("shear rate",
                      "0",
                      Patterns::Anything(),
                      "gamma_dot of the Lees-Edwards shear v_x = gamma_dot (y - L_y/2); with an "
                      "inertial number it must be 0 (the rate then follows from I).");
    prm.declare_entry("inertial number",
                      "0",
                      Patterns::Anything(),
                      "I = gamma_dot d / sqrt(p / rho_s) (> 0, with a pressure): the shear rate "
                      "is I sqrt(p / rho_s) / d. 0: the shear rate entry is used.");
    prm.declare_entry("pressure",
                      "0",
                      Patterns::Anything(),
                      "The imposed normal stress P_yy (> 0: the barostat moves the box height; "
                      "0: a box of fixed height).");
    prm.declare_entry("barostat rate",
                      "1",
                      Patterns::Anything(),
                      "1/tau (> 0) of the barostat dL_y/dt = L_y (P_yy - p) / (p tau).");
    prm.leave_subsection();

    prm.enter_subsection("time stepping");
    prm.declare_entry("time step", "1e-4", Patterns::Anything(), "dt (> 0).");
    prm.declare_entry("steps", "10000", Patterns::Anything(), "Number of steps (1..1e9).");
    prm.leave_subsection();

    prm.enter_subsection("sampling");
    prm.declare_entry("start", "5000", Patterns::Anything(), "First sampled step.");
    prm.declare_entry("interval", "10", Patterns::Anything(), "Steps between samples (>= 1).");
    prm.declare_entry("blocks",
                      "10",
                      Patterns::Anything(),
                      "Blocks of the block averages (2..1000) that give the standard errors.");
    prm.leave_subsection();

    prm.enter_subsection("output");
    prm.declare_entry("directory", "output", Patterns::Anything(), "Folder for all output.");
    prm.declare_entry("replace existing output",
                      "true",
                      Patterns::Bool(),
                      "false: refuse to write into a non-empty folder.");
    prm.declare_entry("progress", "true", Patterns::Bool(), "Print progress lines.");
    prm.declare_entry("snapshot interval",
                      "0",
                      Patterns::Anything(),
                      "Steps between grain snapshots particles_NNNN.vtu (position, diameter, "
                      "velocity, spin) in particles.pvd for ParaView; 0: none.");
    prm.leave_subsection();
  }

  void GrainParameters::parse(ParameterHandler &prm)
  {
    dimension = read_module_and_dimension(prm, "grains", "grains in a grain scene");
    checkpoint.parse(prm);
    prm.enter_subsection("scene");
    scene_name = get_name(prm, "scene/", "name");
    require(trim(prm.get("job")) == "shear", "scene/job", prm.get("job"), "shear");
    prm.leave_subsection();

    auto &s = settings;
    prm.enter_subsection("grains");
    count          = get_count(prm, "grains/", "count", 2, 10000000);
    diameter       = get_positive(prm, "grains/", "diameter");
    polydispersity = get_number(prm, "grains/", "polydispersity");
    require(polydispersity >= 0. && polydispersity < 1.,
            "grains/polydispersity",
            prm.get("polydispersity"),
            "a number in [0, 1)");
    s.grain_density        = get_positive(prm, "grains/", "grain density");
    initial_solid_fraction = get_number(prm, "grains/", "initial solid fraction");
    const double densest   = dimension == 2 ? 0.5 : 0.3;
    require(initial_solid_fraction > 0. && initial_solid_fraction <= densest,
            "grains/initial solid fraction",
            prm.get("initial solid fraction"),
            "a number in (0, " + text_of(densest) +
              "] (random sequential placement; the barostat compacts the packing)");
    seed      = get_count(prm, "grains/", "seed", 0, 9223372036854775807UL);
    s.threads = get_count(prm, "grains/", "threads", 1, 256);
    s.skin    = get_number(prm, "grains/", "skin");
    require(s.skin > 0. && s.skin <= 2., "grains/skin", prm.get("skin"), "a number in (0, 2]");
    prm.leave_subsection();

    prm.enter_subsection("contact");
    {
      const std::string law = trim(prm.get("law"));
      require(law == "linear" || law == "hertz", "contact/law", law, "linear, hertz");
      s.law.type = law == "linear" ? ContactLaw::Type::linear : ContactLaw::Type::hertz;
    }
    s.law.normal_stiffness = get_positive(prm, "contact/", "normal stiffness");
    s.law.normal_damping   = get_number(prm, "contact/", "normal damping");
    require(
      s.law.normal_damping >= 0., "contact/normal damping", prm.get("normal damping"), ">= 0");
    s.law.tangential_stiffness = trim(prm.get("tangential stiffness")).empty()
                                   ? s.law.normal_stiffness * (dimension == 3 ? 2. / 7. : 1. / 3.)
                                   : get_number(prm, "contact/", "tangential stiffness");
    require(s.law.tangential_stiffness >= 0.,
            "contact/tangential stiffness",
            prm.get("tangential stiffness"),
            ">= 0 (or empty)");
    s.law.tangential_damping = trim(prm.get("tangential damping")).empty()
                                 ? 0.5 * s.law.normal_damping
                                 : get_number(prm, "contact/", "tangential damping");
    require(s.law.tangential_damping >= 0.,
            "contact/tangential damping",
            prm.get("tangential damping"),
            ">= 0 (or empty)");
    s.law.friction = get_number(prm, "contact/", "friction");
    require(s.law.friction >= 0., "contact/friction", prm.get("friction"), ">= 0");
    s.law.rolling_friction = get_number(prm, "contact/", "rolling friction");
    require(s.law.rolling_friction >= 0.,
            "contact/rolling friction",
            prm.get("rolling friction"),
            ">= 0");
    minimum_steps_per_contact = get_number(prm, "contact/", "steps per contact");
    require(minimum_steps_per_contact >= 10.,
            "contact/steps per contact",
            prm.get("steps per contact"),
            "a number >= 10");
    prm.leave_subsection();

    prm.enter_subsection("shear");
    s.shear_rate      = get_number(prm, "shear/", "shear rate");
    inertial_number   = get_number(prm, "shear/", "inertial number");
    s.target_pressure = get_number(prm, "shear/", "pressure");
    s.barostat_rate   = get_positive(prm, "shear/", "barostat rate");
    require(s.target_pressure >= 0., "shear/pressure", prm.get("pressure"), ">= 0");
    require(inertial_number >= 0., "shear/inertial number", prm.get("inertial number"), ">= 0");
    if (inertial_number > 0.)
      {
        require(s.target_pressure > 0.,
                "shear/inertial number",
                prm.get("inertial number"),
                "0 unless shear/pressure > 0 (I needs the imposed pressure)");
        require(s.shear_rate == 0.,
                "shear/shear rate",
                prm.get("shear rate"),
                "0 with an inertial number (the rate is I sqrt(p / rho_s) / d)");
        s.shear_rate = inertial_number * std::sqrt(s.target_pressure / s.grain_density) / diameter;
      }
    prm.leave_subsection();

    prm.enter_subsection("time stepping");
    s.time_step = get_positive(prm, "time stepping/", "time step");
    steps       = get_count(prm, "time stepping/", "steps", 1, 1000000000);
    {
      const double t_c = shortest_contact_time(*this);
      require(std::isfinite(t_c),
              "contact/normal damping",
              text_of(s.law.normal_damping),
              "a damping below 2 sqrt(k_n / m_eff) (this one is overdamped: no contact time)");
      require(t_c / s.time_step >= minimum_steps_per_contact,
              "time stepping/time step",
              text_of(s.time_step),
              "<= " + text_of(t_c / minimum_steps_per_contact) +
                ": the contact time of two of the smallest grains, " + text_of(t_c) +
                ", over contact/steps per contact = " + text_of(minimum_steps_per_contact));
    }
    prm.leave_subsection();

    // the cubic box of the initial placement
    {
      // the mean of (d / d_mean)^dim over the uniform distribution of diameters
      const double a = 1. - 0.5 * polydispersity, b = 1. + 0.5 * polydispersity;
      const double mean_power =
        polydispersity == 0.
          ? 1.
          : (std::pow(b, dimension + 1) - std::pow(a, dimension + 1)) / ((dimension + 1) * (b - a));
      const double solid = count * grain_volume(dimension, diameter) * mean_power;
      const double L     = std::pow(solid / initial_solid_fraction, 1. / dimension);
      for (unsigned int d = 0; d < 3; ++d)
        s.box_lengths[d] = L;
      const double reach = 3. * diameter * (1. + 0.5 * polydispersity) * (1. + s.skin);
      require(L >= reach,
              "grains/count",
              std::to_string(count),
              "enough grains for a box of at least three neighbour-list reaches (" +
                text_of(reach) + "; this box is " + text_of(L) + ")");
    }

    prm.enter_subsection("sampling");
    sample_start    = get_count(prm, "sampling/", "start", 0, 1000000000);
    sample_interval = get_count(prm, "sampling/", "interval", 1, 1000000000);
    blocks          = get_count(prm, "sampling/", "blocks", 2, 1000);
    require(sample_start < steps,
            "sampling/start",
            prm.get("start"),
            "a step before time stepping/steps = " + std::to_string(steps));
    require((steps - sample_start) / sample_interval >= blocks,
            "sampling/interval",
            prm.get("interval"),
            "an interval that gives at least sampling/blocks = " + std::to_string(blocks) +
              " samples between sampling/start and time stepping/steps");
    prm.leave_subsection();

    prm.enter_subsection("output");
    output_directory        = trim(prm.get("directory"));
    replace_existing_output = prm.get_bool("replace existing output");
    progress                = prm.get_bool("progress");
    snapshot_interval       = get_count(prm, "output/", "snapshot interval", 0, 1000000000);
    require(snapshot_interval == 0 || steps / snapshot_interval <= 100000,
            "output/snapshot interval",
            prm.get("snapshot interval"),
            "0 or an interval that writes at most 100000 snapshots");
    prm.leave_subsection();
  }

  GrainParameters
  read_grain_parameters(ParameterHandler &handler, const std::string &file, const bool resume)
  {
    GrainParameters::declare(handler);
    read_parameter_file(handler, file);
    GrainParameters p;
    p.parameter_file = file;
    p.parse(handler);
    p.checkpoint.resume = resume;
    OutputDirectory::check(p.output_directory, p.replace_existing_output, resume);
    return p;
  }

  namespace
  {
    /**
     * Places @p prm.count grains at random without overlap (random
     * sequential placement, largest first) in the box, at rest relative to
     * the shear profile; InputError naming the initial solid fraction if
     * a grain finds no place.
     */
    template <int dim>
    void place_grains(const GrainParameters &prm, GranularSystem<dim> &system)
    {
      std::mt19937_64                        random(prm.seed);
      std::uniform_real_distribution<double> unit(0., 1.);
      std::vector<double>                    diameters(prm.count);
      for (auto &d : diameters)
        d = prm.diameter * (1. + prm.polydispersity * (unit(random) - 0.5));
      std::sort(diameters.begin(), diameters.end(), std::greater<>());
      const auto &L = prm.settings.box_lengths;
      // a grid of cells of the largest diameter for the overlap checks
      const double                  cell = diameters.front();
      std::array<unsigned int, dim> cells;
      unsigned int                  total = 1;
      for (unsigned int d = 0; d < dim; ++d)
        total *= (cells[d] = std::max(1u, static_cast<unsigned int>(L[d] / cell)));
      std::vector<std::vector<unsigned int>> grid(total);
      std::vector<std::array<double, dim>>   placed;
      auto index_of = [&](const std::array<double, dim> &x, std::array<int, dim> &c) {
        unsigned int index = 0, stride = 1;
        for (unsigned int d = 0; d < dim; ++d)
          {
            c[d] = std::min<int>(cells[d] - 1, static_cast<int>(x[d] / L[d] * cells[d]));
            index += c[d] * stride;
            stride *= cells[d];
          }
        return index;
      };
      for (unsigned int k = 0; k < prm.count; ++k)
        {
          bool found = false;
          for (unsigned int attempt = 0; attempt < 100000 && !found; ++attempt)
            {
              std::array<double, dim> x;
              for (unsigned int d = 0; d < dim; ++d)
                x[d] = unit(random) * L[d];
              std::array<int, dim> c;
              index_of(x, c);
              bool free = true;
              for (unsigned int n = 0; n < std::pow(3, dim) && free; ++n)
                {
                  unsigned int index = 0, stride = 1, rest = n;
                  for (unsigned int d = 0; d < dim; ++d)
                    {
                      const int cd = (c[d] + int(rest % 3) - 1 + int(cells[d])) % int(cells[d]);
                      rest /= 3;
                      index += cd * stride;
                      stride *= cells[d];
                    }
                  for (const unsigned int j : grid[index])
                    {
                      double r2 = 0.;
                      for (unsigned int d = 0; d < dim; ++d)
                        {
                          double r = x[d] - placed[j][d];
                          r -= L[d] * std::round(r / L[d]);
                          r2 += r * r;
                        }
                      const double reach = 0.5 * (diameters[k] + diameters[j]);
                      if (r2 < reach * reach)
                        {
                          free = false;
                          break;
                        }
                    }
                }
              if (!free)
                continue;
              found = true;
              grid[index_of(x, c)].push_back(placed.size());
              placed.push_back(x);
              std::array<double, dim> v{};
              v[0] = prm.settings.shear_rate * (x[1] - 0.5 * L[1]);
              system.add_grain(x, 0.5 * diameters[k], v);
            }
          require(found,
                  "grains/initial solid fraction",
                  text_of(prm.initial_solid_fraction),
                  "a lower solid fraction: grain " + std::to_string(k) +
                    " found no place after 100000 random tries");
        }
      system.initialize();
    }

    /// The grains as VTK points: velocity, diameter, spin, frozen.
    template <int dim>
    std::string snapshot_vtu(const GranularSystem<dim> &system)
    {
      const unsigned int                  n    = system.n_grains();
      std::vector<run_support::PointData> data = {{"diameter", std::vector<double>(n)},
                                                  {"spin_z", std::vector<double>(n)},
                                                  {"frozen", std::vector<double>(n)}};
      for (unsigned int i = 0; i < n; ++i)
        {
          data[0].values[i] = 2. * system.radius[i];
          data[1].values[i] = system.spin[i][2];
          data[2].values[i] = system.frozen[i];
        }
      return run_support::points_vtu<dim>(system.position, system.velocity, data, n);
    }

    /// The measures of one sample, in the order of samples.csv's columns.
    constexpr unsigned int n_series               = 12;
    const char            *series_names[n_series] = {"box_height",
                                                     "solid_fraction",
                                                     "normal_pressure",
                                                     "shear_stress",
                                                     "first_normal_stress_difference",
                                                     "second_normal_stress_difference",
                                                     "mean_spin",
                                                     "granular_temperature",
                                                     "coordination_number",
                                                     "sliding_fraction",
                                                     "largest_overlap",
                                                     "kinetic_pressure"};

    template <int dim>
    std::array<double, n_series> sample_of(const GranularSystem<dim> &system)
    {
      std::array<double, n_series> m{};
      const auto                   sigma   = system.stress();
      const auto                   kinetic = system.stress(true);
      m[0]                                 = system.box()[1];
      m[1]                                 = system.solid_fraction();
      m[2]                                 = -sigma[1][1];
      m[3]                                 = sigma[0][1];
      m[4]                                 = sigma[0][0] - sigma[1][1];
      m[5]                                 = dim == 3 ? sigma[1][1] - sigma[dim - 1][dim - 1] : 0.;
      double spin = 0., temperature = 0., moving = 0.;
      for (unsigned int i = 0; i < system.n_grains(); ++i)
        if (!system.frozen[i])
          {
            spin += system.spin[i][2];
            moving += 1.;
          }
      // T = tr(kinetic stress) / (dim n): the mean of m v'^2 per component
      for (unsigned int d = 0; d < dim; ++d)
        temperature -= kinetic[d][d];
      double volume = 1.;
      for (unsigned int d = 0; d < dim; ++d)
        volume *= system.box()[d];
      m[6]  = spin / moving;
      m[7]  = temperature * volume / (dim * moving);
      m[8]  = 2. * system.n_contacts() / moving;
      m[9]  = system.n_contacts() > 0 ? double(system.n_sliding()) / system.n_contacts() : 0.;
      m[10] = system.largest_overlap();
      m[11] = -kinetic[1][1];
      return m;
    }

    /**
     * The mean of @p values and its standard error from @p blocks block
     * means (the block length should exceed the correlation time: the
     * errors of a too short run are too small; state the blocks).
     */
    std::pair<double, double> block_average(const std::vector<double> &values,
                                            const unsigned int         blocks)
    {
      const std::size_t   length = values.size() / blocks;
      std::vector<double> means(blocks, 0.);
      for (unsigned int b = 0; b < blocks; ++b)
        {
          for (std::size_t k = 0; k < length; ++k)
            means[b] += values[b * length + k];
          means[b] /= length;
        }
      double mean = 0., square = 0.;
      for (const double m : means)
        mean += m / blocks;
      for (const double m : means)
        square += (m - mean) * (m - mean);
      return {mean, std::sqrt(square / (blocks * (blocks - 1.)))};
    }

    template <int dim>
    int run_dim(const GrainParameters &prm, const std::string &dir, Summary &summary)
    {
      const GrainSettings &s = prm.settings;
      GranularSystem<dim>  system(s);
      place_grains(prm, system);
      summary.set("n_grains", system.n_grains());
      const double t_c       = shortest_contact_time(prm);
      const double mean_pair = 0.5 * grain_mass(prm, prm.diameter);
      summary.set_measure("contact_time", s.law.contact_time(mean_pair));
      summary.set_measure("restitution", s.law.restitution(mean_pair));
      summary.set_measure("steps_per_contact", t_c / s.time_step);
      summary.set_measure("shear_rate", s.shear_rate);
      summary.set_measure("initial_solid_fraction", system.solid_fraction());

      std::vector<std::vector<double>> series(n_series);
      std::ostringstream               csv;
      csv << "step,time";
      for (const char *name : series_names)
        csv << ',' << name;
      csv << '\n';
      csv.precision(10);
      run_support::Snapshots snapshots(dir);
      double                 largest_overlap = 0.;
      // the slab profile across y (in y / L_y: L_y moves with the barostat;
      // slabs of two diameters of the initial, loose box):
      // per slab the summed solid volume, x velocity, spin and grain count
      const unsigned int  slabs = std::max(1L, std::lround(0.5 * s.box_lengths[1] / prm.diameter));
      std::vector<double> slab_solid(slabs, 0.), slab_velocity(slabs, 0.), slab_spin(slabs, 0.),
        slab_count(slabs, 0.);
      double slab_volume  = 0.; // summed over the samples
      double earlier_wall = 0.;

      namespace fs                 = std::filesystem;
      const std::string checkpoint = dir + "/checkpoint/state.bin";
      const auto        start      = std::chrono::steady_clock::now();
      auto              elapsed    = [&]() {
        return earlier_wall +
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      };
      auto save_checkpoint = [&]() {
        std::ostringstream out(std::ios::binary);
        system.save(out);
        snapshots.save(out);
        std::string rows = csv.str();
        double      wall = elapsed();
        binary::Writer{out}(series,
                            rows,
                            largest_overlap,
                            wall,
                            slab_solid,
                            slab_velocity,
                            slab_spin,
                            slab_count,
                            slab_volume);
        fs::create_directories(dir + "/checkpoint");
        write_file_atomically(checkpoint, out.str());
        write_file_atomically(dir + "/samples.csv", rows);
      };
      unsigned int first_step = 1;
      if (prm.checkpoint.resume && fs::exists(checkpoint))
        {
          std::ifstream in(checkpoint, std::ios::binary);
          system.load(in);
          snapshots.load(in);
          std::string rows;
          binary::Reader{in}(series,
                             rows,
                             largest_overlap,
                             earlier_wall,
                             slab_solid,
                             slab_velocity,
                             slab_spin,
                             slab_count,
                             slab_volume);
          csv.str("");
          csv << rows;
          first_step = system.steps() + 1;
          summary.set_measure("resumed_at_step", first_step);
          if (prm.progress)
            std::cout << "resuming " << dir << " at step " << first_step << std::endl;
        }
      auto last_checkpoint = std::chrono::steady_clock::now();

      for (unsigned int step = first_step; step <= prm.steps; ++step)
        {
          system.step();
          largest_overlap = std::max(largest_overlap, system.largest_overlap());
          if (const std::string where = system.instability(); !where.empty())
            {
              std::ostringstream m;
              m << "the grains went unstable at step " << step << " (t = " << system.time()
                << "): " << where << "; stiffen contact/normal stiffness or lower time "
                << "stepping/time step = " << s.time_step;
              write_file_atomically(dir + "/samples.csv", csv.str());
              return run_support::fail(summary, m.str());
            }
          if (prm.snapshot_interval > 0 && step % prm.snapshot_interval == 0)
            snapshots.write(system.time(), snapshot_vtu(system));
          if (step >= prm.sample_start && (step - prm.sample_start) % prm.sample_interval == 0)
            {
              const auto m = sample_of(system);
              {
                const double height = system.box()[1];
                double       volume = height / slabs;
                for (unsigned int d = 0; d < dim; ++d)
                  if (d != 1)
                    volume *= system.box()[d];
                slab_volume += volume;
                for (unsigned int i = 0; i < system.n_grains(); ++i)
                  if (!system.frozen[i])
                    {
                      const double       y = std::max(system.position[dim * i + 1] / height, 0.);
                      const unsigned int k =
                        std::min<unsigned int>(slabs - 1, static_cast<unsigned int>(y * slabs));
                      slab_solid[k] += grain_volume(dim, 2. * system.radius[i]);
                      slab_velocity[k] += system.velocity[dim * i];
                      slab_spin[k] += system.spin[i][2];
                      slab_count[k] += 1.;
                    }
              }
              csv << step << ',' << system.time();
              for (unsigned int k = 0; k < n_series; ++k)
                {
                  series[k].push_back(m[k]);
                  csv << ',' << m[k];
                }
              csv << '\n';
              if (prm.progress && series[0].size() % 100 == 0)
                std::cout << "step " << step << "  t = " << system.time() << "  phi = " << m[1]
                          << "  mu = " << m[3] / m[2] << "  P_yy = " << m[2] << std::endl;
            }
          if (Interruption::requested())
            {
              save_checkpoint();
              summary.set("status", "interrupted");
              summary.set("message",
                          Interruption::signal_name() + " at step " + std::to_string(step) +
                            ": checkpoint written; continue with micropolar --resume");
              std::cerr << "micropolar: " << Interruption::signal_name() << " at step " << step
                        << ": checkpoint written in " << dir
                        << "/checkpoint; continue with micropolar --resume" << std::endl;
              return exit_interrupted;
            }
          if (step < prm.steps && prm.checkpoint.due(step, last_checkpoint))
            {
              save_checkpoint();
              last_checkpoint = std::chrono::steady_clock::now();
            }
        }
      const double wall = elapsed();
      write_file_atomically(dir + "/samples.csv", csv.str());
      snapshots.finish(summary);

      // block averages with standard errors
      for (unsigned int k = 0; k < n_series; ++k)
        {
          if (dim == 2 && k == 5)
            continue;
          const auto [mean, error] = block_average(series[k], prm.blocks);
          summary.set_measure(series_names[k], mean);
          summary.set_measure(std::string(series_names[k]) + "_standard_error", error);
        }
      {
        // ratios from block means: mu_eff = sigma_xy / P_yy, I, spin / (-gamma_dot / 2)
        const std::size_t   length = series[2].size() / prm.blocks;
        std::vector<double> mu, inertial, spin;
        for (unsigned int b = 0; b < prm.blocks; ++b)
          {
            double p = 0., tau = 0., w = 0.;
            for (std::size_t k = 0; k < length; ++k)
              {
                p += series[2][b * length + k] / length;
                tau += series[3][b * length + k] / length;
                w += series[6][b * length + k] / length;
              }
            mu.push_back(tau / p);
            inertial.push_back(s.shear_rate * prm.diameter / std::sqrt(p / s.grain_density));
            spin.push_back(s.shear_rate != 0. ? w / (-0.5 * s.shear_rate) : 0.);
          }
        const auto m = block_average(mu, prm.blocks);
        summary.set_measure("stress_ratio", m.first);
        summary.set_measure("stress_ratio_standard_error", m.second);
        const auto i = block_average(inertial, prm.blocks);
        summary.set_measure("inertial_number", i.first);
        summary.set_measure("inertial_number_standard_error", i.second);
        if (s.shear_rate != 0.)
          {
            const auto w = block_average(spin, prm.blocks);
            summary.set_measure("spin_over_half_vorticity", w.first);
            summary.set_measure("spin_over_half_vorticity_standard_error", w.second);
          }
        const double p = summary.measure("normal_pressure");
        summary.set_measure("stiffness_level", s.law.normal_stiffness / (p * prm.diameter));
      }
      {
        // profile.csv: the window-averaged slab profile; the solid fraction
        // counts a grain in the slab of its centre
        std::ostringstream profile;
        profile
          << "# averaged over " << series[0].size() << " samples from step " << prm.sample_start
          << "; y in units of the box height, mean height " << summary.measure("box_height") << "\n"
          << "y_over_height,solid_fraction,velocity_x,spin_z,half_vorticity_z,grain_samples\n";
        profile.precision(10);
        const double height = summary.measure("box_height"), dy = 1. / slabs;
        auto         mean = [&](const std::vector<double> &sum, const unsigned int j) {
          return slab_count[j] > 0. ? sum[j] / slab_count[j] : 0.;
        };
        for (unsigned int k = 0; k < slabs; ++k)
          {
            const unsigned int lo = k == 0 ? 0 : k - 1, hi = k + 1 == slabs ? k : k + 1;
            const double       half_vorticity = -0.5 *
                                          (mean(slab_velocity, hi) - mean(slab_velocity, lo)) /
                                          ((hi - lo) * dy * height);
            profile << (k + 0.5) * dy << ',' << slab_solid[k] / slab_volume << ','
                    << mean(slab_velocity, k) << ',' << mean(slab_spin, k) << ',' << half_vorticity
                    << ',' << slab_count[k] << '\n';
          }
        write_file_atomically(dir + "/profile.csv", profile.str());
      }
      summary.set_measure("largest_overlap_over_run", largest_overlap);
      summary.set_measure("samples", series[0].size());
      summary.set_measure("blocks", prm.blocks);
      summary.set_measure("steps", prm.steps);
      summary.set_measure("time_step", s.time_step);
      summary.set_measure("neighbour_list_builds", system.n_builds());
      summary.set_measure("run_time_s", wall);
      summary.set_measure("grain_steps_per_second", system.n_grains() * double(prm.steps) / wall);
      return exit_success;
    }

    /// The entries a resumed run may change: they do not change its result.
    const std::set<std::string> free_entries = {"output/progress",
                                                "grains/threads",
                                                "checkpoint/interval steps",
                                                "checkpoint/interval seconds"};
  } // namespace

  int run_grain_job(const GrainParameters  &prm,
                    const ParameterHandler &handler,
                    MPI_Comm                comm,
                    Summary                *summary_out)
  {
    const std::string &target = prm.output_directory;
    const bool         resume = prm.checkpoint.resume;
    Summary            summary;
    int                code = exit_success;
    on_rank_zero(comm, [&]() {
      const std::string dir   = OutputDirectory::begin(target, resume);
      const auto        start = std::chrono::steady_clock::now();
      summary.set("scene", prm.scene_name);
      summary.set("parameter_file", prm.parameter_file);
      summary.set("module", "grains");
      summary.set("dimension", prm.dimension);
      summary.set("contact_law", prm.settings.law.name());
      summary.set("integrator",
                  "velocity Verlet, damping at the half-step velocity (LAMMPS fix nve/sphere)");
      summary.set("status", "success");
      run_support::record_parameters(handler, dir, resume, free_entries);
      try
        {
          code = prm.dimension == 2 ? run_dim<2>(prm, dir, summary) : run_dim<3>(prm, dir, summary);
        }
      catch (const InputError &)
        {
          OutputDirectory::finish(target, exit_input_error);
          throw;
        }
      catch (const std::exception &e)
        {
          code = exit_internal_error;
          summary.set("status", "failed");
          summary.set("message", e.what());
          std::cerr << "micropolar: " << e.what() << std::endl;
        }
      summary.set("wall_time_s",
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      summary.write(dir + "/summary.json");
      OutputDirectory::finish(target, code);
    });
    code = Utilities::MPI::broadcast(comm, code, 0);
    if (summary_out)
      *summary_out = summary;
    return code;
  }
} // namespace micropolar::particles
