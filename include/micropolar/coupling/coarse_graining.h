#pragma once

#include <deal.II/base/point.h>
#include <deal.II/base/tensor.h>

#include <array>
#include <vector>

namespace micropolar::coupling
{
  /**
   * What a coarse-graining reads of a particle state: per particle its
   * position, velocity, mass and intrinsic angular momentum I w; per
   * contact (or pair force) the two particles, the force on i from j and
   * the branch vector x_i - x_j (minimum image); the box and which of its
   * directions are periodic, with a Lees-Edwards offset and velocity jump
   * of the image above in y (a sheared periodic box). Any particle system
   * (grains, SDPD bodies) fills one.
   */
  template <int dim>
  struct ParticleSnapshot
  {
    /// One pair force f_ij acting on i from j, along the branch r_ij = x_i - x_j,
    /// with the contact's torques on i and on j about their centres (zero for
    /// central pair forces).
    struct Contact
    {
      unsigned int           i = 0, j = 0;
      dealii::Tensor<1, dim> force, branch;
      dealii::Tensor<1, 3>   torque_i, torque_j;
    };

    std::vector<dealii::Point<dim>>     position;
    std::vector<dealii::Tensor<1, dim>> velocity;
    std::vector<double>                 mass;
    std::vector<dealii::Tensor<1, 3>>   angular_momentum; ///< empty: no spin density
    std::vector<Contact>                contacts;
    std::array<double, dim>             box{};
    std::array<bool, dim>               periodic{};
    double                              shear_offset  = 0.; ///< x shift of the image above in y
    double                              velocity_jump = 0.; ///< its x velocity jump
  };

  /**
   * The continuum fields at one point. Cauchy stresses, negative in
   * compression, with the divergence over the second index: d sigma_ab /
   * dx_b + rho b_a = 0 at rest (particles::GranularSystem::stress() is the
   * transpose: their means agree, the instantaneous antisymmetric parts
   * are opposite).
   */
  template <int dim>
  struct CoarseGrainedFields
  {
    double                 density = 0.;
    dealii::Tensor<1, dim> momentum, velocity;
    dealii::Tensor<2, dim> kinetic_stress, contact_stress;
    double                 granular_temperature = 0.; ///< (1/dim) sum m |v'|^2 phi / rho
    dealii::Tensor<1, 3>   spin_density;              ///< sum I w phi, intrinsic angular momentum
    /// M_ab = -sum_contacts (1/2)(t_i - t_j)_a r_b psi_ij: torque component a
    /// (0..2) carried across planes normal to b (b < dim; the rest zero)
    dealii::Tensor<2, 3> couple_stress;

    dealii::Tensor<2, dim> stress() const { return kinetic_stress + contact_stress; }
  };

  /**
   * Coarse-graining of particle data into continuum fields (model.md 6;
   * Goldhirsch 2010, Weinhart et al. 2012) with Lucy's kernel of support w
   * (phi integrates to one):
   * - rho(x) = sum m_i phi(x - x_i), j = sum m_i v_i phi, V = j / rho;
   * - kinetic stress -sum m_i v'_i (x) v'_i phi, v'_i = v_i - V(x) (the
   *   velocity at the field point, for which the coarse-grained momentum
   *   balance d j/dt = div sigma + b holds exactly);
   * - contact stress -1/2 sum_(i != j) f_ij (x) r_ij psi_ij(x), each
   *   contact once as -f_ij (x) r_ij psi_ij, psi_ij(x) = int_0^1 phi(x - x_i +
   *   s r_ij) ds by Gauss-Legendre quadrature on the pieces of the segment
   *   between the points where it enters and leaves the support and its
   *   closest approach to x;
   * - granular temperature and the spin density;
   * - couple stress -sum_contacts (1/2)(t_i - t_j) (x) r_ij psi_ij(x) from the
   *   contacts' torques t_i on i and t_j on j: since phi(x - x_i) - phi(x -
   *   x_j) = -div(r_ij psi_ij), its divergence is the torque the contacts
   *   transfer, sum (1/2)(t_i - t_j)(phi(x - x_i) - phi(x - x_j)); the rest
   *   of the torques, (1/2)(t_i + t_j) = -(1/2) r_ij x f_ij, is the source
   *   the antisymmetric contact stress balances (doc/coupling.md).
   * The minimum image is taken in the periodic directions (with the
   * Lees-Edwards shift across y). Particles and contacts are binned in
   * cells of the support, so a point visits only its neighbourhood.
   */
  template <int dim>
  class CoarseGraining
  {
  public:
    /// @p width: the kernel's support w (> 0).
    explicit CoarseGraining(double width);

    double width() const { return support; }

    /// phi(r) = c / w^dim (1 + 3q)(1 - q)^3, q = r / w < 1.
    double kernel(double r) const;

    /// psi(x) of the segment from @p a (s = 0) to @p a - @p r (s = 1): int_0^1 phi(|a - s r|) ds.
    double line_kernel(const dealii::Tensor<1, dim> &a, const dealii::Tensor<1, dim> &r) const;

    /// The fields of @p snapshot at @p points.
    std::vector<CoarseGrainedFields<dim>>
    evaluate(const ParticleSnapshot<dim>           &snapshot,
             const std::vector<dealii::Point<dim>> &points) const;

  private:
    double support, normalization;
  };
} // namespace micropolar::coupling
