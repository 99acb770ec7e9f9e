#include <deal.II/base/data_out_base.h>
#include <deal.II/base/mpi.h>
#include <deal.II/base/utilities.h>

#include <micropolar/core/binary_io.h>
#include <micropolar/core/input_error.h>
#include <micropolar/core/output_directory.h>
#include <micropolar/core/parameter_file.h>
#include <micropolar/core/run_control.h>
#include <micropolar/particles/contact_parameters.h>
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
                      "shear: simple shear of a periodic packing (Lees-Edwards); chute: a layer "
                      "on a rough base of frozen grains under inclined gravity, periodic along "
                      "x (and z), with a free surface.");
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
    prm.declare_entry("initial packing",
                      "random",
                      Patterns::Anything(),
                      "random (random sequential placement at the initial solid fraction) or "
                      "lattice (scene/job = chute only: a simple cubic, or square, lattice of "
                      "spacing 1.001 times the largest diameter, filled layer by layer above "
                      "the base: a dense start).");
    prm.declare_entry("seed", "1", Patterns::Anything(), "Seed of the placement (0..2^63).");
    prm.declare_entry("threads", "1", Patterns::Anything(), "Threads over grains (1..256).");
    prm.declare_entry("skin",
                      "0.2",
                      Patterns::Anything(),
                      "Neighbour-list skin over the largest diameter (0 < skin <= 2).");
    prm.declare_entry("sort interval",
                      "1000",
                      Patterns::Anything(),
                      "Every this many steps the grains are renumbered in the order of the "
                      "neighbour list's cells, so that neighbours are close in memory (0: "
                      "never; 0..1e9). The grains' numbers in the snapshots are those they "
                      "were placed with.");
    prm.leave_subsection();

    prm.enter_subsection("contact");
    ContactParameters::declare(prm, false);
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

    prm.enter_subsection("chute");
    prm.declare_entry("angle",
                      "24",
                      Patterns::Anything(),
                      "The slope theta in degrees (0 <= theta < 60): gravity g (sin theta, "
                      "-cos theta) in the x-y plane.");
    prm.declare_entry("gravity", "1", Patterns::Anything(), "g (> 0).");
    prm.declare_entry("length", "10", Patterns::Anything(), "L_x, periodic (> 0).");
    prm.declare_entry("width", "10", Patterns::Anything(), "L_z, periodic (> 0; 3D).");
    prm.declare_entry("base diameter",
                      "1",
                      Patterns::Anything(),
                      "The diameter of the frozen grains of the rough base (> 0).");
    prm.declare_entry("base coverage",
                      "0.5",
                      Patterns::Anything(),
                      "The fraction of the base covered by its grains: of the area (3D, at "
                      "most 0.5) or of the length (2D, at most 0.7), placed at random "
                      "(chute/base = layer).");
    prm.declare_entry("base",
                      "layer",
                      Patterns::Anything(),
                      "layer: one layer of frozen grains on the flat wall, placed at random to "
                      "the base coverage; settled: grains of the base diameter (with the "
                      "polydispersity of the flowing ones) settled under gravity normal to the "
                      "wall, those with their centre below the base thickness frozen (cut "
                      "from a settled packing, as chute DEM does).");
    prm.declare_entry("base thickness",
                      "2",
                      Patterns::Anything(),
                      "chute/base = settled: the height of the cut in base diameters (1..5); "
                      "the base's top is taken at (thickness + 1/2) base diameters.");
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
    run_support::declare_output(prm, "position, diameter, velocity, spin");
    prm.declare_entry("initial state file",
                      "false",
                      Patterns::Bool(),
                      "true: write the grains as placed into initial_state.data, a LAMMPS "
                      "data file (atom_style sphere: id, type 1 moving or 2 frozen, diameter, "
                      "density, position), so that another code can start from the same "
                      "grains.");
    prm.leave_subsection();
  }

  void GrainParameters::parse(ParameterHandler &prm)
  {
    dimension = read_module_and_dimension(prm, "grains", "grains in a grain scene");
    checkpoint.parse(prm);
    prm.enter_subsection("scene");
    scene_name = get_name(prm, "scene/", "name");
    {
      const std::string name = trim(prm.get("job"));
      require(name == "shear" || name == "chute", "scene/job", name, "shear, chute");
      job = name == "shear" ? Job::shear : Job::chute;
    }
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
            "a number in (0, " + to_text(densest) +
              "] (random sequential placement; the barostat compacts the packing)");
    {
      const std::string packing = trim(prm.get("initial packing"));
      require(packing == "random" || packing == "lattice",
              "grains/initial packing",
              packing,
              "random, lattice");
      lattice = packing == "lattice";
    }
    seed      = get_count(prm, "grains/", "seed", 0, 9223372036854775807UL);
    s.threads = get_count(prm, "grains/", "threads", 1, 256);
    s.skin    = get_number(prm, "grains/", "skin");
    require(s.skin > 0. && s.skin <= 2., "grains/skin", prm.get("skin"), "a number in (0, 2]");
    s.sort_interval = get_count(prm, "grains/", "sort interval", 0, 1000000000);
    prm.leave_subsection();

    prm.enter_subsection("contact");
    contact.parse(prm, dimension, false);
    s.law = contact.law;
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

    prm.enter_subsection("chute");
    angle = get_number(prm, "chute/", "angle");
    require(angle >= 0. && angle < 60., "chute/angle", prm.get("angle"), "degrees in [0, 60)");
    const double gravity = get_positive(prm, "chute/", "gravity");
    const double length  = get_positive(prm, "chute/", "length");
    const double width   = get_positive(prm, "chute/", "width");
    base_diameter        = get_positive(prm, "chute/", "base diameter");
    base_coverage        = get_number(prm, "chute/", "base coverage");
    const double most    = dimension == 2 ? 0.7 : 0.5;
    require(job != Job::chute || (base_coverage > 0. && base_coverage <= most),
            "chute/base coverage",
            prm.get("base coverage"),
            "a fraction in (0, " + to_text(most) + "] (random placement jams above)");
    {
      const std::string base = trim(prm.get("base"));
      require(base == "layer" || base == "settled", "chute/base", base, "layer, settled");
      settled_base = base == "settled";
    }
    base_thickness = get_number(prm, "chute/", "base thickness");
    require(base_thickness >= 1. && base_thickness <= 5.,
            "chute/base thickness",
            prm.get("base thickness"),
            "a number of base diameters in [1, 5]");
    prm.leave_subsection();
    require(!lattice || job == Job::chute,
            "grains/initial packing",
            "lattice",
            "random with scene/job = shear (the lattice is a dense start for the chute)");
    if (job == Job::chute)
      {
        require(s.shear_rate == 0. && s.target_pressure == 0.,
                s.shear_rate != 0. ? "shear/shear rate" : "shear/pressure",
                s.shear_rate != 0. ? to_text(s.shear_rate) : to_text(s.target_pressure),
                "0 with scene/job = chute (gravity drives the chute)");
        s.periodic_y  = false;
        s.bottom_wall = true;
        s.gravity     = {
              {gravity * std::sin(angle * M_PI / 180.), -gravity * std::cos(angle * M_PI / 180.), 0.}};
        base_top = settled_base ? (base_thickness + 0.5) * base_diameter : base_diameter;
      }

    prm.enter_subsection("time stepping");
    s.time_step = get_positive(prm, "time stepping/", "time step");
    steps       = get_count(prm, "time stepping/", "steps", 1, 1000000000);
    contact.check_time_step(s.time_step,
                            0.5 * grain_mass(*this, diameter * (1. - 0.5 * polydispersity)),
                            "two of the smallest grains");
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
      if (job == Job::chute)
        {
          // periodic x (and z); the grains start in y between the base and
          // the height that gives the initial solid fraction
          s.box_lengths[0]  = length;
          s.box_lengths[2]  = width;
          const double area = dimension == 2 ? length : length * width;
          s.box_lengths[1]  = base_top + solid / (initial_solid_fraction * area) + diameter;
          if (lattice)
            {
              const double spacing   = lattice_spacing();
              unsigned int per_layer = 1;
              for (unsigned int d = 0; d < dimension; ++d)
                if (d != 1)
                  per_layer *= static_cast<unsigned int>(s.box_lengths[d] / spacing);
              require(per_layer > 0,
                      "chute/length",
                      to_text(length),
                      "at least one lattice spacing (" + to_text(spacing) + ")");
              const unsigned int layers = (count + per_layer - 1) / per_layer;
              s.box_lengths[1]          = base_top + layers * spacing + diameter;
            }
        }
      const double reach = 3. * diameter * (1. + 0.5 * polydispersity) * (1. + s.skin);
      if (job == Job::shear)
        require(L >= reach,
                "grains/count",
                std::to_string(count),
                "enough grains for a box of at least three neighbour-list reaches (" +
                  to_text(reach) + "; this box is " + to_text(L) + ")");
      else
        for (unsigned int d = 0; d < dimension; ++d)
          if (d != 1)
            require(s.box_lengths[d] >= reach,
                    d == 0 ? "chute/length" : "chute/width",
                    to_text(s.box_lengths[d]),
                    "at least three neighbour-list reaches (" + to_text(reach) + ")");
    }

    prm.enter_subsection("sampling");
    run_support::parse_sampling_window(prm, steps, sample_start, sample_interval);
    blocks = get_count(prm, "sampling/", "blocks", 2, 1000);
    require((steps - sample_start) / sample_interval >= blocks,
            "sampling/interval",
            prm.get("interval"),
            "an interval that gives at least sampling/blocks = " + std::to_string(blocks) +
              " samples between sampling/start and time stepping/steps");
    prm.leave_subsection();

    prm.enter_subsection("output");
    run_support::parse_output(
      prm, steps, output_directory, replace_existing_output, progress, snapshot_interval);
    initial_state_file = prm.get_bool("initial state file");
    prm.leave_subsection();
  }

  GrainParameters
  read_grain_parameters(ParameterHandler &handler, const std::string &file, const bool resume)
  {
    return run_support::read_parameters<GrainParameters>(handler, file, resume);
  }

  namespace
  {
    /**
     * Random sequential placement: puts grains of @p diameters (largest
     * first) one by one at random points of the box (in y only between
     * @p low and @p high, with the axes in @p flat_axis held at @p low: a
     * layer) where they overlap no grain placed before, periodic images
     * included along x, z (and y if @p periodic_y). Returns the positions;
     * InputError naming @p parameter (with @p value) if a grain finds no
     * place in 100000 tries.
     */
    template <int dim>
    std::vector<std::array<double, dim>> random_placement(std::vector<double>          diameters,
                                                          const std::array<double, 3> &L,
                                                          const double                 low,
                                                          const double                 high,
                                                          const bool                   periodic_y,
                                                          const bool                   layer,
                                                          std::mt19937_64             &random,
                                                          const std::string           &parameter,
                                                          const double                 value)
    {
      std::uniform_real_distribution<double> unit(0., 1.);
      // a grid of cells of the largest diameter for the overlap checks
      const double                  cell = *std::max_element(diameters.begin(), diameters.end());
      std::array<unsigned int, dim> cells;
      std::array<double, dim>       origin{}, extent;
      unsigned int                  total = 1;
      for (unsigned int d = 0; d < dim; ++d)
        {
          origin[d] = d == 1 ? low : 0.;
          extent[d] = d == 1 ? std::max(high - low, cell) : L[d];
          total *= (cells[d] = std::max(1u, static_cast<unsigned int>(extent[d] / cell)));
        }
      std::vector<std::vector<unsigned int>> grid(total);
      std::vector<std::array<double, dim>>   placed;
      auto index_of = [&](const std::array<double, dim> &x, std::array<int, dim> &c) {
        unsigned int index = 0, stride = 1;
        for (unsigned int d = 0; d < dim; ++d)
          {
            const double t = (x[d] - origin[d]) / extent[d];
            c[d]           = std::clamp(static_cast<int>(t * cells[d]), 0, int(cells[d]) - 1);
            index += c[d] * stride;
            stride *= cells[d];
          }
        return index;
      };
      for (unsigned int k = 0; k < diameters.size(); ++k)
        {
          bool found = false;
          for (unsigned int attempt = 0; attempt < 100000 && !found; ++attempt)
            {
              std::array<double, dim> x;
              for (unsigned int d = 0; d < dim; ++d)
                x[d] = d != 1  ? unit(random) * L[d]
                       : layer ? low
                               : low + unit(random) * (high - low);
              std::array<int, dim> c;
              index_of(x, c);
              bool free = true;
              for (unsigned int n = 0; n < std::pow(3, dim) && free; ++n)
                {
                  unsigned int index = 0, stride = 1, rest = n;
                  bool         outside = false;
                  for (unsigned int d = 0; d < dim; ++d)
                    {
                      int cd = c[d] + int(rest % 3) - 1;
                      rest /= 3;
                      const bool wraps = d != 1 || periodic_y;
                      if (!wraps && (cd < 0 || cd >= int(cells[d])))
                        outside = true;
                      cd = (cd + int(cells[d])) % int(cells[d]);
                      index += cd * stride;
                      stride *= cells[d];
                    }
                  if (outside)
                    continue;
                  for (const unsigned int j : grid[index])
                    {
                      double r2 = 0.;
                      for (unsigned int d = 0; d < dim; ++d)
                        {
                          double r = x[d] - placed[j][d];
                          if (d != 1 || periodic_y)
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
            }
          require(found,
                  parameter,
                  to_text(value),
                  "a lower value: grain " + std::to_string(k) +
                    " found no place after 100000 random tries");
        }
      return placed;
    }

    /// @p n diameters uniform in d (1 +- p/2), largest first.
    std::vector<double> random_diameters(const GrainParameters &prm,
                                         const unsigned int     n,
                                         const double           mean,
                                         std::mt19937_64       &random)
    {
      std::uniform_real_distribution<double> unit(0., 1.);
      std::vector<double>                    diameters(n);
      for (auto &d : diameters)
        d = mean * (1. + prm.polydispersity * (unit(random) - 0.5));
      std::sort(diameters.begin(), diameters.end(), std::greater<>());
      return diameters;
    }

    /// The grains of the simple shear: at random in the periodic box, with
    /// the velocity of the shear profile.
    template <int dim>
    void place_grains(const GrainParameters &prm, GranularSystem<dim> &system)
    {
      std::mt19937_64 random(prm.seed);
      const auto      diameters = random_diameters(prm, prm.count, prm.diameter, random);
      const auto     &L         = prm.settings.box_lengths;
      const auto      x         = random_placement<dim>(diameters,
                                           L,
                                           0.,
                                           L[1],
                                           true,
                                           false,
                                           random,
                                           "grains/initial solid fraction",
                                           prm.initial_solid_fraction);
      for (unsigned int k = 0; k < x.size(); ++k)
        {
          std::array<double, dim> v{};
          v[0] = prm.settings.shear_rate * (x[k][1] - 0.5 * L[1]);
          system.add_grain(x[k], 0.5 * diameters[k], v);
        }
      system.initialize();
    }

    /**
     * The grains of the chute: a rough base of frozen grains (diameter
     * chute/base diameter, placed at random in a layer on the flat wall,
     * touching it, to the coverage chute/base coverage), and above it the
     * flowing grains at random, at rest.
     */
    /**
     * The base cut from a settled packing (chute/base = settled): grains of
     * the base diameter, enough for a layer of (thickness + 1) diameters at
     * a solid fraction of 0.64, placed at random at 0.3 above the flat wall
     * and settled under gravity of the chute's magnitude normal to the wall,
     * with a rolling friction of at least 0.2, until their kinetic energy
     * is below 1e-6 m g d per grain (at least 5, at most 100 time units
     * sqrt(d/g)); returns the centres and radii of
     * those whose centre is below the thickness, and the settling time.
     */
    template <int dim>
    std::pair<std::vector<std::pair<std::array<double, dim>, double>>, double>
    settled_base(const GrainParameters &prm, std::mt19937_64 &random)
    {
      GrainSettings s = prm.settings;
      const double  g = std::hypot(s.gravity[0], s.gravity[1]);
      s.gravity       = {{0., -g, 0.}};
      // rolling resistance while settling: spheres on the flat wall would
      // otherwise roll on for ever (no dissipation without slip)
      s.law.rolling_friction = std::max(s.law.rolling_friction, 0.2);
      const double d         = prm.base_diameter;
      double       area      = 1.;
      for (unsigned int k = 0; k < dim; ++k)
        if (k != 1)
          area *= s.box_lengths[k];
      const double       volume = grain_volume(dim, d);
      const unsigned int count  = std::ceil(0.64 * area * (prm.base_thickness + 1.) * d / volume);
      s.box_lengths[1]          = count * volume / (0.3 * area) + d;
      GrainParameters settling  = prm;
      settling.diameter         = d;
      const auto          diameters = random_diameters(settling, count, d, random);
      const auto          x         = random_placement<dim>(diameters,
                                           s.box_lengths,
                                           0.5 * d,
                                           s.box_lengths[1] - 0.5 * d,
                                           false,
                                           false,
                                           random,
                                           "chute/base thickness",
                                           prm.base_thickness);
      GranularSystem<dim> system(s);
      for (unsigned int k = 0; k < x.size(); ++k)
        system.add_grain(x[k], 0.5 * diameters[k]);
      system.initialize();
      const double mass = prm.settings.grain_density * volume, unit = std::sqrt(d / g);
      while (system.time() < 100. * unit)
        {
          for (unsigned int k = 0; k < 1000; ++k)
            system.step(false);
          if (const std::string where = system.instability(); !where.empty())
            throw std::runtime_error("the settling of the base went unstable: " + where);
          if (system.time() >= 5. * unit && system.kinetic_energy() < 1e-6 * count * mass * g * d)
            break;
        }
      std::vector<std::pair<std::array<double, dim>, double>> base;
      for (unsigned int i = 0; i < system.n_grains(); ++i)
        if (system.position[dim * i + 1] < prm.base_thickness * d)
          {
            std::array<double, dim> c;
            for (unsigned int k = 0; k < dim; ++k)
              c[k] = system.position[dim * i + k];
            base.emplace_back(c, system.radius[i]);
          }
      return {base, system.time()};
    }

    template <int dim>
    double place_chute(const GrainParameters &prm, GranularSystem<dim> &system)
    {
      std::mt19937_64 random(prm.seed);
      const auto     &L    = prm.settings.box_lengths;
      const double    base = prm.base_diameter;
      double          area = 1.;
      for (unsigned int d = 0; d < dim; ++d)
        if (d != 1)
          area *= L[d];
      double settling_time = 0.;
      if (prm.settled_base)
        {
          const auto [grains, time] = settled_base<dim>(prm, random);
          for (const auto &[x, r] : grains)
            system.add_grain(x, r, {}, {}, true);
          settling_time = time;
        }
      else
        {
          const unsigned int n_base = std::max(
            1L,
            std::lround(prm.base_coverage * area / (dim == 2 ? base : M_PI * base * base / 4.)));
          const std::vector<double> base_diameters(n_base, base);
          const auto                b = random_placement<dim>(base_diameters,
                                               L,
                                               0.5 * base,
                                               0.5 * base,
                                               false,
                                               true,
                                               random,
                                               "chute/base coverage",
                                               prm.base_coverage);
          for (const auto &x : b)
            system.add_grain(x, 0.5 * base, {}, {}, true);
        }
      const auto diameters = random_diameters(prm, prm.count, prm.diameter, random);
      if (prm.lattice)
        {
          // layer by layer on the lattice above the base
          const double                  spacing = prm.lattice_spacing();
          std::array<unsigned int, dim> n{};
          for (unsigned int d = 0; d < dim; ++d)
            n[d] = d == 1 ? 1 : static_cast<unsigned int>(L[d] / spacing);
          const unsigned int per_layer = dim == 2 ? n[0] : n[0] * n[dim - 1];
          for (unsigned int k = 0; k < prm.count; ++k)
            {
              std::array<double, dim> x;
              const unsigned int      layer = k / per_layer, place = k % per_layer;
              x[0] = (place % n[0] + 0.5) * L[0] / n[0];
              x[1] = prm.base_top + (layer + 0.5) * spacing;
              if constexpr (dim == 3)
                x[2] = (place / n[0] + 0.5) * L[2] / n[2];
              system.add_grain(x, 0.5 * diameters[k]);
            }
          system.initialize();
          return settling_time;
        }
      const double margin = 0.5 * diameters.front();
      const auto   x      = random_placement<dim>(diameters,
                                           L,
                                           prm.base_top + margin,
                                           L[1] - margin,
                                           false,
                                           false,
                                           random,
                                           "grains/initial solid fraction",
                                           prm.initial_solid_fraction);
      for (unsigned int k = 0; k < x.size(); ++k)
        system.add_grain(x[k], 0.5 * diameters[k]);
      system.initialize();
      return settling_time;
    }

    /**
     * The grains as a LAMMPS data file (atom_style sphere): atom id, type
     * (1 moving, 2 frozen), diameter, density, position; the box of the
     * system (y from 0 to its height: the chute's base wall is at 0).
     */
    template <int dim>
    void write_lammps_data(const GranularSystem<dim> &system, const std::string &file)
    {
      const auto        &L = system.box();
      std::ostringstream out;
      out.precision(17);
      out << "micropolar grains as placed (" << dim << "D)\n\n"
          << system.n_grains() << " atoms\n2 atom types\n\n"
          << "0 " << L[0] << " xlo xhi\n0 " << L[1] << " ylo yhi\n"
          << (dim == 3 ? "0 " + to_text(L[2]) : std::string("-0.5 0.5")) << " zlo zhi\n\n"
          << "Atoms # sphere\n\n";
      for (unsigned int i = 0; i < system.n_grains(); ++i)
        {
          const double d      = 2. * system.radius[i];
          const double volume = grain_volume(dim, d);
          out << i + 1 << ' ' << (system.frozen[i] ? 2 : 1) << ' ' << d << ' '
              << system.mass[i] / volume << ' ' << system.position[dim * i] << ' '
              << system.position[dim * i + 1] << ' '
              << (dim == 3 ? system.position[dim * i + 2] : 0.) << '\n';
        }
      write_file_atomically(file, out.str());
    }

    /// The grains as VTK points: velocity, diameter, spin, frozen.
    template <int dim>
    std::string snapshot_vtu(const GranularSystem<dim> &system)
    {
      const unsigned int                  n    = system.n_grains();
      std::vector<run_support::PointData> data = {{"diameter", std::vector<double>(n)},
                                                  {"spin_z", std::vector<double>(n)},
                                                  {"frozen", std::vector<double>(n)},
                                                  {"grain", std::vector<double>(n)}};
      for (unsigned int i = 0; i < n; ++i)
        {
          data[0].values[i] = 2. * system.radius[i];
          data[1].values[i] = system.spin[i][2];
          data[2].values[i] = system.frozen[i];
          data[3].values[i] = system.id[i]; // the number it was placed with
        }
      return run_support::points_vtu<dim>(system.position, system.velocity, data, n);
    }

    /**
     * The samples of a run as series of named scalars: the rows of
     * samples.csv, and block averages with standard errors into the summary.
     */
    class SampleSeries
    {
    public:
      explicit SampleSeries(std::vector<std::string> names)
          : names(std::move(names))
          , values(this->names.size())
      {
        csv << "step,time";
        for (const auto &name : this->names)
          csv << ',' << name;
        csv << '\n';
        csv.precision(10);
      }

      void add(const unsigned long step, const double time, const std::vector<double> &sample)
      {
        times.push_back(time);
        csv << step << ',' << time;
        for (unsigned int k = 0; k < names.size(); ++k)
          {
            values[k].push_back(sample[k]);
            csv << ',' << sample[k];
          }
        csv << '\n';
      }

      std::size_t                size() const { return values[0].size(); }
      const std::vector<double> &operator[](const unsigned int k) const { return values[k]; }

      /// @p scale times the ratio of two series' means over each of @p blocks blocks.
      std::vector<double> block_ratios(const unsigned int numerator,
                                       const unsigned int denominator,
                                       const unsigned int blocks,
                                       const double       scale = 1.) const
      {
        const std::size_t   length = size() / blocks;
        std::vector<double> ratios;
        for (unsigned int b = 0; b < blocks; ++b)
          {
            double top = 0., bottom = 0.;
            for (std::size_t k = 0; k < length; ++k)
              {
                top += values[numerator][b * length + k];
                bottom += values[denominator][b * length + k];
              }
            ratios.push_back(scale * top / bottom);
          }
        return ratios;
      }

      /// The block average of @p scale times the ratio of two series' block means.
      std::pair<double, double> ratio(const unsigned int numerator,
                                      const unsigned int denominator,
                                      const unsigned int blocks,
                                      const double       scale = 1.) const
      {
        return run_support::block_average(block_ratios(numerator, denominator, blocks, scale),
                                          blocks);
      }

      /// The least-squares slope of series @p k against time.
      double slope(const unsigned int k) const
      {
        const double n  = size();
        double       tm = 0., vm = 0., tv = 0., tt = 0.;
        for (std::size_t j = 0; j < size(); ++j)
          tm += times[j] / n, vm += values[k][j] / n;
        for (std::size_t j = 0; j < size(); ++j)
          {
            tv += (times[j] - tm) * (values[k][j] - vm);
            tt += (times[j] - tm) * (times[j] - tm);
          }
        return tt > 0. ? tv / tt : 0.;
      }

      /// The change of series @p k from the first to the last sample over
      /// the time between them.
      double change_rate(const unsigned int k) const
      {
        return size() > 1 ? (values[k].back() - values[k].front()) / duration() : 0.;
      }

      /// The mean of series @p k over the samples after the first.
      double mean_after_first(const unsigned int k) const
      {
        double sum = 0.;
        for (std::size_t j = 1; j < size(); ++j)
          sum += values[k][j];
        return size() > 1 ? sum / (size() - 1) : 0.;
      }

      /// The time from the first to the last sample.
      double duration() const { return times.empty() ? 0. : times.back() - times.front(); }

      /// The mean of series @p k over block @p b of @p blocks.
      double block_mean(const unsigned int k, const unsigned int b, const unsigned int blocks) const
      {
        const std::size_t length = size() / blocks;
        double            sum    = 0.;
        for (std::size_t j = 0; j < length; ++j)
          sum += values[k][b * length + j];
        return sum / length;
      }

      /// Every series' block mean and standard error into @p summary.
      void report(Summary &summary, const unsigned int blocks) const
      {
        for (unsigned int k = 0; k < names.size(); ++k)
          {
            const auto [mean, error] = run_support::block_average(values[k], blocks);
            summary.set_measure(names[k], mean);
            summary.set_measure(names[k] + "_standard_error", error);
          }
      }

      void write(const std::string &dir) const
      {
        write_file_atomically(dir + "/samples.csv", csv.str());
      }

      void save(std::ostream &out) const
      {
        const std::string rows = csv.str();
        binary::Writer{out}(values, times, rows);
      }

      void load(std::istream &in)
      {
        std::string rows;
        binary::Reader{in}(values, times, rows);
        csv.str("");
        csv << rows;
      }

    private:
      std::vector<std::string>         names;
      std::vector<std::vector<double>> values;
      std::vector<double>              times;
      std::ostringstream               csv;
    };

    /**
     * Profiles across y in slabs of equal thickness from y = 0 up to
     * @p height (the box height if @p relative: it moves with the barostat):
     * solid fraction (a grain counts in the slab of its centre), x velocity,
     * spin, and the stresses sigma_xy and sigma_yy: their kinetic part
     * relative to the slab's mean velocity, their contact part split
     * between the slabs that each branch vector crosses in proportion to
     * the length inside (the line integral of model.md 6 with a kernel that
     * is one in the slab). sigma_xy is the flux of x momentum across planes
     * normal to y (r_y f_x). Sums over the samples, written as averages.
     */
    template <int dim>
    class SlabProfile
    {
    public:
      SlabProfile(const unsigned int slabs, const double height, const bool relative)
          : slabs(slabs)
          , height(height)
          , relative(relative)
          , sums(slabs, std::array<double, n_columns>{})
      {
      }

      void record(const GranularSystem<dim> &system)
      {
        const double top   = relative ? system.box()[1] : height;
        const double width = top / slabs;
        double       area  = 1.; // of a slab's face
        for (unsigned int d = 0; d < dim; ++d)
          if (d != 1)
            area *= system.box()[d];
        const double volume  = width * area;
        auto         slab_of = [&](const double y) {
          return std::min<unsigned int>(slabs - 1,
                                        static_cast<unsigned int>(std::max(y, 0.) / width));
        };
        std::vector<std::array<double, 3>> mean(slabs, {{0., 0., 0.}}); // m, m v_x, m v_y
        for (unsigned int i = 0; i < system.n_grains(); ++i)
          if (!system.frozen[i])
            {
              const unsigned int k = slab_of(system.position[dim * i + 1]);
              mean[k][0] += system.mass[i];
              mean[k][1] += system.mass[i] * system.velocity[dim * i];
              mean[k][2] += system.mass[i] * system.velocity[dim * i + 1];
            }
        for (unsigned int i = 0; i < system.n_grains(); ++i)
          if (!system.frozen[i])
            {
              const unsigned int k  = slab_of(system.position[dim * i + 1]);
              auto              &c  = sums[k];
              const double       m  = system.mass[i];
              const double       ux = system.velocity[dim * i] - mean[k][1] / mean[k][0];
              const double       uy = system.velocity[dim * i + 1] - mean[k][2] / mean[k][0];
              c[0] += m / system.get_settings().grain_density / volume; // solid fraction
              c[1] += system.velocity[dim * i];
              c[2] += system.spin[i][2];
              c[3] += 1.;
              c[4] -= m * ux * uy / volume; // kinetic sigma_xy
              c[5] -= m * uy * uy / volume; // kinetic sigma_yy
            }
        // the mass above a plane, averaged over the planes of each slab: a
        // grain counts with the part of the slab below its centre
        for (unsigned int i = 0; i < system.n_grains(); ++i)
          if (!system.frozen[i])
            {
              const double y = system.position[dim * i + 1];
              for (unsigned int k = 0; k < slabs && k * width < y; ++k)
                sums[k][8] += system.mass[i] * std::min((y - k * width) / width, 1.) / area;
            }
        system.for_each_contact(
          [&](unsigned int, const unsigned int j, const Vector3 &r, const Vector3 &f) {
            const double yj = system.position[dim * j + 1], yi = yj + r[1];
            const double lo = std::min(yi, yj), hi = std::max(yi, yj);
            auto         add = [&](const unsigned int k, const double share) {
              sums[k][6] -= share * r[1] * f[0] / volume; // contact sigma_xy (r_y f_x)
              sums[k][7] -= share * r[1] * f[1] / volume; // contact sigma_yy
            };
            if (hi - lo < 1e-12 * width)
              {
                add(slab_of(0.5 * (lo + hi)), 1.);
                return;
              }
            const unsigned int first = slab_of(lo), last = slab_of(hi);
            for (unsigned int k = first; k <= last; ++k)
              {
                // the first and last slabs also take what lies below 0 and above the top
                const double from = k == first ? lo : k * width;
                const double to   = k == last ? hi : (k + 1) * width;
                add(k, (to - from) / (hi - lo));
              }
          });
        ++samples;
      }

      /// The window averages of one slab.
      struct Row
      {
        double y, solid_fraction, velocity_x, spin_z, sigma_xy, sigma_yy, grains;
        double mass_above; ///< per unit area, over the slab's planes
      };

      /// The slabs' averages; @p mean_height the mean box height if relative.
      std::vector<Row> rows(const double mean_height) const
      {
        std::vector<Row> result;
        const double     width = (relative ? mean_height : height) / slabs;
        const double     n     = std::max(samples, 1u);
        for (unsigned int k = 0; k < slabs; ++k)
          {
            const auto &c = sums[k];
            Row         row;
            row.y              = (k + 0.5) * width;
            row.solid_fraction = c[0] / n;
            row.velocity_x     = c[3] > 0. ? c[1] / c[3] : 0.;
            row.spin_z         = c[3] > 0. ? c[2] / c[3] : 0.;
            row.sigma_xy       = (c[4] + c[6]) / n;
            row.sigma_yy       = (c[5] + c[7]) / n;
            row.grains         = c[3] / n;
            row.mass_above     = c[8] / n;
            result.push_back(row);
          }
        return result;
      }

      void write(const std::string &dir, const double mean_height, const std::string &comment) const
      {
        const auto         r = rows(mean_height);
        std::ostringstream out;
        out << "# " << comment << "; window averages over " << samples << " samples\n"
            << "y,solid_fraction,velocity_x,spin_z,half_vorticity_z,sigma_xy,sigma_yy,"
               "stress_ratio,mass_above,grains\n";
        out.precision(10);
        for (unsigned int k = 0; k < r.size(); ++k)
          {
            const unsigned int lo = k == 0 ? 0 : k - 1, hi = k + 1 == r.size() ? k : k + 1;
            const double       half_vorticity =
              -0.5 * (r[hi].velocity_x - r[lo].velocity_x) / (r[hi].y - r[lo].y);
            out << r[k].y << ',' << r[k].solid_fraction << ',' << r[k].velocity_x << ','
                << r[k].spin_z << ',' << half_vorticity << ',' << r[k].sigma_xy << ','
                << r[k].sigma_yy << ','
                << (r[k].sigma_yy < 0. ? r[k].sigma_xy / -r[k].sigma_yy : 0.) << ','
                << r[k].mass_above << ',' << r[k].grains << '\n';
          }
        write_file_atomically(dir + "/profile.csv", out.str());
      }

      void save(std::ostream &out) const { binary::Writer{out}(sums, samples); }
      void load(std::istream &in) { binary::Reader{in}(sums, samples); }

    private:
      static constexpr unsigned int              n_columns = 9;
      const unsigned int                         slabs;
      const double                               height;
      const bool                                 relative;
      std::vector<std::array<double, n_columns>> sums;
      unsigned int                               samples = 0;
    };

    /// What every grain sampler holds: its time series and its slab profile, and their checkpoint.
    template <int dim>
    class SeriesAndProfile
    {
    public:
      SeriesAndProfile(std::vector<std::string> names, SlabProfile<dim> profile)
          : series(std::move(names))
          , profile(std::move(profile))
      {
      }

      void save(std::ostream &out) const
      {
        series.save(out);
        profile.save(out);
      }

      void load(std::istream &in)
      {
        series.load(in);
        profile.load(in);
      }

      /// Called after every step (the chute sums its base force there).
      void after_step(const GranularSystem<dim> &) {}

    protected:
      SampleSeries     series;
      SlabProfile<dim> profile;
    };

    /// The simple shear's measures: stress, solid fraction, spin, temperature, contacts.
    template <int dim>
    class ShearSampler : public SeriesAndProfile<dim>
    {
      using SeriesAndProfile<dim>::series;
      using SeriesAndProfile<dim>::profile;

    public:
      ShearSampler(const GrainParameters &prm, const GranularSystem<dim> &)
          : SeriesAndProfile<dim>(
              series_names(),
              SlabProfile<dim>(
                std::max(1L, std::lround(0.5 * prm.settings.box_lengths[1] / prm.diameter)),
                1.,
                true))
          , prm(prm)
      {
      }

      /// The columns; N2 = sigma_yy - sigma_zz in 3D only.
      static std::vector<std::string> series_names()
      {
        std::vector<std::string> names = {"box_height",
                                          "solid_fraction",
                                          "normal_pressure",
                                          "shear_stress",
                                          "first_normal_stress_difference",
                                          "mean_spin",
                                          "granular_temperature",
                                          "coordination_number",
                                          "sliding_fraction",
                                          "largest_overlap",
                                          "kinetic_pressure"};
        if (dim == 3)
          names.push_back("second_normal_stress_difference");
        return names;
      }

      void record(const GranularSystem<dim> &system)
      {
        const auto sigma = system.stress(), kinetic = system.stress(true);
        double     spin = 0., temperature = 0., moving = 0., volume = 1.;
        for (unsigned int i = 0; i < system.n_grains(); ++i)
          if (!system.frozen[i])
            {
              spin += system.spin[i][2];
              moving += 1.;
            }
        // T = tr(kinetic stress) / (dim n): the mean of m v'^2 per component
        for (unsigned int d = 0; d < dim; ++d)
          {
            temperature -= kinetic[d][d];
            volume *= system.box()[d];
          }
        std::vector<double> sample = {
          system.box()[1],
          system.solid_fraction(),
          -sigma[1][1],
          sigma[0][1],
          sigma[0][0] - sigma[1][1],
          spin / moving,
          temperature * volume / (dim * moving),
          2. * system.n_contacts() / moving,
          system.n_contacts() > 0 ? double(system.n_sliding()) / system.n_contacts() : 0.,
          system.largest_overlap(),
          -kinetic[1][1]};
        if (dim == 3)
          sample.push_back(sigma[1][1] - sigma[dim - 1][dim - 1]);
        series.add(system.steps(), system.time(), sample);
        profile.record(system);
      }

      std::string progress() const
      {
        std::ostringstream m;
        const std::size_t  k = series.size() - 1;
        m << "phi = " << series[1][k] << "  mu = " << series[3][k] / series[2][k]
          << "  P_yy = " << series[2][k];
        return m.str();
      }

      void finish(const std::string &dir, Summary &summary) const
      {
        series.write(dir);
        series.report(summary, prm.blocks);
        const double rate = prm.settings.shear_rate;
        const auto   mu   = series.ratio(3, 2, prm.blocks);
        summary.set_measure("stress_ratio", mu.first);
        summary.set_measure("stress_ratio_standard_error", mu.second);
        // steadiness: the difference of the means over the second and the
        // first half of the sampled window (blocks/2 blocks each) in their
        // combined standard errors (the calibration job's criterion)
        {
          const unsigned int  half = prm.blocks / 2;
          std::vector<double> solid;
          for (unsigned int b = 0; b < 2 * half; ++b)
            solid.push_back(series.block_mean(1, b, 2 * half));
          summary.set_measure(
            "stress_ratio_drift_in_standard_errors",
            run_support::drift_between_halves(series.block_ratios(3, 2, 2 * half), 2 * half));
          summary.set_measure("solid_fraction_drift_in_standard_errors",
                              run_support::drift_between_halves(solid, 2 * half));
        }
        // I = gamma_dot d / sqrt(P_yy / rho_s) from the block means of P_yy
        std::vector<double> inertial;
        for (unsigned int b = 0; b < prm.blocks; ++b)
          inertial.push_back(
            rate * prm.diameter /
            std::sqrt(series.block_mean(2, b, prm.blocks) / prm.settings.grain_density));
        const auto i = run_support::block_average(inertial, prm.blocks);
        summary.set_measure("inertial_number", i.first);
        summary.set_measure("inertial_number_standard_error", i.second);
        if (rate != 0.)
          {
            // the mean spin over half the vorticity of v_x = rate y, -rate/2
            const auto w = run_support::block_average(series[5], prm.blocks);
            summary.set_measure("spin_over_half_vorticity", w.first / (-0.5 * rate));
            summary.set_measure("spin_over_half_vorticity_standard_error",
                                w.second / (0.5 * std::abs(rate)));
          }
        const double p = summary.measure("normal_pressure");
        summary.set_measure("stiffness_level",
                            prm.settings.law.normal_stiffness / (p * prm.diameter));
        profile.write(dir,
                      summary.measure("box_height"),
                      "simple shear; y from the bottom of the box, mean height " +
                        to_text(summary.measure("box_height")));
      }

    private:
      const GrainParameters &prm;
    };

    /**
     * The chute's measures: the time series of the mean velocity, the
     * kinetic energy, the base force and its ratio F_x / -F_y (tan theta in
     * a steady state: the base carries the layer), the flow height (twice
     * the centre of mass above the base); the depth profiles; whether the
     * layer stopped or flows steadily.
     */
    template <int dim>
    class ChuteSampler : public SeriesAndProfile<dim>
    {
      using SeriesAndProfile<dim>::series;
      using SeriesAndProfile<dim>::profile;

    public:
      ChuteSampler(const GrainParameters &prm, const GranularSystem<dim> &system)
          : SeriesAndProfile<dim>(
              {"mean_velocity",
               "kinetic_energy_per_grain",
               "base_force_x",
               "base_force_y",
               "flow_height",
               "coordination_number",
               "largest_overlap",
               "momentum_per_mass"},
              SlabProfile<dim>(
                std::max(1L, std::lround(system.box()[1] / prm.diameter)), system.box()[1], false))
          , prm(prm)
      {
        for (unsigned int i = 0; i < system.n_grains(); ++i)
          if (!system.frozen[i])
            moving_mass += system.mass[i];
      }

      /**
       * The base force of this step: the force on the frozen grains and the
       * reaction on the flat wall under them. Samples take its mean over
       * the steps since the last one (a step's force is the contacts' of
       * that instant, and sampled alone it aliases the impacts).
       */
      void after_step(const GranularSystem<dim> &system)
      {
        const Vector3 &frozen = system.frozen_force();
        for (unsigned int d = 0; d < dim; ++d)
          base_sum[d] += frozen[d] - system.wall_forces()[0][d];
        ++base_steps;
      }

      void save(std::ostream &out) const
      {
        SeriesAndProfile<dim>::save(out);
        binary::Writer{out}(base_sum, base_steps);
      }

      void load(std::istream &in)
      {
        SeriesAndProfile<dim>::load(in);
        binary::Reader{in}(base_sum, base_steps);
      }

      void record(const GranularSystem<dim> &system)
      {
        double  velocity = 0., moving = 0., height = 0., momentum = 0.;
        Vector3 base{};
        for (unsigned int d = 0; d < dim; ++d)
          base[d] = base_steps > 0 ? base_sum[d] / base_steps : 0.;
        base_sum   = {};
        base_steps = 0;
        for (unsigned int i = 0; i < system.n_grains(); ++i)
          if (!system.frozen[i])
            {
              velocity += system.velocity[dim * i];
              momentum += system.mass[i] * system.velocity[dim * i];
              height += system.position[dim * i + 1];
              moving += 1.;
            }
        series.add(system.steps(),
                   system.time(),
                   {velocity / moving,
                    system.kinetic_energy() / moving,
                    base[0],
                    base[1],
                    2. * (height / moving - prm.base_top),
                    2. * system.n_contacts() / moving,
                    system.largest_overlap(),
                    momentum / moving_mass});
        profile.record(system);
      }

      std::string progress() const
      {
        std::ostringstream m;
        const std::size_t  k = series.size() - 1;
        m << "mean velocity = " << series[0][k]
          << "  base force ratio = " << series[2][k] / -series[3][k];
        return m.str();
      }

      void finish(const std::string &dir, Summary &summary) const
      {
        series.write(dir);
        series.report(summary, prm.blocks);
        const double tan_theta = std::tan(prm.angle * M_PI / 180.);
        const auto   ratio     = series.ratio(2, 3, prm.blocks, -1.);
        summary.set_measure("base_force_ratio", ratio.first);
        summary.set_measure("base_force_ratio_standard_error", ratio.second);
        summary.set_measure("tan_theta", tan_theta);
        // the momentum balance of the layer along the slope, M dV/dt = M g
        // sin theta - F_x over the sampling window: the change of the
        // layer's momentum over its mass (the grains' mean velocity weighs
        // small and large grains alike, and they flow apart) from the first
        // sample to the last, against the one the base force leaves, whose
        // samples are the means over the steps between samples
        const double g            = std::hypot(prm.settings.gravity[0], prm.settings.gravity[1]);
        const double acceleration = series.change_rate(7);
        const double mean_force   = series.mean_after_first(2);
        summary.set_measure("acceleration", acceleration);
        summary.set_measure("fitted_acceleration_of_the_mean_velocity", series.slope(0));
        summary.set_measure("acceleration_from_base_force",
                            g * std::sin(prm.angle * M_PI / 180.) - mean_force / moving_mass);
        // the state: stopped (the last block's mean velocity below 1e-3
        // sqrt(g d)); steady (at the acceleration the base force leaves,
        // the mean velocity changes by less than 5 % over the sampling
        // window: the time-averaged force is a steadier estimate of the mean
        // acceleration than the slope of the fluctuating velocity); else
        // accelerating or decelerating
        const double last     = series.block_mean(0, prm.blocks - 1, prm.blocks);
        const double before   = series.block_mean(0, prm.blocks - 2, prm.blocks);
        const double velocity = summary.measure("mean_velocity");
        const double balance  = summary.measure("acceleration_from_base_force");
        const bool   stopped  = std::abs(last) < 1e-3 * std::sqrt(g * prm.diameter);
        summary.set("state",
                    stopped                                                             ? "stopped"
                    : std::abs(balance) * series.duration() < 0.05 * std::abs(velocity) ? "steady"
                    : balance > 0. ? "accelerating"
                                   : "decelerating");
        summary.set_measure("mean_velocity_last_block", last);
        summary.set_measure("mean_velocity_block_before", before);

        // the bulk: slabs between 0.2 and 0.8 of the flow height above the base
        const double flow_height = summary.measure("flow_height");
        const auto   rows        = profile.rows(0.);
        const double g_normal    = g * std::cos(prm.angle * M_PI / 180.);
        double       solid = 0., xy = 0., yy = 0., spin = 0., vorticity = 0., lithostatic = 0.;
        unsigned int count = 0;
        for (unsigned int k = 1; k + 1 < rows.size(); ++k)
          {
            const double y = rows[k].y - prm.base_top;
            if (y < 0.2 * flow_height || y > 0.8 * flow_height)
              continue;
            solid += rows[k].solid_fraction;
            xy += rows[k].sigma_xy;
            yy += rows[k].sigma_yy;
            spin += rows[k].spin_z;
            vorticity += -0.5 * (rows[k + 1].velocity_x - rows[k - 1].velocity_x) /
                         (rows[k + 1].y - rows[k - 1].y);
            // -sigma_yy against the weight of the grains above, g cos theta
            // times their mass per unit area (both averaged over the slab's planes)
            lithostatic = std::max(
              lithostatic, std::abs(-rows[k].sigma_yy / (g_normal * rows[k].mass_above) - 1.));
            ++count;
          }
        if (count > 0)
          {
            summary.set_measure("bulk_solid_fraction", solid / count);
            summary.set_measure("bulk_stress_ratio", -xy / yy);
            if (!stopped)
              summary.set_measure("bulk_spin_over_half_vorticity", spin / vorticity);
            summary.set_measure("bulk_lithostatic_deviation", lithostatic);
          }
        profile.write(
          dir, 0., "chute at " + to_text(prm.angle) + " deg; y from the flat wall under the base");
      }

    private:
      const GrainParameters &prm;
      double                 moving_mass = 0.;
      Vector3      base_sum{};     // the base force summed over the steps since the last sample
      unsigned int base_steps = 0; // those steps
    };

    /**
     * One grain run from the placement (or its checkpoint) to the end,
     * written into @p dir: the steps with the blow-up check after each,
     * the snapshots, the samples; checkpoints when due and on SIGTERM or
     * SIGINT; then the files and the measures of summary.json. An
     * @p observer, if given, reads every sampled state.
     */
    template <int dim, template <int> class Sampler>
    int run_dim(const GrainParameters &prm,
                const std::string     &dir,
                Summary               &summary,
                SampleObserver        *observer)
    {
      const GrainSettings &s = prm.settings;
      GranularSystem<dim>  system(s);
      if (prm.job == GrainParameters::Job::chute)
        {
          const double settling = place_chute(prm, system);
          if (prm.settled_base)
            {
              summary.set_measure("base_settling_time", settling);
              summary.set_measure("base_grains", system.n_grains() - system.n_moving());
            }
        }
      else
        place_grains(prm, system);
      summary.set("n_grains", system.n_grains());
      summary.set_measure("moving_grains", system.n_moving());
      if (prm.initial_state_file && system.steps() == 0)
        write_lammps_data(system, dir + "/initial_state.data");
      const double t_c       = shortest_contact_time(prm);
      const double mean_pair = 0.5 * grain_mass(prm, prm.diameter);
      summary.set_measure("contact_time", s.law.contact_time(mean_pair));
      summary.set_measure("restitution", s.law.restitution(mean_pair));
      summary.set_measure("steps_per_contact", t_c / s.time_step);
      summary.set_measure("shear_rate", s.shear_rate);
      summary.set_measure("initial_solid_fraction", system.solid_fraction());

      Sampler<dim>           sampler(prm, system);
      run_support::Snapshots snapshots(dir);
      double                 largest_overlap = 0., earlier_wall = 0.;
      const auto             start   = std::chrono::steady_clock::now();
      auto                   elapsed = [&]() {
        return earlier_wall +
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      };
      auto save_checkpoint = [&]() {
        run_support::write_checkpoint(dir, [&](std::ostream &out) {
          system.save(out);
          snapshots.save(out);
          sampler.save(out);
          binary::Writer{out}(largest_overlap, elapsed());
        });
      };
      const unsigned long first_step = run_support::first_step_after_checkpoint(
        dir, prm.checkpoint.resume, prm.progress, summary, [&](std::istream &in) {
          system.load(in);
          snapshots.load(in);
          sampler.load(in);
          binary::Reader{in}(largest_overlap, earlier_wall);
          return system.steps();
        });
      auto         last_checkpoint = std::chrono::steady_clock::now();
      unsigned int samples         = 0;
      if (observer)
        observer->start();
      for (unsigned int step = first_step; step <= prm.steps; ++step)
        {
          // the contact forces are kept for the steps that sample them
          system.step(step >= prm.sample_start &&
                      (step - prm.sample_start) % prm.sample_interval == 0);
          sampler.after_step(system);
          largest_overlap = std::max(largest_overlap, system.largest_overlap());
          if (const std::string where = system.instability(); !where.empty())
            {
              std::ostringstream m;
              m << "the grains went unstable at step " << step << " (t = " << system.time()
                << "): " << where << "; stiffen contact/normal stiffness or lower time "
                << "stepping/time step = " << s.time_step;
              return run_support::fail(summary, m.str());
            }
          if (prm.snapshot_interval > 0 && step % prm.snapshot_interval == 0)
            snapshots.write(system.time(), snapshot_vtu(system));
          if (step >= prm.sample_start && (step - prm.sample_start) % prm.sample_interval == 0)
            {
              sampler.record(system);
              if (observer)
                observer->sample(system);
              if (prm.progress && ++samples % 100 == 0)
                std::cout << "step " << step << "  t = " << system.time() << "  "
                          << sampler.progress() << std::endl;
            }
          if (const int code = run_support::checkpoint_after_step(
                step, prm.steps, prm.checkpoint, last_checkpoint, save_checkpoint, summary, dir);
              code >= 0)
            return code;
        }
      const double wall = elapsed();
      snapshots.finish(summary);
      sampler.finish(dir, summary);
      if (observer)
        observer->report(summary);
      summary.set_measure("largest_overlap_over_run", largest_overlap);
      summary.set_measure("blocks", prm.blocks);
      summary.set_measure("steps", prm.steps);
      summary.set_measure("time_step", s.time_step);
      summary.set_measure("neighbour_list_builds", system.n_builds());
      summary.set_measure("run_time_s", wall);
      summary.set_measure("grain_steps_per_second", system.n_grains() * double(prm.steps) / wall);
      summary.set_measure("peak_memory_mb", run_support::peak_memory_mb());
      return exit_success;
    }

    template <int dim>
    int run_job(const GrainParameters &prm,
                const std::string     &dir,
                Summary               &summary,
                SampleObserver        *observer)
    {
      return prm.job == GrainParameters::Job::chute
               ? run_dim<dim, ChuteSampler>(prm, dir, summary, observer)
               : run_dim<dim, ShearSampler>(prm, dir, summary, observer);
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
                    Summary                *summary_out,
                    SampleObserver         *observer)
  {
    return run_support::run_scene(
      prm,
      "grains",
      handler,
      free_entries,
      comm,
      summary_out,
      [&](Summary &summary) {
        summary.set("contact_law", prm.settings.law.name());
        summary.set("integrator",
                    "velocity Verlet, damping at the half-step velocity (LAMMPS fix nve/sphere)");
      },
      [&](const auto dim, const std::string &dir, Summary &summary) {
        return run_job<decltype(dim)::value>(prm, dir, summary, observer);
      });
  }
} // namespace micropolar::particles
