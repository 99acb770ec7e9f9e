#pragma once

#include <micropolar/continuum/constitutive_law.h>

#include <vector>

namespace micropolar
{
  /**
   * The uniform plane simple shear whose stability is analysed: u = gamma
   * y, spin -gamma/2 (no relative spin), uniform density, and for a law
   * with fluctuation energy eps = eps_eq (local equilibrium of the base
   * state); the pressure is the law's at that state.
   */
  struct PlaneShearState
  {
    double density             = 0.3;
    double shear_rate          = 1.;
    double grain_radius        = 0.05;
    double rotational_coupling = 1.;
    double conductivity        = 0.; ///< kappa of the fluctuation-energy balance
    double relaxation_rate     = 0.; ///< lambda of the fluctuation-energy balance
  };

  /// One eigenvalue lambda of the linearized equations: growth rate and frequency.
  struct GrowthRate
  {
    double rate      = 0.; ///< Re lambda: a perturbation grows as exp(rate t)
    double frequency = 0.; ///< Im lambda
  };

  /**
   * The linear stability of the fast regime's equations (model.md sections
   * 2 and 3: mass, momentum and angular momentum with the density of the
   * law's equation of state, and the fluctuation-energy balance if the law
   * has one) about uniform plane shear, to a plane wave exp(i k.x +
   * lambda t) of wave vector k in the plane of shear, with frozen
   * coefficients: the base state's advection shifts every equation's
   * lambda by the same i k.v and is left out (the frame moves with the
   * point), and the base velocity gradient enters the momentum balance.
   * The linearization is the Newton tangent of the assembly, written for a
   * plane wave: the dissipation form through dissipation_features(), the
   * law's chi, pressure and density with their derivatives.
   *
   * Hadamard's test (as Barker et al. 2015 apply it to mu(I)): the
   * equations are ill-posed if the largest growth rate grows without bound
   * as |k| grows (here as |k|^2); then the time-dependent problem and its
   * discretizations do not converge under refinement. A growth rate that
   * stays bounded is a well-posed problem, unstable if it is positive at
   * some finite |k| (an instability of the flow, not of the equations).
   *
   * Returns the eigenvalue of largest real part, or not a number if the
   * base state is not a state of the law (a density at or beyond close
   * packing).
   */
  GrowthRate plane_shear_growth_rate(const ConstitutiveLaw &law,
                                     const PlaneShearState &state,
                                     double                 wave_number_x,
                                     double                 wave_number_y);

  /// The growth rate of one wave vector, given by its length and direction.
  struct StabilityRow
  {
    double     wave_number = 0.;
    double     angle       = 0.; ///< of k to the flow direction x, degrees in [0, 180)
    GrowthRate growth;
  };

  /**
   * The growth rates of the grid of wave vectors: every |k| of
   * @p wave_numbers in @p n_angles directions evenly spaced in [0, 180)
   * degrees (k and -k give complex conjugate eigenvalues), ordered by |k|,
   * then by angle.
   */
  std::vector<StabilityRow> growth_rates(const ConstitutiveLaw     &law,
                                         const PlaneShearState     &state,
                                         const std::vector<double> &wave_numbers,
                                         unsigned int               n_angles);

  /// The most unstable direction of each |k| of a grid from growth_rates().
  std::vector<StabilityRow> most_unstable_directions(const std::vector<StabilityRow> &grid);

  /// The same, computed on the grid of growth_rates().
  std::vector<StabilityRow> most_unstable_directions(const ConstitutiveLaw     &law,
                                                     const PlaneShearState     &state,
                                                     const std::vector<double> &wave_numbers,
                                                     unsigned int               n_angles);
} // namespace micropolar
