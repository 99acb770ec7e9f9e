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
