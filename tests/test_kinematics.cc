// Unit tests of the rate measures and omega_hat (model.md sections 2, 4.5).
#include <micropolar/continuum/kinematics.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace micropolar;

namespace
{
  struct RandomRates
  {
    std::mt19937                           engine{20261212};
    std::uniform_real_distribution<double> uniform{-1., 1.};

    Tensor<2, 3> matrix(const unsigned int dim)
    {
      Tensor<2, 3> m;
      for (unsigned int i = 0; i < dim; ++i)
        for (unsigned int j = 0; j < dim; ++j)
          m[i][j] = uniform(engine);
      return m;
    }
    Tensor<1, 3> vector()
    {
      Tensor<1, 3> v;
      for (unsigned int i = 0; i < 3; ++i)
        v[i] = uniform(engine);
      return v;
    }
  };
} // namespace

// (17)-(20): the rms tangential slip over contact directions is
// 2 sqrt(6)/3 a omega_hat for any velocity gradient, spin and spin gradient.
TEST(OmegaHat, DirectionAverageIdentity3D)
{
  RandomRates random;
  for (unsigned int trial = 0; trial < 50; ++trial)
    {
      const double       a = 0.05 + 0.5 * std::abs(random.uniform(random.engine));
      const Tensor<2, 3> L = random.matrix(3), G = random.matrix(3);
      const Tensor<1, 3> w         = random.vector();
      const double       omega_hat = std::sqrt(omega_hat_squared(a, rate_measures(L, w, G)));
      EXPECT_NEAR(rms_contact_slip(a, L, w, G),
                  2. * std::sqrt(6.) / 3. * a * omega_hat,
                  1e-12 * (1. + omega_hat));
    }
}

// Plane flow: v = (vx(x,y), vy(x,y), 0), w = omega e_z, grad omega in plane.
TEST(OmegaHat, DirectionAverageIdentity2D)
{
  RandomRates random;
  for (unsigned int trial = 0; trial < 50; ++trial)
    {
      const double a = 0.05 + 0.5 * std::abs(random.uniform(random.engine));
      Tensor<2, 2> grad_v;
      for (unsigned int i = 0; i < 2; ++i)
        for (unsigned int j = 0; j < 2; ++j)
          grad_v[i][j] = random.uniform(random.engine);
      const Tensor<2, 3> L = embed_velocity_gradient<2>(grad_v);
      Tensor<1, 3>       w;
      w[2] = random.uniform(random.engine);
      Tensor<2, 3> G;
      G[2][0]                = random.uniform(random.engine);
      G[2][1]                = random.uniform(random.engine);
      const double omega_hat = std::sqrt(omega_hat_squared(a, rate_measures(L, w, G)));
      EXPECT_NEAR(rms_contact_slip(a, L, w, G),
                  2. * std::sqrt(6.) / 3. * a * omega_hat,
                  1e-12 * (1. + omega_hat));

      // the plane-flow formula of model.md section 2
      const double E_E = [&]() {
        const double d = grad_v[0][0] + grad_v[1][1];
        double       s = 0.;
        for (unsigned int i = 0; i < 2; ++i)
          for (unsigned int j = 0; j < 2; ++j)
            s += std::pow(0.5 * (grad_v[i][j] + grad_v[j][i]), 2);
        return s - d * d / 3.;
      }();
      const double r = 0.5 * (grad_v[1][0] - grad_v[0][1]) - w[2];
      EXPECT_NEAR(omega_hat * omega_hat,
                  0.3 * E_E + r * r + 0.4 * a * a * (G[2][0] * G[2][0] + G[2][1] * G[2][1]),
                  1e-12);
    }
}

// (22): particles at rest with uniform rotation: omega_hat = |w|;
// (23): rotation constrained to the flow: omega_hat^2 = 3/10 E:E.
TEST(OmegaHat, SpecialCases)
{
  RandomRates        random;
  const Tensor<1, 3> w = random.vector();
  EXPECT_NEAR(
    omega_hat_squared(0.3, rate_measures(Tensor<2, 3>(), w, Tensor<2, 3>())), w * w, 1e-14);

  const Tensor<2, 3> L           = random.matrix(3);
  const Tensor<1, 3> constrained = 0.5 * curl_from_gradient(L);
  const RateMeasures m           = rate_measures(L, constrained, Tensor<2, 3>());
  EXPECT_NEAR(m.relative_spin.norm(), 0., 1e-15);
  EXPECT_NEAR(
    omega_hat_squared(0.3, m), 0.3 * (m.deviatoric_strain_rate * m.deviatoric_strain_rate), 1e-14);
  // E is traceless with the 3D trace, also in plane flow
  EXPECT_NEAR(trace(m.deviatoric_strain_rate), 0., 1e-14);
}

// The flattened features reproduce the bilinear form exactly.
TEST(OmegaHat, FeaturesReproduceTheDissipationForm)
{
  RandomRates random;
  for (unsigned int trial = 0; trial < 20; ++trial)
    {
      const double       a = 0.2, c = 0.7;
      const RateMeasures x  = rate_measures(random.matrix(3), random.vector(), random.matrix(3));
      const RateMeasures y  = rate_measures(random.matrix(3), random.vector(), random.matrix(3));
      const auto         fx = dissipation_features(a, x, c), fy = dissipation_features(a, y, c);
      double             dot = 0.;
      for (unsigned int k = 0; k < 21; ++k)
        dot += fx[k] * fy[k];
      dot -= fx[21] * fy[21];
      EXPECT_NEAR(dot, dissipation_form(a, x, y, c), 1e-13);
      EXPECT_NEAR(dissipation_form(a, x, y, c), dissipation_form(a, y, x, c), 1e-14);
    }
}
