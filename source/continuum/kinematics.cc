#include <deal.II/base/quadrature_lib.h>

#include <micropolar/continuum/kinematics.h>

#include <cmath>

namespace micropolar
{
  Tensor<1, 3> curl_from_gradient(const Tensor<2, 3> &g)
  {
    Tensor<1, 3> curl;
    curl[0] = g[2][1] - g[1][2];
    curl[1] = g[0][2] - g[2][0];
    curl[2] = g[1][0] - g[0][1];
    return curl;
  }

  double
  dissipation_form(const double a, const RateMeasures &x, const RateMeasures &y, const double c)
  {
    const Tensor<1, 3> curl_x    = curl_from_gradient(x.spin_gradient);
    const Tensor<1, 3> curl_y    = curl_from_gradient(y.spin_gradient);
    const double       curvature = curl_x * curl_y +
                             3. * scalar_product(x.spin_gradient, y.spin_gradient) -
                             trace(x.spin_gradient) * trace(y.spin_gradient);
    return 0.3 * (x.deviatoric_strain_rate * y.deviatoric_strain_rate) +
           c * (x.relative_spin * y.relative_spin) + 0.1 * a * a * curvature;
  }

  double omega_hat_squared(const double a, const RateMeasures &x, const double c)
  {
    return dissipation_form(a, x, x, c);
  }

  DissipationFeatures dissipation_features(const double a, const RateMeasures &x, const double c)
  {
    DissipationFeatures f;
    const double        diagonal = std::sqrt(0.3), off_diagonal = std::sqrt(0.6);
    const auto         &E = x.deviatoric_strain_rate;
    f[0]                  = diagonal * E[0][0];
    f[1]                  = diagonal * E[1][1];
    f[2]                  = diagonal * E[2][2];
    f[3]                  = off_diagonal * E[0][1];
    f[4]                  = off_diagonal * E[0][2];
    f[5]                  = off_diagonal * E[1][2];
    const double coupling = std::sqrt(c);
    for (unsigned int d = 0; d < 3; ++d)
      f[6 + d] = coupling * x.relative_spin[d];
    const double       length = std::sqrt(0.1) * a;
    const Tensor<1, 3> curl   = curl_from_gradient(x.spin_gradient);
    for (unsigned int d = 0; d < 3; ++d)
      f[9 + d] = length * curl[d];
    for (unsigned int i = 0; i < 3; ++i)
      for (unsigned int j = 0; j < 3; ++j)
        f[12 + 3 * i + j] = std::sqrt(3.) * length * x.spin_gradient[i][j];
    f[21] = length * trace(x.spin_gradient);
    return f;
  }

  template <int dim>
  Tensor<2, 3> embed_velocity_gradient(const Tensor<2, dim> &g)
  {
    Tensor<2, 3> embedded;
    for (unsigned int i = 0; i < dim; ++i)
      for (unsigned int j = 0; j < dim; ++j)
        embedded[i][j] = g[i][j];
    return embedded;
  }

  RateMeasures rate_measures(const Tensor<2, 3> &velocity_gradient,
                             const Tensor<1, 3> &spin,
                             const Tensor<2, 3> &spin_gradient)
  {
    RateMeasures                m;
    const SymmetricTensor<2, 3> strain_rate = symmetrize(velocity_gradient);
    m.deviatoric_strain_rate                = deviator(strain_rate);
    // 1/2 curl v from the skew part of the velocity gradient
    m.relative_spin = 0.5 * curl_from_gradient(velocity_gradient) - spin;
    m.spin_gradient = spin_gradient;
    return m;
  }

  double rms_contact_slip(const double        a,
                          const Tensor<2, 3> &L,
                          const Tensor<1, 3> &w,
                          const Tensor<2, 3> &G)
  {
    // Gauss-Legendre in cos(theta) times the trapezoidal rule in phi: exact
    // for the polynomial integrand (degree 6 in nu).
    const QGauss<1>    gauss(8);
    const unsigned int n_phi = 16;
    double             sum   = 0.;
    for (unsigned int q = 0; q < gauss.size(); ++q)
      {
        const double z  = 2. * gauss.point(q)[0] - 1.;
        const double s  = std::sqrt(1. - z * z);
        const double wq = gauss.weight(q); // weights sum to 1 on [0,1]
        for (unsigned int k = 0; k < n_phi; ++k)
          {
            const double phi = 2. * M_PI * k / n_phi;
            Tensor<1, 3> nu;
            nu[0]                                = s * std::cos(phi);
            nu[1]                                = s * std::sin(phi);
            nu[2]                                = z;
            const Tensor<1, 3> Lnu               = L * nu;
            const Tensor<1, 3> tangential_strain = Lnu - (nu * Lnu) * nu;
            const Tensor<1, 3> Gnu               = G * nu;
            const Tensor<1, 3> xi =
              2. * a *
              (tangential_strain - cross_product_3d(w, nu) - a * cross_product_3d(Gnu, nu));
            sum += wq / n_phi * (xi * xi);
          }
      }
    return std::sqrt(sum);
  }

  template Tensor<2, 3> embed_velocity_gradient<2>(const Tensor<2, 2> &);
  template Tensor<2, 3> embed_velocity_gradient<3>(const Tensor<2, 3> &);
} // namespace micropolar
