#pragma once

#include <micropolar/particles/contact.h>
#include <micropolar/particles/kernel.h>
#include <micropolar/particles/magnetic.h>
#include <micropolar/particles/matrix_viscosity.h>
#include <micropolar/particles/random.h>
#include <micropolar/particles/rigid_body.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <istream>
#include <limits>
#include <ostream>
#include <string>
#include <vector>

namespace micropolar::particles
{
  namespace internal
  {
    /// r_ij and v_ij = v_i - v_j with the Lees-Edwards minimum image.
    template <int dim>
    inline void separation(const double                *xi,
                           const double                *xj,
                           const double                *vi,
                           const double                *vj,
                           const std::array<double, 3> &box,
                           const double                 offset,
                           const double                 jump,
                           double                      *r,
                           double                      *v,
                           const bool                   periodic_y = true)
    {
      for (unsigned int d = 0; d < dim; ++d)
        {
          r[d] = xi[d] - xj[d];
          v[d] = vi[d] - vj[d];
        }
      if (!periodic_y)
        ;
      else if (r[1] > 0.5 * box[1])
        {
          r[1] -= box[1];
          r[0] -= offset;
          v[0] -= jump;
        }
      else if (r[1] < -0.5 * box[1])
        {
          r[1] += box[1];
          r[0] += offset;
          v[0] += jump;
        }
      // the nearest image along the other axes: r lies within two box
      // lengths (positions in the box, the offset below one length)
      for (unsigned int d = 0; d < dim; ++d)
        if (d != 1)
          {
            const double length = box[d], half = 0.5 * box[d];
            if (r[d] > half)
              {
                r[d] -= length;
                if (r[d] > half)
                  r[d] -= length;
              }
            else if (r[d] < -half)
              {
                r[d] += length;
                if (r[d] < -half)
                  r[d] += length;
              }
          }
    }

    /**
     * The Wiener increments of one pair over a step dt, contracted with the
     * unit vector e: traceless = (dW_sym - tr(dW)/D I) e and trace = tr(dW),
     * dW a D x D matrix of independent increments of variance dt (drawn as
     * uniform numbers of that variance). In 2D the symmetric traceless part
     * is drawn directly, [[s1, s2], [s2, -s1]] with var s = dt/2 (the trace
     * does not enter the 2D force). Covariances (doc/sdpd.md):
     * <traceless traceless^T> = dt/2 (I + (1 - 2/D) e e^T), <trace^2> = D dt.
     */
    template <int dim>
    inline void pair_noise(
      const std::uint64_t key, const double *e, const double dt, double *traceless, double &trace)
    {
      if constexpr (dim == 2)
        {
          const double scale = std::sqrt(0.5 * dt);
          const double s1    = scale * CounterRandom::centred(key, 0),
                       s2    = scale * CounterRandom::centred(key, 1);
          traceless[0]       = s1 * e[0] + s2 * e[1];
          traceless[1]       = s2 * e[0] - s1 * e[1];
          trace              = 0.;
        }
      else
        {
          const double scale = std::sqrt(dt);
          double       W[dim][dim];
          trace = 0.;
          for (unsigned int p = 0; p < dim; ++p)
            for (unsigned int q = 0; q < dim; ++q)
              W[p][q] = scale * CounterRandom::centred(key, p * dim + q);
          for (unsigned int p = 0; p < dim; ++p)
            trace += W[p][p];
          for (unsigned int p = 0; p < dim; ++p)
            {
              traceless[p] = 0.;
              for (unsigned int q = 0; q < dim; ++q)
                traceless[p] += (0.5 * (W[p][q] + W[q][p]) - (p == q ? trace / dim : 0.)) * e[q];
            }
        }
    }
  } // namespace internal

  struct SdpdSettings;

  /**
   * The largest stable time step of a state in @p dim dimensions by the
   * sound-speed and viscous limits: min(0.25 h / max(c, sqrt(kT/m), u_max),
   * 0.06 h^2 rho / eta), h the kernel cut-off, m = rho dx^dim, u_max the
   * fastest imposed flow (Lees-Edwards at the box faces, a moving wall).
   */
  double stable_time_step(const SdpdSettings &settings, unsigned int dim);

  /// The equation of state p(rho) of the SDPD fluid.
  struct EquationOfState
  {
    enum class Type
    {
      linear, ///< p = p_b + c^2 (rho - rho0)
      tait    ///< p = p_b + rho0 c^2 / gamma ((rho/rho0)^gamma - 1)
    };
    Type   type                = Type::linear;
    double reference_density   = 1.;
    double sound_speed         = 10.;
    double exponent            = 7.;
    double background_pressure = 0.;

    double pressure(double density) const;
  };

  /**
   * Shear at an imposed particle pressure, the way Boyer et al. (2011)
   * impose it with a porous plate: two planes normal to y at y = L_y/2 -+
   * gap/2 that the fluid passes through and the bodies do not. The planes
   * move along x with the imposed shear flow at their height, rate (y -
   * L_y/2), and a body whose solid radius crosses one feels the contact
   * law against it, friction included. The fluid passes them along y but
   * not along them (a porous plate is no-slip for the fluid): in a slab of
   * one spacing about each plane its x and z velocity relaxes to the
   * plane's over a time t_r. The planes' drag (on the bodies and on the
   * slabs' fluid) plus the shear stress of the fluid outside is the
   * layer's shear stress. The gap follows the bodies' mean force on the
   * two planes per unit area, Pi_planes, averaged exponentially over a
   * time t_a, by d gap/dt = gap rate (Pi_planes - Pi) / Pi, at most 1e-3 of
   * itself per step (stable while rate t_a times the layer's stiffness
   * d ln Pi / d ln gap stays below about one); outside the planes the box
   * is pure fluid, so the layer dilates or compacts at constant volume of
   * the box. doc/sdpd.md has what the flat planes do to the layer (the
   * bodies slip within about a radius of them).
   */
  struct PermeablePlanes
  {
    bool   enabled        = false;
    double pressure       = 1.;  ///< Pi, the imposed particle pressure (> 0)
    double barostat_rate  = 0.1; ///< 1/tau of the gap
    double averaging_time = 0.5; ///< t_a of the pressure the barostat follows
    /// t_r: the fluid's velocity along the planes relaxes to theirs over
    /// this time in a slab of one spacing about each
    double fluid_relaxation_time = 0.2;
    double initial_gap           = 0.; ///< the gap at the start (the bodies are placed inside)
    /// 0: flat planes. Otherwise rough planes: each plane carries frozen
    /// spheres (disks in 2D) of this radius centred on it, a square lattice
    /// of n_x x n_z with n = floor(L / (2 r)) and spacing L / n (a row in
    /// 2D), that move with the plane and push the bodies with the contact
    /// law in place of the flat plane (the frozen base of chute DEM: the
    /// bodies cannot slide along it as they do along a flat plane)
    double roughness_radius = 0.;

    /// the frozen spheres per plane along x and z (1 along z in 2D) for a
    /// box of @p box_lengths (frozen_sphere_counts of roughness_radius)
    std::array<unsigned int, 2> rough_counts(const std::array<double, 3> &box_lengths,
                                             unsigned int                 dim) const;
  };

  /// A square lattice (a row in 2D) of touching frozen spheres of @p radius
  /// across a box of @p box_lengths: floor(L / (2 r)), at least 1, along x
  /// and z (1 along z in 2D), at spacing L / count. A rough plane's spheres
  /// and a rough base's bodies.
  std::array<unsigned int, 2>
  frozen_sphere_counts(const std::array<double, 3> &box_lengths, unsigned int dim, double radius);

  /**
   * Everything an SDPD state needs: box, fluid, kernel, integration. The
   * same for 2D and 3D (a 2D state uses the first two box lengths).
   */
  struct SdpdSettings
  {
    std::array<double, 3> box_lengths{};
    double                shear_rate = 0.; ///< Lees-Edwards: v_x = shear_rate (y - L_y/2)
    /// rigid bodies, disks in 2D and spheres in 3D: centre x, y, z (unused
    /// in 2D), radius; the lattice particles inside move as one body
    std::vector<std::array<double, 4>> bodies;
    /// the lubrication correction between nearby bodies
    LubricationSettings lubrication;
    /// frictional contacts between the bodies (their contact radius is the
    /// solid radius): off unless @p body_contacts
    bool body_contacts = false;
    /// the planes of an imposed particle pressure (needs body_contacts)
    PermeablePlanes permeable_planes;
    /// paramagnetic bodies: the dipole pair forces in the applied field
    MagneticSettings magnetic;
    ContactLaw       contact_law;
    /// viscous pair force: Espanol-Revenga (a v_ij + b e (e.v_ij), zero bulk
    /// viscosity) or central (b' e (e.v_ij) only, b' = 2 (D+2) eta: conserves
    /// angular momentum, bulk viscosity eta (D+2)/D; for suspended bodies)
    bool   central_viscous_force = false;
    bool   walls         = false; ///< walls of frozen particles below y = 0 and above y = L_y
    double wall_velocity = 0.;    ///< x velocity of the upper wall (the lower one is at rest)
    /// a rough base (walls only): > 0 puts a row (2D) or a square lattice
    /// (3D) of frozen bodies of this radius on the lower wall, touching it
    /// and each other, floor(L/(2 r)) along x (and z) at spacing
    /// L/floor(L/(2 r)); they come after the moving bodies and are
    /// obstacles of infinite mass to their contacts and lubrication
    double     base_roughness_radius = 0.;
    double     spacing               = 1.; ///< initial lattice spacing
    KernelType kernel                = KernelType::lucy;
    double     cutoff_ratio          = 3.; ///< kernel cut-off / spacing
    /// the neighbour list holds the particles within cut-off + skin
    /// (skin over the spacing) and is rebuilt when two particles may have
    /// come closer than that by the skin: 0 rebuilds it every step. The
    /// trajectory does not depend on the skin, bit for bit (the pairs are
    /// summed in the order of the partners' numbers)
    double          skin = 0.;
    EquationOfState equation_of_state;
    double          viscosity = 1.; ///< eta (the zero-shear viscosity of a thinning matrix)
    /// a shear-thinning matrix: each particle's viscosity from its SPH shear
    /// rate, a pair's the mean of its two (viscous force and noise alike)
    MatrixViscosity matrix;
    double          temperature  = 1.; ///< k_B T
    double          body_force   = 0.; ///< per unit mass along x
    double          body_force_y = 0.; ///< per unit mass along y (gravity normal to a slope)
    /// the rigid bodies' density over the fluid's: a body's mass and inertia
    /// are this times its members', and so is its share of the body force
    double        body_density_ratio = 1.;
    double        time_step          = 1e-3;
    std::uint64_t seed               = 1;
    unsigned int  threads            = 1;
  };

  /// Time averages of the samplers over a window.
  template <int dim>
  struct SdpdAverages
  {
    unsigned int            samples = 0;
    std::array<double, dim> temperature_ratio{}; ///< m <(v_a - u_a)^2> / k_B T per component
    std::array<std::array<double, dim>, dim> pressure_tensor{}; ///< kinetic + pair virial
    std::array<std::array<double, dim>, dim> kinetic_pressure{};
    double                                   number_density = 0.;
  };

  /**
   * A periodic SDPD fluid (Espanol and Revenga 2003, isothermal) of equal
   * particles in a box, optionally sheared through Lees-Edwards sliding
   * periodic images: SPH number density, pressure pair force, viscous pair
   * force and the random pair force with the symmetric traceless Wiener
   * matrix, whose amplitudes follow from the fluctuation-dissipation
   * theorem (doc/sdpd.md derives the factors in 2D and 3D). Pairs are found
   * with cell lists; every particle sums its own pairs, so forces do not
   * depend on the number of threads; the noise of a pair is a counter-based
   * function of (seed, step, pair). Integrated by velocity Verlet with the
   * Groot-Warren velocity predictor (lambda = 1/2).
   */
  template <int dim>
  class SdpdSystem
  {
  public:
    explicit SdpdSystem(const SdpdSettings &settings);

    /// Places particles on a lattice at rest plus thermal velocities at
    /// k_B T (zero total momentum) plus the Lees-Edwards shear profile.
    void initialize_lattice();

    /// Advances one time step. The pairs' virial (the pair part of
    /// pressure_tensor()) is kept only if @p keep_virial: a step that does
    /// not sample the stress can leave it out (the trajectory is the same).
    void step(bool keep_virial = true);

    /// Steps since the start, time.
    std::uint64_t steps() const { return step_count; }
    double        time() const { return step_count * settings.time_step; }

    /// The fluid particles (wall particles come after them in the arrays).
    unsigned int n_particles() const { return n_fluid; }

    /// Angular velocity of rigid body @p b about z (the vorticity axis of the shear).
    double body_angular_velocity(unsigned int b) const { return bodies[b].angular_velocity[2]; }

    /// Rigid body @p b.
    const RigidBody<dim> &body(unsigned int b) const { return bodies[b]; }

    /// The smallest gap between two bodies in the last step (infinite
    /// without two bodies).
    double smallest_gap() const { return last_smallest_gap; }

    /// The largest overlap of two bodies in contact now, over the sum of
    /// their radii (0 without contacts).
    double largest_overlap() const { return current_overlap; }

    /// Body pairs in contact now, and those sliding (at Coulomb's cap).
    unsigned int n_contacts() const { return contact_count; }
    unsigned int n_sliding_contacts() const { return sliding_count; }

    /// The contact part of the pressure tensor, (1/V) sum r_ab (x) F_ab.
    std::array<std::array<double, dim>, dim> contact_pressure() const;

    /// The lubrication part of the pressure tensor (of the last step).
    std::array<std::array<double, dim>, dim> lubrication_pressure() const;

    /**
     * Every SDPD pair force of the last step once, for the coarse-graining:
     * @p f(i, j, branch, force, arm_i, arm_j) with the force on particle i
     * from j, the molecular branch (x_i - x_j with a body particle at its
     * body's centre, the arm of the pressure tensor's virial) and each
     * particle's offset from its body's centre (zero for the fluid: the
     * arm of the pair force's torque on a body). Pairs inside one body and
     * pairs with a wall particle (j >= n_particles(): walls are external)
     * are left out.
     */
    void for_each_pair_force(const std::function<void(unsigned int  i,
                                                      unsigned int  j,
                                                      const double *branch,
                                                      const double *force,
                                                      const double *arm_i,
                                                      const double *arm_j)> &f) const;

    /// The x shift of the Lees-Edwards image above in y, now (0 without shear).
    double shear_offset() const;

    const SdpdSettings &get_settings() const { return settings; }

    /// The lubrication forces between bodies of the last step (each of its
    /// two half steps as a pair of half the force), and the contacts.
    const std::vector<BodyPairForce> &lubrication_pair_forces() const { return lubrication_pairs; }
    const std::vector<BodyPairForce> &contact_pair_forces() const { return contact_pairs; }

    unsigned int n_bodies() const { return bodies.size(); }

    /// The gap between the permeable planes now (0 without them).
    double plane_gap() const { return plane_gap_now; }
    /// the x displacement of the frozen spheres of the lower (0) and upper
    /// (1) rough plane since the start (wrapped into [0, L_x))
    double rough_plane_shift(const unsigned int side) const { return rough_shift[side]; }

    /// The bodies' force on the permeable planes per unit area, the mean of
    /// the two planes, at the positions of the last step.
    double plane_pressure() const { return plane_pressure_now; }

    /// The planes' x force on the bodies and on the fluid of their slabs per
    /// unit area, the mean of the upper plane's and minus the lower one's,
    /// of the last step: the part of the layer's shear stress the planes
    /// carry.
    double plane_shear_stress() const { return plane_shear_now; }

    /**
     * The shear rate of the pure fluid outside the permeable planes (across
     * the Lees-Edwards image at y = 0), the least-squares slope du_x/dy of
     * its particles at least @p margin from the planes. The fluid carries
     * eta times it across the planes, the rest of the layer's shear stress.
     */
    double outside_shear_rate(double margin) const;

    /// The bodies' volume (their lattice particles') over the layer's
    /// between the permeable planes.
    double layer_solid_fraction() const;

    /**
     * The core of the layer between the permeable planes: the slab of
     * @p fraction of the gap about y = L_y/2. Returns its solid fraction
     * (body particles over all particles there) and its shear rate, the
     * least-squares slope du_x/dy of every particle's velocity there.
     */
    std::array<double, 2> layer_core(double fraction) const;

    /**
     * Makes the fluid particles @p indices paramagnetic (settings.magnetic,
     * for cheap runs: a chain of single particles instead of rigid bodies).
     * Each carries the induced dipole of a sphere of radius @p radius along
     * the field and feels the dipoles' pair forces of the others and, with
     * body contacts on, the contact law at that radius between them (a
     * particle has no spin: the tangential force acts at the centres and
     * turns nothing). Their forces are added to the present ones.
     */
    void set_magnetic_particles(const std::vector<unsigned int> &indices, double radius);
    /// The paramagnetic single particles, and their radius.
    const std::vector<unsigned int> &magnetic_particles() const { return magnetic_members; }
    double                           magnetic_particle_radius() const { return magnetic_radius; }
    /// The largest overlap of two paramagnetic particles now, over their
    /// diameter (0 without contacts between them).
    double magnetic_particle_overlap() const { return magnetic_overlap; }

    /// Fluid, body and wall particles (the length of the state arrays / dim).
    unsigned int n_all_particles() const { return n; }

    /// The rigid body particle @p i belongs to, -1 for the fluid and walls.
    int body_of_particle(unsigned int i) const { return body_of[i]; }

    /// Body particles over all fluid and body particles.
    double solid_fraction() const
    {
      std::size_t members = 0;
      for (const auto &b : bodies)
        members += b.members.size();
      return double(members) / n_fluid;
    }

    /// The local viscosity and shear rate sqrt(2 D':D') of fluid particle
    /// @p i in the last force pass (a thinning matrix only; else eta and 0).
    double local_viscosity(unsigned int i) const
    {
      return matrix_viscosity.empty() ? settings.viscosity : matrix_viscosity[i];
    }
    double local_shear_rate(unsigned int i) const
    {
      return shear_rate_of.empty() ? 0. : shear_rate_of[i];
    }

    /// Mean x velocity of the fluid in @p bins slabs across 0 < y < L_y.
    std::vector<double> velocity_profile(unsigned int bins) const;
    /// The fraction of the particles in each of @p bins slabs across 0 < y
    /// < L_y that belong to moving bodies (not to a rough base's frozen
    /// ones): the solid fraction across y.
    std::vector<double> solid_fraction_profile(unsigned int bins) const;
    double              particle_mass() const { return mass; }
    double              mean_neighbours() const;

    /// Builds of the neighbour list since the start (or the last load()).
    std::uint64_t n_list_builds() const { return builds; }

    /// Total momentum (per component) relative to the shear profile's.
    std::array<double, dim> total_momentum() const;

    /// The instantaneous pressure tensor: kinetic (peculiar velocities) +
    /// virial. Throws std::logic_error for the virial after a step that did
    /// not keep it.
    std::array<std::array<double, dim>, dim> pressure_tensor(bool kinetic_only = false) const;

    /// m <(v_a - u_a)^2> / k_B T per component, now.
    std::array<double, dim> temperature_ratio() const;

    /// Largest stable time step by the sound-speed and viscous limits.
    double stable_time_step() const;

    /// Empty if the state is sound; else where it is not: a non-finite
    /// velocity, a particle whose speed relative to the imposed flow
    /// carries it more than a kernel cut-off in one step, or two bodies in
    /// contact that overlap by more than a tenth of the smaller diameter.
    std::string instability() const;

    /// Empty unless the permeable planes have come within a kernel cut-off
    /// of filling the box height (the imposed particle pressure does not
    /// hold the layer together); then what happened and what to change.
    std::string layer_failure() const;

    /// The force limit of the current state: 0.25 sqrt(h m / max |f|).
    double force_time_step() const;

    /**
     * Writes the dynamic state, everything step() carries from one step to
     * the next (particles, bodies, step count), bit for bit; load() into a
     * system of the same settings after initialize_lattice() continues it
     * exactly as if it had not stopped.
     */
    void save(std::ostream &out) const;
    void load(std::istream &in);

    // the state, structure of arrays: x[dim * i + d]
    std::vector<double> position, velocity, force, density;

  private:
    /// The mean of @p value(i) over the fluid particles i in each of
    /// @p bins slabs across 0 < y < L_y (0 in an empty slab).
    std::vector<double> slab_means(unsigned int                               bins,
                                   const std::function<double(unsigned int)> &value) const;
    void                build_cells();
    void                compute_density();
    /// The pair forces; the per-particle virial too if @p keep_virial.
    void compute_forces(bool keep_virial = true);
    /// Each fluid particle's SPH velocity gradient sum_j F_ij v_ij (x) r_ij /
    /// d_j, its shear rate and the matrix viscosity there.
    void compute_matrix_viscosity();
    /// Morris et al.'s factor beta = 1 + d_wall / max(d_fluid, dx/2) of the
    /// velocity of fluid particle i relative to wall particle j (distances to
    /// the wall surface).
    double              wall_extrapolation(unsigned int i, unsigned int j) const;
    std::vector<double> matrix_viscosity, shear_rate_of;
    bool                virial_kept = true;
    void                wrap(unsigned int i);
    /// Wraps @p x into the box (Lees-Edwards across y); returns the jump
    /// of the x velocity that goes with the image.
    double wrap_position(double *x) const;

    /// r_ij and v_ij (minimum image, Lees-Edwards @p offset and @p jump); returns |r_ij|^2.
    double pair_separation(
      unsigned int i, unsigned int j, double offset, double jump, double *r, double *v) const;

    /// Calls f(j) for every particle j != i in the cells around i.
    template <typename PairFunction>
    void for_each_neighbour(unsigned int i, PairFunction &&f) const;

    /// Calls f(j, k, owned) for every pair of fluid particle i within the
    /// cut-off, in increasing order of the partner j (first the partners
    /// j < i, which compute the pair, then those i computes, j > i): k is
    /// the pair's position in the candidates (of j if not owned).
    template <typename PairFunction>
    void for_each_pair_in_order(unsigned int i, PairFunction &&f) const;

    /// Lists, for every fluid particle i, the particles j > i within the
    /// cut-off plus the skin (sorted by number); if @p fresh, zeroes the
    /// displacements and counts the build (a loaded state keeps those of
    /// the run that wrote it: the list is then at least as fresh as they
    /// say).
    void build_candidates(bool fresh = true);

    /// Whether two particles may have come within the cut-off since the
    /// last build_candidates() without being listed: twice the largest
    /// displacement of a particle relative to the imposed shear flow (a body
    /// member moves at most as fast as its body's outermost member), plus
    /// what the shear flow moves a pair near the cut-off, exceeds the skin.
    bool candidates_are_stale() const;

    /// The pair force on fluid particle i from j (a fluid, body or wall
    /// particle) at separation r (|r|^2 = r2) and relative velocity v;
    /// the force on j is exactly minus it.
    void pair_force(unsigned int  i,
                    unsigned int  j,
                    const double *r,
                    const double *v,
                    double        r2,
                    double       *fp) const;


    // the pairs, each once, computed by the particle of the lower number:
    // for candidate k of fluid particle i (at candidate_start[i] + ..), the
    // kernel value (0 beyond the cut-off) and the pair force on i; the
    // candidates j < i of i at other_start[i] .. other_start[i + 1], with
    // the position of i in j's list
    std::vector<double>       pair_kernel, pair_force_of;
    std::vector<unsigned int> other_partner, other_slot;
    std::vector<std::size_t>  other_start;
    // what each thread lists before the lists are joined (kept between builds)
    std::vector<std::vector<unsigned int>> partner_chunks;
    // the candidates j > i within cut-off + skin of each fluid particle i,
    // sorted, at candidate_start[i] .. candidate_start[i + 1]; the skin in
    // use (at most what the cells allow)
    std::vector<unsigned int> candidate_count, candidate_list;
    std::vector<std::size_t>  candidate_start;
    double                    skin_length   = 0.;
    bool                      candidates_ok = false; // false: build before the next density
    std::vector<double>       displacement;          // of each fluid particle since the build
    std::vector<double>       body_travel; // bound on a body member's travel since the build
    std::vector<double>       body_reach;  // largest distance of a member from its centre
    std::uint64_t             built_step = 0;
    std::uint64_t             builds     = 0;

    SdpdSettings  settings;
    Kernel<dim>   kernel;
    CounterRandom random;
    unsigned int  n              = 0; // fluid + wall particles
    unsigned int  n_fluid        = 0;
    double        wall_thickness = 0.; // layers of frozen particles: at least a cut-off
    double        cell_origin_y  = 0.; // lowest y of the cell grid
    double        mass           = 0.;
    std::uint64_t step_count     = 0;
    std::vector<RigidBody<dim>>   bodies;
    std::vector<int>              body_of;       // body of a particle, -1 for the fluid and walls
    std::vector<double>           centre_offset; // r_i - centre of its body (0 for the fluid)
    std::vector<double>           member_jump;   // x velocity of a member's Lees-Edwards image
    std::array<double, dim * dim> lubrication_virial{}; // sum r_ab (x) F_ab of the last step
    std::vector<BodyPairForce>    lubrication_pairs, contact_pairs; // the pairs of the last step
    double                        last_smallest_gap = std::numeric_limits<double>::infinity();
    void                          place_body_members(RigidBody<dim> &body);
    void                          set_member_velocities(const RigidBody<dim> &body);
    void                          wrap_body(RigidBody<dim> &body);
    void                          lubricate(double dt);
    /// The fields of a checkpoint, one list for save (a Writer) and load (a Reader).
    template <typename Self, typename Archive>
    static void transfer_state(Self &self, const Archive &archive);
    void        kick_bodies(double dt);
    /// The contact forces and torques of the bodies at the current
    /// positions (velocities of the half step), advancing the histories
    /// over a step.
    void compute_body_contacts();
    /// The dipole pair forces on the bodies at the current positions and
    /// time (a function of them: recomputed, not checkpointed).
    void compute_body_magnetic();
    /// The permeable planes' normal forces on the bodies at the current
    /// positions and gap, and the planes' pressure.
    void                 compute_plane_forces();
    double               plane_gap_now           = 0.; // between the permeable planes
    double               gap_rate                = 0.; // d gap/dt of the last step
    double               plane_pressure_now      = 0.;
    double               plane_shear_now         = 0.;
    double               averaged_plane_pressure = 0.;        // what the barostat follows
    std::vector<Vector3> body_plane_force, body_plane_torque; // of the planes on each body
    std::vector<ContactHistory>
                 plane_histories;         // body b on the lower plane at 2 b, the upper at 2 b + 1
    double       plane_overlap      = 0.; // largest overlap with a plane over a diameter
    unsigned int plane_overlap_body = 0;
    /// rough planes: the frozen spheres' count per plane along x and z,
    /// their spacing, the x displacement of each plane's spheres (lower,
    /// upper; the planes move with the imposed shear flow) and the contact
    /// histories of body b with sphere k (both planes) at b n_rough + k
    std::array<unsigned int, 2> rough_count{};
    std::array<double, 2>       rough_spacing{}, rough_shift{};
    std::vector<ContactHistory> rough_histories;
    /// @p body's centre less that of frozen sphere (@p ix, @p iz) of rough
    /// plane @p side at height @p plane, minimum image along x and z, in
    /// @p separation; returns its square
    double rough_separation(const RigidBody<dim> &body,
                            unsigned int          side,
                            unsigned int          ix,
                            unsigned int          iz,
                            double                plane,
                            Vector3              &separation) const;
    /// the forces of flat planes on the bodies (part of
    /// compute_plane_forces), adding to the planes' push and drag
    void flat_plane_forces(double &pushed, double &dragged);
    /// the forces of the frozen spheres of the rough planes on the bodies
    /// (part of compute_plane_forces), adding to the planes' push and drag
    void rough_plane_forces(double &pushed, double &dragged);
    /// the lubrication of the bodies on the rough planes' frozen spheres
    /// over @p dt (part of lubricate), summed into rough_lubrication_impulse
    void lubricate_on_rough_planes(double dt);
    /// the push and drag impulses of that lubrication over the step
    std::array<double, 2> rough_lubrication_impulse{};
    /// whether @p point, @p height above plane @p side (0 lower, 1 upper),
    /// is inside one of that rough plane's frozen spheres
    bool inside_rough_sphere(const double *point, unsigned int side, double height) const;
    /// the velocity of the lower (@p side -1) or upper (+1) permeable plane:
    /// the imposed shear flow at its height along x, the barostat's along y
    Vector3 plane_velocity(const double side) const
    {
      const double middle = 0.5 * settings.box_lengths[1],
                   plane  = middle + side * 0.5 * plane_gap_now;
      return {{settings.shear_rate * (plane - middle), side * 0.5 * gap_rate, 0.}};
    }
    /// the area of one permeable plane (its length in 2D)
    double plane_area() const
    {
      return dim == 2 ? settings.box_lengths[0] : settings.box_lengths[0] * settings.box_lengths[2];
    }
    bool planes_are_rough() const
    {
      return settings.permeable_planes.enabled && settings.permeable_planes.roughness_radius > 0.;
    }
    /// x_A - x_B and v_A - v_B of two bodies' centres (minimum image, Lees-Edwards).
    void                 body_separation(const RigidBody<dim> &A,
                                         const RigidBody<dim> &B,
                                         double                offset,
                                         double                jump,
                                         double               *r,
                                         double               *v) const;
    std::vector<Vector3> body_magnetic_force;
    /// The dipole and contact forces between the paramagnetic single
    /// particles, added to their forces.
    void                        add_magnetic_particle_forces();
    std::vector<unsigned int>   magnetic_members;
    double                      magnetic_radius  = 0.;
    double                      magnetic_overlap = 0.;
    std::array<unsigned int, 2> magnetic_overlap_pair{}; // particles of magnetic_overlap
    /// the contact history of pair (a, b) of them, a < b, at a * count + b
    std::vector<ContactHistory> magnetic_histories;

    // the contacts of the bodies: the history of pair (a, b), a < b, at
    // a * n_bodies + b; the force and torque on each body; the virial
    std::vector<ContactHistory>   contact_histories;
    std::vector<Vector3>          body_contact_force, body_contact_torque;
    std::array<double, dim * dim> contact_virial{};
    double                        current_overlap = 0.;
    std::array<unsigned int, 2>   overlap_pair{}; // the bodies of current_overlap
    /// the overlap (over the smaller diameter) beyond which instability() reports a blow-up
    static constexpr double maximum_overlap = 0.1;
    std::array<std::array<double, dim>, dim>
                 box_average(const std::array<double, dim * dim> &sum) const;
    unsigned int contact_count = 0, sliding_count = 0;

    std::vector<double> pressure; // p_i / d_i^2
    std::vector<double> inverse_density;
    std::vector<double> virial; // per particle, dim x dim, half of its pairs

    // cell lists
    std::array<unsigned int, dim> n_cells{};
    std::array<double, dim>       cell_size{};
    std::vector<unsigned int>     cell_start, cell_particles;
  };
} // namespace micropolar::particles
