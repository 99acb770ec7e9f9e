#include <micropolar/core/least_squares.h>

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>

namespace micropolar
{
  double LeastSquaresFit::standard_error(const unsigned int k) const
  {
    return std::sqrt(covariance.at(k).at(k));
  }

  LeastSquaresFit fit_least_squares(const std::vector<std::vector<double>> &design,
                                    const std::vector<double>              &y,
                                    const std::vector<double>              &standard_errors)
  {
    const std::size_t n = design.size();
    if (n == 0 || y.size() != n || (!standard_errors.empty() && standard_errors.size() != n))
      throw std::invalid_argument("least squares: the design, the data and the standard errors "
                                  "must have one row per datum");
    const std::size_t p = design[0].size();
    if (p == 0 || n < p)
      throw std::invalid_argument("least squares: fewer data than coefficients");
    Eigen::MatrixXd X(n, p);
    Eigen::VectorXd b(n);
    for (std::size_t i = 0; i < n; ++i)
      {
        if (design[i].size() != p)
          throw std::invalid_argument("least squares: rows of different lengths");
        const double w = standard_errors.empty() ? 1. : 1. / standard_errors[i];
        if (!(w > 0.) || !std::isfinite(w))
          throw std::invalid_argument("least squares: a standard error is not > 0");
        for (std::size_t k = 0; k < p; ++k)
          X(i, k) = w * design[i][k];
        b(i) = w * y[i];
      }
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(X);
    if (qr.rank() < static_cast<Eigen::Index>(p))
      throw std::invalid_argument("least squares: the design has rank below the number of "
                                  "coefficients");
    const Eigen::VectorXd c = qr.solve(b);

    LeastSquaresFit fit;
    fit.coefficients.assign(c.data(), c.data() + p);
    fit.residual_norm      = (X * c - b).norm();
    fit.degrees_of_freedom = n - p;
    // (X^T X)^-1 = P R^-1 R^-T P^T from the QR factors
    const Eigen::MatrixXd R =
      qr.matrixR().topLeftCorner(p, p).template triangularView<Eigen::Upper>();
    const Eigen::MatrixXd R_inverse = R.inverse();
    Eigen::MatrixXd       covariance =
      qr.colsPermutation() * (R_inverse * R_inverse.transpose()) * qr.colsPermutation().transpose();
    if (standard_errors.empty())
      covariance *= fit.degrees_of_freedom > 0
                      ? fit.residual_norm * fit.residual_norm / fit.degrees_of_freedom
                      : 0.;
    fit.covariance.assign(p, std::vector<double>(p));
    for (std::size_t i = 0; i < p; ++i)
      for (std::size_t k = 0; k < p; ++k)
        fit.covariance[i][k] = covariance(i, k);
    return fit;
  }

  LeastSquaresFit fit_line(const std::vector<double> &x,
                           const std::vector<double> &y,
                           const std::vector<double> &standard_errors)
  {
    std::vector<std::vector<double>> design;
    for (const double xi : x)
      design.push_back({1., xi});
    return fit_least_squares(design, y, standard_errors);
  }
} // namespace micropolar
