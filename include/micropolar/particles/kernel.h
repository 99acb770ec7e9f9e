#pragma once

#include <string>
#include <vector>

namespace micropolar::particles
{
  /**
   * A smoothing kernel W(r) of compact support (cut-off radius h) in dim
   * dimensions, normalised so that its integral over the plane or space is
   * one, with F(r) = -W'(r)/r >= 0, the form in which SDPD uses its
   * gradient: grad W(r_ij) = -r_ij F(r_ij).
   */
  /// The kernels of the particle module.
  enum class KernelType
  {
    lucy,       ///< W = C (1 + 3q)(1 - q)^3, q = r/h
    wendland_c2 ///< W = C (1 - q)^4 (1 + 4q)
  };

  template <int dim>
  class Kernel
  {
  public:
    using Type = KernelType;

    Kernel(Type type, double cutoff);

    double value(const double r) const
    {
      const double q = r / h;
      if (q >= 1.)
        return 0.;
      const double s = 1. - q;
      if (kind == Type::lucy)
        return normalisation * (1. + 3. * q) * s * s * s;
      return normalisation * s * s * s * s * (1. + 4. * q);
    }

    /// -W'(r)/r: positive inside the support, zero outside. Lucy: dW/dq =
    /// -12 C q (1-q)^2; Wendland C2: dW/dq = -20 C q (1-q)^3.
    double gradient_factor(const double r) const
    {
      const double q = r / h;
      if (q >= 1.)
        return 0.;
      const double s = 1. - q;
      if (kind == Type::lucy)
        return 12. * normalisation * s * s / (h * h);
      return 20. * normalisation * s * s * s / (h * h);
    }

    double cutoff() const { return h; }

    Type type() const { return kind; }

    /// "lucy", "wendland"
    static Type        type_from_name(const std::string &name);
    static std::string name(Type type);

  private:
    Type   kind;
    double h, normalisation;
  };
} // namespace micropolar::particles
