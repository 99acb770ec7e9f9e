#include <deal.II/base/function_parser.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_in.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/vector.h>

#include <micropolar/continuum/fast_flow_solutions.h>
#include <micropolar/continuum/laws/collisional_law.h>
#include <micropolar/continuum/parameters.h>
#include <micropolar/continuum/plane_shear_stability.h>
#include <micropolar/core/input_error.h>
#include <micropolar/core/parameter_file.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace micropolar
{
  namespace
  {

    template <typename Enum>
    Enum select(const std::string                               &parameter,
                const std::string                               &value,
                const std::vector<std::pair<std::string, Enum>> &choices)
    {
      std::string allowed;
      for (const auto &[name, choice] : choices)
        {
          if (name == value)
            return choice;
          allowed += (allowed.empty() ? "" : ", ") + name;
        }
      throw InputError(parameter, value, allowed);
    }

    types::boundary_id parse_boundary_id(const std::string &parameter, const std::string &text)
    {
      try
        {
          std::size_t used = 0;
          const int   id   = std::stoi(text, &used);
          if (used == text.size() && id >= 0 && id < 255)
            return static_cast<types::boundary_id>(id);
        }
      catch (const std::exception &)
        {
        }
      throw InputError(parameter, text, "a boundary id, an integer 0..254");
    }

    // Parses "2: no-slip, 3: prescribed" into a map id -> condition.
    template <typename Condition>
    std::map<types::boundary_id, Condition>
    parse_conditions(const std::string                                    &parameter,
                     const std::string                                    &text,
                     const std::vector<std::pair<std::string, Condition>> &choices)
    {
      std::map<types::boundary_id, Condition> conditions;
      for (const auto &item : split_list(text, ','))
        {
          const auto colon = item.find(':');
          require(colon != std::string::npos,
                  parameter,
                  item,
                  "a list of 'boundary id: type' pairs separated by commas");
          const auto id = parse_boundary_id(parameter, trim(item.substr(0, colon)));
          require(conditions.count(id) == 0, parameter, item, "each boundary id at most once");
          conditions[id] = select(parameter, trim(item.substr(colon + 1)), choices);
        }
      return conditions;
    }

    template <int dim>
    void check_expression(const std::string                   &parameter,
                          const std::string                   &expression,
                          const unsigned int                   n_components,
                          const std::map<std::string, double> &constants)
    {
      if (split_list(expression, ';').empty())
        return; // empty: the zero field
      const auto parts = split_list(expression, ';');
      require(parts.size() == n_components,
              parameter,
              expression,
              std::to_string(n_components) + " expressions separated by ';' (one per component)");
      try
        {
          FunctionParser<dim> f(n_components);
          f.initialize(
            FunctionParser<dim>::default_variable_names() + ",t", parts, constants, true);
          Point<dim> p;
          for (unsigned int d = 0; d < dim; ++d)
            p[d] = 0.1234 + 0.1 * d;
          Vector<double> values(n_components);
          f.vector_value(p, values);
        }
      catch (...)
        {
          throw InputError(parameter,
                           expression,
                           "expressions in x, y" + std::string(dim == 3 ? ", z" : "") +
                             " and t that muparser can evaluate");
        }
    }

    /**
     * The coarse cells of a subdivided generator, counted from its
     * repetitions before anything is built (a mesh of 1e10 cells would
     * exhaust the memory while being checked); 0 for other generators.
     */
    double generator_coarse_cells(const Parameters &p, const unsigned int dim)
    {
      const auto arguments = split_list(p.generator_arguments, ':');
      if (arguments.empty())
        return 0.;
      double cells = 1.;
      if (p.generator_name == "subdivided_hyper_rectangle")
        {
          const auto repetitions = split_list(arguments[0], ',');
          if (repetitions.size() != dim)
            return 0.;
          for (const auto &r : repetitions)
            cells *= parse_number(r, "geometry/generator arguments");
          return cells;
        }
      if (p.generator_name == "subdivided_hyper_cube")
        return std::pow(parse_number(arguments[0], "geometry/generator arguments"), dim);
      return 0.;
    }

    /// What the parameter check learns from the coarse mesh.
    struct CoarseMesh
    {
      std::set<types::boundary_id> boundary_ids;
      double                       n_cells = 0.;
    };

    template <int dim>
    CoarseMesh check_coarse_mesh(const Parameters &p)
    {
      Triangulation<dim> tria;
      if (p.mesh_source == "generator")
        {
          const double cells = generator_coarse_cells(p, dim);
          require(cells <= p.max_unknowns,
                  "geometry/generator arguments",
                  p.generator_arguments,
                  "repetitions giving at most discretization/max unknowns = " +
                    std::to_string(p.max_unknowns) + " coarse cells (these give " + to_text(cells) +
                    ")");
          try
            {
              GridGenerator::generate_from_name_and_arguments(
                tria, p.generator_name, p.generator_arguments);
            }
          catch (...)
            {
              throw InputError("geometry/generator arguments",
                               p.generator_name + "(" + p.generator_arguments + ")",
                               "a deal.II GridGenerator function name and its arguments "
                               "separated by ':' (see the deal.II GridGenerator "
                               "documentation), valid in dimension " +
                                 std::to_string(dim));
            }
        }
      else
        {
          std::ifstream in(p.mesh_file);
          require(static_cast<bool>(in),
                  "geometry/mesh file",
                  p.mesh_file,
                  "an existing, readable Gmsh .msh file");
          GridIn<dim> grid_in;
          grid_in.attach_triangulation(tria);
          try
            {
              grid_in.read_msh(in);
            }
          catch (const std::exception &e)
            {
              std::string reason = e.what();
              const auto  pos    = reason.find("Additional information:");
              if (pos != std::string::npos)
                reason = trim(reason.substr(pos + 23));
              const auto end = reason.find("\n\nStacktrace");
              if (end != std::string::npos)
                reason = reason.substr(0, end);
              throw InputError("geometry/mesh file",
                               p.mesh_file,
                               "a Gmsh .msh file of a " + std::to_string(dim) +
                                 "D mesh that deal.II can read (reading "
                                 "failed: " +
                                 trim(reason) + ")");
            }
          catch (...)
            {
              throw InputError(
                "geometry/mesh file", p.mesh_file, "a Gmsh .msh file that deal.II can read");
            }
        }
      require(
        tria.n_active_cells() > 0, "geometry", p.mesh_source, "a mesh with at least one cell");
      const auto ids = tria.get_boundary_ids();
      CoarseMesh mesh;
      mesh.boundary_ids = {ids.begin(), ids.end()};
      mesh.n_cells      = tria.n_active_cells();

      // every face of a periodic boundary must have its partner
      for (const auto &pair : p.periodic_pairs)
        {
          if (mesh.boundary_ids.count(pair.first) == 0 || mesh.boundary_ids.count(pair.second) == 0)
            continue; // reported by the caller, with the ids of the mesh
          unsigned int n_first = 0, n_second = 0;
          for (const auto &face : tria.active_face_iterators())
            if (face->at_boundary())
              {
                n_first += face->boundary_id() == pair.first;
                n_second += face->boundary_id() == pair.second;
              }
          std::vector<GridTools::PeriodicFacePair<typename Triangulation<dim>::cell_iterator>>
                            matched;
          const std::string item = std::to_string(pair.first) + ":" + std::to_string(pair.second) +
                                   ":" + "xyz"[pair.direction];
          bool ok = n_first == n_second;
          try
            {
              if (ok)
                GridTools::collect_periodic_faces(
                  tria, pair.first, pair.second, pair.direction, matched);
            }
          catch (...)
            {
              ok = false;
            }
          require(ok && matched.size() == n_first,
                  "boundary conditions/periodic",
                  item,
                  "two boundaries whose faces match one to one after a translation along the "
                  "given direction (boundary " +
                    std::to_string(pair.first) + " has " + std::to_string(n_first) +
                    " faces, boundary " + std::to_string(pair.second) + " has " +
                    std::to_string(n_second) + ", " + std::to_string(matched.size()) +
                    " pairs match along " + "xyz"[pair.direction] + ")");
        }

      // the profile line must lie in the domain (the coarse cells cover it)
      for (unsigned int k = 0; k < p.profile_points; ++k)
        {
          Point<dim> x;
          for (unsigned int d = 0; d < dim; ++d)
            x[d] = p.profile_start[d] +
                   (p.profile_end[d] - p.profile_start[d]) * k / (p.profile_points - 1.);
          bool inside = false;
          for (const auto &cell : tria.active_cell_iterators())
            if (cell->point_inside(x))
              {
                inside = true;
                break;
              }
          std::ostringstream where;
          where << x;
          require(inside,
                  "output/profile",
                  where.str(),
                  "points inside the mesh (point " + std::to_string(k) + " of the line is not)");
        }
      return mesh;
    }
  } // namespace

  void SceneParameters::declare(ParameterHandler &prm)
  {
    prm.enter_subsection("scene");
    {
      prm.declare_entry(
        "name", "unnamed", Patterns::Anything(), "Name of the scene, reported in summary.json.");
      prm.declare_entry("job",
                        "run",
                        Patterns::Anything(),
                        "What to do: 'run' (one run of the scene) or "
                        "'convergence study' (refinement cycles measured "
                        "against the exact solution of subsection "
                        "verification) or 'angle of repose' (a sweep and a "
                        "bisection on the slope angle, subsection 'angle of "
                        "repose'; frictional law) or 'plane shear stability' (the "
                        "growth rates of plane waves in uniform plane shear, subsection "
                        "'plane shear stability'; equations = fast).");
      prm.declare_entry("equations",
                        "momentum",
                        Patterns::Anything(),
                        "The balance laws solved: 'momentum' (mass, momentum and angular "
                        "momentum of the slow, incompressible regime), 'fast' (the same balances "
                        "with a density that varies and the pressure of the law's equation of "
                        "state: the fast regime, law collisional) or 'fluctuation energy' "
                        "(the fluctuation-energy equation alone, in the flow of subsection "
                        "'fluctuation energy', with law collisional-fluctuation).");
      prm.declare_entry("spin",
                        "true",
                        Patterns::Bool(),
                        "true: micropolar (independent spin field); false: "
                        "classical continuum, no spin unknowns.");
    }
    prm.leave_subsection();
  }

  void SceneParameters::parse(ParameterHandler &prm)
  {
    prm.enter_subsection("scene");
    scene_name = get_name(prm, "scene/", "name");
    job        = select<Job>("scene/job",
                      prm.get("job"),
                      {{"run", Job::run},
                              {"convergence study", Job::convergence_study},
                              {"angle of repose", Job::angle_of_repose},
                              {"plane shear stability", Job::plane_shear_stability}});
    equations  = select<Equations>("scene/equations",
                                  prm.get("equations"),
                                  {{"momentum", Equations::momentum},
                                    {"fast", Equations::fast_flow},
                                    {"fluctuation energy", Equations::fluctuation_energy}});
    spin       = prm.get_bool("spin");
    prm.leave_subsection();
  }

  void FluctuationEnergyParameters::declare(ParameterHandler &prm)
  {
    prm.enter_subsection("fluctuation energy");
    {
      prm.declare_entry("conductivity",
                        "0",
                        Patterns::Anything(),
                        "kappa >= 0 of the conduction term div(kappa grad eps).");
      prm.declare_entry("relaxation rate",
                        "0",
                        Patterns::Anything(),
                        "lambda >= 0 of the relaxation term -rho lambda (eps - eps_eq), "
                        "eps_eq = T_e a^2 omega_hat^2 / 5; implicit, so any lambda dt is "
                        "allowed (large lambda dt gives local equilibrium).");
      prm.declare_entry("degree",
                        "1",
                        Patterns::Anything(),
                        "Degree (1..4) of the continuous Lagrange element of eps.");
      prm.declare_entry("lumped mass",
                        "true",
                        Patterns::Bool(),
                        "Time-derivative, relaxation and compression terms integrated at the "
                        "element's Gauss-Lobatto nodes (diagonal): with degree 1 and bdf1 "
                        "the discrete eps stays >= 0 by construction.");
      prm.declare_entry("flow velocity",
                        "",
                        Patterns::Anything(),
                        "The prescribed flow (scene/equations = fluctuation energy): dim "
                        "expressions in x, y, z, t separated by ';' (empty: at rest).");
      prm.declare_entry("flow spin",
                        "",
                        Patterns::Anything(),
                        "Its spin: 1 expression in 2D, 3 in 3D (empty: zero; give "
                        "1/2 curl v for a flow with its rotation constrained).");
      prm.declare_entry("initial value",
                        "0",
                        Patterns::Anything(),
                        "eps at t = 0 (>= 0): an expression in x, y, z.");
      prm.declare_entry("prescribed value",
                        "",
                        Patterns::Anything(),
                        "Dirichlet conditions 'id: expression' separated by ';' (eps = g; "
                        "expressions in x, y, z, t).");
      prm.declare_entry("inflow",
                        "",
                        Patterns::Anything(),
                        "Flux conditions 'id: expression' separated by ';': the conducted "
                        "energy flux into the material, kappa d eps/dn = q (n the outward "
                        "normal). Boundaries without a condition are adiabatic.");
      prm.declare_entry("exact value",
                        "",
                        Patterns::Anything(),
                        "The exact eps(x, y, z, t) to report errors against (empty: none).");
    }
    prm.leave_subsection();
  }

  void FluctuationEnergyParameters::parse(ParameterHandler &prm)
  {
    prm.enter_subsection("fluctuation energy");
    const std::string path = "fluctuation energy/";
    conductivity           = get_number(prm, path, "conductivity");
    require(conductivity >= 0, path + "conductivity", to_text(conductivity), ">= 0");
    relaxation_rate = get_number(prm, path, "relaxation rate");
    require(relaxation_rate >= 0, path + "relaxation rate", to_text(relaxation_rate), ">= 0");
    energy_degree   = get_count(prm, path, "degree", 1, 4);
    lumped_mass     = prm.get_bool("lumped mass");
    flow_velocity   = prm.get("flow velocity");
    flow_spin       = prm.get("flow spin");
    initial_energy  = prm.get("initial value");
    exact_energy    = prm.get("exact value");
    auto conditions = [&](const std::string &entry) {
      std::map<types::boundary_id, std::string> result;
      for (const auto &item : split_list(prm.get(entry), ';'))
        {
          const auto colon = item.find(':');
          require(colon != std::string::npos && colon + 1 < item.size(),
                  path + entry,
                  item,
                  "a list of 'boundary id: expression' separated by ';'");
          const auto id = parse_boundary_id(path + entry, trim(item.substr(0, colon)));
          require(result.count(id) == 0, path + entry, item, "each boundary id at most once");
          result[id] = trim(item.substr(colon + 1));
        }
      return result;
    };
    energy_values = conditions("prescribed value");
    energy_fluxes = conditions("inflow");
    for (const auto &[id, q] : energy_fluxes)
      require(energy_values.count(id) == 0,
              path + "inflow",
              std::to_string(id),
              "boundaries without a prescribed value (one condition per boundary)");
    prm.leave_subsection();
  }

  void MaterialParameters::declare(ParameterHandler &prm)
  {
    prm.enter_subsection("material");
    {
      prm.declare_entry("density", "1", Patterns::Anything(), "Bulk density rho (> 0).");
      prm.declare_entry("grain radius",
                        "0.1",
                        Patterns::Anything(),
                        "Grain radius a (> 0): the couple-stress length; the "
                        "spin inertia per unit mass is 2/5 a^2.");
      prm.declare_entry("law", "newtonian", Patterns::Anything(), law_documentation());
      prm.declare_entry("convective inertia",
                        "true",
                        Patterns::Bool(),
                        "Include (v.grad) v and (v.grad) w in the material "
                        "derivatives.");
      prm.declare_entry("rotational coupling factor",
                        "1",
                        Patterns::Anything(),
                        "Factor c >= 0 on the r.r term of the internal power "
                        "(Eringen kappa_E = c chi/2). Kanatani's theory has "
                        "c = 1; other values are for verification only.");
      declare_law_parameters(prm);
    }
    prm.leave_subsection();
  }

  void MaterialParameters::parse(ParameterHandler &prm)
  {
    prm.enter_subsection("material");
    density             = get_positive(prm, "material/", "density");
    grain_radius        = get_positive(prm, "material/", "grain radius");
    law_name            = prm.get("law");
    law                 = create_law(law_name, prm);
    convective_inertia  = prm.get_bool("convective inertia");
    rotational_coupling = get_number(prm, "material/", "rotational coupling factor");
    require(rotational_coupling >= 0,
            "material/rotational coupling factor",
            to_text(rotational_coupling),
            ">= 0");
    prm.leave_subsection();
  }

  void DiscretizationParameters::declare(ParameterHandler &prm)
  {
    prm.enter_subsection("discretization");
    prm.declare_entry("pressure degree",
                      "1",
                      Patterns::Anything(),
                      "Polynomial degree k >= 1 of the pressure; velocity and "
                      "spin use k+1 (Taylor-Hood).");
    prm.declare_entry(
      "max unknowns",
      "4000000",
      Patterns::Anything(),
      "Largest problem accepted: a scene whose finest mesh has more unknowns "
      "(estimated at parse time from the coarse mesh and the refinements) is "
      "refused (measured: about 5 kB of memory per unknown with the direct solver in 2D).");
    prm.leave_subsection();
  }

  void DiscretizationParameters::parse(ParameterHandler &prm)
  {
    prm.enter_subsection("discretization");
    pressure_degree = get_count(prm, "discretization/", "pressure degree", 1, 4);
    max_unknowns    = get_count(prm, "discretization/", "max unknowns", 1, 100000000000UL);
    prm.leave_subsection();
  }

  void GeometryParameters::declare(ParameterHandler &prm)
  {
    prm.enter_subsection("geometry");
    {
      prm.declare_entry("mesh source",
                        "generator",
                        Patterns::Anything(),
                        "'generator' (a deal.II GridGenerator function) or "
                        "'gmsh' (a .msh file).");
      prm.declare_entry("generator",
                        "hyper_cube",
                        Patterns::Anything(),
                        "Name of the GridGenerator function, e.g. "
                        "subdivided_hyper_rectangle.");
      prm.declare_entry("generator arguments",
                        "0: 1: true",
                        Patterns::Anything(),
                        "Arguments of the GridGenerator function separated "
                        "by ':', e.g. '1,8 : 0,-1 : 0.25,1 : true'.");
      prm.declare_entry(
        "mesh file", "", Patterns::Anything(), "Gmsh .msh file when mesh source = gmsh.");
      prm.declare_entry("global refinements",
                        "0",
                        Patterns::Anything(),
                        "Global refinements of the coarse mesh (0..12); in "
                        "a convergence study, those of the first cycle.");
    }
    prm.leave_subsection();
  }

  void GeometryParameters::parse(ParameterHandler &prm, const std::string &parameter_file)
  {
    prm.enter_subsection("geometry");
    mesh_source = prm.get("mesh source");
    require(mesh_source == "generator" || mesh_source == "gmsh",
            "geometry/mesh source",
            mesh_source,
            "generator, gmsh");
    generator_name      = trim(prm.get("generator"));
    generator_arguments = prm.get("generator arguments");
    mesh_file           = trim(prm.get("mesh file"));
    if (mesh_source == "gmsh" && !mesh_file.empty() &&
        std::filesystem::path(mesh_file).is_relative() && !parameter_file.empty())
      mesh_file = (std::filesystem::path(parameter_file).parent_path() / mesh_file).string();
    require(mesh_source != "gmsh" || !mesh_file.empty(),
            "geometry/mesh file",
            "",
            "a .msh file name when mesh source = gmsh");
    global_refinements = get_count(prm, "geometry/", "global refinements", 0, 12);
    prm.leave_subsection();
  }

  void BoundaryParameters::declare(ParameterHandler &prm)
  {
    prm.enter_subsection("boundary conditions");
    {
      prm.declare_entry("periodic",
                        "",
                        Patterns::Anything(),
                        "Periodic pairs 'id1:id2:direction' separated by "
                        "commas, direction x, y or z.");
      prm.declare_entry("velocity",
                        "",
                        Patterns::Anything(),
                        "Velocity conditions 'id: type' separated by commas; "
                        "type no-slip, prescribed, exact, traction-free or free-slip "
                        "(zero normal velocity and no tangential traction, on a plane "
                        "boundary normal to x, y or z). Boundaries not named are "
                        "traction-free.");
      prm.declare_entry("spin",
                        "",
                        Patterns::Anything(),
                        "Spin conditions 'id: type' separated by commas; type "
                        "no-spin, prescribed, exact or couple-traction-free. "
                        "Boundaries not named are couple-traction-free.");
      prm.declare_entry("prescribed velocity",
                        "",
                        Patterns::Anything(),
                        "Velocity on 'prescribed' boundaries: dim "
                        "expressions in x, y, z, t separated by ';' (empty: "
                        "zero).");
      prm.declare_entry("prescribed spin",
                        "",
                        Patterns::Anything(),
                        "Spin on 'prescribed' boundaries: 1 expression in "
                        "2D, 3 in 3D.");
      prm.declare_entry("imposed velocity component",
                        "none",
                        Patterns::Anything(),
                        "A velocity component imposed at every node of the domain, not "
                        "only on boundaries: none, x, y or z (the uniform shear of the "
                        "dilatation test, model.md 4.4; scene/equations = fast only).");
      prm.declare_entry("imposed velocity",
                        "",
                        Patterns::Anything(),
                        "With an imposed velocity component: its value, 1 expression in x, "
                        "y, z, t.");
      prm.declare_entry("pressure level",
                        "0",
                        Patterns::Anything(),
                        "The pressure at the point where it is pinned (the smallest support "
                        "point) when no boundary is traction-free; for example the confining "
                        "pressure of a Couette cell, whose pressure is uniform. Must be 0 "
                        "when a traction-free boundary fixes the level.");
      prm.declare_entry("imposed spin",
                        "",
                        Patterns::Anything(),
                        "The spin imposed at every node of the domain (empty: none), 1 "
                        "expression in 2D, 3 in 3D (scene/equations = fast only).");
    }
    prm.leave_subsection();
  }

  void
  BoundaryParameters::parse(ParameterHandler &prm, const unsigned int dimension, const bool spin)
  {
    prm.enter_subsection("boundary conditions");
    periodic_pairs.clear();
    for (const auto &item : split_list(prm.get("periodic"), ','))
      {
        const auto        parts = split_list(item, ':');
        const std::string allowed =
          "'id1:id2:direction' with direction x, y" + std::string(dimension == 3 ? " or z" : "");
        require(parts.size() == 3, "boundary conditions/periodic", item, allowed);
        PeriodicPair pair;
        pair.first                   = parse_boundary_id("boundary conditions/periodic", parts[0]);
        pair.second                  = parse_boundary_id("boundary conditions/periodic", parts[1]);
        const std::string directions = dimension == 3 ? "xyz" : "xy";
        require(parts[2].size() == 1 && directions.find(parts[2][0]) != std::string::npos,
                "boundary conditions/periodic",
                item,
                allowed);
        pair.direction = directions.find(parts[2][0]);
        require(pair.first != pair.second,
                "boundary conditions/periodic",
                item,
                "two different boundary ids (a boundary cannot be its own partner)");
        periodic_pairs.push_back(pair);
      }
    velocity_conditions =
      parse_conditions<VelocityCondition>("boundary conditions/velocity",
                                          prm.get("velocity"),
                                          {{"no-slip", VelocityCondition::no_slip},
                                           {"prescribed", VelocityCondition::prescribed},
                                           {"exact", VelocityCondition::exact},
                                           {"traction-free", VelocityCondition::traction_free},
                                           {"free-slip", VelocityCondition::free_slip}});
    spin_conditions = parse_conditions<SpinCondition>(
      "boundary conditions/spin",
      prm.get("spin"),
      {{"no-spin", SpinCondition::no_spin},
       {"prescribed", SpinCondition::prescribed},
       {"exact", SpinCondition::exact},
       {"couple-traction-free", SpinCondition::couple_traction_free}});
    require(spin || spin_conditions.empty(),
            "boundary conditions/spin",
            prm.get("spin"),
            "empty when scene/spin = false");
    prescribed_velocity = prm.get("prescribed velocity");
    prescribed_spin     = prm.get("prescribed spin");
    {
      const std::string component = trim(prm.get("imposed velocity component"));
      imposed_velocity_component  = select<int>(
        "boundary conditions/imposed velocity component",
        component,
        dimension == 3
           ? std::vector<std::pair<std::string, int>>{{"none", -1}, {"x", 0}, {"y", 1}, {"z", 2}}
           : std::vector<std::pair<std::string, int>>{{"none", -1}, {"x", 0}, {"y", 1}});
      imposed_velocity = trim(prm.get("imposed velocity"));
      imposed_spin     = trim(prm.get("imposed spin"));
      pressure_level   = get_number(prm, "boundary conditions/", "pressure level");
      require((imposed_velocity_component >= 0) == !imposed_velocity.empty(),
              "boundary conditions/imposed velocity",
              imposed_velocity,
              "one expression exactly when the imposed velocity component is not none");
      require(spin || imposed_spin.empty(),
              "boundary conditions/imposed spin",
              imposed_spin,
              "empty when scene/spin = false");
    }
    prm.leave_subsection();
    for (const auto &pair : periodic_pairs)
      for (const auto id : {pair.first, pair.second})
        require(velocity_conditions.count(id) == 0 && spin_conditions.count(id) == 0,
                "boundary conditions/periodic",
                std::to_string(id),
                "boundaries that have no velocity or spin condition");
  }

  void LoadParameters::declare(ParameterHandler &prm)
  {
    prm.enter_subsection("loads");
    {
      prm.declare_entry(
        "body force", "", Patterns::Anything(), "Body force per unit mass b: dim expressions.");
      prm.declare_entry("body couple",
                        "",
                        Patterns::Anything(),
                        "Body couple per unit mass: 1 expression in 2D, 3 in "
                        "3D (spin scenes only).");
      prm.declare_entry("function constants",
                        "",
                        Patterns::Anything(),
                        "Constants for all expressions: 'name=value' "
                        "separated by commas.");
      prm.declare_entry("hydrostatic body force",
                        "",
                        Patterns::Anything(),
                        "b_h per unit mass (dim expressions; empty: none): the part of the "
                        "body force that the hydrostatic pressure of an interstitial fluid of "
                        "density 'hydrostatic density' balances, e.g. gravity's component "
                        "normal to a slope. The load is rho b - rho_f b_h, and the pressure "
                        "unknown is the excess over the fluid's (the particle pressure of a "
                        "submerged layer).");
      prm.declare_entry("hydrostatic density",
                        "0",
                        Patterns::Anything(),
                        "rho_f of 'hydrostatic body force' (>= 0; > 0 needs it).");
    }
    prm.leave_subsection();
  }

  void LoadParameters::parse(ParameterHandler &prm)
  {
    prm.enter_subsection("loads");
    body_force             = prm.get("body force");
    body_couple            = prm.get("body couple");
    hydrostatic_body_force = trim(prm.get("hydrostatic body force"));
    hydrostatic_density    = get_number(prm, "loads/", "hydrostatic density");
    require(hydrostatic_density >= 0.,
            "loads/hydrostatic density",
            prm.get("hydrostatic density"),
            "a density >= 0");
    require(hydrostatic_density == 0. || !hydrostatic_body_force.empty(),
            "loads/hydrostatic body force",
            "(empty)",
            "dim expressions when loads/hydrostatic density > 0");
    function_constants.clear();
    for (const auto &c : split_list(prm.get("function constants"), ','))
      {
        const auto eq = c.find('=');
        require(eq != std::string::npos,
                "loads/function constants",
                c,
                "a list of name=value separated by commas");
        const std::string name = trim(c.substr(0, eq));
        require(!name.empty() && (std::isalpha(name[0]) || name[0] == '_') &&
                  std::all_of(name.begin(),
                              name.end(),
                              [](const char ch) { return std::isalnum(ch) || ch == '_'; }),
                "loads/function constants",
                c,
                "name=number with a name of letters, digits and '_'");
        function_constants[name] =
          parse_number(c.substr(eq + 1), "loads/function constants (" + name + ")");
      }
    prm.leave_subsection();
  }

  void InitialStateParameters::declare(ParameterHandler &prm)
  {
    prm.enter_subsection("initial state");
    {
      prm.declare_entry("velocity",
                        "",
                        Patterns::Anything(),
                        "Initial velocity: dim expressions separated by ';' (empty: zero).");
      prm.declare_entry("spin",
                        "",
                        Patterns::Anything(),
                        "Initial spin: 1 expression in 2D, 3 in 3D (empty: zero).");
    }
    prm.declare_entry("pressure",
                      "",
                      Patterns::Anything(),
                      "Initial pressure, one expression (empty: zero). A first Newton "
                      "iterate for pressure-dependent laws (for example hydrostatic).");
    prm.declare_entry("density",
                      "",
                      Patterns::Anything(),
                      "Initial bulk density of the fast regime (scene/equations = fast), one "
                      "expression, 0 < rho < close packing (empty: material/density); the "
                      "initial pressure is then the law's, p(rho, omega_hat) of the initial flow.");
    prm.leave_subsection();
  }

  void InitialStateParameters::parse(ParameterHandler &prm)
  {
    prm.enter_subsection("initial state");
    initial_velocity = prm.get("velocity");
    initial_spin     = prm.get("spin");
    initial_pressure = prm.get("pressure");
    initial_density  = prm.get("density");
    prm.leave_subsection();
  }

  void TimeSteppingParameters::declare(ParameterHandler &prm)
  {
    prm.enter_subsection("time stepping");
    {
      prm.declare_entry("scheme", "steady", Patterns::Anything(), "steady, bdf1 or bdf2.");
      prm.declare_entry("time step", "0.1", Patterns::Anything(), "Time step (> 0).");
      prm.declare_entry("end time", "1", Patterns::Anything(), "End time (> 0).");
      prm.declare_entry("max step cuts",
                        "5",
                        Patterns::Anything(),
                        "How often a failed step is retried with a cut time "
                        "step before the run stops (0..20).");
      prm.declare_entry(
        "step cut factor", "0.5", Patterns::Anything(), "Factor of a step cut, in (0, 1).");
      prm.declare_entry("max courant number",
                        "0",
                        Patterns::Anything(),
                        "Largest Courant number dt |v|max / h of a step (h: the smallest vertex "
                        "distance over the velocity degree; >= 0): each step is at most this "
                        "times h / |v|max of the state it starts from, and at most the time "
                        "step; 0: off (every step is the time step, but for cuts).");
      prm.declare_entry("max steps",
                        "1000000",
                        Patterns::Anything(),
                        "Most steps a run may take (end time / time step); a scene with more "
                        "is refused at parse time.");
    }
    prm.leave_subsection();
  }

  void TimeSteppingParameters::parse(ParameterHandler &prm)
  {
    prm.enter_subsection("time stepping");
    time_scheme = select<TimeScheme>(
      "time stepping/scheme",
      prm.get("scheme"),
      {{"steady", TimeScheme::steady}, {"bdf1", TimeScheme::bdf1}, {"bdf2", TimeScheme::bdf2}});
    time_step          = get_positive(prm, "time stepping/", "time step");
    end_time           = get_positive(prm, "time stepping/", "end time");
    max_step_cuts      = get_count(prm, "time stepping/", "max step cuts", 0, 20);
    step_cut_factor    = get_fraction(prm, "time stepping/", "step cut factor");
    max_steps          = get_count(prm, "time stepping/", "max steps", 1, 1000000000);
    max_courant_number = get_number(prm, "time stepping/", "max courant number");
    require(max_courant_number >= 0,
            "time stepping/max courant number",
            trim(prm.get("max courant number")),
            "a number >= 0 (0: off)");
    prm.leave_subsection();
  }

  void NonlinearSolverParameters::declare(ParameterHandler &prm)
  {
    prm.enter_subsection("nonlinear solver");
    {
      prm.declare_entry("method", "newton", Patterns::Anything(), "newton or picard.");
      prm.declare_entry("tolerance",
                        "1e-10",
                        Patterns::Anything(),
                        "Relative tolerance (> 0, < 1): a step has converged when the "
                        "residual norm is at most this times the residual norm of the "
                        "first iterate of the step, or when the norm of the update is at "
                        "most this times the norm of the iterate.");
      prm.declare_entry(
        "max iterations", "30", Patterns::Anything(), "Iterations per step (1..1000).");
      prm.declare_entry(
        "line search", "true", Patterns::Bool(), "Backtracking line search on the residual norm.");
      prm.declare_entry("verbose",
                        "false",
                        Patterns::Bool(),
                        "Print the residual of every iteration, and the linear iterations of every "
                        "solve (and whether the fast regime built its preconditioner for it).");
      prm.declare_entry("check jacobian",
                        "false",
                        Patterns::Bool(),
                        "Compare the assembled Jacobian with a finite difference of "
                        "the residual at every iteration (costly; for testing).");
    }
    prm.leave_subsection();
  }

  void NonlinearSolverParameters::parse(ParameterHandler &prm)
  {
    prm.enter_subsection("nonlinear solver");
    nonlinear_method = select<NonlinearMethod>(
      "nonlinear solver/method",
      prm.get("method"),
      {{"newton", NonlinearMethod::newton}, {"picard", NonlinearMethod::picard}});
    nonlinear_tolerance      = get_fraction(prm, "nonlinear solver/", "tolerance");
    max_nonlinear_iterations = get_count(prm, "nonlinear solver/", "max iterations", 1, 1000);
    line_search              = prm.get_bool("line search");
    nonlinear_verbose        = prm.get_bool("verbose");
    check_jacobian           = prm.get_bool("check jacobian");
    prm.leave_subsection();
  }

  void LinearSolverParameters::declare(ParameterHandler &prm)
  {
    prm.enter_subsection("linear solver");
    {
      prm.declare_entry("type",
                        "direct",
                        Patterns::Anything(),
                        "direct (sparse LU, small problems) or fgmres "
                        "(block preconditioner with AMG, large problems).");
      prm.declare_entry(
        "tolerance", "1e-10", Patterns::Anything(), "Relative tolerance of fgmres (> 0, < 1).");
      prm.declare_entry(
        "max iterations", "1000", Patterns::Anything(), "fgmres iterations (1..100000).");
      prm.declare_entry("restart",
                        "200",
                        Patterns::Anything(),
                        "Krylov vectors kept by fgmres before a restart (2..1000); memory is "
                        "restart times the size of the solution.");
      prm.declare_entry("reuse preconditioner",
                        "true",
                        Patterns::Bool(),
                        "The fast regime with fgmres: keep the AMG hierarchies of "
                        "the block preconditioner over Newton iterations and time steps; a "
                        "solve with kept ones gets twice the iterations (plus 10) of the first "
                        "solve after their build, and one that does not converge within them "
                        "is repeated with new ones (counted in kept_preconditioners_given_up "
                        "of summary.json). They are also built again when the mesh changes. "
                        "false: build them for every solve.");
    }
    prm.leave_subsection();
  }

  void LinearSolverParameters::parse(ParameterHandler &prm)
  {
    prm.enter_subsection("linear solver");
    linear_solver = select<LinearSolverType>(
      "linear solver/type",
      prm.get("type"),
      {{"direct", LinearSolverType::direct}, {"fgmres", LinearSolverType::fgmres_block_amg}});
    linear_tolerance      = get_fraction(prm, "linear solver/", "tolerance");
    max_linear_iterations = get_count(prm, "linear solver/", "max iterations", 1, 100000);
    krylov_restart        = get_count(prm, "linear solver/", "restart", 2, 1000);
    reuse_preconditioner  = prm.get_bool("reuse preconditioner");
    prm.leave_subsection();
  }

  void OutputParameters::declare(ParameterHandler &prm)
  {
    prm.enter_subsection("output");
    {
      prm.declare_entry("directory", "output", Patterns::Anything(), "Folder for all output.");
      prm.declare_entry("replace existing output",
                        "true",
                        Patterns::Bool(),
                        "false: refuse to write into a non-empty folder.");
      prm.declare_entry("vtu", "true", Patterns::Bool(), "Write VTU/PVTU fields and a PVD series.");
      prm.declare_entry("vtu interval",
                        "1",
                        Patterns::Anything(),
                        "Write fields every n steps (0: final state only).");
      prm.declare_entry("progress", "true", Patterns::Bool(), "Print a progress line per step.");
      prm.declare_entry("max output files",
                        "100000",
                        Patterns::Anything(),
                        "Most files a run may write; a scene that would write more is "
                        "refused at parse time.");
      prm.declare_entry("profile",
                        "",
                        Patterns::Anything(),
                        "Sample the fields along a line with every VTU output, "
                        "into profile_NNNN.csv: 'start : end : points', e.g. "
                        "'0.1,-1 : 0.1,1 : 101' (empty: no profile).");
      prm.declare_entry("print timings",
                        "true",
                        Patterns::Bool(),
                        "Print wall-clock timings (false for output that "
                        "compares exactly).");
    }
    prm.leave_subsection();
  }

  void OutputParameters::parse(ParameterHandler &prm, const unsigned int dimension)
  {
    prm.enter_subsection("output");
    output_directory        = trim(prm.get("directory"));
    replace_existing_output = prm.get_bool("replace existing output");
    write_vtu               = prm.get_bool("vtu");
    vtu_interval            = get_count(prm, "output/", "vtu interval", 0, 1000000);
    max_output_files        = get_count(prm, "output/", "max output files", 1, 100000000);
    progress                = prm.get_bool("progress");
    print_timings           = prm.get_bool("print timings");
    profile_points          = 0;
    profile_start.clear();
    profile_end.clear();
    if (const std::string profile = trim(prm.get("profile")); !profile.empty())
      {
        const auto        parts   = split_list(profile, ':');
        const std::string allowed = "'start : end : points' with points of " +
                                    std::to_string(dimension) + " coordinates and 2..100000 points";
        require(parts.size() == 3, "output/profile", profile, allowed);
        for (const unsigned int k : {0u, 1u})
          {
            const auto coordinates = split_list(parts[k], ',');
            require(coordinates.size() == dimension, "output/profile", profile, allowed);
            for (const auto &c : coordinates)
              (k == 0 ? profile_start : profile_end).push_back(parse_number(c, "output/profile"));
          }
        profile_points = parse_count(parts[2], "output/profile (points)", 2, 100000);
      }
    prm.leave_subsection();
  }

  void MeasureParameters::declare(ParameterHandler &prm)
  {
    prm.enter_subsection("measures");
    {
      prm.declare_entry("slab level",
                        "",
                        Patterns::Anything(),
                        "Level y0 (second coordinate, normal to the slope) of the slab "
                        "y > y0 whose mean velocity along x and its rate of change "
                        "(the slab acceleration, model.md 4.2 eq. 33) are measured "
                        "every step (empty: no slab measures).");
      prm.declare_entry("parallel flow tolerance",
                        "1e-6",
                        Patterns::Anything(),
                        "With slab measures: the run stops (exit 3) when the velocity "
                        "normal to the slope exceeds this fraction of the largest "
                        "velocity, i.e. when the layer has left the parallel flow (an "
                        "instability of the rate-independent law where the mesh does "
                        "not resolve the grain radius). >= 0; 0: no check.");
    }
    prm.leave_subsection();
  }

  void MeasureParameters::parse(ParameterHandler &prm)
  {
    prm.enter_subsection("measures");
    {
      const std::string level = trim(prm.get("slab level"));
      slab_measures           = !level.empty();
      if (slab_measures)
        slab_level = get_number(prm, "measures/", "slab level");
      parallel_flow_tolerance = get_number(prm, "measures/", "parallel flow tolerance");
      require(parallel_flow_tolerance >= 0,
              "measures/parallel flow tolerance",
              to_text(parallel_flow_tolerance),
              ">= 0");
    }
    prm.leave_subsection();
  }

  void AngleOfReposeParameters::declare(ParameterHandler &prm)
  {
    prm.enter_subsection("angle of repose");
    {
      prm.declare_entry("angle constant",
                        "theta_deg",
                        Patterns::Anything(),
                        "The function constant (loads/function constants) that is the "
                        "slope angle in degrees; the job sets it for every run.");
      prm.declare_entry("sweep",
                        "20 : 45 : 1",
                        Patterns::Anything(),
                        "'first : last : step' in degrees: the angles run in turn until "
                        "the layer first flows (0 < first < last < 90, step > 0).");
      prm.declare_entry("tolerance",
                        "0.01",
                        Patterns::Anything(),
                        "Bisection stops when the bracket is narrower than this (degrees, "
                        "> 0).");
      prm.declare_entry("flowing threshold",
                        "1e-4",
                        Patterns::Anything(),
                        "The layer flows when the slab acceleration at the end time is "
                        "above this fraction of |body force| (> 0); below, it creeps.");
      prm.declare_entry("acceleration angle offset",
                        "5",
                        Patterns::Anything(),
                        "The run that measures the slab acceleration is made at the "
                        "critical angle plus this (degrees, > 0).");
      prm.declare_entry("acceleration initial velocity",
                        "",
                        Patterns::Anything(),
                        "Initial velocity of the acceleration run (empty: the scene's). "
                        "A sheared layer puts the bulk at yield, where eq. (33) holds.");
      prm.declare_entry("acceleration initial spin",
                        "",
                        Patterns::Anything(),
                        "Initial spin of the acceleration run (empty: the scene's).");
      prm.declare_entry("acceleration time scheme",
                        "bdf2",
                        Patterns::Anything(),
                        "Time scheme of the acceleration run: bdf1 or bdf2.");
      prm.declare_entry("acceleration time step",
                        "0.05",
                        Patterns::Anything(),
                        "Time step of the acceleration run (> 0).");
      prm.declare_entry("acceleration end time",
                        "1",
                        Patterns::Anything(),
                        "End time of the acceleration run (> 0); the slab acceleration "
                        "is that of its last step.");
    }
    prm.leave_subsection();
  }

  void AngleOfReposeParameters::parse(ParameterHandler &prm)
  {
    prm.enter_subsection("angle of repose");
    {
      angle_constant            = trim(prm.get("angle constant"));
      const std::string sweep   = prm.get("sweep");
      const std::string allowed = "'first : last : step' in degrees, 0 < first < last < 90, "
                                  "0 < step <= last - first";
      const auto        parts   = split_list(sweep, ':');
      require(parts.size() == 3, "angle of repose/sweep", sweep, allowed);
      std::array<double, 3> numbers{};
      for (unsigned int k = 0; k < 3; ++k)
        try
          {
            std::size_t used = 0;
            numbers[k]       = std::stod(parts[k], &used);
            require(used == parts[k].size(), "angle of repose/sweep", sweep, allowed);
          }
        catch (const std::logic_error &)
          {
            throw InputError("angle of repose/sweep", sweep, allowed);
          }
      const auto [first, last, step] = numbers;
      require(first > 0 && last < 90 && first < last && step > 0 && step <= last - first,
              "angle of repose/sweep",
              sweep,
              allowed);
      require((last - first) / step <= 1000,
              "angle of repose/sweep",
              sweep,
              "at most 1000 angles ((last - first) / step <= 1000)");
      angle_sweep.clear();
      for (unsigned int k = 0; first + k * step <= last + 1e-9 * step; ++k)
        angle_sweep.push_back(first + k * step);
      angle_tolerance = get_positive(prm, "angle of repose/", "tolerance");
      // the bisection halves the bracket of one sweep step: at most 40 runs
      require(angle_tolerance >= step * std::pow(2., -40.),
              "angle of repose/tolerance",
              prm.get("tolerance"),
              "a tolerance of at least sweep step / 2^40 = " + to_text(step * std::pow(2., -40.)) +
                " deg (at most 40 bisection runs)");
      flowing_threshold = get_positive(prm, "angle of repose/", "flowing threshold");
      acceleration_angle_offset =
        get_positive(prm, "angle of repose/", "acceleration angle offset");
      acceleration_initial_velocity = trim(prm.get("acceleration initial velocity"));
      acceleration_initial_spin     = trim(prm.get("acceleration initial spin"));
      acceleration_time_scheme =
        select<TimeScheme>("angle of repose/acceleration time scheme",
                           prm.get("acceleration time scheme"),
                           {{"bdf1", TimeScheme::bdf1}, {"bdf2", TimeScheme::bdf2}});
      acceleration_time_step = get_positive(prm, "angle of repose/", "acceleration time step");
      acceleration_end_time  = get_positive(prm, "angle of repose/", "acceleration end time");
    }
    prm.leave_subsection();
  }

  void StabilityParameters::declare(ParameterHandler &prm)
  {
    prm.enter_subsection("plane shear stability");
    {
      prm.declare_entry("shear rate",
                        "10",
                        Patterns::Anything(),
                        "gamma of the base state u = gamma y, spin -gamma/2 (> 0); its density "
                        "is material/density, eps = eps_eq for a law with fluctuation energy.");
      prm.declare_entry("wave numbers",
                        "1, 10, 100, 1000, 10000",
                        Patterns::Anything(),
                        "The lengths |k| of the wave vectors analysed, increasing and > 0, "
                        "comma-separated (at most 1000).");
      prm.declare_entry("angles",
                        "360",
                        Patterns::Anything(),
                        "How many directions of k, evenly spaced in [0, 180) degrees from "
                        "the flow direction (4..100000).");
    }
    prm.leave_subsection();
  }

  void StabilityParameters::parse(ParameterHandler &prm)
  {
    prm.enter_subsection("plane shear stability");
    {
      const std::string path    = "plane shear stability/";
      stability_shear_rate      = get_positive(prm, path, "shear rate");
      const std::string text    = prm.get("wave numbers");
      const std::string allowed = "a comma-separated list of 1 to 1000 increasing numbers > 0";
      stability_wave_numbers.clear();
      for (const auto &item : split_list(text, ','))
        {
          const double k = parse_number(item, path + "wave numbers");
          require(k > 0. && (stability_wave_numbers.empty() || k > stability_wave_numbers.back()),
                  path + "wave numbers",
                  text,
                  allowed);
          stability_wave_numbers.push_back(k);
        }
      require(!stability_wave_numbers.empty() && stability_wave_numbers.size() <= 1000,
              path + "wave numbers",
              text,
              allowed);
      stability_angles = get_count(prm, path, "angles", 4, 100000);
    }
    prm.leave_subsection();
  }

  void VerificationParameters::declare(ParameterHandler &prm)
  {
    prm.enter_subsection("verification");
    {
      prm.declare_entry("exact solution",
                        "none",
                        Patterns::Anything(),
                        "none, poiseuille (model.md 4.1), manufactured, or expressions "
                        "(the exact velocity, spin and pressure below, with the loads of "
                        "subsection loads as their body force and couple). When set, the "
                        "body force, body couple and 'exact' boundary values come from it "
                        "and errors are measured.");
      prm.declare_entry("exact velocity",
                        "",
                        Patterns::Anything(),
                        "With exact solution = expressions: the velocity, dim expressions in "
                        "x, y, z, t and the function constants, separated by ';'.");
      prm.declare_entry("exact spin",
                        "",
                        Patterns::Anything(),
                        "With exact solution = expressions: the spin (1 expression in 2D, 3 "
                        "in 3D; empty: zero).");
      prm.declare_entry("exact pressure",
                        "",
                        Patterns::Anything(),
                        "With exact solution = expressions: the pressure (empty: zero); it "
                        "is compared with the discrete one after both are shifted to zero "
                        "mean.");
      prm.declare_entry("manufactured time profile",
                        "linear",
                        Patterns::Anything(),
                        "Time factor of the manufactured solution: linear (1 + t, exact "
                        "for BDF1 and BDF2: errors of the space discretization) or sine "
                        "(1 + sin t: errors of the time discretization).");
      prm.declare_entry(
        "convergence cycles", "5", Patterns::Anything(), "Cycles of a convergence study (2..12).");
      prm.declare_entry("poiseuille force",
                        "1",
                        Patterns::Anything(),
                        "Body force G = rho b_x of the Poiseuille solution (> 0).");
      prm.declare_entry("poiseuille half width",
                        "1",
                        Patterns::Anything(),
                        "Half width h of the channel -h < y < h (> 0).");
      prm.declare_entry("fast state",
                        "none",
                        Patterns::Anything(),
                        "The exact state a fast scene (scene/equations = fast) is measured "
                        "against at its end time: none, chute (the steady fast chute of "
                        "model.md 4.6, with the scene's mass per base area and the slope of "
                        "its body force) or dilated layer (the thermally dilated layer of "
                        "model.md 4.4 under a lid at the top of the domain, with the imposed "
                        "shear rate). The summary gets the relative L2 errors of density, "
                        "pressure and shear rate over the band below (with the law "
                        "collisional-fluctuation, of eps against eps_eq too; the dilated layer "
                        "needs the law collisional).");
      prm.declare_entry("fast state band",
                        "",
                        Patterns::Anything(),
                        "'from, to': the band from < y < to where the fast state's errors "
                        "are measured (empty: the whole domain); a chute excludes its "
                        "basal spin layer this way.");
    }
    prm.leave_subsection();
  }

  void VerificationParameters::parse(ParameterHandler &prm)
  {
    prm.enter_subsection("verification");
    exact_solution     = select<ExactSolutionKind>("verification/exact solution",
                                               prm.get("exact solution"),
                                               {{"none", ExactSolutionKind::none},
                                                    {"poiseuille", ExactSolutionKind::poiseuille},
                                                    {"manufactured", ExactSolutionKind::manufactured},
                                                    {"expressions", ExactSolutionKind::expressions}});
    exact_velocity     = trim(prm.get("exact velocity"));
    exact_spin         = trim(prm.get("exact spin"));
    exact_pressure     = trim(prm.get("exact pressure"));
    convergence_cycles = get_count(prm, "verification/", "convergence cycles", 2, 12);
    {
      const std::string profile = prm.get("manufactured time profile");
      require(profile == "linear" || profile == "sine",
              "verification/manufactured time profile",
              profile,
              "linear, sine");
      manufactured_sine_in_time = profile == "sine";
    }
    poiseuille_force      = get_positive(prm, "verification/", "poiseuille force");
    poiseuille_half_width = get_positive(prm, "verification/", "poiseuille half width");
    fast_state            = select<FastStateKind>("verification/fast state",
                                       prm.get("fast state"),
                                       {{"none", FastStateKind::none},
                                                   {"chute", FastStateKind::chute},
                                                   {"dilated layer", FastStateKind::dilated_layer}});
    {
      const std::string band  = trim(prm.get("fast state band"));
      const auto        parts = split_list(band, ',');
      require(parts.empty() || parts.size() == 2,
              "verification/fast state band",
              band,
              "empty or two numbers 'from, to' with from < to");
      fast_state_from = -std::numeric_limits<double>::infinity();
      fast_state_to   = std::numeric_limits<double>::infinity();
      if (parts.size() == 2)
        {
          fast_state_from = parse_number(parts[0], "verification/fast state band");
          fast_state_to   = parse_number(parts[1], "verification/fast state band");
          require(fast_state_from < fast_state_to,
                  "verification/fast state band",
                  band,
                  "two numbers 'from, to' with from < to");
        }
    }
    prm.leave_subsection();
  }

  void Parameters::declare(ParameterHandler &prm)
  {
    prm.declare_entry("module",
                      "continuum",
                      Patterns::Anything(),
                      "What the file runs: continuum (this solver) or particles (the SDPD "
                      "module, with its own entries: micropolar --print-parameters particles).");
    prm.declare_entry(
      "dimension", "2", Patterns::Anything(), "Space dimension: 2 (plane flow, scalar spin) or 3.");
    CheckpointSettings::declare(prm);
    SceneParameters::declare(prm);
    MaterialParameters::declare(prm);
    DiscretizationParameters::declare(prm);
    GeometryParameters::declare(prm);
    BoundaryParameters::declare(prm);
    LoadParameters::declare(prm);
    InitialStateParameters::declare(prm);
    TimeSteppingParameters::declare(prm);
    NonlinearSolverParameters::declare(prm);
    LinearSolverParameters::declare(prm);
    OutputParameters::declare(prm);
    MeasureParameters::declare(prm);
    AngleOfReposeParameters::declare(prm);
    VerificationParameters::declare(prm);
    FluctuationEnergyParameters::declare(prm);
    StabilityParameters::declare(prm);
  }

  void Parameters::parse(ParameterHandler &prm)
  {
    dimension = read_module_and_dimension(
      prm,
      "continuum",
      "continuum in a continuum scene (particles files are read by the particle module)");

    checkpoint.parse(prm);
    SceneParameters::parse(prm);
    MaterialParameters::parse(prm);
    DiscretizationParameters::parse(prm);
    GeometryParameters::parse(prm, parameter_file);
    BoundaryParameters::parse(prm, dimension, spin);
    LoadParameters::parse(prm);
    InitialStateParameters::parse(prm);
    TimeSteppingParameters::parse(prm);
    NonlinearSolverParameters::parse(prm);
    LinearSolverParameters::parse(prm);
    OutputParameters::parse(prm, dimension);
    MeasureParameters::parse(prm);
    AngleOfReposeParameters::parse(prm);
    VerificationParameters::parse(prm);
    FluctuationEnergyParameters::parse(prm);
    StabilityParameters::parse(prm);
    check_combinations();
  }

  void Parameters::check_fast_chute_exists() const
  {
    // the body force at the origin: b = g (sin theta, -cos theta)
    const auto parts = split_list(body_force, ';');
    require(parts.size() == dimension,
            "loads/body force",
            body_force,
            "dim expressions, the gravity of the chute (verification/fast state = chute)");
    std::vector<double> b(dimension);
    for (unsigned int d = 0; d < dimension; ++d)
      {
        FunctionParser<3> f(1);
        f.initialize("x,y,z,t", parts[d], function_constants, true);
        b[d] = f.value(Point<3>());
      }
    const double slope       = std::atan2(b[0], -b[1]);
    const auto  *collisional = dynamic_cast<const CollisionalLaw *>(law.get());
    require(collisional != nullptr && b[1] < 0.,
            "verification/fast state",
            "chute",
            "a collisional law and a body force with b_y < 0 (the base at the bottom)");
    const CollisionalLaw::Constants &c = collisional->law_constants();
    // the density of the steady chute does not depend on its mass
    const FastChute::Constants chute =
      FastChute::of_law(c, grain_radius, slope, std::hypot(b[0], b[1]), 1.);
    try
      {
        const FastChute exists(chute);
      }
    catch (const std::domain_error &)
      {
        const double ratio = 10. * std::tan(slope) / (3. * std::sqrt(10.) * c.friction_coefficient);
        const double limit = std::atan(3. * std::sqrt(10.) / 10. * c.friction_coefficient *
                                       std::cbrt(c.close_packing / c.grain_density)) *
                             180. / numbers::PI;
        std::ostringstream why;
        why << "a slope with a steady fast chute: at theta = " << slope * 180. / numbers::PI
            << " deg the steady state of model.md 4.6 needs the density "
            << ratio * ratio * ratio * c.grain_density << " >= close packing " << c.close_packing
            << ", so no steady fast state exists (slopes below " << limit << " deg have one)";
        throw InputError("verification/fast state", "chute", why.str());
      }
  }

  void Parameters::check_combinations() const
  {
    if (job == Job::plane_shear_stability)
      {
        // the job needs the law and the material only: no mesh, no time stepping
        require(equations == Equations::fast_flow && law->pressure_is_constitutive(),
                "scene/job",
                "plane shear stability",
                "run, convergence study or angle of repose unless scene/equations = fast with "
                "the law collisional or collisional-fluctuation (the job linearizes the fast "
                "regime)");
        PlaneShearState base;
        base.density      = density;
        base.shear_rate   = stability_shear_rate;
        base.grain_radius = grain_radius;
        const GrowthRate g =
          plane_shear_growth_rate(*law, base, 0., stability_wave_numbers.front());
        require(std::isfinite(g.rate),
                "material/density",
                to_text(density),
                "a density of the law's states, 0 < density < its close packing density, with "
                "scene/job = plane shear stability");
        return;
      }
    if (equations != Equations::fast_flow)
      {
        require(imposed_velocity_component < 0 && imposed_spin.empty(),
                "boundary conditions/imposed velocity component",
                imposed_velocity_component < 0 ? "none, with an imposed spin" : "a component",
                "none and an empty imposed spin unless scene/equations = fast");
        require(fast_state == FastStateKind::none,
                "verification/fast state",
                "a fast state",
                "none unless scene/equations = fast");
      }
    if (equations == Equations::fast_flow)
      {
        require(law->pressure_is_constitutive(),
                "material/law",
                law_name,
                "collisional or collisional-fluctuation with scene/equations = fast");
        if (law->has_fluctuation_energy())
          {
            require(!trim(initial_energy).empty(),
                    "fluctuation energy/initial value",
                    initial_energy,
                    "an expression > 0 everywhere with scene/equations = fast and the law "
                    "collisional-fluctuation (its unknown is ln eps)");
            std::vector<std::pair<std::string, std::string>> energy_expressions = {
              {"initial value", initial_energy}, {"exact value", exact_energy}};
            for (const auto &[id, g] : energy_values)
              energy_expressions.emplace_back("prescribed value", g);
            for (const auto &[id, q] : energy_fluxes)
              energy_expressions.emplace_back("inflow", q);
            for (const auto &[name, expression] : energy_expressions)
              if (dimension == 2)
                check_expression<2>(
                  "fluctuation energy/" + name, expression, 1, function_constants);
              else
                check_expression<3>(
                  "fluctuation energy/" + name, expression, 1, function_constants);
            require(fast_state != FastStateKind::dilated_layer,
                    "verification/fast state",
                    "dilated layer",
                    "none or chute with the law collisional-fluctuation (the dilated layer of "
                    "model.md 4.4 is a state of local equilibrium; the chute of 4.6 is a state "
                    "of both closures, with eps = eps_eq)");
          }
        require(job == Job::run,
                "scene/job",
                "a study",
                "run or plane shear stability with scene/equations = fast");
        require(time_scheme != TimeScheme::steady,
                "time stepping/scheme",
                "steady",
                "bdf1 or bdf2 with scene/equations = fast (the mass of a fast state comes "
                "from its initial density: it is reached in time)");
        require(nonlinear_method == NonlinearMethod::newton,
                "nonlinear solver/method",
                "picard",
                "newton with scene/equations = fast");
        require(exact_solution == ExactSolutionKind::none,
                "verification/exact solution",
                "an exact solution",
                "none with scene/equations = fast (the fast scenes measure against model.md "
                "4.3-4.6 in their summaries)");
        if (dimension == 2)
          check_expression<2>("initial state/density", initial_density, 1, function_constants);
        else
          check_expression<3>("initial state/density", initial_density, 1, function_constants);
        const unsigned int spin_components = dimension == 3 ? 3 : 1;
        if (dimension == 2)
          {
            check_expression<2>(
              "boundary conditions/imposed velocity", imposed_velocity, 1, function_constants);
            check_expression<2>("boundary conditions/imposed spin",
                                imposed_spin,
                                spin_components,
                                function_constants);
          }
        else
          {
            check_expression<3>(
              "boundary conditions/imposed velocity", imposed_velocity, 1, function_constants);
            check_expression<3>("boundary conditions/imposed spin",
                                imposed_spin,
                                spin_components,
                                function_constants);
          }
        if (fast_state == FastStateKind::chute)
          check_fast_chute_exists();
        require(fast_state != FastStateKind::dilated_layer ||
                  (imposed_velocity_component == 0 && !imposed_spin.empty()),
                "verification/fast state",
                "dilated layer",
                "a scene with boundary conditions/imposed velocity component = x and an imposed "
                "spin (the uniform shear of model.md 4.4)");
      }
    else if (equations == Equations::momentum)
      require(!law->pressure_is_constitutive(),
              "material/law",
              law_name,
              "a law with the pressure as the multiplier of incompressibility with scene/equations "
              "= momentum (the momentum balance of the fast regime, with its density field, is not "
              "part of this version; scene/equations = fluctuation energy takes "
              "collisional-fluctuation)");
    else
      {
        require(law->has_fluctuation_energy(),
                "material/law",
                law_name,
                "collisional-fluctuation with scene/equations = fluctuation energy");
        require(
          job == Job::run, "scene/job", "a study", "run with scene/equations = fluctuation energy");
        require(time_scheme != TimeScheme::steady || relaxation_rate > 0 || !energy_values.empty(),
                "fluctuation energy/relaxation rate",
                "0",
                "> 0, or a prescribed value on some boundary, for a steady solve (otherwise "
                "nothing fixes the level of eps)");
        auto check_energy =
          [&](const std::string &name, const std::string &expression, const unsigned int n) {
            if (dimension == 2)
              check_expression<2>("fluctuation energy/" + name, expression, n, function_constants);
            else
              check_expression<3>("fluctuation energy/" + name, expression, n, function_constants);
          };
        {
          LawState state;
          state.density            = density;
          state.fluctuation_energy = 1.;
          state.grain_radius       = grain_radius;
          require(std::isfinite(law->evaluate(state).pressure),
                  "material/density",
                  to_text(density),
                  "a density below the law's close packing density (the pressure 2 rho0 rho "
                  "eps / (rho0 - rho) is infinite at and beyond it)");
        }
        check_energy("flow velocity", flow_velocity, dimension);
        check_energy("flow spin", flow_spin, dimension == 2 ? 1 : 3);
        check_energy("initial value", initial_energy, 1);
        check_energy("exact value", exact_energy, 1);
        for (const auto &[id, g] : energy_values)
          check_energy("prescribed value", g, 1);
        for (const auto &[id, q] : energy_fluxes)
          check_energy("inflow", q, 1);
      }
    require(job != Job::convergence_study || exact_solution != ExactSolutionKind::none,
            "verification/exact solution",
            "none",
            "poiseuille or manufactured when scene/job = convergence study");
    require(exact_solution != ExactSolutionKind::manufactured || law->is_linear(),
            "material/law",
            law_name,
            "newtonian with verification/exact solution = manufactured");
    require(exact_solution != ExactSolutionKind::poiseuille || law->is_linear(),
            "verification/exact solution",
            "poiseuille",
            "a scene with the newtonian law");
    require(exact_solution != ExactSolutionKind::manufactured || rotational_coupling == 1.,
            "material/rotational coupling factor",
            to_text(rotational_coupling),
            "1 with verification/exact solution = manufactured");
    if (job == Job::angle_of_repose)
      {
        require(law->repose_angle_tangent().has_value(),
                "material/law",
                law_name,
                "a law with an angle of repose (frictional) with scene/job = angle of repose");
        require(time_scheme != TimeScheme::steady,
                "time stepping/scheme",
                "steady",
                "bdf1 or bdf2 with scene/job = angle of repose (a flowing layer has no "
                "steady state)");
        require(slab_measures,
                "measures/slab level",
                "",
                "a level y0 inside the layer with scene/job = angle of repose");
        std::string names;
        for (const auto &[name, value] : function_constants)
          names += (names.empty() ? "" : ", ") + name;
        require(function_constants.count(angle_constant) == 1,
                "angle of repose/angle constant",
                angle_constant,
                "one of the function constants (" + names + ")");
      }
    for (const auto &[id, c] : velocity_conditions)
      require(c != VelocityCondition::exact || exact_solution != ExactSolutionKind::none,
              "boundary conditions/velocity",
              std::to_string(id) + ": exact",
              "'exact' only with an exact solution");
    for (const auto &[id, c] : spin_conditions)
      require(c != SpinCondition::exact || exact_solution != ExactSolutionKind::none,
              "boundary conditions/spin",
              std::to_string(id) + ": exact",
              "'exact' only with an exact solution");

    const unsigned int n_spin = n_spin_components();
    auto check = [&](const std::string &name, const std::string &expression, const unsigned int n) {
      if (dimension == 2)
        check_expression<2>(name, expression, n, function_constants);
      else
        check_expression<3>(name, expression, n, function_constants);
    };
    check("boundary conditions/prescribed velocity", prescribed_velocity, dimension);
    check("loads/body force", body_force, dimension);
    if (!hydrostatic_body_force.empty())
      {
        check("loads/hydrostatic body force", hydrostatic_body_force, dimension);
        require(equations != Equations::fast_flow && exact_solution == ExactSolutionKind::none,
                "loads/hydrostatic body force",
                hydrostatic_body_force,
                "empty with scene/equations = fast or an exact solution (the hydrostatic "
                "load is built for the slow regime's momentum balance)");
      }
    check("initial state/velocity", initial_velocity, dimension);
    check("initial state/pressure", initial_pressure, 1);
    if (exact_solution == ExactSolutionKind::expressions)
      {
        require(!exact_velocity.empty(),
                "verification/exact velocity",
                "",
                "the exact velocity with exact solution = expressions");
        check("verification/exact velocity", exact_velocity, dimension);
        check("verification/exact pressure", exact_pressure, 1);
        if (spin)
          check("verification/exact spin", exact_spin, n_spin);
      }
    check(
      "angle of repose/acceleration initial velocity", acceleration_initial_velocity, dimension);
    if (spin)
      {
        check("angle of repose/acceleration initial spin", acceleration_initial_spin, n_spin);
        check("boundary conditions/prescribed spin", prescribed_spin, n_spin);
        check("loads/body couple", body_couple, n_spin);
        check("initial state/spin", initial_spin, n_spin);
      }
  }

  void Parameters::check_mesh()
  {
    const CoarseMesh mesh =
      dimension == 2 ? check_coarse_mesh<2>(*this) : check_coarse_mesh<3>(*this);
    const std::set<types::boundary_id> &ids = mesh.boundary_ids;

    // the size of the scene, before anything is built: cells of the finest
    // mesh, unknowns (Taylor-Hood Q(k+1)-Q(k), spin as the velocity), steps
    // and files; each is refused above its limit entry
    {
      const unsigned int finest =
        global_refinements + (job == Job::convergence_study ? convergence_cycles - 1 : 0);
      const double cells          = mesh.n_cells * std::pow(2., double(dimension * finest));
      const double velocity_nodes = std::pow(pressure_degree + 1., double(dimension));
      const double unknowns       = cells * ((dimension + n_spin_components()) * velocity_nodes +
                                       std::pow(double(pressure_degree), double(dimension)));
      require(unknowns <= max_unknowns,
              "geometry/global refinements",
              std::to_string(global_refinements),
              "a mesh of at most discretization/max unknowns = " + std::to_string(max_unknowns) +
                " unknowns (this one has about " + to_text(unknowns) + " on " + to_text(cells) +
                " cells; measured about 5 kB of memory each with the direct solver: raise 'max "
                "unknowns' if the machine has it)");
    }
    {
      auto steps_of = [&](const TimeScheme scheme, const double dt, const double end) {
        return scheme == TimeScheme::steady ? 1. : std::ceil(end / dt - 1e-9);
      };
      const double steps = steps_of(time_scheme, time_step, end_time);
      require(steps <= max_steps,
              "time stepping/time step",
              to_text(time_step),
              "a step giving at most time stepping/max steps = " + std::to_string(max_steps) +
                " steps to the end time " + to_text(end_time) + " (this one gives " +
                to_text(steps) + ")");
      if (job == Job::angle_of_repose)
        require(steps_of(acceleration_time_scheme, acceleration_time_step, acceleration_end_time) <=
                  max_steps,
                "angle of repose/acceleration time step",
                to_text(acceleration_time_step),
                "a step giving at most time stepping/max steps = " + std::to_string(max_steps) +
                  " steps");
      const double outputs = !write_vtu ? 1. : (vtu_interval == 0 ? 1. : steps / vtu_interval + 1.);
      const double files   = outputs * (2. + (profile_points > 0 ? 1. : 0.)) + 4.;
      require(files <= max_output_files,
              "output/vtu interval",
              std::to_string(vtu_interval),
              "an interval writing at most output/max output files = " +
                std::to_string(max_output_files) + " files (this one writes about " +
                to_text(files) + ")");
    }
    auto exists = [&](const types::boundary_id id, const std::string &where) {
      std::string present;
      for (const auto i : ids)
        present += (present.empty() ? "" : ", ") + std::to_string(i);
      require(ids.count(id) > 0, where, std::to_string(id), "boundary ids of the mesh: " + present);
    };
    for (const auto &[id, c] : velocity_conditions)
      exists(id, "boundary conditions/velocity");
    for (const auto &[id, c] : spin_conditions)
      exists(id, "boundary conditions/spin");
    for (const auto &[id, g] : energy_values)
      exists(id, "fluctuation energy/prescribed value");
    for (const auto &[id, q] : energy_fluxes)
      exists(id, "fluctuation energy/inflow");
    std::set<types::boundary_id> periodic;
    for (const auto &pair : periodic_pairs)
      {
        exists(pair.first, "boundary conditions/periodic");
        exists(pair.second, "boundary conditions/periodic");
        periodic.insert(pair.first);
        periodic.insert(pair.second);
      }
    // The pressure level is fixed by the equations only if some boundary is
    // traction-free; otherwise one pressure unknown is pinned.
    pin_pressure = equations != Equations::fast_flow; // an equation of state fixes the level
    for (const auto id : ids)
      if (periodic.count(id) == 0)
        {
          const auto it = velocity_conditions.find(id);
          if (it == velocity_conditions.end() || it->second == VelocityCondition::traction_free)
            pin_pressure = false;
        }
    require(pin_pressure || pressure_level == 0.,
            "boundary conditions/pressure level",
            to_text(pressure_level),
            "0: a traction-free boundary (or the equation of state of scene/equations = fast) "
            "fixes the pressure level of this scene");
  }

} // namespace micropolar
