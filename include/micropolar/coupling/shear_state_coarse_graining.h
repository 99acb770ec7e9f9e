#pragma once

#include <micropolar/coupling/coarse_graining.h>
#include <micropolar/particles/sample_observer.h>

#include <array>
#include <map>
#include <string>
#include <vector>

namespace micropolar::coupling
{
  /**
   * The homogenization interface's measures of a calibration state while
   * it runs (model.md 6): at every @p stride-th sampled step the state's
   * ParticleSnapshot is coarse-grained (CoarseGraining, Lucy's kernel of
   * support @p width) at a lattice of points in its sheared region and
   * averaged over them; the series of these averages give means with the
   * standard errors of @p blocks block means, reported in the run's summary
   * as coarse_grained_* beside the module's own measures of the same state:
   * - grains in a Lees-Edwards box: the lattice fills the box; the solid
   *   fraction rho / rho_s, the shear stress sigma_xy, the normal stress
   *   -sigma_yy and their stress ratio (ratio of the means), as the grain
   *   module's box stress;
   * - SDPD bodies in a Lees-Edwards box (imposed fraction): the lattice
   *   fills the box; the solid fraction from the bodies (each its lattice
   *   volume at its centre), the shear stress sigma_xy of every pair force
   *   and particle, the relative viscosity sigma_xy / (eta_f gamma_dot) and
   *   the particle pressure -tr(sigma_c) / dim of the lubrication and
   *   contact forces between bodies, as the module's pressure tensors;
   * - SDPD between permeable planes (imposed pressure): the lattice fills
   *   the layer's core (the central half of the gap, as the module's
   *   layer_core); the solid fraction, the shear stress, the particle
   *   pressure from the mixture's momentum balance (the total normal
   *   stress -sigma_yy of the core less that of the pure fluid outside, on
   *   the row at y = 0: the planes are the only y force between the two),
   *   the bodies' own normal stress -sigma_yy (their kinetic stress and the
   *   lubrication and contact forces between them; the rest of the
   *   particle pressure is the fluid's traction on the bodies), the shear
   *   rate (the slope of V_x over the lattice's rows), and the friction
   *   tau / Pi and the viscous number eta_f gamma / Pi at the planes'
   *   pressure Pi as the module measures it over all its samples
   *   (plane_pressure of the summary; the mixture's balance gives Pi too,
   *   but through the difference of two fluid pressures, and so far more
   *   noisily).
   * In the Lees-Edwards boxes the kinetic stress is taken about the box's
   * mean flow (the module's reference), not about the kernel's local
   * velocity, which a kernel of a grain or two makes the grain's own.
   * The grains' lattice has a spacing of at most half the kernel's
   * support, so that its point average integrates the fields over the box;
   * the suspensions' (whose fluid pairs make a point far dearer) has that
   * spacing across y and a spacing of at most the support across x and z,
   * where the state is homogeneous.
   */
  class ShearStateCoarseGraining : public particles::SampleObserver
  {
  public:
    /**
     * The kernel's support is @p widths particle diameters of @p diameter
     * (> 0 both), every @p stride-th (>= 1) sampled step is coarse-grained,
     * the errors are those of @p blocks (>= 2) block means. A box whose
     * periodic length is below twice the support plus the longest branch
     * raises InputError naming calibration/coarse-graining width with the
     * largest width that fits.
     */
    ShearStateCoarseGraining(double       widths,
                             double       diameter,
                             unsigned int stride,
                             unsigned int blocks);

    void start() override;
    void sample(const particles::GranularSystem<2> &system) override;
    void sample(const particles::GranularSystem<3> &system) override;
    void sample(const particles::SdpdSystem<2> &system) override;
    void sample(const particles::SdpdSystem<3> &system) override;

    /// The coarse-grained measures, if at least 2 samples per block were taken.
    void report(Summary &summary) const override;

  private:
    template <int dim>
    void sample_grains(const particles::GranularSystem<dim> &system);
    template <int dim>
    void sample_suspension(const particles::SdpdSystem<dim> &system);

    /// Cell centres of a lattice of @p count points along [@p low, @p high).
    static std::vector<double> lattice(double low, double high, unsigned int count);
    /// Points per direction over a length: @p per_width of them per support width at least.
    unsigned int points_over(double length, double per_width) const;
    /// InputError if the kernel's images would overlap in @p snapshot's box.
    template <int dim>
    void check_fits(const ParticleSnapshot<dim> &snapshot) const;

    double       widths, diameter, width;
    unsigned int stride, blocks;
    unsigned int sampled_steps = 0; ///< sampled steps seen since start()
    bool         suspension = false, layer = false;
    double       viscosity = 0., imposed_shear_rate = 0.;
    double       points = 0.; ///< lattice points summed over the coarse-grained samples
    /// per coarse-grained snapshot, the averages over the lattice
    std::vector<double> solid_fraction, shear_stress, normal_stress, shear_rate;
    std::vector<double> body_pressure; ///< the layer's: -sigma_yy of the bodies alone
  };

  /// A state's coarse-grained measures: the name after coarse_grained_ ->
  /// {mean, standard error}.
  using CoarseGrainedMeasures = std::map<std::string, std::array<double, 2>>;

  /**
   * The coarse-grained measures of @p summary (a run's, or a state file's),
   * each with its error named NAME + @p error_suffix (_block_error for one
   * run, _standard_error for an ensemble of states or a state file).
   */
  CoarseGrainedMeasures coarse_grained_measures(const Summary     &summary,
                                                const std::string &error_suffix);

  /// The means of the runs' measures with the standard error of their
  /// ensemble (one run: its own measures).
  CoarseGrainedMeasures combine_runs(const std::vector<CoarseGrainedMeasures> &runs);

  /**
   * A mean {value, standard error} of the layer's core divided by the
   * planes' particle pressure @p pressure (standard error
   * @p pressure_error), the two errors combined as if independent: the
   * interface's mu and J at imposed pressure.
   */
  std::array<double, 2>
  at_plane_pressure(const std::array<double, 2> &mean, double pressure, double pressure_error);

  /// Writes @p measures into @p state_file as coarse_grained_NAME and
  /// coarse_grained_NAME_standard_error.
  void write_measures(const CoarseGrainedMeasures &measures, Summary &state_file);

} // namespace micropolar::coupling
