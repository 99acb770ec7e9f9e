// The linearized fast-regime equations about uniform plane shear, for one
// plane wave (doc/theory.md, "Well-posedness of the fast regime"). The
// unknowns are the amplitudes of the velocity (u, v), the spin w_z, the
// pressure and, for a law with fluctuation energy, eps. Each equation is
// the weak form of the assembly (problem_assembly_fast.cc) tested with the
// complex conjugate of the same plane wave, so that the tangent is the
// assembly's one: the dissipation form sum_k s_k f_k(X) f_k(Y) of the
// perturbation X and the test Y, chi and the pressure perturbed through
// omega_hat^2, the pressure, the density and eps.
#include <micropolar/continuum/kinematics.h>
#include <micropolar/continuum/plane_shear_stability.h>

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <limits>

namespace micropolar
{
  namespace
  {
    using Complex  = std::complex<double>;
    using Features = std::array<Complex, 22>;

    /// The dissipation features of a complex perturbation (they are linear).
    Features complex_features(const double        a,
                              const double        coupling,
                              const Tensor<2, 3> &velocity_gradient_re,
                              const Tensor<2, 3> &velocity_gradient_im,
                              const Tensor<1, 3> &spin_re,
                              const Tensor<2, 3> &spin_gradient_im)
    {
      const DissipationFeatures re = dissipation_features(
        a, rate_measures(velocity_gradient_re, spin_re, Tensor<2, 3>()), coupling);
      const DissipationFeatures im = dissipation_features(
        a, rate_measures(velocity_gradient_im, Tensor<1, 3>(), spin_gradient_im), coupling);
      Features f;
      for (unsigned int k = 0; k < 22; ++k)
        f[k] = Complex(re[k], im[k]);
      return f;
    }

    /// The dissipation form of two feature vectors (the divergence entry with sign -1).
    Complex form(const Features &x, const Features &y)
    {
      Complex sum = 0.;
      for (unsigned int k = 0; k < 21; ++k)
        sum += x[k] * y[k];
      return sum - x[21] * y[21];
    }

    Features conjugate(const Features &x)
    {
      Features c;
      for (unsigned int k = 0; k < 22; ++k)
        c[k] = std::conj(x[k]);
      return c;
    }
  } // namespace

  GrowthRate plane_shear_growth_rate(const ConstitutiveLaw &law,
                                     const PlaneShearState &state,
                                     const double           kx,
                                     const double           ky)
  {
    const double a = state.grain_radius, gamma = state.shear_rate, rho = state.density;
    const double c = state.rotational_coupling;

    // the base state: u = gamma y, w = -gamma/2 (r = 0)
    Tensor<2, 3> base_gradient;
    base_gradient[0][1] = gamma;
    Tensor<1, 3> base_spin;
    base_spin[2] = -gamma / 2.;
    const Features base =
      complex_features(a, c, base_gradient, Tensor<2, 3>(), base_spin, Tensor<2, 3>());
    const double omega2 = form(base, base).real();

    LawState s;
    s.omega_hat_squared    = omega2;
    s.density              = rho;
    s.grain_radius         = a;
    const bool with_energy = law.has_fluctuation_energy();
    if (with_energy)
      s.fluctuation_energy = law.equilibrium_fluctuation_energy(s);
    s.pressure                   = law.evaluate(s).pressure;
    const LawResponse     r      = law.evaluate(s);
    const DensityResponse d      = law.density_at_pressure(s);
    const double          p      = s.pressure;
    const double          eps_eq = with_energy ? s.fluctuation_energy / omega2 : 0.;
    if (!std::isfinite(r.chi) || !std::isfinite(p) || !std::isfinite(d.density) ||
        !(d.d_density_d_pressure > 0.))
      {
        // not a state of the law (at or beyond close packing)
        const double nan = std::numeric_limits<double>::quiet_NaN();
        return {nan, nan};
      }

    // the unit perturbations: u, v (velocity gradient i k (x) e_j), w (spin
    // e_z and its gradient i k)
    const unsigned int    n_kinematic = 3, pressure = 3, energy = 4;
    const unsigned int    n = with_energy ? 5 : 4;
    std::vector<Features> unit(n_kinematic);
    const double          k[2] = {kx, ky};
    for (unsigned int j = 0; j < 2; ++j)
      {
        Tensor<2, 3> gradient;
        gradient[j][0] = kx;
        gradient[j][1] = ky;
        unit[j] = complex_features(a, c, Tensor<2, 3>(), gradient, Tensor<1, 3>(), Tensor<2, 3>());
      }
    {
      Tensor<1, 3> spin;
      spin[2] = 1.;
      Tensor<2, 3> gradient;
      gradient[2][0] = kx;
      gradient[2][1] = ky;
      unit[2]        = complex_features(a, c, Tensor<2, 3>(), Tensor<2, 3>(), spin, gradient);
    }
    // g(X) = B(base, X): omega_hat^2 changes by 2 g(X)
    std::vector<Complex> g(n_kinematic), g_test(n_kinematic);
    for (unsigned int j = 0; j < n_kinematic; ++j)
      {
        g[j]      = form(base, unit[j]);
        g_test[j] = form(base, conjugate(unit[j]));
      }

    // lambda M x = -A x
    Eigen::MatrixXcd A = Eigen::MatrixXcd::Zero(n, n), M = Eigen::MatrixXcd::Zero(n, n);
    // chi changes by chi_w d omega^2 + chi_p dp + chi_rho d rho + chi_e d eps,
    // the density by rho_p dp + rho_w d omega^2 + rho_e d eps
    const double chi_omega =
      r.d_chi_d_omega_hat_squared + r.d_chi_d_density * d.d_density_d_omega_hat_squared;
    const double chi_p = r.d_chi_d_pressure + r.d_chi_d_density * d.d_density_d_pressure;
    const double chi_energy =
      r.d_chi_d_fluctuation_energy + r.d_chi_d_density * d.d_density_d_fluctuation_energy;
    for (unsigned int m = 0; m < n_kinematic; ++m)
      {
        const Features test = conjugate(unit[m]);
        // the divergence of the test velocity, -i k_m
        const Complex test_divergence = m < 2 ? Complex(0., -k[m]) : Complex(0.);
        M(m, m)                       = m < 2 ? rho : 0.4 * a * a * rho;
        for (unsigned int j = 0; j < n_kinematic; ++j)
          A(m, j) = r.chi * form(unit[j], test) + 2. * chi_omega * g[j] * g_test[m];
        // -p div(test): the pressure's perturbation
        A(m, pressure) = chi_p * g_test[m] - test_divergence;
        if (with_energy)
          A(m, energy) = chi_energy * g_test[m];
      }
    // the base velocity gradient in rho (v . grad) v: rho gamma v along x
    A(0, 1) += rho * gamma;
    // mass: d rho/dt + rho div v = 0
    for (unsigned int j = 0; j < n_kinematic; ++j)
      M(pressure, j) = 2. * d.d_density_d_omega_hat_squared * g[j];
    M(pressure, pressure) = d.d_density_d_pressure;
    A(pressure, 0)        = Complex(0., rho * kx);
    A(pressure, 1)        = Complex(0., rho * ky);
    if (with_energy)
      {
        M(pressure, energy) = d.d_density_d_fluctuation_energy;
        // rho d eps/dt + p div v + kappa |k|^2 eps + rho lambda (eps - eps_eq(omega^2)) = 0
        M(energy, energy) = rho;
        A(energy, 0)      = Complex(0., p * kx);
        A(energy, 1)      = Complex(0., p * ky);
        for (unsigned int j = 0; j < n_kinematic; ++j)
          A(energy, j) -= rho * state.relaxation_rate * eps_eq * 2. * g[j];
        A(energy, energy) = state.conductivity * (kx * kx + ky * ky) + rho * state.relaxation_rate;
      }

    const Eigen::MatrixXcd                      system = -M.partialPivLu().solve(A);
    Eigen::ComplexEigenSolver<Eigen::MatrixXcd> solver(system, false);
    GrowthRate                                  largest;
    largest.rate = -std::numeric_limits<double>::infinity();
    for (Eigen::Index i = 0; i < solver.eigenvalues().size(); ++i)
      if (solver.eigenvalues()[i].real() > largest.rate)
        {
          largest.rate      = solver.eigenvalues()[i].real();
          largest.frequency = solver.eigenvalues()[i].imag();
        }
    return largest;
  }

  std::vector<StabilityRow> growth_rates(const ConstitutiveLaw     &law,
                                         const PlaneShearState     &state,
                                         const std::vector<double> &wave_numbers,
                                         const unsigned int         n_angles)
  {
    std::vector<StabilityRow> grid;
    for (const double K : wave_numbers)
      for (unsigned int i = 0; i < n_angles; ++i)
        {
          StabilityRow row;
          row.wave_number    = K;
          row.angle          = 180. * i / n_angles;
          const double theta = row.angle * M_PI / 180.;
          row.growth =
            plane_shear_growth_rate(law, state, K * std::cos(theta), K * std::sin(theta));
          grid.push_back(row);
        }
    return grid;
  }

  std::vector<StabilityRow> most_unstable_directions(const std::vector<StabilityRow> &grid)
  {
    std::vector<StabilityRow> rows;
    for (const StabilityRow &row : grid)
      if (rows.empty() || rows.back().wave_number != row.wave_number)
        rows.push_back(row);
      else if (row.growth.rate > rows.back().growth.rate)
        rows.back() = row;
    return rows;
  }

  std::vector<StabilityRow> most_unstable_directions(const ConstitutiveLaw     &law,
                                                     const PlaneShearState     &state,
                                                     const std::vector<double> &wave_numbers,
                                                     const unsigned int         n_angles)
  {
    return most_unstable_directions(growth_rates(law, state, wave_numbers, n_angles));
  }
} // namespace micropolar
