// Unit tests of the constitutive laws: values, limits and the derivatives
// the Newton tangent is built from.
#include <deal.II/base/parameter_handler.h>

#include <micropolar/continuum/laws/frictional_law.h>
#include <micropolar/continuum/laws/newtonian_law.h>
#include <micropolar/core/input_error.h>
#include <micropolar/core/summary.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace micropolar;

namespace
{
  using Regularization = FrictionalLaw::Regularization;

  /// d chi/d(omega_hat^2) and d chi/dp by central differences.
  void expect_consistent_derivatives(const ConstitutiveLaw &law, const LawState &state)
  {
    const double h_s  = 1e-6 * std::max(state.omega_hat_squared, 1e-8);
    const double h_p  = 1e-6 * std::max(std::abs(state.pressure), 1e-8);
    LawState     plus = state, minus = state;
    plus.omega_hat_squared += h_s;
    minus.omega_hat_squared -= h_s;
    const double fd_s = (law.evaluate(plus).chi - law.evaluate(minus).chi) / (2. * h_s);
    plus = minus = state;
    plus.pressure += h_p;
    minus.pressure -= h_p;
    const double      fd_p     = (law.evaluate(plus).chi - law.evaluate(minus).chi) / (2. * h_p);
    const LawResponse response = law.evaluate(state);
    EXPECT_NEAR(response.d_chi_d_omega_hat_squared, fd_s, 1e-6 * std::abs(fd_s) + 1e-12);
    EXPECT_NEAR(response.d_chi_d_pressure, fd_p, 1e-6 * std::abs(fd_p) + 1e-12);
  }
} // namespace

TEST(FrictionalLaw, DerivativesMatchFiniteDifferences)
{
  for (const auto kind : {Regularization::bercovier_engelman, Regularization::papanastasiou})
    {
      const FrictionalLaw law(0.7, kind, 1e-2, 0., 1e300);
      for (const double omega_hat : {1e-3, 1e-2, 0.3, 5.})
        for (const double p : {0.1, 2.})
          {
            LawState state;
            state.omega_hat_squared = omega_hat * omega_hat;
            state.pressure          = p;
            expect_consistent_derivatives(law, state);
          }
    }
}

TEST(FrictionalLaw, PerfectlyPlasticLimit)
{
  // delta/omega_hat -> 0: chi -> sqrt(6) mu p / omega_hat, both regularizations
  for (const auto kind : {Regularization::bercovier_engelman, Regularization::papanastasiou})
    {
      const FrictionalLaw law(0.5, kind, 1e-6, 0., 1e300);
      LawState            state;
      state.omega_hat_squared = 0.04;
      state.pressure          = 3.;
      EXPECT_NEAR(law.evaluate(state).chi, std::sqrt(6.) * 0.5 * 3. / 0.2, 1e-4);
    }
  // at rest the regularized chi is finite: sqrt(6) mu p / delta
  const FrictionalLaw law(0.5, Regularization::bercovier_engelman, 1e-3, 0., 1e300);
  LawState            rest;
  rest.pressure = 2.;
  EXPECT_NEAR(law.evaluate(rest).chi, std::sqrt(6.) * 0.5 * 2. / 1e-3, 1e-9);
  const FrictionalLaw papanastasiou(0.5, Regularization::papanastasiou, 1e-3, 0., 1e300);
  EXPECT_NEAR(papanastasiou.evaluate(rest).chi, std::sqrt(6.) * 0.5 * 2. / 1e-3, 1e-9);
  EXPECT_EQ(papanastasiou.evaluate(rest).d_chi_d_omega_hat_squared, 0.);
}

TEST(FrictionalLaw, CohesionlessAndBounded)
{
  const FrictionalLaw law(0.7, Regularization::bercovier_engelman, 1e-2, 0.5, 100.);
  LawState            tension;
  tension.omega_hat_squared = 1.;
  tension.pressure          = -1.;
  EXPECT_EQ(law.evaluate(tension).chi, 0.5); // p_+ = 0, then the floor
  EXPECT_EQ(law.evaluate(tension).d_chi_d_pressure, 0.);
  LawState rest;
  rest.pressure = 10.;
  EXPECT_EQ(law.evaluate(rest).chi, 100.); // capped
  EXPECT_EQ(law.evaluate(rest).d_chi_d_omega_hat_squared, 0.);
}

TEST(Laws, CreatedByNameWithCheckedParameters)
{
  ParameterHandler prm;
  declare_law_parameters(prm);
  EXPECT_EQ(create_law("newtonian", prm)->name(), "newtonian");
  EXPECT_EQ(create_law("frictional", prm)->name(), "frictional");
  prm.enter_subsection("frictional");
  prm.set("delta", "0");
  prm.leave_subsection();
  try
    {
      create_law("frictional", prm);
      FAIL();
    }
  catch (const InputError &e)
    {
      EXPECT_NE(std::string(e.what()).find("material/frictional/delta"), std::string::npos);
    }
  EXPECT_THROW(create_law("coulomb", prm), InputError);
}

// Every registered law declares its parameters, is documented in the
// 'material/law' entry, is created by name from its defaults and reports
// itself; only the frictional law has an angle of repose and a plastic
// dissipation, and none of the slow-flow laws gives a constitutive pressure.
TEST(Laws, RegistryDescribesAndCreatesEveryLaw)
{
  ParameterHandler prm;
  declare_law_parameters(prm);
  const std::string documentation = law_documentation();
  ASSERT_EQ(law_names().size(), registered_laws().size());
  for (const auto &description : registered_laws())
    {
      EXPECT_NE(documentation.find(description.name + " ("), std::string::npos) << description.name;
      const auto law = create_law(description.name, prm);
      EXPECT_EQ(law->name(), description.name);
      EXPECT_FALSE(law->pressure_is_constitutive());
      Summary summary;
      law->report(summary);
    }
  const auto frictional = create_law("frictional", prm);
  ASSERT_TRUE(frictional->repose_angle_tangent().has_value());
  EXPECT_NEAR(*frictional->repose_angle_tangent(), 3. * std::sqrt(10.) / 10. * 0.7, 1e-15);
  EXPECT_FALSE(create_law("newtonian", prm)->repose_angle_tangent().has_value());
  LawState state;
  state.omega_hat_squared = 0.25;
  state.pressure          = 2.;
  EXPECT_NEAR(frictional->plastic_dissipation(state), std::sqrt(6.) * 0.7 * 2. * 0.5, 1e-14);
  EXPECT_EQ(create_law("newtonian", prm)->plastic_dissipation(state), 0.);
  // the law reports its regularization into summary.json
  Summary summary;
  frictional->report(summary);
  EXPECT_NE(summary.to_json().find("\"regularization\": \"bercovier-engelman\""),
            std::string::npos);
}
