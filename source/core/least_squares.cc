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

  LeastSquaresFit fit_nonlinear_least_squares(const NonlinearModel      &model,
                                              const std::vector<double> &initial,
                                              const std::vector<double> &x,
                                              const std::vector<double> &y,
                                              const std::vector<double> &standard_errors,
                                              const unsigned int         max_iterations)
  {
    const std::size_t n = x.size(), p = initial.size();
    if (y.size() != n || (!standard_errors.empty() && standard_errors.size() != n))
      throw std::invalid_argument("nonlinear least squares: the abscissae, the data and the "
                                  "standard errors must have one entry per datum");
    if (p == 0 || n < p)
      throw std::invalid_argument("nonlinear least squares: fewer data than coefficients");
    std::vector<double> weight(n, 1.);
    for (std::size_t i = 0; i < n && !standard_errors.empty(); ++i)
      {
        weight[i] = 1. / standard_errors[i];
        if (!(weight[i] > 0.) || !std::isfinite(weight[i]))
          throw std::invalid_argument("nonlinear least squares: a standard error is not > 0");
      }
    // the weighted residual r_i = w_i (y_i - f_i) and Jacobian J_ik = w_i df_i/dc_k at c
    std::vector<double> gradient(p);
    const auto evaluate = [&](const Eigen::VectorXd &c, Eigen::VectorXd &r, Eigen::MatrixXd *J) {
      const std::vector<double> coefficients(c.data(), c.data() + p);
      for (std::size_t i = 0; i < n; ++i)
        {
          const double f = model(coefficients, x[i], gradient);
          r(i)           = weight[i] * (y[i] - f);
          if (J)
            for (std::size_t k = 0; k < p; ++k)
              (*J)(i, k) = weight[i] * gradient[k];
        }
      return r.squaredNorm();
    };
    Eigen::VectorXd c = Eigen::Map<const Eigen::VectorXd>(initial.data(), p);
    Eigen::VectorXd r(n), trial_r(n);
    Eigen::MatrixXd J(n, p);
    double          cost = evaluate(c, r, &J);
    if (!std::isfinite(cost))
      throw std::runtime_error("nonlinear least squares: the model is not finite at the initial "
                               "coefficients");
    double lambda    = 1e-3;
    bool   converged = false;
    for (unsigned int iteration = 0; iteration < max_iterations && !converged; ++iteration)
      {
        const Eigen::MatrixXd A      = J.transpose() * J;
        const Eigen::VectorXd g      = J.transpose() * r;
        Eigen::MatrixXd       damped = A;
        damped.diagonal() += lambda * A.diagonal().cwiseMax(1e-300);
        const Eigen::VectorXd step       = damped.ldlt().solve(g);
        const Eigen::VectorXd trial      = c + step;
        const double          trial_cost = evaluate(trial, trial_r, nullptr);
        if (std::isfinite(trial_cost) && trial_cost <= cost)
          {
            const double decrease = cost - trial_cost;
            c                     = trial;
            cost                  = evaluate(c, r, &J);
            lambda                = std::max(lambda / 3., 1e-12);
            converged = step.norm() <= 1e-12 * (c.norm() + 1e-12) || decrease <= 1e-15 * cost;
          }
        else
          {
            lambda *= 4.;
            if (lambda > 1e16)
              converged = true; // no step decreases the cost: a minimum to round-off
          }
      }
    if (!converged)
      throw std::runtime_error("nonlinear least squares: no convergence in " +
                               std::to_string(max_iterations) + " iterations");

    LeastSquaresFit fit;
    fit.coefficients.assign(c.data(), c.data() + p);
    fit.residual_norm                   = std::sqrt(cost);
    fit.degrees_of_freedom              = n - p;
    const Eigen::MatrixXd             A = J.transpose() * J;
    Eigen::FullPivLU<Eigen::MatrixXd> lu(A);
    if (lu.rank() < static_cast<Eigen::Index>(p))
      throw std::runtime_error("nonlinear least squares: the coefficients are not determined by "
                               "the data (the Jacobian has rank below the number of coefficients)");
    Eigen::MatrixXd covariance = lu.inverse();
    if (standard_errors.empty())
      covariance *= fit.degrees_of_freedom > 0 ? cost / fit.degrees_of_freedom : 0.;
    fit.covariance.assign(p, std::vector<double>(p));
    for (std::size_t i = 0; i < p; ++i)
      for (std::size_t k = 0; k < p; ++k)
        fit.covariance[i][k] = covariance(i, k);
    return fit;
  }
} // namespace micropolar
