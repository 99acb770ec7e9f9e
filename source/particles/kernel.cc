#include <micropolar/core/input_error.h>
#include <micropolar/particles/kernel.h>

#include <cmath>

namespace micropolar::particles
{
  namespace
  {
    constexpr double pi = 3.14159265358979323846;
  }

  template <int dim>
  Kernel<dim>::Kernel(const Type type, const double cutoff)
      : kind(type)
      , h(cutoff)
  {
    // integral of W over the plane (2 pi r dr) or space (4 pi r^2 dr) = 1
    if (type == Type::lucy)
      normalisation = dim == 2 ? 5. / (pi * h * h) : 105. / (16. * pi * h * h * h);
    else
      normalisation = dim == 2 ? 7. / (pi * h * h) : 21. / (2. * pi * h * h * h);
  }

  template <int dim>
  typename Kernel<dim>::Type Kernel<dim>::type_from_name(const std::string &name)
  {
    if (name == "lucy")
      return Type::lucy;
    if (name == "wendland")
      return Type::wendland_c2;
    throw InputError("particles/kernel", name, "lucy, wendland");
  }

  template <int dim>
  std::string Kernel<dim>::name(const Type type)
  {
    return type == Type::lucy ? "lucy" : "wendland";
  }

  template class Kernel<2>;
  template class Kernel<3>;
} // namespace micropolar::particles
