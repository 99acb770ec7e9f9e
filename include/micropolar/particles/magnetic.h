#pragma once

#include <array>
#include <cmath>
#include <vector>

namespace micropolar::particles
{
  /**
   * Paramagnetic bodies in an applied field (the second seed document's
   * paramagnetic beads): each body carries the induced dipole m = V Delta_chi
   * B / mu0 along the applied field B(t), constant along x or rotating in
   * the xy plane, B = B0 (cos w t, sin w t, 0). V is the volume of a sphere
   * of the body's radius (in 2D the disks stand for a monolayer of spheres).
   * Mutual induction is left out, and a superparamagnetic bead's moment
   * follows the field without turning the bead: the bodies feel the pair
   * forces of the dipoles and no magnetic torque. doc/sdpd.md (Paramagnetic
   * bodies) defines the Mason number and derives the free-draining chain.
   */
  struct MagneticSettings
  {
    bool   enabled           = false;
    double field             = 1.; ///< B0
    double angular_frequency = 0.; ///< w: 0 for a constant field along x
    double susceptibility    = 1.; ///< Delta chi
    double permeability      = 1.; ///< mu0
    /// pairs farther apart than this (centre to centre) are left out; 0:
    /// every pair at its minimum image
    double cutoff = 0.;

    /// The unit vector of the field at time @p t.
    std::array<double, 3> direction(const double t) const
    {
      const double angle = angular_frequency * t;
      return {{std::cos(angle), std::sin(angle), 0.}};
    }

    /// The field's angle in the xy plane at time @p t.
    double field_angle(const double t) const { return angular_frequency * t; }

    /// |m| of a body of radius @p radius.
    double moment(const double radius) const
    {
      return 4. / 3. * M_PI * radius * radius * radius * susceptibility * field / permeability;
    }

    /**
     * The Mason number of a bead of radius @p a in a fluid of viscosity
     * @p eta: the viscous torque on two touching beads turning at w (free
     * draining, 12 pi eta a^3 w) over the largest magnetic torque between
     * them (3 mu0 m^2 / (32 pi a^3), at 45 degrees to the field): Mn = 72
     * mu0 eta w / (Delta_chi B0)^2, independent of a.
     */
    double mason_number(const double eta) const
    {
      return 72. * permeability * eta * angular_frequency /
             (susceptibility * susceptibility * field * field);
    }
  };

  /**
   * The force on dipole i from dipole j at r = x_i - x_j (mu0 @p mu0):
   * 3 mu0 / (4 pi r^4) [(m_i.e) m_j + (m_j.e) m_i + (m_i.m_j) e - 5 (m_i.e)
   * (m_j.e) e], e = r/|r|. For equal moments along b at angle theta to e it
   * is 3 mu0 m^2/(4 pi r^4) [(1 - 3 cos^2 theta) e + sin(2 theta) t], t the
   * unit vector normal to e towards b: attraction along the field,
   * repulsion across it, no normal part at the magic angle arccos(1/sqrt 3).
   */
  inline std::array<double, 3> dipole_pair_force(const std::array<double, 3> &m_i,
                                                 const std::array<double, 3> &m_j,
                                                 const std::array<double, 3> &r,
                                                 const double                 mu0)
  {
    const double          r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2], distance = std::sqrt(r2);
    std::array<double, 3> e{{r[0] / distance, r[1] / distance, r[2] / distance}};
    double                mie = 0., mje = 0., mij = 0.;
    for (unsigned int d = 0; d < 3; ++d)
      mie += m_i[d] * e[d], mje += m_j[d] * e[d], mij += m_i[d] * m_j[d];
    const double          K = 3. * mu0 / (4. * M_PI * r2 * r2);
    std::array<double, 3> f{};
    for (unsigned int d = 0; d < 3; ++d)
      f[d] = K * (mie * m_j[d] + mje * m_i[d] + (mij - 5. * mie * mje) * e[d]);
    return f;
  }

  /// x_a - x_b at the minimum image of the periodic directions of @p box
  /// (y periodic unless @p walls; a length of 0: not periodic; no
  /// Lees-Edwards offset).
  std::array<double, 3> minimum_image(const std::array<double, 3> &a,
                                      const std::array<double, 3> &b,
                                      const std::array<double, 3> &box,
                                      unsigned int                 dim,
                                      bool                         walls);

  /**
   * The clusters of bodies (chains) at centres @p centres (3 per body, the
   * minimum image in the periodic directions of @p box, y periodic unless
   * @p walls) whose surfaces are closer than @p bond_gap: the cluster
   * number of every body, clusters numbered in the order of their lowest
   * body.
   */
  std::vector<unsigned int> body_clusters(const std::vector<std::array<double, 3>> &centres,
                                          const std::vector<double>                &radii,
                                          const std::array<double, 3>              &box,
                                          unsigned int                              dim,
                                          bool                                      walls,
                                          double                                    bond_gap);

  /**
   * The orientation of the cluster of bodies @p members (unwrapped member by
   * member through the minimum image to the nearest one placed, so a chain
   * longer than half the box stays whole): the angle in [0, pi) of the
   * principal axis of its centres in the xy plane, and the angle of the
   * axis between the two bodies at its middle along that axis (the local
   * direction at the chain's centre; the principal angle for fewer than
   * two bodies).
   */
  std::array<double, 2> cluster_orientation(const std::vector<std::array<double, 3>> &centres,
                                            const std::vector<unsigned int>          &members,
                                            const std::array<double, 3>              &box,
                                            unsigned int                              dim,
                                            bool                                      walls);

  /// The angle between two axes (directions modulo pi), in [0, pi/2].
  inline double axis_angle(const double a, const double b)
  {
    double d = std::fmod(std::abs(a - b), M_PI);
    return d > 0.5 * M_PI ? M_PI - d : d;
  }

  /// The signed lag of axis @p behind behind axis @p ahead, in (-pi/2, pi/2].
  inline double axis_lag(const double ahead, const double behind)
  {
    double d = std::fmod(ahead - behind, M_PI);
    if (d > 0.5 * M_PI)
      d -= M_PI;
    else if (d <= -0.5 * M_PI)
      d += M_PI;
    return d;
  }
} // namespace micropolar::particles
