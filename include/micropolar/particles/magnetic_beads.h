#pragma once

#include <micropolar/particles/magnetic.h>

#include <array>
#include <cstdint>
#include <istream>
#include <ostream>
#include <string>
#include <vector>

namespace micropolar::particles
{
  /**
   * Paramagnetic beads in a Stokes fluid without inertia (Stokesian
   * dynamics): what moves the beads and how. The beads are spheres of one
   * radius; their moments are the induced dipoles of MagneticSettings, and
   * a linear repulsive spring keeps them from overlapping. The fluid is
   * unbounded and at rest at infinity; its hydrodynamics is either left out
   * (free draining: each bead is dragged by 6 pi eta a alone, the model of
   * the rigid-chain estimate of doc/sdpd.md) or taken to the far-field
   * order of Rotne, Prager and Yamakawa.
   */
  struct MagneticBeadSettings
  {
    /// How a bead's velocity follows from the forces on all beads.
    enum class Mobility
    {
      free_draining, ///< u_i = F_i / (6 pi eta a)
      rotne_prager   ///< u_i = sum_j M_ij F_j, the Rotne-Prager-Yamakawa tensor
    };
    Mobility         mobility          = Mobility::free_draining;
    double           radius            = 1.;   ///< a
    double           viscosity         = 1.;   ///< eta
    double           contact_stiffness = 100.; ///< k of the repulsion k (2a - r), r < 2a
    double           time_step         = 1e-3;
    MagneticSettings magnetic;

    /// 6 pi eta a.
    double drag() const { return 6. * M_PI * viscosity * radius; }

    /**
     * The largest time step of the contacts: 6 pi eta a / (4 k). A straight
     * chain's stiffest mode relaxes at 4 k / (6 pi eta a) (free draining;
     * the Rotne-Prager mobility of a close pair is smaller), and Heun's
     * method is stable up to twice that rate's inverse, so this is half the
     * limit of a chain.
     */
    double contact_time_step() const { return drag() / (4. * contact_stiffness); }
  };

  /// The Rotne-Prager-Yamakawa mobility of two spheres of radius @p a at
  /// r = x_i - x_j in a fluid of viscosity @p eta: M_ij = A I + B e e;
  /// returns {A, B}. For r >= 2a, A = (1 + 2a^2/(3r^2)) / (8 pi eta r), B =
  /// (1 - 2a^2/r^2) / (8 pi eta r); for overlapping spheres Yamakawa's
  /// regular form, A = (1 - 9r/(32a)) / (6 pi eta a), B = 3r / (32 a 6 pi eta a).
  std::array<double, 2> rotne_prager_coefficients(double r, double a, double eta);

  /**
   * The beads and their motion: positions only (no inertia), advanced by
   * Heun's method (the explicit trapezoidal rule, second order) of dx/dt =
   * M(x) F(x, t), F the dipole pair forces in the field at t (every pair,
   * or those within the magnetic cut-off) and the contact springs. In 2D
   * the beads are spheres whose centres stay in the plane z = 0 (a
   * monolayer; the hydrodynamics is the 3D one), in 3D they move freely.
   */
  template <int dim>
  class MagneticBeads
  {
  public:
    explicit MagneticBeads(const MagneticBeadSettings &settings);

    /// Adds a bead at @p position; returns its index.
    unsigned int add_bead(const std::array<double, dim> &position);

    /// Advances one time step.
    void step();

    std::uint64_t steps() const { return step_count; }
    double        time() const { return step_count * settings.time_step; }
    unsigned int  n_beads() const { return position.size() / dim; }

    /// The bead centres as 3-vectors (z = 0 in 2D).
    std::vector<std::array<double, 3>> centres() const;

    /// The velocities of the beads now (dim per bead), from the forces now.
    std::vector<double> velocities() const;

    /// The largest overlap over the diameter now (0 if none).
    double largest_overlap() const;

    /// Empty if the state is sound; else where it is not (step, bead,
    /// position): a coordinate that is not finite or an overlap beyond a
    /// quarter of the diameter.
    std::string instability() const;

    /// Bit-for-bit state for checkpoints.
    void save(std::ostream &out) const;
    void load(std::istream &in);

    const MagneticBeadSettings &get_settings() const { return settings; }

    std::vector<double> position; ///< dim per bead

  private:
    /// The force on every bead (dim each) at positions @p x and time @p t.
    std::vector<double> forces(const std::vector<double> &x, double t) const;
    /// The velocities M(x) F (dim per bead).
    std::vector<double> mobility_times(const std::vector<double> &x,
                                       const std::vector<double> &force) const;

    MagneticBeadSettings settings;
    std::uint64_t        step_count = 0;
  };

  /**
   * The rigid chain of the lag estimate: @p n beads in a straight line at
   * centre distance @p spacing, turning rigidly about their centre at unit
   * angular velocity in the plane, in the fluid of @p settings (its
   * mobility). Returns the hydrodynamic torque that turns it, the forces
   * from the resistance problem M F = U (free draining: 6 pi eta a spacing^2
   * n (n^2 - 1) / 12).
   */
  double
  rigid_chain_drag_torque(const MagneticBeadSettings &settings, unsigned int n, double spacing);

  /**
   * The steady lag of that rigid chain behind the field rotating at w:
   * the magnetic torque 3 mu0 m^2 S_n sin(2 alpha) / (4 pi spacing^3), S_n
   * = sum_{k=1}^{n-1} (n - k) / k^3, balances the drag torque w T(n), so
   * sin 2 alpha = w T(n) 4 pi spacing^3 / (3 mu0 m^2 S_n). Returns sin 2
   * alpha (above 1: the chain cannot follow).
   */
  double
  rigid_chain_sin_twice_lag(const MagneticBeadSettings &settings, unsigned int n, double spacing);

  /// The Mason number at which that rigid chain's lag reaches 45 degrees:
  /// the Mn of settings divided by rigid_chain_sin_twice_lag.
  double rigid_chain_critical_mason_number(const MagneticBeadSettings &settings,
                                           unsigned int                n,
                                           double                      spacing);
} // namespace micropolar::particles
