#pragma once

#include <functional>
#include <vector>

namespace micropolar
{
  /**
   * The result of a linear least-squares fit y ~ X c: the coefficients, their
   * covariance matrix and the residual. With the standard errors of the data
   * given, the covariance is (X^T W X)^-1, W = diag(1/sigma^2) (the
   * propagated data errors); without them it is s^2 (X^T X)^-1 with the
   * residual variance s^2 = |r|^2/(n - p) (zero when n = p).
   */
  struct LeastSquaresFit
  {
    std::vector<double>              coefficients;
    std::vector<std::vector<double>> covariance;
    double                           residual_norm      = 0.; ///< |W^1/2 (y - X c)|
    unsigned int                     degrees_of_freedom = 0;  ///< n - p

    /// The standard error of coefficient @p k, sqrt(covariance[k][k]).
    double standard_error(unsigned int k) const;
  };

  /**
   * Solves the least-squares problem of the rows of @p design (n rows of p
   * columns) and the data @p y by a column-pivoting Householder QR (Eigen);
   * @p standard_errors (empty, or one per datum, > 0) weight the rows.
   * Throws std::invalid_argument for sizes that do not match, fewer data
   * than coefficients, or a design of lower rank than p.
   */
  LeastSquaresFit fit_least_squares(const std::vector<std::vector<double>> &design,
                                    const std::vector<double>              &y,
                                    const std::vector<double>              &standard_errors = {});

  /**
   * A model y = f(c, x) of coefficients c: returns f and writes df/dc_k
   * into @p gradient (sized like c).
   */
  using NonlinearModel =
    std::function<double(const std::vector<double> &c, double x, std::vector<double> &gradient)>;

  /**
   * Nonlinear least squares by Levenberg-Marquardt (Eigen): minimizes
   * sum_i ((y_i - f(c, x_i)) / sigma_i)^2 from @p initial, the weights as in
   * fit_least_squares. The covariance is that of the model linearized at
   * the minimum, (J^T W J)^-1 (times s^2 without standard errors).
   * Throws std::runtime_error if it does not converge in
   * @p max_iterations or meets a value that is not finite, and
   * std::invalid_argument for sizes that do not match or fewer data than
   * coefficients.
   */
  LeastSquaresFit fit_nonlinear_least_squares(const NonlinearModel      &model,
                                              const std::vector<double> &initial,
                                              const std::vector<double> &x,
                                              const std::vector<double> &y,
                                              const std::vector<double> &standard_errors = {},
                                              unsigned int               max_iterations  = 500);

  /// The straight line y = c0 + c1 x through the points (x, y).
  LeastSquaresFit fit_line(const std::vector<double> &x,
                           const std::vector<double> &y,
                           const std::vector<double> &standard_errors = {});
} // namespace micropolar
