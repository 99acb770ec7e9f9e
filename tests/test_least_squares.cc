// The least-squares fits of core (Eigen's column-pivoting QR): exact data
// are fitted exactly, the covariance is the textbook one, bad designs are
// refused.
#include <micropolar/core/least_squares.h>

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

using namespace micropolar;

TEST(LeastSquares, LineThroughExactDataAndItsCovariance)
{
  const std::vector<double> x = {-1., 0., 0.5, 2., 3.};
  std::vector<double>       y;
  for (const double xi : x)
    y.push_back(1.5 - 2.25 * xi);
  const LeastSquaresFit exact = fit_line(x, y);
  EXPECT_NEAR(exact.coefficients[0], 1.5, 1e-14);
  EXPECT_NEAR(exact.coefficients[1], -2.25, 1e-14);
  EXPECT_LT(exact.residual_norm, 1e-13);
  EXPECT_LT(exact.standard_error(1), 1e-13);

  // with the data's standard error sigma given, var(slope) = sigma^2 / Sxx
  // and var(intercept) = sigma^2 (1/n + xbar^2/Sxx), whatever the data
  const double        sigma = 0.1;
  std::vector<double> noisy = y;
  noisy[1] += 0.05, noisy[3] -= 0.08;
  const LeastSquaresFit fit  = fit_line(x, noisy, std::vector<double>(x.size(), sigma));
  double                mean = 0., sxx = 0.;
  for (const double xi : x)
    mean += xi / x.size();
  for (const double xi : x)
    sxx += (xi - mean) * (xi - mean);
  EXPECT_NEAR(fit.covariance[1][1], sigma * sigma / sxx, 1e-15);
  EXPECT_NEAR(fit.covariance[0][0], sigma * sigma * (1. / x.size() + mean * mean / sxx), 1e-15);
  EXPECT_NEAR(fit.covariance[0][1], -sigma * sigma * mean / sxx, 1e-15);
  EXPECT_EQ(fit.degrees_of_freedom, 3u);
}

TEST(LeastSquares, QuadraticModelAndRefusedDesigns)
{
  std::vector<std::vector<double>> design;
  std::vector<double>              y;
  for (const double t : {0., 1., 2., 3.})
    {
      design.push_back({1., t, t * t});
      y.push_back(2. - t + 0.5 * t * t);
    }
  const LeastSquaresFit fit = fit_least_squares(design, y);
  EXPECT_NEAR(fit.coefficients[2], 0.5, 1e-13);
  EXPECT_THROW(fit_least_squares({{1., 2.}, {2., 4.}, {3., 6.}}, {1., 2., 3.}),
               std::invalid_argument); // rank 1
  EXPECT_THROW(fit_line({1.}, {1.}), std::invalid_argument);
  EXPECT_THROW(fit_line({1., 2.}, {1.}), std::invalid_argument);
  EXPECT_THROW(fit_line({1., 2.}, {1., 2.}, {0.1, 0.}), std::invalid_argument);
}

namespace
{
  /// mu(I) = mu_s + (mu_2 - mu_s) / (1 + I_0 / I), c = (mu_s, mu_2, I_0).
  double mu_of_i(const std::vector<double> &c, const double I, std::vector<double> &gradient)
  {
    const double f = I / (I + c[2]);
    gradient       = {1. - f, f, -(c[1] - c[0]) * I / ((I + c[2]) * (I + c[2]))};
    return c[0] + (c[1] - c[0]) * f;
  }
} // namespace

// Levenberg-Marquardt recovers the constants of exact mu(I) data from a
// poor start, and on a model that is linear in its coefficients it gives
// the coefficients and covariance of the linear solver (to round-off).
TEST(LeastSquares, NonlinearFitRecoversMuOfIAndMatchesTheLinearFit)
{
  const std::vector<double> I = {0.01, 0.02, 0.05, 0.1, 0.2, 0.4, 0.8};
  std::vector<double>       mu, gradient(3);
  for (const double i : I)
    mu.push_back(mu_of_i({0.38, 0.64, 0.28}, i, gradient));
  const LeastSquaresFit fit = fit_nonlinear_least_squares(mu_of_i, {0.2, 1.0, 0.05}, I, mu);
  EXPECT_NEAR(fit.coefficients[0], 0.38, 1e-9);
  EXPECT_NEAR(fit.coefficients[1], 0.64, 1e-9);
  EXPECT_NEAR(fit.coefficients[2], 0.28, 1e-9);
  EXPECT_LT(fit.residual_norm, 1e-10);

  const std::vector<double> x = {0., 1., 2., 3., 5.}, y = {1.1, 2.9, 5.2, 6.8, 11.3},
                            errors = {0.1, 0.2, 0.1, 0.3, 0.2};
  const auto line = [](const std::vector<double> &c, const double x, std::vector<double> &g) {
    g = {1., x};
    return c[0] + c[1] * x;
  };
  const LeastSquaresFit nonlinear = fit_nonlinear_least_squares(line, {0., 0.}, x, y, errors);
  const LeastSquaresFit linear    = fit_line(x, y, errors);
  for (unsigned int k = 0; k < 2; ++k)
    {
      EXPECT_NEAR(nonlinear.coefficients[k], linear.coefficients[k], 1e-10);
      for (unsigned int l = 0; l < 2; ++l)
        EXPECT_NEAR(nonlinear.covariance[k][l], linear.covariance[k][l], 1e-12);
    }
  EXPECT_NEAR(nonlinear.residual_norm, linear.residual_norm, 1e-10);
  // two coefficients of one datum are refused
  EXPECT_THROW(fit_nonlinear_least_squares(line, {0., 0.}, {1.}, {1.}), std::invalid_argument);
}
