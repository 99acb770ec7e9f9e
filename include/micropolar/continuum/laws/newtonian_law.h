#pragma once

#include <micropolar/continuum/constitutive_law.h>

namespace micropolar
{
  /// The micropolar Newtonian law: constant chi (the verification law).
  class NewtonianLaw : public ConstitutiveLaw
  {
  public:
    explicit NewtonianLaw(double chi);
    LawResponse evaluate(const LawState &state) const override;
    bool        is_linear() const override { return true; }
    std::string name() const override { return "newtonian"; }
    void        report(Summary &summary) const override;

  private:
    double chi;
  };

  /// The registration of the Newtonian law (law_registry.cc lists it).
  LawDescription newtonian_law_description();
} // namespace micropolar
