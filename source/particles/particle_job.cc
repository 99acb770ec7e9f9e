#include <deal.II/base/data_out_base.h>
#include <deal.II/base/mpi.h>
#include <deal.II/base/utilities.h>

#include <micropolar/core/binary_io.h>
#include <micropolar/core/input_error.h>
#include <micropolar/core/output_directory.h>
#include <micropolar/core/parameter_file.h>
#include <micropolar/core/run_control.h>
#include <micropolar/particles/chain_sampler.h>
#include <micropolar/particles/contact_parameters.h>
#include <micropolar/particles/particle_job.h>
#include <micropolar/particles/run_support.h>

#include <algorithm>
#include <boost/serialization/map.hpp>
#include <boost/serialization/string.hpp>
#include <boost/serialization/vector.hpp>
#include <cctype>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>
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

    /// Refuses (naming @p entry) a lattice of frozen spheres of @p radius
    /// (frozen_sphere_counts: a rough plane's or a rough base's) with a
    /// hole that the smallest of the settings' bodies passes through: a
    /// body at the centre of a hole touches its corners (a row's two
    /// neighbours in 2D) only if it is too large to pass.
    void require_no_hole(const SdpdSettings &s,
                         const unsigned int  dimension,
                         const double        radius,
                         const std::string  &entry,
                         const std::string  &frozen)
    {
      const auto counts = frozen_sphere_counts(s.box_lengths, dimension, radius);
      double     hole   = 0.;
      for (unsigned int k = 0; k < (dimension == 3 ? 2 : 1); ++k)
        hole += std::pow(0.5 * s.box_lengths[2 * k] / counts[k], 2);
      double smallest = s.bodies.front()[3];
      for (const auto &b : s.bodies)
        smallest = std::min(smallest, b[3]);
      require(
        std::sqrt(hole) < smallest + radius,
        entry,
        text_of(radius),
        "a radius whose frozen " + frozen + " leave no hole a body of radius " + text_of(smallest) +
          " passes through (their spacing " + text_of(s.box_lengths[0] / counts[0]) + " along x" +
          (dimension == 3 ? ", " + text_of(s.box_lengths[2] / counts[1]) + " along z" : "") + ")");
    }
  } // namespace

  void ParticleParameters::declare(ParameterHandler &prm)
  {
    prm.declare_entry("module", "particles", Patterns::Anything(), "particles: the SDPD module.");
    CheckpointSettings::declare(prm);
    prm.declare_entry("dimension", "2", Patterns::Anything(), "2 or 3.");
    prm.enter_subsection("scene");
    prm.declare_entry("name", "unnamed", Patterns::Anything(), "Name, reported in summary.json.");
    prm.declare_entry("job", "run", Patterns::Anything(), "run: one SDPD state.");
    prm.leave_subsection();

    prm.enter_subsection("particles");
    run_support::declare_lattice(prm);
    prm.declare_entry("neighbour skin",
                      "0.3",
                      Patterns::Anything(),
                      "The neighbour list holds the particles within cut-off + skin and is "
                      "rebuilt when two may have come closer than that by the skin; over the "
                      "spacing (0..2; 0: rebuilt every step). The results do not depend on it.");
    prm.declare_entry("density", "1", Patterns::Anything(), "Reference mass density rho0 (> 0).");
    prm.declare_entry("viscosity", "1", Patterns::Anything(), "Shear viscosity eta (> 0).");
    prm.declare_entry("temperature", "1", Patterns::Anything(), "k_B T (>= 0; 0: no noise).");
    prm.declare_entry("equation of state", "linear", Patterns::Anything(), "linear or tait.");
    prm.declare_entry("sound speed", "10", Patterns::Anything(), "c (> 0).");
    prm.declare_entry("tait exponent", "7", Patterns::Anything(), "gamma of Tait (> 1).");
    prm.declare_entry("background pressure", "0", Patterns::Anything(), "p_b.");
    prm.declare_entry("shear rate",
                      "0",
                      Patterns::Anything(),
                      "Lees-Edwards shear rate: v_x = rate (y - L_y/2) (0: periodic box).");
    prm.declare_entry("body force", "0", Patterns::Anything(), "Per unit mass along x.");
    prm.declare_entry("body force y",
                      "0",
                      Patterns::Anything(),
                      "Per unit mass along y (with 'body force': gravity on an incline, the "
                      "slope along x; with walls the fluid builds its hydrostatic pressure and "
                      "the bodies feel their buoyancy through it).");
    prm.declare_entry("rigid body density",
                      "1",
                      Patterns::Anything(),
                      "The rigid bodies' density over the fluid's (> 0; 1: neutrally buoyant): "
                      "a body's mass, inertia and body force are this times its members'.");
    prm.declare_entry("walls",
                      "false",
                      Patterns::Bool(),
                      "true: walls of frozen particles (as thick as the cut-off) below y = 0 and "
                      "above y = L_y with the no-slip treatment of Morris et al. (1997); y is "
                      "then not periodic.");
    prm.declare_entry("wall velocity", "0", Patterns::Anything(), "x velocity of the upper wall.");
    prm.declare_entry("rough base radius",
                      "0",
                      Patterns::Anything(),
                      "0: a flat lower wall. r > 0 (walls only, with contact/enabled): a rough "
                      "base of frozen bodies of radius r resting on the lower wall, floor(L/(2 "
                      "r)) along x (and z) at spacing L/floor(L/(2 r)), touching where L is a "
                      "multiple of 2 r (a row of disks in 2D, a square lattice of spheres in "
                      "3D; no body may fit through their holes); they hold the "
                      "fluid inside them at rest and are obstacles of infinite mass to the "
                      "bodies' contacts and lubrication.");
    prm.declare_entry("rigid body layer",
                      "0",
                      Patterns::Anything(),
                      "0: the random bodies fill the box. h > 0 (walls only): they fill a layer "
                      "of height h on the lower wall (on the rough base's tops, 2 r), "
                      "particles/rigid body fraction being the fraction of that layer: the "
                      "start of a sediment.");
    prm.declare_entry("viscous force",
                      "espanol-revenga",
                      Patterns::Anything(),
                      "espanol-revenga (a v_ij + b e(e.v_ij), zero bulk viscosity) or central "
                      "(along e only: conserves angular momentum, bulk viscosity eta (D+2)/D; "
                      "needed for the rotation of suspended bodies).");
    prm.declare_entry("rigid bodies",
                      "",
                      Patterns::Anything(),
                      "Rigid disks (2D: 'x, y, radius; ...') or spheres (3D: 'x, y, z, radius; "
                      "...'): the lattice particles inside each move as one rigid body under "
                      "the summed force and torque.");
    prm.declare_entry("rigid body fraction",
                      "0",
                      Patterns::Anything(),
                      "0: the bodies are those of 'rigid bodies'; in (0, 0.55]: instead, equal "
                      "bodies of 'rigid body radius' filling this fraction of the box, placed "
                      "at random from the seed (each state its own placement) with surfaces "
                      "at least a tenth of a spacing apart.");
    prm.declare_entry("rigid body radius",
                      "3",
                      Patterns::Anything(),
                      "Radius of the randomly placed bodies (> spacing).");
    prm.declare_entry("seed",
                      "1",
                      Patterns::Anything(),
                      "Seed of the noise and of a random body placement (0..2^63).");
    prm.declare_entry("threads", "1", Patterns::Anything(), "Threads over particles (1..256).");
    prm.declare_entry("max particles",
                      "10000000",
                      Patterns::Anything(),
                      "Largest lattice accepted (1..2e9): a scene with more particles is refused "
                      "at parse time (measured: 0.5 kB of memory each in 2D, 1.5 kB in 3D).");
    prm.declare_entry("states",
                      "1",
                      Patterns::Anything(),
                      "Independent states with seeds seed, seed + 1, ... (1..10000), spread "
                      "over the MPI ranks; summary.json averages their measures.");
    prm.leave_subsection();

    prm.enter_subsection("magnetic");
    prm.declare_entry("enabled",
                      "false",
                      Patterns::Bool(),
                      "true: paramagnetic rigid bodies, each with the induced dipole m = V "
                      "Delta_chi B / mu0 along the applied field (V of a sphere of the body's "
                      "radius), and the dipoles' pair forces (doc/sdpd.md, Paramagnetic bodies).");
    declare_magnetic_field(prm);
    prm.declare_entry("particles",
                      "",
                      Patterns::Anything(),
                      "Single paramagnetic SDPD particles instead of bodies, for cheap runs: "
                      "'x, y; x, y; ...' (2D) or 'x, y, z; ...' (3D); the fluid particle "
                      "nearest each point carries the dipole of a sphere of particle radius "
                      "and, with contact/enabled, the contact law at that radius (no spin). "
                      "Empty: the dipoles are on the rigid bodies.");
    prm.declare_entry("particle radius",
                      "0.5",
                      Patterns::Anything(),
                      "The radius of a paramagnetic particle (> 0, at most the lattice spacing): "
                      "its dipole is that of a sphere of this radius, and two of them touch at "
                      "twice it.");
    prm.leave_subsection();

    prm.enter_subsection("matrix");
    prm.declare_entry("viscosity model",
                      "newtonian",
                      Patterns::Anything(),
                      "newtonian, carreau (eta = eta_inf + (eta0 - eta_inf) (1 + (lambda "
                      "gamma_dot)^2)^((n-1)/2)) or cross (eta_inf + (eta0 - eta_inf) / (1 + "
                      "(lambda gamma_dot)^n)): a shear-thinning matrix, eta0 = "
                      "particles/viscosity; each particle's viscosity from its SPH shear rate "
                      "sqrt(2 D':D'), a pair's the mean of its two (viscous force and noise).");
    prm.declare_entry(
      "infinite-shear viscosity", "0", Patterns::Anything(), "eta_inf (0 <= eta_inf <= eta0).");
    prm.declare_entry("time constant", "1", Patterns::Anything(), "lambda (> 0).");
    prm.declare_entry("exponent",
                      "0.5",
                      Patterns::Anything(),
                      "n: carreau 0 < n <= 1 (1: Newtonian), cross n > 0.");
    prm.leave_subsection();

    prm.enter_subsection("lubrication");
    prm.declare_entry("enabled",
                      "false",
                      Patterns::Bool(),
                      "true: the pairwise lubrication correction between rigid bodies closer "
                      "than the cut-off gap (normal ~ 1/h and tangential ~ ln(1/h) for spheres, "
                      "h^-3/2 and h^-1/2 for disks), integrated implicitly pair by pair.");
    prm.declare_entry("cutoff gap",
                      "1",
                      Patterns::Anything(),
                      "h_c (> minimum gap): the surface gap below which the correction acts, "
                      "about the gap the particles still resolve (a lattice spacing).");
    prm.declare_entry("minimum gap",
                      "0.01",
                      Patterns::Anything(),
                      "h_min (> 0): the resistance is held at its value at this gap.");
    prm.leave_subsection();

    prm.enter_subsection("contact");
    ContactParameters::declare(prm, true);
    prm.leave_subsection();

    prm.enter_subsection("particle pressure");
    prm.declare_entry("enabled",
                      "false",
                      Patterns::Bool(),
                      "true: two planes normal to y, permeable to the fluid and not to the "
                      "bodies, hold the bodies in a layer about y = L_y/2 whose height follows "
                      "the imposed particle pressure (shear at imposed particle pressure, "
                      "Boyer et al. 2011). The planes move with the imposed shear flow, push "
                      "the bodies with the contact law (needs contact/enabled = true) and hold "
                      "the fluid's velocity along them (fluid relaxation time).");
    prm.declare_entry("pressure",
                      "1",
                      Patterns::Anything(),
                      "Pi (> 0): the bodies' force on the planes per unit area that the "
                      "barostat holds.");
    prm.declare_entry("layer height",
                      "0",
                      Patterns::Anything(),
                      "The planes' distance at the start, at least a body diameter plus two "
                      "spacings and at most the box height less two kernel cut-offs; "
                      "particles/rigid body fraction is then the fraction of this layer, "
                      "and the bodies are placed inside it.");
    prm.declare_entry("barostat rate",
                      "0.1",
                      Patterns::Anything(),
                      "1/tau (> 0) of d gap/dt = gap (Pi_planes - Pi) / (Pi tau), at most 1e-3 "
                      "of the gap per step.");
    prm.declare_entry("fluid relaxation time",
                      "0.2",
                      Patterns::Anything(),
                      "t_r (> 0): in a slab of one spacing about each plane the fluid's "
                      "velocity along the plane relaxes to the plane's over this time (the "
                      "fluid passes the planes along y only, like a porous plate, no-slip).");
    prm.declare_entry("averaging time",
                      "0.5",
                      Patterns::Anything(),
                      "t_a (> 0): the barostat follows the planes' pressure averaged "
                      "exponentially over this time (a few contacts at a time make it come in "
                      "spikes); about two contact times. The barostat is stable while rate t_a "
                      "times the layer's stiffness d ln Pi / d ln gap is below about one: lower "
                      "the rate if the gap oscillates.");
    prm.declare_entry("roughness radius",
                      "0",
                      Patterns::Anything(),
                      "0: flat planes (the bodies slide along them). r > 0: rough planes, "
                      "each a square lattice (a row in 2D) of frozen spheres of radius r "
                      "centred on the plane, floor(L/(2 r)) along x and z at spacing L/floor(L/(2 "
                      "r)), moving with the plane and pushing the bodies with the contact law; "
                      "a body may not fit through their holes, and the bodies are placed "
                      "between the spheres' tops (layer height less 2 r).");
    prm.leave_subsection();

    prm.enter_subsection("time stepping");
    prm.declare_entry("time step",
                      "0.005",
                      Patterns::Anything(),
                      "dt (> 0, at most the sound-speed, viscous and force limits).");
    prm.declare_entry("steps", "1000", Patterns::Anything(), "Number of steps (1..1e9).");
    prm.leave_subsection();

    prm.enter_subsection("sampling");
    prm.declare_entry("start", "100", Patterns::Anything(), "First sampled step.");
    prm.declare_entry("interval", "10", Patterns::Anything(), "Steps between samples (>= 1).");
    prm.declare_entry("profile times",
                      "",
                      Patterns::Anything(),
                      "Times at which the x velocity across y (one bin per lattice row) is "
                      "written to profile_NNNN.csv, comma-separated, in (0, steps dt].");
    prm.leave_subsection();

    prm.enter_subsection("output");
    run_support::declare_output(
      prm, "positions, velocity, density, body, kind: 0 fluid, 1 body, 2 wall");
    prm.declare_entry("max output files",
                      "100000",
                      Patterns::Anything(),
                      "Most files a run may write (snapshots, profiles, ...); a scene that would "
                      "write more is refused at parse time.");
    prm.leave_subsection();
  }

  std::vector<std::array<double, 4>>
  ParticleParameters::place_bodies(const std::string &text, const std::uint64_t seed) const
  {
    try
      {
        // with the permeable planes: in their layer, clear of them
        const auto &planes         = settings.permeable_planes;
        auto        box            = settings.box_lengths;
        bool        walls          = settings.walls;
        double      wall_clearance = 1.001 * settings.spacing; // a spacing from the walls
        double      shift          = 0.;
        if (planes.enabled) // between the tops of a rough plane's spheres
          {
            box[1] = planes.initial_gap - 2. * planes.roughness_radius, walls = true,
            wall_clearance = 0.1 * settings.spacing;
            shift          = 0.5 * (settings.box_lengths[1] - box[1]);
          }
        else if (body_layer_height > 0.) // a layer on the base
          {
            const double base = 2. * settings.base_roughness_radius;
            box[1]            = body_layer_height;
            shift             = base;
            if (base > 0.)
              wall_clearance = 0.1 * settings.spacing; // on the frozen bodies' tops
          }
        auto bodies = random_body_placement(dimension,
                                            box,
                                            body_radius,
                                            body_fraction,
                                            0.1 * settings.spacing,
                                            walls,
                                            wall_clearance,
                                            seed);
        for (auto &b : bodies)
          b[1] += shift;
        return bodies;
      }
    catch (const std::runtime_error &e)
      {
        throw InputError("particles/rigid body fraction",
                         text,
                         std::string("a fraction the bodies can be placed at (") + e.what() + ")");
      }
  }

  void ParticleParameters::parse(ParameterHandler &prm)
  {
    dimension = read_module_and_dimension(prm, "particles", "particles in a particle scene");
    checkpoint.parse(prm);
    prm.enter_subsection("scene");
    scene_name = get_name(prm, "scene/", "name");
    require(trim(prm.get("job")) == "run", "scene/job", prm.get("job"), "run");
    prm.leave_subsection();

    prm.enter_subsection("particles");
    auto &s   = settings;
    s.spacing = get_positive(prm, "particles/", "lattice spacing");
    {
      const auto        parts = split_list(prm.get("box"), ',');
      const std::string allowed =
        std::to_string(dimension) + " lengths > 0, multiples of the lattice spacing";
      require(parts.size() == dimension, "particles/box", prm.get("box"), allowed);
      for (unsigned int d = 0; d < dimension; ++d)
        {
          const double length = parse_number(parts[d], "particles/box");
          const double cells  = length / s.spacing;
          require(length > 0 && std::abs(cells - std::round(cells)) < 1e-9 * cells,
                  "particles/box",
                  prm.get("box"),
                  allowed);
          s.box_lengths[d] = length;
        }
    }
    {
      // the lattice has prod(L_d / spacing) particles (counted in floating
      // point: an unsigned product overflows at 2^32)
      double lattice = 1.;
      for (unsigned int d = 0; d < dimension; ++d)
        lattice *= std::round(s.box_lengths[d] / s.spacing);
      max_particles = get_count(prm, "particles/", "max particles", 1, 2000000000);
      require(lattice <= max_particles,
              "particles/box",
              prm.get("box"),
              "at most particles/max particles = " + std::to_string(max_particles) +
                " lattice particles (this box has " + text_of(lattice) +
                "; raise 'max particles' if the machine has the memory, measured 0.5 kB each "
                "in 2D, 1.5 kB in 3D)");
    }
    kernel_name    = trim(prm.get("kernel"));
    s.kernel       = Kernel<3>::type_from_name(kernel_name);
    s.cutoff_ratio = get_number(prm, "particles/", "cutoff");
    require(s.cutoff_ratio >= 1.5 && s.cutoff_ratio <= 6,
            "particles/cutoff",
            prm.get("cutoff"),
            "a number from 1.5 to 6");
    s.skin = get_number(prm, "particles/", "neighbour skin");
    require(s.skin >= 0. && s.skin <= 2.,
            "particles/neighbour skin",
            prm.get("neighbour skin"),
            "a number from 0 to 2");
    for (unsigned int d = 0; d < dimension; ++d)
      require(s.box_lengths[d] >= 3 * s.cutoff_ratio * s.spacing,
              "particles/box",
              prm.get("box"),
              "lengths of at least three kernel cut-offs (" +
                text_of(3 * s.cutoff_ratio * s.spacing) + ")");
    s.equation_of_state.reference_density = get_positive(prm, "particles/", "density");
    s.viscosity                           = get_positive(prm, "particles/", "viscosity");
    s.temperature                         = get_number(prm, "particles/", "temperature");
    require(s.temperature >= 0, "particles/temperature", prm.get("temperature"), ">= 0");
    equation_of_state_name = trim(prm.get("equation of state"));
    require(equation_of_state_name == "linear" || equation_of_state_name == "tait",
            "particles/equation of state",
            equation_of_state_name,
            "linear, tait");
    s.equation_of_state.type = equation_of_state_name == "linear" ? EquationOfState::Type::linear
                                                                  : EquationOfState::Type::tait;
    s.equation_of_state.sound_speed = get_positive(prm, "particles/", "sound speed");
    s.equation_of_state.exponent    = get_number(prm, "particles/", "tait exponent");
    require(s.equation_of_state.exponent > 1 && s.equation_of_state.exponent <= 100,
            "particles/tait exponent",
            prm.get("tait exponent"),
            "a number in (1, 100] (7 for water)");
    s.equation_of_state.background_pressure = get_number(prm, "particles/", "background pressure");
    s.shear_rate                            = get_number(prm, "particles/", "shear rate");
    s.body_force                            = get_number(prm, "particles/", "body force");
    s.body_force_y                          = get_number(prm, "particles/", "body force y");
    s.body_density_ratio                    = get_positive(prm, "particles/", "rigid body density");
    s.walls                                 = prm.get_bool("walls");
    s.wall_velocity                         = get_number(prm, "particles/", "wall velocity");
    s.base_roughness_radius                 = get_number(prm, "particles/", "rough base radius");
    {
      double smallest_length = s.box_lengths[0];
      if (dimension == 3)
        smallest_length = std::min(smallest_length, s.box_lengths[2]);
      require(s.base_roughness_radius == 0. ||
                (s.walls && s.base_roughness_radius > s.spacing &&
                 s.base_roughness_radius <= 0.5 * smallest_length &&
                 4. * s.base_roughness_radius + 2. * s.spacing <= s.box_lengths[1]),
              "particles/rough base radius",
              prm.get("rough base radius"),
              "0 (a flat lower wall) or, with particles/walls = true, a radius above the lattice "
              "spacing " +
                text_of(s.spacing) + ", up to half the box along x" +
                std::string(dimension == 3 ? " and z" : "") + " (" +
                text_of(0.5 * smallest_length) + ") and below a quarter of the box height");
    }
    body_layer_height = get_number(prm, "particles/", "rigid body layer");
    {
      const std::string viscous = trim(prm.get("viscous force"));
      require(viscous == "espanol-revenga" || viscous == "central",
              "particles/viscous force",
              viscous,
              "espanol-revenga, central");
      s.central_viscous_force = viscous == "central";
    }
    // the permeable planes first: the random placement fills their layer
    body_radius                  = get_positive(prm, "particles/", "rigid body radius");
    const std::string walls_text = prm.get("walls");
    prm.leave_subsection();
    prm.enter_subsection("particle pressure");
    {
      auto &planes          = s.permeable_planes;
      planes.enabled        = prm.get_bool("enabled");
      planes.pressure       = get_positive(prm, "particle pressure/", "pressure");
      planes.barostat_rate  = get_positive(prm, "particle pressure/", "barostat rate");
      planes.initial_gap    = get_number(prm, "particle pressure/", "layer height");
      planes.averaging_time = get_positive(prm, "particle pressure/", "averaging time");
      planes.fluid_relaxation_time =
        get_positive(prm, "particle pressure/", "fluid relaxation time");
      planes.roughness_radius = get_number(prm, "particle pressure/", "roughness radius");
      require(planes.roughness_radius >= 0. && (planes.roughness_radius == 0. ||
                                                planes.roughness_radius <= 0.5 * s.box_lengths[0]),
              "particle pressure/roughness radius",
              prm.get("roughness radius"),
              "0 (flat planes) or a radius up to half the box length along x (" +
                text_of(0.5 * s.box_lengths[0]) + ")");
      if (planes.enabled)
        {
          const double cutoff = s.cutoff_ratio * s.spacing;
          require(!s.walls,
                  "particles/walls",
                  walls_text,
                  "false with particle pressure/enabled = true (the planes hold the bodies in "
                  "a periodic box)");
          const double rough = 2. * planes.roughness_radius; // the spheres' share
          require(planes.initial_gap >= 2. * body_radius + 2. * s.spacing + rough &&
                    planes.initial_gap <= s.box_lengths[1] - 2. * cutoff,
                  "particle pressure/layer height",
                  prm.get("layer height"),
                  "a height from a body diameter plus two spacings" +
                    std::string(rough > 0. ? " plus two roughness radii" : "") + " (" +
                    text_of(2. * body_radius + 2. * s.spacing + rough) +
                    ") to the box height less two kernel cut-offs (" +
                    text_of(s.box_lengths[1] - 2. * cutoff) + ")");
        }
    }
    prm.leave_subsection();
    prm.enter_subsection("particles");
    s.bodies.clear();
    body_fraction = get_number(prm, "particles/", "rigid body fraction");
    require(body_fraction >= 0. && body_fraction <= 0.55,
            "particles/rigid body fraction",
            prm.get("rigid body fraction"),
            "a fraction in [0, 0.55] (0: the list of particles/rigid bodies)");
    require(body_fraction == 0. || split_list(prm.get("rigid bodies"), ';').empty(),
            "particles/rigid bodies",
            prm.get("rigid bodies"),
            "empty with particles/rigid body fraction > 0 (the bodies are placed at random)");
    {
      const double base = 2. * s.base_roughness_radius;
      require(body_layer_height == 0. || (s.walls && body_fraction > 0. &&
                                          body_layer_height >= 2. * body_radius + s.spacing &&
                                          body_layer_height <= s.box_lengths[1] - base - s.spacing),
              "particles/rigid body layer",
              prm.get("rigid body layer"),
              "0 (the whole box) or, with particles/walls = true and particles/rigid body "
              "fraction > 0, a height from a body diameter plus a spacing (" +
                text_of(2. * body_radius + s.spacing) + ") to the box height less the base" +
                std::string(base > 0. ? " (2 r = " + text_of(base) + ")" : "") +
                " less a spacing (" + text_of(s.box_lengths[1] - base - s.spacing) + ")");
    }
    std::vector<std::string> body_items = split_list(prm.get("rigid bodies"), ';');
    if (body_fraction > 0.)
      {
        require(body_radius > s.spacing,
                "particles/rigid body radius",
                prm.get("rigid body radius"),
                "a radius > particles/lattice spacing = " + text_of(s.spacing));
        const auto placed =
          place_bodies(prm.get("rigid body fraction"),
                       get_count(prm, "particles/", "seed", 0, 9223372036854775807UL));
        body_items.clear();
        for (const auto &b : placed)
          {
            std::string item;
            for (unsigned int d = 0; d < dimension; ++d)
              item += text_of(b[d]) + ", ";
            body_items.push_back(item + text_of(b[3]));
          }
      }
    for (const auto &item : body_items)
      {
        const auto        parts = split_list(item, ',');
        const std::string allowed =
          dimension == 2 ? "'x, y, radius; ...' (2D disks) inside the box, radius > spacing"
                         : "'x, y, z, radius; ...' (3D spheres) inside the box, radius > spacing";
        require(parts.size() == dimension + 1, "particles/rigid bodies", item, allowed);
        std::array<double, 4> body{};
        for (unsigned int k = 0; k <= dimension; ++k)
          body[k == dimension ? 3 : k] = parse_number(parts[k], "particles/rigid bodies");
        bool inside = body[3] > s.spacing;
        for (unsigned int d = 0; d < dimension; ++d)
          inside = inside && body[d] >= 0 && body[d] < s.box_lengths[d];
        require(inside, "particles/rigid bodies", item, allowed);
        // a body must leave fluid around it: smaller than the box (it would
        // overlap its own periodic image) and, with walls, clear of them
        for (unsigned int d = 0; d < dimension; ++d)
          require(2. * body[3] + 2. * s.spacing <= s.box_lengths[d],
                  "particles/rigid bodies",
                  item,
                  "a radius with a diameter at least two spacings below every box length (" +
                    text_of(s.box_lengths[d]) + " along " + std::string(1, "xyz"[d]) + ")");
        require(!s.walls || (body[1] - body[3] >= s.spacing &&
                             body[1] + body[3] <= s.box_lengths[1] - s.spacing),
                "particles/rigid bodies",
                item,
                "a body clear of the walls at y = 0 and y = " + text_of(s.box_lengths[1]) +
                  " (by one spacing) with particles/walls = true");
        require(s.base_roughness_radius == 0. || body[1] - body[3] >= 2. * s.base_roughness_radius,
                "particles/rigid bodies",
                item,
                "a body above the rough base's tops at y = " +
                  text_of(2. * s.base_roughness_radius));
        require(!s.permeable_planes.enabled ||
                  std::abs(body[1] - 0.5 * s.box_lengths[1]) + body[3] <=
                    0.5 * s.permeable_planes.initial_gap - s.permeable_planes.roughness_radius,
                "particles/rigid bodies",
                item,
                "a body inside the layer of particle pressure/layer height = " +
                  text_of(s.permeable_planes.initial_gap) +
                  " about y = " + text_of(0.5 * s.box_lengths[1]) +
                  (s.permeable_planes.roughness_radius > 0.
                     ? " less the roughness radius on each side"
                     : ""));
        for (const auto &other : s.bodies) // no two bodies overlap (minimum image)
          {
            double r2 = 0.;
            for (unsigned int d = 0; d < dimension; ++d)
              {
                const double l = s.box_lengths[d];
                double       r = body[d] - other[d];
                r -= l * std::round(r / l);
                r2 += r * r;
              }
            require(std::sqrt(r2) >= body[3] + other[3],
                    "particles/rigid bodies",
                    item,
                    "bodies that do not overlap (periodic images included)");
          }
        s.bodies.push_back(body);
      }
    require(!s.walls || s.shear_rate == 0.,
            "particles/shear rate",
            prm.get("shear rate"),
            "0 with particles/walls = true (Lees-Edwards images need a periodic y)");
    s.seed    = get_count(prm, "particles/", "seed", 0, 9223372036854775807UL);
    s.threads = get_count(prm, "particles/", "threads", 1, 256);
    states    = get_count(prm, "particles/", "states", 1, 10000);
    prm.leave_subsection();

    prm.enter_subsection("magnetic");
    {
      auto &m   = s.magnetic;
      m.enabled = prm.get_bool("enabled");
      parse_magnetic_field(prm, m, bond_gap);
      magnetic_radius = get_positive(prm, "magnetic/", "particle radius");
      require(magnetic_radius <= s.spacing,
              "magnetic/particle radius",
              prm.get("particle radius"),
              "a radius in (0, particles/lattice spacing = " + text_of(s.spacing) + "]");
      magnetic_points.clear();
      const std::string allowed =
        dimension == 2 ? "'x, y; ...' inside the box" : "'x, y, z; ...' inside the box";
      for (const auto &item : split_list(prm.get("particles"), ';'))
        {
          const auto parts = split_list(item, ',');
          require(parts.size() == dimension, "magnetic/particles", item, allowed);
          std::array<double, 3> point{};
          bool                  inside = true;
          for (unsigned int d = 0; d < dimension; ++d)
            {
              point[d] = parse_number(parts[d], "magnetic/particles");
              inside   = inside && point[d] >= 0. && point[d] < s.box_lengths[d];
            }
          require(inside, "magnetic/particles", item, allowed);
          magnetic_points.push_back(point);
        }
      require(magnetic_points.empty() || m.enabled,
              "magnetic/particles",
              prm.get("particles"),
              "empty unless magnetic/enabled = true");
    }
    prm.leave_subsection();

    prm.enter_subsection("matrix");
    {
      const std::string model = trim(prm.get("viscosity model"));
      require(model == "newtonian" || model == "carreau" || model == "cross",
              "matrix/viscosity model",
              model,
              "newtonian, carreau, cross");
      auto &m                    = s.matrix;
      m.type                     = model == "carreau" ? MatrixViscosity::Type::carreau
                                   : model == "cross" ? MatrixViscosity::Type::cross
                                                      : MatrixViscosity::Type::newtonian;
      m.infinite_shear_viscosity = get_number(prm, "matrix/", "infinite-shear viscosity");
      require(m.infinite_shear_viscosity >= 0 && m.infinite_shear_viscosity <= s.viscosity,
              "matrix/infinite-shear viscosity",
              prm.get("infinite-shear viscosity"),
              "a number from 0 to particles/viscosity = " + text_of(s.viscosity) +
                " (the matrix thins)");
      m.time_constant = get_positive(prm, "matrix/", "time constant");
      m.exponent      = get_positive(prm, "matrix/", "exponent");
      require(m.type != MatrixViscosity::Type::carreau || m.exponent <= 1.,
              "matrix/exponent",
              prm.get("exponent"),
              "0 < n <= 1 for carreau (shear thinning)");
    }
    prm.leave_subsection();

    prm.enter_subsection("lubrication");
    s.lubrication.enabled     = prm.get_bool("enabled");
    s.lubrication.minimum_gap = get_positive(prm, "lubrication/", "minimum gap");
    s.lubrication.cutoff_gap  = get_number(prm, "lubrication/", "cutoff gap");
    require(s.lubrication.cutoff_gap > s.lubrication.minimum_gap,
            "lubrication/cutoff gap",
            prm.get("cutoff gap"),
            "a gap > lubrication/minimum gap = " + text_of(s.lubrication.minimum_gap));
    prm.leave_subsection();

    prm.enter_subsection("contact");
    contact.parse(prm, dimension, true);
    s.body_contacts = contact.enabled;
    s.contact_law   = contact.law;
    prm.leave_subsection();
    require(s.base_roughness_radius == 0. ||
              (s.body_contacts && !s.permeable_planes.enabled && !s.magnetic.enabled),
            "particles/rough base radius",
            text_of(s.base_roughness_radius),
            "0 unless contact/enabled = true (the base pushes the bodies with the contact law), "
            "without particle pressure/enabled and magnetic/enabled");
    if (s.base_roughness_radius > 0. && !s.bodies.empty())
      require_no_hole(
        s, dimension, s.base_roughness_radius, "particles/rough base radius", "bodies");
    require(!s.permeable_planes.enabled || (s.body_contacts && !s.bodies.empty()),
            "particle pressure/enabled",
            "true",
            "false unless contact/enabled = true and the scene has rigid bodies (the planes "
            "push the bodies with the contact law)");

    if (const auto &planes = s.permeable_planes; planes.enabled && planes.roughness_radius > 0.)
      require_no_hole(
        s, dimension, planes.roughness_radius, "particle pressure/roughness radius", "spheres");

    prm.enter_subsection("time stepping");
    s.time_step = get_positive(prm, "time stepping/", "time step");
    steps       = get_count(prm, "time stepping/", "steps", 1, 1000000000);
    if (const auto &planes = s.permeable_planes; planes.enabled)
      for (const auto &[name, value] :
           {std::pair<std::string, double>{"fluid relaxation time", planes.fluid_relaxation_time},
            {"averaging time", planes.averaging_time}})
        require(value >= s.time_step,
                "particle pressure/" + name,
                text_of(value),
                "a time >= time stepping/time step = " + text_of(s.time_step) +
                  " (relaxed explicitly, once a step)");
    require(magnetic_points.empty() || s.bodies.empty(),
            "magnetic/particles",
            "(" + std::to_string(magnetic_points.size()) + " points)",
            "empty in a scene with rigid bodies (the dipoles are on the bodies or on single "
            "particles, not both)");
    if (s.body_contacts && magnetic_points.size() > 1)
      contact.check_time_step(s.time_step,
                              0.5 * s.equation_of_state.reference_density *
                                std::pow(s.spacing, dimension),
                              "two paramagnetic particles");
    if (s.body_contacts && (s.bodies.size() > 1 || s.permeable_planes.enabled))
      {
        // the two smallest bodies, of the fluid's density: their lattice
        // mass differs from this by the lattice's count of members
        double smallest = s.bodies.front()[3];
        for (const auto &b : s.bodies)
          smallest = std::min(smallest, b[3]);
        const double volume =
          dimension == 2 ? M_PI * smallest * smallest : 4. / 3. * M_PI * std::pow(smallest, 3);
        // two bodies: half a body's mass; a body on a plane: its mass
        contact.check_time_step(s.time_step,
                                (s.bodies.size() > 1 ? 0.5 : 1.) *
                                  s.equation_of_state.reference_density * volume,
                                s.bodies.size() > 1 ? "two of the smallest rigid bodies"
                                                    : "a rigid body on a permeable plane");
      }
    {
      const double stable = stable_time_step(s, dimension);
      require(s.time_step <= stable,
              "time stepping/time step",
              text_of(s.time_step),
              "<= " + text_of(stable) +
                " (0.25 h / max(c, sqrt(kT/m), fastest imposed flow) and 0.06 h^2 rho / eta, h "
                "the kernel cut-off)");
    }
    prm.leave_subsection();

    prm.enter_subsection("sampling");
    sample_start    = get_count(prm, "sampling/", "start", 0, 1000000000);
    sample_interval = get_count(prm, "sampling/", "interval", 1, 1000000000);
    profile_times.clear();
    for (const auto &item : split_list(prm.get("profile times"), ','))
      {
        const double t = parse_number(item, "sampling/profile times");
        require(t > 0 && t <= steps * s.time_step * (1 + 1e-12),
                "sampling/profile times",
                prm.get("profile times"),
                "times in (0, steps x time step]");
        profile_times.push_back(t);
      }
    require(sample_start < steps,
            "sampling/start",
            prm.get("start"),
            "a step before time stepping/steps = " + std::to_string(steps));
    {
      // samples are taken at the steps >= start, start + k interval, in 1..steps
      const unsigned long first = sample_start == 0 ? sample_interval : sample_start;
      require(first <= steps,
              "sampling/interval",
              prm.get("interval"),
              "an interval that gives at least one sample between sampling/start = " +
                std::to_string(sample_start) +
                " and time stepping/steps = " + std::to_string(steps));
    }
    prm.leave_subsection();

    prm.enter_subsection("output");
    // the count of files is checked below against max output files
    run_support::parse_output(
      prm, 0, output_directory, replace_existing_output, progress, snapshot_interval);
    max_output_files = get_count(prm, "output/", "max output files", 1, 100000000);
    {
      const double files =
        states * ((snapshot_interval > 0 ? double(steps / snapshot_interval) : 0.) +
                  profile_times.size() + 4);
      require(files <= max_output_files,
              "output/snapshot interval",
              prm.get("snapshot interval"),
              "an interval that writes at most output/max output files = " +
                std::to_string(max_output_files) + " files (this scene writes " + text_of(files) +
                ")");
    }
    prm.leave_subsection();
  }

  ParticleParameters
  read_particle_parameters(ParameterHandler &handler, const std::string &file, const bool resume)
  {
    return run_support::read_parameters<ParticleParameters>(
      handler, file, resume, check_initial_state);
  }

  namespace
  {
    /**
     * The fluid particle nearest each of @p points (minimum image), each
     * particle once: InputError naming magnetic/particles if two points
     * share their nearest particle.
     */
    template <int dim>
    std::vector<unsigned int>
    nearest_fluid_particles(const SdpdSystem<dim>                    &system,
                            const std::vector<std::array<double, 3>> &points)
    {
      const SdpdSettings       &s = system.get_settings();
      std::vector<unsigned int> chosen;
      for (const auto &point : points)
        {
          unsigned int best     = 0;
          double       distance = std::numeric_limits<double>::infinity();
          for (unsigned int i = 0; i < system.n_particles(); ++i)
            {
              if (system.body_of_particle(i) >= 0)
                continue;
              std::array<double, 3> x{};
              for (unsigned int d = 0; d < dim; ++d)
                x[d] = system.position[dim * i + d];
              const auto   r  = minimum_image(x, point, s.box_lengths, dim, s.walls);
              const double d2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
              if (d2 < distance)
                distance = d2, best = i;
            }
          if (std::find(chosen.begin(), chosen.end(), best) != chosen.end())
            {
              std::string where;
              for (unsigned int d = 0; d < dim; ++d)
                where += (d ? ", " : "") + text_of(point[d]);
              throw InputError("magnetic/particles",
                               where + " (its nearest particle is an earlier point's)",
                               "points a lattice spacing apart, each nearest its own particle");
            }
          chosen.push_back(best);
        }
      return chosen;
    }

    /// The initial state of @p prm: the lattice with its bodies, then the
    /// paramagnetic single particles (InputError naming magnetic/particles
    /// if two points share their nearest particle).
    template <int dim>
    void initialize_state(SdpdSystem<dim> &system, const ParticleParameters &prm)
    {
      system.initialize_lattice();
      if (!prm.magnetic_points.empty())
        system.set_magnetic_particles(nearest_fluid_particles(system, prm.magnetic_points),
                                      prm.magnetic_radius);
    }

    template <int dim>
    void check_initial_state_dim(const ParticleParameters &prm)
    {
      SdpdSystem<dim> system(prm.settings);
      initialize_state(system, prm);
      const double limit = system.force_time_step();
      require(prm.settings.time_step <= limit,
              "time stepping/time step",
              text_of(prm.settings.time_step),
              "<= " + text_of(limit) +
                ", the force limit 0.25 sqrt(h m / max |f|) of the initial state");
    }
  } // namespace

  void check_initial_state(const ParticleParameters &prm)
  {
    if (prm.dimension == 2)
      check_initial_state_dim<2>(prm);
    else
      check_initial_state_dim<3>(prm);
  }

  namespace
  {
    /**
     * The particles of @p system as a VTK unstructured grid of vertices,
     * through deal.II's DataOutBase (base64, zlib-compressed VTU): one
     * zero-dimensional patch per particle with velocity, density, body and
     * kind (0 fluid, 1 body member, 2 wall).
     */
    template <int dim>
    std::string snapshot_vtu(const SdpdSystem<dim> &system)
    {
      const unsigned int                  n    = system.n_all_particles();
      std::vector<run_support::PointData> data = {{"density", std::vector<double>(n)},
                                                  {"body", std::vector<double>(n)},
                                                  {"kind", std::vector<double>(n)}};
      for (unsigned int i = 0; i < n; ++i)
        {
          // walls carry no density of their own
          data[0].values[i] =
            i < system.n_particles() ? system.particle_mass() * system.density[i] : 0.;
          data[1].values[i] = system.body_of_particle(i);
          data[2].values[i] = i >= system.n_particles()         ? 2
                              : system.body_of_particle(i) >= 0 ? 1
                                                                : 0;
        }
      for (const unsigned int i : system.magnetic_particles())
        data[2].values[i] = 3; // kind: 0 fluid, 1 body, 2 wall, 3 paramagnetic particle
      return run_support::points_vtu<dim>(system.position, system.velocity, data, n);
    }

    /**
     * The sampler of a particle run: every sample step it records the
     * temperature ratios, the pressure tensor (full and kinetic part), the
     * total momentum, the spin of every body and the velocity and body-spin
     * profiles across y (one bin per lattice row); it writes samples.csv and
     * the window-averaged profile.csv, and reports the averages.
     */
    template <int dim>
    class Sampler
    {
    public:
      Sampler(const SdpdSystem<dim> &system, const SdpdSettings &settings)
          : settings(settings)
          , body_spin(system.n_bodies(), Vector3{})
          , bins(std::lround(settings.box_lengths[1] / settings.spacing))
          , mean_velocity(bins, 0.)
          , spin_sum(bins, 0.)
          , spin_count(bins, 0.)
          , mean_solid(bins, 0.)
      {
        csv << "step,time";
        for (unsigned int d = 0; d < dim; ++d)
          csv << ",temperature_ratio_" << axes[d];
        for (unsigned int p = 0; p < dim; ++p)
          for (unsigned int q = 0; q < dim; ++q)
            csv << ",pressure_" << axes[p] << axes[q];
        for (unsigned int d = 0; d < dim; ++d)
          csv << ",momentum_" << axes[d];
        if (settings.permeable_planes.enabled)
          csv << ",plane_pressure,plane_gap,core_solid_fraction,core_shear_rate,layer_shear_stress";
        csv << '\n';
        csv.precision(10);
      }

      /// Records a sample; false (and nothing recorded) if the pressure
      /// tensor is not finite.
      bool record(const SdpdSystem<dim> &system, const unsigned int step)
      {
        const auto T      = system.temperature_ratio();
        const auto P      = system.pressure_tensor();
        const auto K      = system.pressure_tensor(true);
        const auto M      = system.total_momentum();
        bool       finite = true;
        for (unsigned int p = 0; p < dim; ++p)
          for (unsigned int q = 0; q < dim; ++q)
            finite = finite && std::isfinite(P[p][q]);
        if (!finite)
          return false;
        ++average.samples;
        for (unsigned int b = 0; b < system.n_bodies(); ++b)
          {
            const auto &body = system.body(b);
            for (unsigned int d = 0; d < 3; ++d)
              body_spin[b][d] += body.angular_velocity[d];
            const double y = body.centre[1];
            if (y >= 0 && y < settings.box_lengths[1])
              {
                const unsigned int k =
                  std::min(bins - 1, static_cast<unsigned int>(y / settings.box_lengths[1] * bins));
                spin_sum[k] += body.angular_velocity[2];
                spin_count[k] += 1.;
              }
          }
        {
          const auto u    = system.velocity_profile(bins);
          const auto f    = system.solid_fraction_profile(bins);
          double     flow = 0.;
          for (unsigned int k = 0; k < bins; ++k)
            mean_velocity[k] += u[k], mean_solid[k] += f[k], flow += u[k] / bins;
          flow_series.push_back(flow);
        }
        csv << step << ',' << system.time();
        for (unsigned int d = 0; d < dim; ++d)
          {
            average.temperature_ratio[d] += T[d];
            csv << ',' << T[d];
          }
        for (unsigned int p = 0; p < dim; ++p)
          for (unsigned int q = 0; q < dim; ++q)
            {
              average.pressure_tensor[p][q] += P[p][q];
              average.kinetic_pressure[p][q] += K[p][q];
              csv << ',' << P[p][q];
            }
        for (unsigned int d = 0; d < dim; ++d)
          {
            csv << ',' << M[d];
            if (settings.shear_rate == 0.)
              largest_momentum = std::max(largest_momentum, std::abs(M[d]));
          }
        if (settings.permeable_planes.enabled)
          {
            // the series of the layer (also at rest)
            const auto core = system.layer_core(core_fraction);
            layer_series[0].push_back(system.plane_pressure());
            layer_series[1].push_back(system.plane_gap());
            layer_series[2].push_back(system.layer_solid_fraction());
            layer_series[3].push_back(core[0]);
            layer_series[4].push_back(core[1]);
            // the layer's shear stress: the planes' drag plus what the
            // fluid outside carries across them (a cut-off clear of them
            // and of a rough plane's frozen spheres, which drag the fluid
            // on both sides)
            const double outside =
              system.outside_shear_rate(settings.cutoff_ratio * settings.spacing +
                                        settings.permeable_planes.roughness_radius);
            layer_series[5].push_back(system.plane_shear_stress());
            layer_series[6].push_back(outside);
            layer_series[7].push_back(system.plane_shear_stress() + settings.viscosity * outside);
            csv << ',' << system.plane_pressure() << ',' << system.plane_gap() << ',' << core[0]
                << ',' << core[1] << ',' << layer_series[7].back();
          }
        csv << '\n';
        last_temperature_ratio = T[0];
        if (settings.shear_rate != 0.)
          {
            // the stress series of the block errors: -P_yx / gamma_dot (all,
            // contact, lubrication), N1, N2 (3D)
            const auto   C = system.contact_pressure(), L = system.lubrication_pressure();
            const double rate = settings.shear_rate;
            stress_series[0].push_back(-P[1][0] / rate);
            stress_series[1].push_back(-C[1][0] / rate);
            stress_series[2].push_back(-L[1][0] / rate);
            stress_series[3].push_back(-(P[0][0] - P[1][1]));
            stress_series[4].push_back(dim == 3 ? -(P[1][1] - P[dim - 1][dim - 1]) : 0.);
            stress_series[5].push_back(-(C[0][0] - C[1][1]));
            stress_series[6].push_back(dim == 3 ? -(C[1][1] - C[dim - 1][dim - 1]) : 0.);
            stress_series[7].push_back(
              system.n_bodies() > 0 ? 2. * system.n_contacts() / system.n_bodies() : 0.);
            stress_series[8].push_back(system.n_contacts() > 0
                                         ? double(system.n_sliding_contacts()) / system.n_contacts()
                                         : 0.);
            // the particle pressure: the isotropic part of the stress that
            // the forces between bodies (contacts and lubrication) carry
            double trace = 0.;
            for (unsigned int d = 0; d < dim; ++d)
              trace += C[d][d] + L[d][d];
            stress_series[9].push_back(trace / dim);
          }
        return true;
      }

      unsigned int samples() const { return average.samples; }

      /// The running sums and the rows of samples.csv, bit for bit (checkpoints).
      void save(std::ostream &out) const
      {
        std::string rows = csv.str();
        transfer(*this, binary::Writer{out}, rows);
      }

      void load(std::istream &in)
      {
        std::string rows;
        transfer(*this, binary::Reader{in}, rows);
        // a checkpoint of a version with fewer series (before the particle
        // pressure) resumes with the new ones empty: they are not reported
        if (stress_series.size() < 10)
          stress_series.resize(10);
        csv.str("");
        csv << rows;
      }
      double temperature_ratio_x() const { return last_temperature_ratio; }

      void write_samples(const std::string &dir) const
      {
        write_file_atomically(dir + "/samples.csv", csv.str());
      }

      /// profile.csv: the mean fluid velocity, half the vorticity of the mean
      /// flow -(1/2) du_x/dy (central differences, one-sided at the ends) and
      /// the mean body spin across y.
      void write_profile(const std::string &dir, const unsigned int sample_start)
      {
        std::ostringstream profile;
        profile << "# window-averaged over " << average.samples << " samples from step "
                << sample_start
                << "\ny,velocity_x,half_vorticity_z,body_spin_z,body_samples,solid_fraction\n";
        profile.precision(10);
        const double dy = settings.box_lengths[1] / bins;
        for (unsigned int k = 0; k < bins; ++k)
          mean_velocity[k] /= std::max(1u, average.samples);
        for (unsigned int k = 0; k < bins; ++k)
          {
            const unsigned int lo = k == 0 ? 0 : k - 1, hi = k + 1 == bins ? k : k + 1;
            const double       half_vorticity =
              -0.5 * (mean_velocity[hi] - mean_velocity[lo]) / ((hi - lo) * dy);
            profile << (k + 0.5) * dy << ',' << mean_velocity[k] << ',' << half_vorticity << ','
                    << (spin_count[k] > 0 ? spin_sum[k] / spin_count[k] : 0.) << ','
                    << spin_count[k] << ',' << mean_solid[k] / std::max(1u, average.samples)
                    << '\n';
          }
        write_file_atomically(dir + "/profile.csv", profile.str());
      }

      /// The averages into summary.json: temperatures, pressure tensor, the
      /// shear viscosity and normal stress differences under shear (or the
      /// largest momentum at rest), the body spins.
      void report(const SdpdSystem<dim> &system, Summary &summary)
      {
        for (unsigned int d = 0; d < dim; ++d)
          {
            average.temperature_ratio[d] /= average.samples;
            summary.set_measure(std::string("temperature_ratio_") + axes[d],
                                average.temperature_ratio[d]);
          }
        for (unsigned int p = 0; p < dim; ++p)
          for (unsigned int q = 0; q < dim; ++q)
            {
              average.pressure_tensor[p][q] /= average.samples;
              average.kinetic_pressure[p][q] /= average.samples;
              summary.set_measure(std::string("kinetic_pressure_") + axes[p] + axes[q],
                                  average.kinetic_pressure[p][q]);
              summary.set_measure(std::string("pressure_") + axes[p] + axes[q],
                                  average.pressure_tensor[p][q]);
            }
        const SdpdSettings &s = settings;
        if (s.shear_rate != 0.)
          {
            // the flux of x momentum across planes normal to y, P_yx = (1/V) sum
            // (m u_y u_x + r_y f_x): the SDPD viscous pair force is not central,
            // so the virial is not symmetric and P_xy is not this flux
            const double eta = -average.pressure_tensor[1][0] / s.shear_rate;
            summary.set_measure("shear_rate", s.shear_rate);
            summary.set_measure("shear_viscosity", eta);
            summary.set_measure("shear_viscosity_ratio", eta / s.viscosity);
            if (!s.matrix.newtonian()) // the input curve at the imposed rate
              summary.set_measure("matrix_viscosity_ratio_at_shear_rate",
                                  s.matrix.viscosity(s.viscosity, std::abs(s.shear_rate)) /
                                    s.viscosity);
            // N1 = sigma_xx - sigma_yy, N2 = sigma_yy - sigma_zz (3D), sigma = -P
            summary.set_measure("first_normal_stress_difference",
                                -(average.pressure_tensor[0][0] - average.pressure_tensor[1][1]));
            if (dim == 3)
              summary.set_measure(
                "second_normal_stress_difference",
                -(average.pressure_tensor[1][1] - average.pressure_tensor[dim - 1][dim - 1]));
            // the standard errors of one run from 8 block means of the
            // samples, and the parts the contacts and the lubrication carry
            constexpr unsigned int blocks = 8;
            if (stress_series[0].size() >= 2 * blocks)
              {
                auto error = [&](const unsigned int k) {
                  return run_support::block_average(stress_series[k], blocks).second;
                };
                summary.set_measure("shear_viscosity_ratio_block_error", error(0) / s.viscosity);
                // steadiness: the halves of the blocks in their combined
                // standard errors (the calibration job's criterion)
                summary.set_measure("shear_viscosity_ratio_drift_in_standard_errors",
                                    run_support::drift_between_halves(stress_series[0], blocks));
                summary.set_measure("first_normal_stress_difference_block_error", error(3));
                if (dim == 3)
                  summary.set_measure("second_normal_stress_difference_block_error", error(4));
              }
            if (system.n_bodies() > 1)
              {
                auto mean = [&](const unsigned int k) {
                  double sum = 0.;
                  for (const double x : stress_series[k])
                    sum += x;
                  return stress_series[k].empty() ? 0. : sum / stress_series[k].size();
                };
                summary.set_measure("lubrication_viscosity_ratio", mean(2) / s.viscosity);
                // the rest of the stress: the fluid's pair forces and the
                // momentum flux (of fluid and body particles alike)
                summary.set_measure("fluid_viscosity_ratio",
                                    (mean(0) - mean(1) - mean(2)) / s.viscosity);
                if (s.body_contacts)
                  {
                    summary.set_measure("contact_viscosity_ratio", mean(1) / s.viscosity);
                    summary.set_measure("contact_first_normal_stress_difference", mean(5));
                    if (dim == 3)
                      summary.set_measure("contact_second_normal_stress_difference", mean(6));
                    summary.set_measure("contacts_per_body", mean(7));
                    summary.set_measure("sliding_contact_fraction", mean(8));
                  }
                if (!s.permeable_planes.enabled)
                  report_particle_pressure(summary, mean(0) * s.shear_rate, mean(9));
              }
          }
        else
          {
            // a flow driven by the body force: the window-averaged mean
            // velocity across the gap (profile.csv has its profile;
            // write_profile, called first, turned the sums into means)
            if (s.body_force != 0.)
              {
                double mean = 0.;
                for (const double u : mean_velocity)
                  mean += u / mean_velocity.size();
                summary.set_measure("mean_flow_velocity", mean);
                // its standard error from 8 block means of the samples and
                // the steadiness (the halves in their combined errors)
                constexpr unsigned int blocks = 8;
                if (flow_series.size() >= 2 * blocks)
                  {
                    summary.set_measure("mean_flow_velocity_block_error",
                                        run_support::block_average(flow_series, blocks).second);
                    summary.set_measure("mean_flow_velocity_drift_in_standard_errors",
                                        run_support::drift_between_halves(flow_series, blocks));
                  }
              }
            // momentum scale: N m sqrt(kT/m); without noise (kT = 0) there
            // is no thermal scale and only the absolute value is reported
            summary.set_measure("max_momentum", largest_momentum);
            if (s.temperature > 0.)
              summary.set_measure(
                "max_momentum_relative",
                largest_momentum /
                  (system.n_particles() * std::sqrt(system.particle_mass() * s.temperature)));
          }
        if (s.permeable_planes.enabled)
          report_layer(summary);
        for (unsigned int b = 0; b < system.n_bodies(); ++b)
          {
            const double w = body_spin[b][2] / average.samples;
            summary.set_measure("body_angular_velocity_" + std::to_string(b), w);
            if (dim == 3)
              for (unsigned int d = 0; d < 2; ++d)
                summary.set_measure("body_angular_velocity_" + std::string(1, axes[d]) + "_" +
                                      std::to_string(b),
                                    body_spin[b][d] / average.samples);
            if (s.shear_rate != 0.) // half the vorticity of v_x = rate y is -rate/2
              summary.set_measure("body_spin_over_half_vorticity_" + std::to_string(b),
                                  w / (-0.5 * s.shear_rate));
          }
        if (system.n_bodies() > 1 && s.shear_rate != 0.)
          {
            double mean = 0.;
            for (const auto &w : body_spin)
              mean += w[2] / average.samples / system.n_bodies();
            summary.set_measure("mean_body_spin_over_half_vorticity", mean / (-0.5 * s.shear_rate));
          }
        summary.set_measure("samples", average.samples);
      }

    private:
      /**
       * The particle pressure Pi of the forces between bodies and what it
       * gives in the variables of Boyer et al. (2011): the viscous number
       * J = eta_f gamma_dot / Pi and the macroscopic friction coefficient
       * mu = tau / Pi (tau the whole shear stress), each with the standard
       * error of 8 block means (mu's to first order, with the covariance of
       * the blocks of tau and Pi).
       * Pi leaves out the traction of the fluid on each body (its stresslet),
       * so it is the particle pressure where contacts carry it (dense
       * suspensions); J and mu are reported only for a compressive Pi.
       */
      void
      report_particle_pressure(Summary &summary, const double shear_stress, const double pressure)
      {
        const SdpdSettings    &s      = settings;
        constexpr unsigned int blocks = 8;
        const unsigned int     per    = stress_series[9].size() / blocks;
        if (stress_series[9].size() != stress_series[0].size())
          return; // resumed from a checkpoint without the particle pressure's samples
        summary.set_measure("particle_pressure", pressure);
        const double error =
          per >= 2 ? run_support::block_average(stress_series[9], blocks).second : 0.;
        if (per >= 2)
          summary.set_measure("particle_pressure_block_error", error);
        if (!(pressure > 0.))
          return;
        summary.set_measure("viscous_number", s.viscosity * s.shear_rate / pressure);
        summary.set_measure("macroscopic_friction", shear_stress / pressure);
        if (per < 2)
          return;
        summary.set_measure("viscous_number_block_error",
                            s.viscosity * s.shear_rate * error / (pressure * pressure));
        std::vector<double> tau(stress_series[0]);
        for (double &x : tau)
          x *= s.shear_rate;
        summary.set_measure("macroscopic_friction_block_error",
                            run_support::ratio_of_means(tau, stress_series[9], 8)[1]);
      }

      /**
       * Shear at imposed particle pressure (permeable planes): the planes'
       * pressure Pi, the gap, the solid fraction of the layer and of its
       * core (the central half of the gap), the core's shear rate, and from
       * them the layer's relative viscosity tau / (eta_f gamma_core), the
       * viscous number J = eta_f gamma_core / Pi and the macroscopic
       * friction mu = tau / Pi, with the standard errors of 8 block means.
       * tau is the layer's shear stress: in a steady state the x momentum
       * that enters it across a plane is the planes' drag (on the bodies and
       * on the fluid of their slabs) plus the flux the fluid outside carries
       * through the plane, eta_f times its shear rate.
       */
      void report_layer(Summary &summary)
      {
        const SdpdSettings    &s      = settings;
        constexpr unsigned int blocks = 8;
        if (layer_series[0].size() < 2 * blocks)
          return;
        const char *names[] = {"plane_pressure",
                               "layer_gap",
                               "layer_solid_fraction",
                               "core_solid_fraction",
                               "core_shear_rate",
                               "plane_shear_stress",
                               "outside_shear_rate",
                               "layer_shear_stress"};
        for (unsigned int k = 0; k < 8; ++k)
          {
            const auto [mean, error] = run_support::block_average(layer_series[k], blocks);
            summary.set_measure(names[k], mean);
            summary.set_measure(std::string(names[k]) + "_block_error", error);
          }
        summary.set_measure("imposed_particle_pressure", s.permeable_planes.pressure);
        if (s.shear_rate == 0.)
          return;
        const std::vector<double> &tau = layer_series[7];
        std::vector<double>        rate(layer_series[4]);
        for (double &x : rate)
          x *= s.viscosity;
        const auto eta_r = run_support::ratio_of_means(tau, rate, blocks),
                   J     = run_support::ratio_of_means(rate, layer_series[0], blocks),
                   mu    = run_support::ratio_of_means(tau, layer_series[0], blocks);
        summary.set_measure("layer_viscosity_ratio", eta_r[0]);
        summary.set_measure("layer_viscosity_ratio_block_error", eta_r[1]);
        summary.set_measure("viscous_number", J[0]);
        summary.set_measure("viscous_number_block_error", J[1]);
        summary.set_measure("macroscopic_friction", mu[0]);
        summary.set_measure("macroscopic_friction_block_error", mu[1]);
        // steadiness (the calibration job's criterion at imposed pressure):
        // the halves of the blocks of the layer's shear stress (its pressure
        // is the barostat's) and of the core's fraction, in their combined
        // standard errors
        summary.set_measure("layer_shear_stress_drift_in_standard_errors",
                            run_support::drift_between_halves(tau, blocks));
        summary.set_measure("core_solid_fraction_drift_in_standard_errors",
                            run_support::drift_between_halves(layer_series[3], blocks));
      }

      /// The fields of a checkpoint, one list for save and load.
      template <typename Self, typename Archive>
      static void transfer(Self &self, const Archive &archive, std::string &rows)
      {
        archive(rows,
                self.average,
                self.largest_momentum,
                self.last_temperature_ratio,
                self.body_spin,
                self.mean_velocity,
                self.spin_sum,
                self.spin_count,
                self.mean_solid,
                self.flow_series,
                self.stress_series,
                self.layer_series);
      }

      static constexpr const char *axes = "xyz";
      const SdpdSettings          &settings;
      std::ostringstream           csv;
      SdpdAverages<dim>            average;
      double                       largest_momentum       = 0.;
      double                       last_temperature_ratio = 0.;
      std::vector<Vector3>         body_spin;
      const unsigned int           bins;
      std::vector<double>          mean_velocity, spin_sum, spin_count;
      /// the solid fraction across y (moving bodies) and the series of the
      /// mean velocity across the gap, one entry per sample
      std::vector<double>              mean_solid, flow_series;
      std::vector<std::vector<double>> stress_series = std::vector<std::vector<double>>(10);
      /// with permeable planes: their pressure, the gap, the layer's and the
      /// core's solid fraction, the core's shear rate, the planes' shear
      /// stress, the outside fluid's shear rate, the layer's shear stress
      std::vector<std::vector<double>> layer_series = std::vector<std::vector<double>>(8);
      /// the core of the layer: this fraction of the gap about its middle
      static constexpr double core_fraction = 0.5;
    };

    /// The instantaneous velocity profile across y at a given time (profile_NNNN.csv).
    template <int dim>
    void write_velocity_profile(const SdpdSystem<dim> &system,
                                const SdpdSettings    &s,
                                const std::string     &file)
    {
      const unsigned int bins = std::lround(s.box_lengths[1] / s.spacing); // one per lattice row
      const auto         u    = system.velocity_profile(bins);
      std::ostringstream profile;
      profile << "# time = " << system.time() << "\ny,velocity_x\n";
      profile.precision(12);
      for (unsigned int b = 0; b < bins; ++b)
        profile << (b + 0.5) * s.box_lengths[1] / bins << ',' << u[b] << '\n';
      write_file_atomically(file, profile.str());
    }

    /**
     * One particle state from the lattice (or from its checkpoint) to the
     * end, written into @p dir: the steps with the instability check after
     * each, the snapshots, the gap monitor of the bodies, the profiles at
     * given times and the samples; checkpoints when due and on SIGTERM or
     * SIGINT; then the files and the measures of summary.json. An
     * @p observer, if given, reads every sampled state.
     */
    template <int dim>
    int run_dim(const ParticleParameters &prm,
                const std::string        &dir,
                Summary                  &summary,
                SampleObserver           *observer)
    {
      const SdpdSettings &s = prm.settings;
      SdpdSystem<dim>     system(s);
      const double        stable = system.stable_time_step(); // checked while parsing

      initialize_state(system, prm);
      const double force_limit = system.force_time_step(); // checked while parsing
      summary.set("n_particles", system.n_particles());
      summary.set_measure("mean_neighbours", system.mean_neighbours());
      if (system.n_bodies() > 0)
        summary.set_measure("solid_fraction", system.solid_fraction());
      summary.set_measure("stable_time_step", stable);
      summary.set_measure("force_time_step", force_limit);

      auto         start = std::chrono::steady_clock::now();
      Sampler<dim> sampler(system, s);
      // the chains of paramagnetic bodies or single particles
      std::unique_ptr<ChainSampler<dim>> chains;
      const unsigned int                 magnetic_particles = system.magnetic_particles().size();
      if (s.magnetic.enabled && (system.n_bodies() > 1 || magnetic_particles > 1))
        chains =
          std::make_unique<ChainSampler<dim>>(s.magnetic, s.box_lengths, s.walls, prm.bond_gap);
      run_support::Snapshots snapshots(dir);
      unsigned int           profiles          = 0;
      double                 smallest_gap      = std::numeric_limits<double>::infinity();
      unsigned int           overlapping_steps = 0;
      double                 largest_overlap   = 0.; // over the smaller diameter, contacts on
      double                 largest_magnetic_overlap = 0.; // of paramagnetic particles
      double                 earlier_wall             = 0.; // of the runs before a resume

      // the checkpoint: the system, the sampler, the snapshots and the
      // counters of this loop, in one file written atomically
      auto elapsed = [&]() {
        return earlier_wall +
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      };
      // the loop's own counters, one list for save and load
      auto counters = [&](const auto &archive, double &wall) {
        archive(profiles,
                smallest_gap,
                overlapping_steps,
                largest_overlap,
                largest_magnetic_overlap,
                wall);
      };
      auto save_checkpoint = [&]() {
        run_support::write_checkpoint(dir, [&](std::ostream &out) {
          system.save(out);
          sampler.save(out);
          snapshots.save(out);
          double wall = elapsed();
          counters(binary::Writer{out}, wall);
          if (chains)
            chains->save(out);
        });
        sampler.write_samples(dir); // what a killed run keeps besides the checkpoint
      };
      const unsigned long first_step = run_support::first_step_after_checkpoint(
        dir, prm.checkpoint.resume, prm.progress, summary, [&](std::istream &in) {
          system.load(in);
          sampler.load(in);
          snapshots.load(in);
          counters(binary::Reader{in}, earlier_wall);
          if (chains)
            chains->load(in);
          return system.steps();
        });
      auto last_checkpoint = std::chrono::steady_clock::now();
      if (observer)
        observer->start();
      for (unsigned int step = first_step; step <= prm.steps; ++step)
        {
          const bool sample =
            step >= prm.sample_start && (step - prm.sample_start) % prm.sample_interval == 0;
          system.step(sample); // the pairs' virial only where the stress is sampled
          if (const std::string where = system.instability(); !where.empty())
            {
              std::ostringstream m;
              m << "the state went unstable at step " << step << " (t = " << system.time()
                << "): " << where << "; lower time stepping/time step = " << s.time_step;
              sampler.write_samples(dir);
              return run_support::fail(summary, m.str());
            }
          if (const std::string what = system.layer_failure(); !what.empty())
            {
              std::ostringstream m;
              m << "the layer could not be held at step " << step << " (t = " << system.time()
                << "): " << what;
              sampler.write_samples(dir);
              return run_support::fail(summary, m.str());
            }
          if (prm.snapshot_interval > 0 && step % prm.snapshot_interval == 0)
            snapshots.write(system.time(), snapshot_vtu(system));
          largest_magnetic_overlap =
            std::max(largest_magnetic_overlap, system.magnetic_particle_overlap());
          if (system.n_bodies() > 1)
            {
              smallest_gap = std::min(smallest_gap, system.smallest_gap());
              if (system.smallest_gap() < 0.)
                ++overlapping_steps;
              largest_overlap = std::max(largest_overlap, system.largest_overlap());
            }
          for (const double t : prm.profile_times)
            if (step == static_cast<unsigned int>(std::lround(t / s.time_step)))
              write_velocity_profile(
                system, s, dir + "/profile_" + Utilities::int_to_string(profiles++, 4) + ".csv");
          if (sample && chains)
            {
              std::vector<std::array<double, 3>> centres;
              std::vector<double>                radii;
              for (unsigned int b = 0; b < system.n_bodies(); ++b)
                {
                  centres.push_back({});
                  for (unsigned int d = 0; d < dim; ++d)
                    centres.back()[d] = system.body(b).centre[d];
                  radii.push_back(system.body(b).radius);
                }
              for (const unsigned int i : system.magnetic_particles())
                {
                  centres.push_back({});
                  for (unsigned int d = 0; d < dim; ++d)
                    centres.back()[d] = system.position[dim * i + d];
                  radii.push_back(system.magnetic_particle_radius());
                }
              chains->record(system.time(), centres, radii);
            }
          if (sample && !sampler.record(system, step))
            {
              std::ostringstream m;
              m << "the state is not finite at step " << step << " (t = " << system.time()
                << "): lower time stepping/time step";
              return run_support::fail(summary, m.str());
            }
          if (sample && observer)
            observer->sample(system);
          if (sample && prm.progress && sampler.samples() % 100 == 0)
            std::cout << "step " << step << "  t = " << system.time()
                      << "  T/T0 = " << sampler.temperature_ratio_x() << std::endl;
          if (const int code = run_support::checkpoint_after_step(
                step, prm.steps, prm.checkpoint, last_checkpoint, save_checkpoint, summary, dir);
              code >= 0)
            return code;
        }
      const double wall = elapsed();
      sampler.write_samples(dir);
      snapshots.finish(summary);
      sampler.write_profile(dir, prm.sample_start);
      sampler.report(system, summary);
      if (observer)
        observer->report(summary);
      if (chains)
        {
          chains->write(dir);
          summary.set_measure("mason_number", s.magnetic.mason_number(s.viscosity));
          summary.set_measure("dipole_moment",
                              s.magnetic.moment(magnetic_particles > 0
                                                  ? system.magnetic_particle_radius()
                                                  : system.body(0).radius));
          if (magnetic_particles > 0)
            summary.set_measure("largest_magnetic_particle_overlap", largest_magnetic_overlap);
          chains->report(prm.sample_start * s.time_step, summary);
        }
      if (system.n_bodies() > 1)
        {
          summary.set_measure("smallest_gap", smallest_gap);
          summary.set_measure("overlapping_steps", overlapping_steps);
          if (s.body_contacts)
            summary.set_measure("largest_overlap_over_run", largest_overlap);
        }
      summary.set_measure("mean_neighbours_end", system.mean_neighbours());
      if (!s.matrix.newtonian())
        {
          // the fluid's local shear rates and viscosities now (not the
          // bodies' particles, which move rigidly)
          double       rate = 0., eta = 0.;
          unsigned int count = 0;
          for (unsigned int i = 0; i < system.n_particles(); ++i)
            if (system.body_of_particle(i) < 0)
              rate += system.local_shear_rate(i), eta += system.local_viscosity(i), ++count;
          summary.set_measure("mean_local_shear_rate", rate / count);
          summary.set_measure("mean_local_viscosity", eta / count);
        }
      summary.set_measure("neighbour_list_builds", double(system.n_list_builds()));
      summary.set_measure("profiles", profiles);
      summary.set_measure("steps", prm.steps);
      summary.set_measure("time_step", s.time_step);
      summary.set_measure("run_time_s", wall);
      summary.set_measure("peak_memory_mb", run_support::peak_memory_mb());
      summary.set_measure("particle_steps_per_second",
                          system.n_particles() * double(prm.steps) / wall);
      return 0;
    }
  } // namespace

  namespace
  {
    /// The entries a resumed run may change: they do not change its result.
    const std::set<std::string> free_entries = {"output/progress",
                                                "particles/threads",
                                                "checkpoint/interval steps",
                                                "checkpoint/interval seconds"};

    /**
     * One state into @p dir (a staging folder): parameters_used.prm first,
     * then the run, then summary.json. A resumed state checks that its
     * parameters are those of its checkpoint.
     */
    int run_state(const ParticleParameters &prm,
                  const ParameterHandler   &handler,
                  const std::string        &dir,
                  Summary                  &summary,
                  SampleObserver           *observer)
    {
      const auto start = std::chrono::steady_clock::now();
      summary.set("scene", prm.scene_name);
      summary.set("parameter_file", prm.parameter_file);
      summary.set("module", "particles");
      summary.set("dimension", prm.dimension);
      summary.set("kernel", prm.kernel_name);
      summary.set("equation_of_state", prm.equation_of_state_name);
      summary.set("integrator",
                  "velocity Verlet, Groot-Warren predictor lambda = 1/2; lubrication: implicit "
                  "pair updates, Strang splitting around the Verlet step");
      summary.set("seed", double(prm.settings.seed));
      summary.set("status", "success");
      run_support::record_parameters(handler,
                                     dir,
                                     prm.checkpoint.resume,
                                     free_entries,
                                     "particles/seed = " + std::to_string(prm.settings.seed) +
                                       "\n");
      {
        // what a killed run leaves besides its checkpoint and samples
        Summary running = summary;
        running.set("status", "running");
        running.write(dir + "/summary.json");
      }
      int code = exit_internal_error;
      try
        {
          code = prm.dimension == 2 ? run_dim<2>(prm, dir, summary, observer)
                                    : run_dim<3>(prm, dir, summary, observer);
        }
      catch (const InputError &)
        {
          throw;
        }
      catch (const std::exception &e)
        {
          summary.set("status", "failed");
          summary.set("message", e.what());
          std::cerr << "micropolar: " << e.what() << std::endl;
        }
      summary.set("wall_time_s",
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      summary.write(dir + "/summary.json");
      return code;
    }

  } // namespace

  int run_particle_job(const ParticleParameters &prm,
                       const ParameterHandler   &handler,
                       MPI_Comm                  comm,
                       Summary                  *summary_out,
                       SampleObserver           *observer)
  {
    const unsigned int rank   = Utilities::MPI::this_mpi_process(comm);
    const unsigned int ranks  = Utilities::MPI::n_mpi_processes(comm);
    const std::string &target = prm.output_directory;
    const bool         resume = prm.checkpoint.resume;
    std::string        stage;
    on_rank_zero(comm, [&]() { stage = OutputDirectory::begin(target, resume); });
    stage = OutputDirectory::staging(target);
    Summary summary;
    if (prm.states == 1)
      {
        // one state needs no MPI: rank 0 runs it, the others wait for its code
        int code = 0;
        on_rank_zero(comm, [&]() {
          code = run_state(prm, handler, stage, summary, observer);
          OutputDirectory::finish(target, code);
        });
        code = Utilities::MPI::broadcast(comm, code, 0);
        if (summary_out)
          *summary_out = summary;
        return code;
      }

    const auto                                 start = std::chrono::steady_clock::now();
    std::vector<std::map<std::string, double>> mine;
    int                                        code = 0;
    for (unsigned int k = rank; k < prm.states && code != exit_interrupted; k += ranks)
      {
        ParticleParameters state = prm;
        state.settings.seed      = prm.settings.seed + k;
        if (prm.body_fraction > 0.) // each state its own placement
          state.settings.bodies = prm.place_bodies(text_of(prm.body_fraction), state.settings.seed);
        const std::string dir = stage + "/state_" + Utilities::int_to_string(k, 4);
        Summary           s;
        // a resumed job keeps the states that had ended
        if (resume && std::filesystem::exists(dir + "/summary.json"))
          {
            const Summary done = Summary::read(dir + "/summary.json");
            if (done.text("status") == "success")
              {
                mine.push_back(done.all_measures());
                continue;
              }
          }
        code = std::max(code, run_state(state, handler, dir, s, observer));
        mine.push_back(s.all_measures());
      }
    code                = Utilities::MPI::max(code, comm);
    const auto gathered = Utilities::MPI::gather(comm, mine, 0);
    on_rank_zero(comm, [&]() {
      std::vector<std::map<std::string, double>> all;
      for (const auto &part : gathered)
        all.insert(all.end(), part.begin(), part.end());
      summary.set("scene", prm.scene_name);
      summary.set("parameter_file", prm.parameter_file);
      summary.set("module", "particles");
      summary.set("status",
                  code == 0                  ? "success"
                  : code == exit_interrupted ? "interrupted"
                                             : "failed");
      summary.set("mpi_ranks", ranks);
      summary.set_measure("states", all.size());
      // the mean of every measure over the states and its standard error
      for (const auto &[name, first] : all.front())
        {
          double sum = 0., sum2 = 0.;
          bool   everywhere = true;
          for (const auto &m : all)
            {
              const auto it = m.find(name);
              if (it == m.end())
                {
                  everywhere = false;
                  break;
                }
              sum += it->second, sum2 += it->second * it->second;
            }
          if (!everywhere)
            continue;
          const double n = all.size(), mean = sum / n;
          summary.set_measure(name, mean);
          summary.set_measure(name + "_standard_error",
                              std::sqrt(std::max(sum2 / n - mean * mean, 0.) / (n - 1.)));
        }
      std::ostringstream used;
      handler.print_parameters(used, ParameterHandler::PRM);
      write_file_atomically(stage + "/parameters_used.prm", used.str());
      summary.set("wall_time_s",
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      summary.write(stage + "/summary.json");
      OutputDirectory::finish(target, code);
    });
    if (summary_out)
      *summary_out = summary;
    return code;
  }
} // namespace micropolar::particles
