#pragma once

#include <micropolar/particles/contact.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <istream>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

namespace micropolar::particles
{
  /**
   * Everything a dry granular state needs: box and boundaries, the contact
   * law, gravity, integration. The same for 2D (disks, mass per unit
   * thickness rho_s pi R^2, inertia m R^2 / 2) and 3D (spheres, rho_s 4/3
   * pi R^3, 2/5 m R^2).
   */
  struct GrainSettings
  {
    std::array<double, 3> box_lengths{{10., 10., 10.}};
    /// y periodic (with Lees-Edwards images when the shear rate is not 0);
    /// false: flat walls at y = 0 and y = L_y as the walls below say
    bool       periodic_y  = true;
    double     shear_rate  = 0.; ///< Lees-Edwards: v_x = shear_rate (y - L_y/2)
    bool       bottom_wall = false, top_wall = false; ///< flat frictional walls (y not periodic)
    double     top_wall_velocity = 0.;                ///< x velocity of the top wall
    Vector3    gravity{};                             ///< acceleration (any inclination)
    ContactLaw law;
    double     grain_density = 1.; ///< rho_s
    /// the barostat (periodic y): the box height follows the normal stress,
    /// dL_y/dt = L_y rate (P_yy - p) / p, the grains' y positions rescaled
    /// with it (Berendsen-type); 0: a box of fixed height
    double       target_pressure = 0.;
    double       barostat_rate   = 0.;  ///< 1/tau of the barostat
    double       skin            = 0.2; ///< neighbour-list skin over the largest diameter
    double       time_step       = 1e-4;
    unsigned int threads         = 1;
    /// below this many grains the loops run on one thread (a step's
    /// parallel region and its barriers cost more than the work: 2 threads
    /// were 2.8 times slower than one on 2064 grains with three regions a
    /// step, and no faster with one, benchmarks/grains_vs_lammps)
    unsigned int parallel_threshold = 8192;
    /// the pair forces are summed in blocks of this many grains (by index):
    /// the blocks, not the threads, set the order of each grain's sums, and
    /// a thread takes a contiguous run of whole blocks. 0: set from the
    /// number of grains alone (never from the threads, so that a run's
    /// results do not depend on them): one block below the parallel
    /// threshold (no pair crosses a block), else at least 64 blocks of at
    /// least 256 grains (benchmarks/grains_vs_lammps: with the 21 blocks of
    /// 1024 of 2e4 grains the threads' runs were 11 and 10 blocks long; with
    /// 42, 64 or 83 blocks two threads took the same time, doc/grains.md)
    unsigned int summation_block = 0;
    /// every this many steps the grains are renumbered in the order of cells
    /// of one largest diameter (and the list rebuilt), so that grains close
    /// in space are close in memory; 0: never. The steps, not the list builds,
    /// set when, so the skin still does not change the result.
    unsigned int sort_interval = 0;
  };

  /// One contact pair of the neighbour list and its tangential history.
  struct GrainPair
  {
    unsigned int   i = 0, j = 0;
    ContactHistory history;
  };

  /**
   * Dry grains: disks (2D) or spheres (3D) with translational and rotational
   * degrees of freedom that interact only by the contact law (contact.h),
   * with flat frictional walls, frozen grains (a rough base: they keep their
   * velocity and take no force), gravity and periodic or Lees-Edwards
   * boundaries. Pairs come from a Verlet list with a skin (rebuilt when a
   * grain has moved half the skin since the last build), which also keeps
   * the tangential histories; each pair's force is computed once and the
   * grains sum their pairs' forces in a fixed order, so results do not
   * depend on the number of threads. Integrated by velocity Verlet with the
   * damping at the half-step velocity, as LAMMPS's fix nve/sphere does.
   */
  template <int dim>
  class GranularSystem
  {
  public:
    explicit GranularSystem(const GrainSettings &settings);

    /// Adds a grain; returns its index. A frozen grain keeps @p velocity.
    unsigned int add_grain(const std::array<double, dim> &position,
                           double                         radius,
                           const std::array<double, dim> &velocity = {},
                           const Vector3                 &spin     = {},
                           bool                           frozen   = false);

    /// Computes the first forces; call after the grains are added.
    void initialize();

    /**
     * Advances one time step. With @p record_contacts false the contact
     * forces and the contact virial are not kept for for_each_contact and
     * stress() (a step of a run that does not look at them then).
     */
    void step(bool record_contacts = true);

    std::uint64_t steps() const { return step_count; }
    double        time() const { return step_count * settings.time_step; }
    unsigned int  n_grains() const { return radius.size(); }
    unsigned int  n_moving() const { return moving; }

    /// Kinetic energy (translation + rotation) of the moving grains.
    double kinetic_energy() const;
    /// Elastic energy stored in the normal springs of the contacts (linear:
    /// k_n delta^2 / 2, Hertz: 2/5 k_n sqrt(R_eff) delta^(5/2)) and in the
    /// tangential springs (k_t xi^2 / 2, linear law).
    double elastic_energy() const;
    /// Potential energy in gravity, -m g . x summed over the moving grains.
    double gravitational_energy() const;

    /// The largest overlap over the diameter (of the smaller grain) now.
    double largest_overlap() const { return last_largest_overlap; }
    /// Contacts now (grain-grain and grain-wall).
    unsigned int n_contacts() const { return last_contacts; }
    /// Sliding contacts now.
    unsigned int n_sliding() const { return last_sliding; }
    /// Neighbour-list builds so far.
    unsigned int n_builds() const { return builds; }

    /**
     * The stress tensor sigma = -(1/V) [sum m v' (x) v' + sum r_ij (x) f_ij]
     * (Cauchy, negative in compression), v' the velocity relative to the
     * Lees-Edwards profile, over the box volume; @p kinetic_only leaves out
     * the contact part. The contact part needs a last step that kept its
     * contact forces (step(true), or any step under the barostat).
     */
    std::array<std::array<double, dim>, dim> stress(bool kinetic_only = false) const;

    /// Solid area (2D) or volume (3D) of the moving grains over the box's.
    double solid_fraction() const;

    /// Empty if the state is sound; else where it is not (step, grain and
    /// position): a value that is not finite, or an overlap beyond half the
    /// smaller diameter.
    std::string instability() const;

    /// The total force that the walls exert (bottom, top), from the last step.
    const std::array<Vector3, 2> &wall_forces() const { return last_wall_force; }
    /// The total force on the frozen grains (the base force of a chute), from the last step.
    const Vector3 &frozen_force() const { return last_frozen_force; }

    /**
     * Calls f(i, j, r_ij, f_ij) for every grain pair in contact after the
     * last step, r_ij = x_i - x_j (minimum image) and f_ij the force on i
     * from j, in the list's order.
     */
    template <typename Function>
    void for_each_contact(Function &&f) const
    {
      for_each_contact_force(
        [&](const unsigned int i, const unsigned int j, const Vector3 &r, const ContactForce &c) {
          f(i, j, r, c.force);
        });
    }

    /// As for_each_contact, with the whole contact force (torques on i and j
    /// too): f(i, j, r_ij, ContactForce).
    template <typename Function>
    void for_each_contact_force(Function &&f) const
    {
      if (!record_contact_forces)
        throw std::logic_error("GranularSystem::for_each_contact_force: the last step was "
                               "taken without keeping its contact forces");
      for (unsigned int k = 0; k < pairs.size(); ++k)
        if (pairs[k].history.active)
          {
            Vector3 r, v;
            separation(pairs[k].i, pairs[k].j, r, v);
            f(pairs[k].i, pairs[k].j, r, pair_force[k]);
          }
    }

    /// The force on grain @p i from the last step (on a frozen grain: the
    /// contacts' alone).
    const double *force_on(const unsigned int i) const { return &force[dim * i]; }

    /// Bit-for-bit state (grains, histories, step count) for checkpoints.
    void save(std::ostream &out) const;
    void load(std::istream &in);

    // the state, per grain: position and velocity dim each, spin 3
    std::vector<double>  position, velocity;
    std::vector<Vector3> spin;
    std::vector<double>  radius, mass, inverse_inertia;
    std::vector<char>    frozen;
    /// the index each grain was added with (grains are renumbered when
    /// GrainSettings::sort_interval is set)
    std::vector<unsigned int> id;

    const GrainSettings &get_settings() const { return settings; }
    /// Lees-Edwards offset of the top image now (the integral of
    /// shear_rate L_y dt, modulo L_x).
    double shear_offset() const { return offset; }
    /// The box lengths now (the height changes under the barostat).
    const std::array<double, 3> &box() const { return settings.box_lengths; }
    /// P_yy = -sigma_yy of the last step (kinetic and contact parts).
    double normal_pressure() const;

  private:
    /// The threads of the loops: settings.threads, or 1 below the parallel threshold.
    unsigned int threads_now() const
    {
      return n_grains() >= settings.parallel_threshold ? settings.threads : 1;
    }
    /// The blocks of grains whose sums the loops make, in order.
    unsigned int n_blocks() const { return (n_grains() + block_size() - 1) / block_size(); }
    /// The grains of one summation block (GrainSettings::summation_block).
    unsigned int block_size() const
    {
      const unsigned int n = n_grains();
      if (settings.summation_block > 0)
        return settings.summation_block;
      if (n < settings.parallel_threshold)
        return std::max(1u, n);
      return std::max(256u, (n + 63) / 64);
    }
    /// What one block of grains adds to a force computation's totals; the
    /// totals are summed over the blocks in their order after the loops.
    struct BlockTotals
    {
      std::array<double, dim * dim> virial{};
      std::array<Vector3, 2>        walls{};  ///< the force of each wall on the block's grains
      Vector3                       frozen{}; ///< the force on the block's frozen grains
      double                        largest = 0., wall_largest = 0.; ///< overlap / d
      /// 0 while every velocity and spin of the kick is finite (0 times a
      /// value that is not finite is NaN, which the sum keeps)
      double       probe    = 0.;
      unsigned int touching = 0, sliding = 0, wall_touching = 0, wall_sliding = 0;
    };
    /// pair_force_loop, then completion_loop: the body of a force
    /// computation's parallel region.
    void force_loops(bool second_kick, std::vector<BlockTotals> &totals);
    /// drift_loop, then, if @p forces_allowed and the list need not be
    /// rebuilt, force_loops with the closing half kick: the body of a step's
    /// parallel region.
    void drift_then_forces(bool                      forces_allowed,
                           std::vector<double>      &block_largest,
                           std::vector<BlockTotals> &totals);
    /// The pair forces block by block (a worksharing loop: called by every
    /// thread of a parallel region, or by one thread alone).
    void pair_force_loop(std::vector<BlockTotals> &totals);
    /// The foreign pairs' shares, walls and gravity added block by block,
    /// and with @p second_kick the half kick that ends a step (a worksharing
    /// loop, after pair_force_loop).
    void completion_loop(bool second_kick, std::vector<BlockTotals> &totals);
    /// The totals of the last force computation from its blocks'.
    void finish_forces(const std::vector<BlockTotals> &totals);
    /// The first half kick and the drift, block by block (a worksharing
    /// loop); each block's largest squared displacement since the last build
    /// in @p largest.
    void drift_loop(std::vector<double> &largest);
    /// The largest of the blocks' largest squared displacements (0 for no block).
    static double largest_of_blocks(const std::vector<double> &block_largest);
    /// The grains binned in cells of at least a width along each axis.
    struct CellBins
    {
      std::array<unsigned int, dim> cells{}; ///< along each axis
      std::array<double, dim>       size{};  ///< of a cell along each axis
      std::vector<unsigned int>     start; ///< each cell's first entry in members (cells x fastest)
      std::vector<unsigned int> members;   ///< the grains cell by cell, each cell's in their order
    };
    /// The grains in cells at least @p width wide.
    CellBins bin_grains(double width) const;
    /// The cell of grain @p i in @p bins (its index along each axis in @p c).
    unsigned int cell_of(const CellBins &bins, unsigned int i, std::array<int, dim> &c) const;
    /// Builds the neighbour list; with @p sort, renumbers the grains first
    /// in the order of cells of one largest diameter.
    void build_neighbour_list(bool sort = false);
    /// Renumbers the grains: new grain p is old grain @p order[p]; the
    /// pairs keep their histories.
    void renumber(const std::vector<unsigned int> &order);
    /// The fields of a checkpoint, one list for save (a Writer) and load (a Reader).
    template <typename Self, typename Archive>
    static void transfer_state(Self &self, const Archive &archive);
    /// pair_force, the blocks' pairs and the foreign lists of the pairs as listed.
    void index_pairs();
    /// The largest squared displacement of a grain since the last build.
    double largest_displacement_squared() const;
    /// Whether a grain may have come within reach of one not listed, given
    /// the largest squared displacement @p largest since the last build.
    bool list_is_stale(double largest) const;
    /// The forces and torques of the grains now; with @p second_kick, the
    /// half kick that ends a step, grain by grain as its force is complete.
    void compute_forces(bool second_kick);
    void wrap(unsigned int i);
    /// r_ij = x_i - x_j (minimum image, Lees-Edwards); returns the image of
    /// j across the sliding boundary (+1 above, -1 below, 0).
    int branch(unsigned int i, unsigned int j, Vector3 &r) const;
    /// r_ij and v_ij (x_i - x_j, minimum image, Lees-Edwards).
    void separation(unsigned int i, unsigned int j, Vector3 &r, Vector3 &v) const;

    GrainSettings             settings;
    std::uint64_t             step_count     = 0;
    double                    offset         = 0.; // Lees-Edwards
    unsigned int              moving         = 0;
    double                    largest_radius = 0.;
    std::vector<double>       force;  // dim per grain
    std::vector<Vector3>      torque; // 3 per grain
    std::vector<GrainPair>    pairs;
    std::vector<ContactForce> pair_force; // of the touching pairs, last step
    std::vector<unsigned int> row_start;  // first pair of each grain as i (n + 1)
    /// A pair as the pair loop's scan reads it: i, and j with the bit
    /// in_contact set while the pair is in contact (pairs[k].history.active,
    /// kept equal to it); 8 bytes a pair instead of the pair's 40.
    struct PairKey
    {
      unsigned int i, j;
    };
    std::vector<PairKey>          pair_key;
    static constexpr unsigned int in_contact = 1u << 31;
    /// the touching pairs of each block of grains in the last step (a buffer)
    std::vector<std::vector<unsigned int>> touching_of_block;
    /// what a pair whose j lies in a later block than i leaves for j
    struct ForeignShare
    {
      Vector3 force{};  ///< on i (j takes the opposite)
      Vector3 torque{}; ///< on j
    };
    std::vector<unsigned int>
      foreign_start; // CSR per grain j: its pairs (i, j) with i in an earlier block
    std::vector<ForeignShare>   foreign_share; // in that order
    std::vector<unsigned int>   foreign_slot;  // of each pair in foreign_share (foreign pairs only)
    bool                        record_contact_forces = true; // pair_force holds the last step's
    std::vector<ContactHistory> wall_history[2];
    std::vector<double>         displacement; // dim per grain, since the last build
    double                      built_offset         = 0.;
    unsigned int                builds               = 0;
    double                      last_largest_overlap = 0.;
    bool                        velocities_finite    = true; // after the last kick
    unsigned int                last_contacts = 0, last_sliding = 0;
    std::array<Vector3, 2>      last_wall_force{};
    Vector3                     last_frozen_force{};
    std::array<double, dim * dim> contact_virial{};
  };
} // namespace micropolar::particles
