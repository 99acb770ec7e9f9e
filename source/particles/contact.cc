#include <micropolar/particles/contact.h>

#include <cmath>
#include <limits>

namespace micropolar::particles
{
  double ContactLaw::contact_time(const double reduced_mass) const
  {
    const double w2 = normal_stiffness / reduced_mass - 0.25 * normal_damping * normal_damping;
    return w2 > 0. ? M_PI / std::sqrt(w2) : std::numeric_limits<double>::infinity();
  }

  double ContactLaw::restitution(const double reduced_mass) const
  {
    return std::exp(-0.5 * normal_damping * contact_time(reduced_mass));
  }

} // namespace micropolar::particles
