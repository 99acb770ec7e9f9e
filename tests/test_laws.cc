// Unit tests of the constitutive laws: values, limits and the derivatives
// the Newton tangent is built from.
#include <deal.II/base/parameter_handler.h>

#include <micropolar/continuum/fast_flow_solutions.h>
#include <micropolar/continuum/laws/collisional_law.h>
#include <micropolar/continuum/laws/frictional_law.h>
#include <micropolar/continuum/laws/newtonian_law.h>
#include <micropolar/continuum/plane_shear_stability.h>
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
// dissipation, and only the collisional laws give a constitutive pressure.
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
      // only the collisional laws of the fast regime give their pressure
      EXPECT_EQ(law->pressure_is_constitutive(), description.name.rfind("collisional", 0) == 0)
        << description.name;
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

namespace
{
  CollisionalLaw collisional(const CollisionalLaw::Closure closure)
  {
    CollisionalLaw::Constants c;
    c.friction_coefficient = 0.5;
    c.partition_constant   = 1.3;
    c.close_packing        = 0.64;
    c.grain_density        = 1.;
    c.delta                = 1e-9;
    return CollisionalLaw(closure, c);
  }

  LawState collisional_state(const double omega_hat_squared,
                             const double density,
                             const double grain_radius,
                             const double fluctuation_energy = 0.)
  {
    LawState state;
    state.omega_hat_squared  = omega_hat_squared;
    state.density            = density;
    state.grain_radius       = grain_radius;
    state.fluctuation_energy = fluctuation_energy;
    return state;
  }

  /// Every derivative of chi and p by central differences (relative 1e-6).
  void expect_consistent_collisional_derivatives(const ConstitutiveLaw &law, const LawState &state)
  {
    const LawResponse r = law.evaluate(state);
    auto check = [&](double LawState::*input, const double exact_chi, const double exact_p) {
      const double h    = 1e-6 * std::max(std::abs(state.*input), 1e-8);
      LawState     plus = state, minus = state;
      plus.*input += h;
      minus.*input -= h;
      const LawResponse up = law.evaluate(plus), down = law.evaluate(minus);
      const double      fd_chi = (up.chi - down.chi) / (2. * h);
      const double      fd_p   = (up.pressure - down.pressure) / (2. * h);
      EXPECT_NEAR(exact_chi, fd_chi, 1e-6 * std::abs(fd_chi) + 1e-14);
      EXPECT_NEAR(exact_p, fd_p, 1e-6 * std::abs(fd_p) + 1e-14);
    };
    check(
      &LawState::omega_hat_squared, r.d_chi_d_omega_hat_squared, r.d_pressure_d_omega_hat_squared);
    check(&LawState::density, r.d_chi_d_density, r.d_pressure_d_density);
    check(&LawState::fluctuation_energy,
          r.d_chi_d_fluctuation_energy,
          r.d_pressure_d_fluctuation_energy);
  }
} // namespace

// model.md 4.3: simple shear du/dy = gamma_dot with r = 0, so omega_hat^2 =
// 3/20 gamma_dot^2 and sigma_yx = 3/10 chi E_xy = 3/20 chi gamma_dot. The
// local-equilibrium law gives sigma_yx = 3 sqrt(15)/200 C gamma_dot^2 and
// p = 3/50 T_e a^2 rho0 rho/(rho0 - rho) gamma_dot^2 (Bagnold: both
// quadratic in the rate) and sigma_yx/p = 3 sqrt(10)/10 mu a/r, over two
// decades of shear rates and three densities. The regularization (delta =
// 1e-9) changes chi by delta^2/(2 omega_hat^2) < 1e-14 relative.
TEST(CollisionalLaw, BagnoldScalingInSimpleShear)
{
  const auto   law = collisional(CollisionalLaw::Closure::local_equilibrium);
  const double mu = 0.5, t = 1.3, rho0 = 0.64, a = 0.01;
  for (const double rho : {0.1, 0.4, 0.6})
    {
      const double        crowding = rho0 * rho / (rho0 - rho);
      const double        c = 2. * std::sqrt(6.) / 5. * t * mu * a * a * std::cbrt(rho) * crowding;
      std::vector<double> log_rate, log_stress;
      for (const double rate : {0.1, 0.3, 1., 3., 10.})
        {
          LawState state;
          state.omega_hat_squared = 3. / 20. * rate * rate;
          state.density           = rho;
          state.grain_radius      = a;
          const LawResponse r     = law.evaluate(state);
          const double      shear = 3. / 20. * r.chi * rate;
          EXPECT_NEAR(shear, 3. * std::sqrt(15.) / 200. * c * rate * rate, 1e-13 * shear);
          EXPECT_NEAR(
            r.pressure, 3. / 50. * t * a * a * crowding * rate * rate, 1e-13 * r.pressure);
          EXPECT_NEAR(shear / r.pressure, 3. * std::sqrt(10.) / 10. * mu * std::cbrt(rho), 1e-12);
          EXPECT_NEAR(shear / r.pressure, law.stress_ratio(rho), 1e-12);
          log_rate.push_back(std::log(rate));
          log_stress.push_back(std::log(shear));
        }
      // the exponent of the rate: 2 to round-off
      for (std::size_t k = 1; k < log_rate.size(); ++k)
        EXPECT_NEAR(
          (log_stress[k] - log_stress[k - 1]) / (log_rate[k] - log_rate[k - 1]), 2., 1e-9);
    }
}

// The eps closure at eps = eps_eq = T_e a^2 omega_hat^2/5 is the local
// equilibrium law (the limit lambda -> infinity of model.md 3).
TEST(CollisionalLaw, FluctuationClosureAtEquilibriumIsLocalEquilibrium)
{
  const auto equilibrium = collisional(CollisionalLaw::Closure::local_equilibrium);
  const auto fluctuation = collisional(CollisionalLaw::Closure::fluctuation_energy);
  for (const double rho : {0.05, 0.3, 0.63})
    for (const double omega2 : {1e-4, 1., 25.})
      {
        LawState state           = collisional_state(omega2, rho, 0.02);
        state.fluctuation_energy = fluctuation.equilibrium_fluctuation_energy(state);
        const LawResponse e = equilibrium.evaluate(state), f = fluctuation.evaluate(state);
        EXPECT_NEAR(f.pressure, e.pressure, 1e-13 * e.pressure);
        EXPECT_NEAR(f.chi, e.chi, 1e-10 * e.chi);
      }
}

TEST(CollisionalLaw, DerivativesMatchFiniteDifferences)
{
  for (const auto closure :
       {CollisionalLaw::Closure::local_equilibrium, CollisionalLaw::Closure::fluctuation_energy})
    {
      const auto law = collisional(closure);
      for (const double rho : {0.05, 0.3, 0.6})
        for (const double omega2 : {1e-3, 0.7, 40.})
          {
            expect_consistent_collisional_derivatives(law,
                                                      collisional_state(omega2, rho, 0.03, 0.2));
          }
    }
}

// model.md 4.6: the steady fast chute has the uniform solid fraction at
// which the stress ratio is tan theta, phi = (10 tan theta/(3 sqrt(10) mu))^3.
TEST(CollisionalLaw, FastChuteDensityGivesTheSlope)
{
  const auto law = collisional(CollisionalLaw::Closure::local_equilibrium);
  for (const double theta_deg : {5., 10., 15.})
    {
      const double tan_theta = std::tan(theta_deg * M_PI / 180.);
      const double phi       = std::pow(10. * tan_theta / (3. * std::sqrt(10.) * 0.5), 3.);
      ASSERT_LT(phi, 0.64);
      EXPECT_NEAR(law.stress_ratio(phi), tan_theta, 1e-13);
    }
}

// At or beyond close packing, or with a negative fluctuation energy, the
// law has no state: a response that is not a number, which the assembly
// reports with its cell (and the step is cut), never a finite wrong value.
TEST(CollisionalLaw, NoStateAtClosePacking)
{
  for (const auto closure :
       {CollisionalLaw::Closure::local_equilibrium, CollisionalLaw::Closure::fluctuation_energy})
    {
      const auto law = collisional(closure);
      LawState   state;
      state.omega_hat_squared  = 1.;
      state.grain_radius       = 0.01;
      state.fluctuation_energy = 0.1;
      for (const double rho : {0.64, 0.7, -0.1, std::nan("")})
        {
          state.density = rho;
          EXPECT_FALSE(std::isfinite(law.evaluate(state).chi)) << rho;
          EXPECT_FALSE(std::isfinite(law.evaluate(state).pressure)) << rho;
        }
      state.density = 0.3;
      EXPECT_TRUE(std::isfinite(law.evaluate(state).pressure));
    }
  const auto law = collisional(CollisionalLaw::Closure::fluctuation_energy);
  LawState   state;
  state.density            = 0.3;
  state.grain_radius       = 0.01;
  state.fluctuation_energy = -1e-12;
  EXPECT_FALSE(std::isfinite(law.evaluate(state).pressure));
  state.fluctuation_energy = 0.; // no agitation: no pressure, no viscosity
  EXPECT_EQ(law.evaluate(state).pressure, 0.);
  EXPECT_EQ(law.evaluate(state).chi, 0.);
}

// The collisional laws are registered, read their constants, refuse a close
// packing denser than the grains, and (needing the density field of the fast
// regime) are refused by a slow-regime scene by name.
TEST(CollisionalLaw, RegisteredAndRefusedWithoutDensityField)
{
  ParameterHandler prm;
  prm.enter_subsection("material");
  declare_law_parameters(prm);
  prm.enter_subsection("collisional");
  prm.set("close packing density", "0.5");
  prm.set("grain density", "2");
  prm.leave_subsection();
  const auto law = create_law("collisional", prm);
  EXPECT_TRUE(law->pressure_is_constitutive());
  EXPECT_EQ(law->name(), "collisional");
  prm.enter_subsection("collisional-fluctuation");
  prm.set("close packing density", "3");
  prm.leave_subsection();
  try
    {
      create_law("collisional-fluctuation", prm);
      ADD_FAILURE() << "a close packing denser than the grains was accepted";
    }
  catch (const InputError &e)
    {
      EXPECT_NE(std::string(e.what()).find("close packing density"), std::string::npos);
    }
  prm.leave_subsection();
}

// model.md 4.4: the dilated layer. The formula and its inverse agree; the
// base has s = rho/(rho0 - rho) = 1/alpha; the mass is rho0 h0 (Simpson's
// rule over 0 < y < 1 + 60 alpha, the tail below e^-60); and the pressure
// of the local-equilibrium law at the layer's density and the imposed shear
// is in hydrostatic balance, dp/dy = -rho g cos theta (central differences).
TEST(FastFlowSolutions, DilatedLayerMassAndHydrostaticBalance)
{
  // alpha = 0.08: a layer that dilates visibly (the decay length alpha h0 is
  // 8000 central-difference steps, truncation error 3e-9 relative)
  const double t = 1.3, a = 0.5, rate = 2., g = 1., h0 = 1., theta = 0.3, rho0 = 0.64;
  const double alpha = DilatedLayer::alpha(t, a, rate, g, h0, theta);
  EXPECT_NEAR(alpha, 3. * t * a * a * rate * rate / (50. * g * h0 * std::cos(theta)), 1e-16);
  const DilatedLayer layer(alpha, rho0, h0);
  const double       base = layer.density(0.);
  EXPECT_NEAR(base / (rho0 - base), 1. / alpha, 1e-10 / alpha);
  for (const double y : {0.1, 0.5, 0.9, 1.0, 1.05})
    EXPECT_NEAR(layer.height(layer.density(y)), y, 1e-12);

  const unsigned int n   = 20000;
  const double       top = h0 * (1. + 60. * alpha), dy = top / n;
  double             mass = 0.;
  for (unsigned int k = 0; k <= n; ++k)
    mass += (k == 0 || k == n ? 1. : k % 2 == 1 ? 4. : 2.) * layer.density(k * dy);
  mass *= dy / 3.;
  EXPECT_NEAR(mass, rho0 * h0, 1e-9 * rho0 * h0);

  const auto law = collisional(CollisionalLaw::Closure::local_equilibrium);
  auto       p   = [&](const double y) {
    return law.evaluate(collisional_state(3. / 20. * rate * rate, layer.density(y), a)).pressure;
  };
  for (const double y : {0.2, 0.7, 1.0, 1.2})
    {
      const double step = 1e-5, dp = (p(y + step) - p(y - step)) / (2. * step);
      const double weight = layer.density(y) * g * std::cos(theta);
      EXPECT_NEAR(dp, -weight, 1e-7 * weight) << y;
    }
}

// The dilated layer under a lid at L (the fixed tall domain of
// prm/dilatation.prm): the mass under the lid is rho0 h0 (Simpson's rule,
// 20000 intervals: error 1e-12 relative), y(rho(y)) = y, the hydrostatic
// balance holds as without a lid, and as L grows the profile tends to the
// unbounded one (the shift of c is alpha e^u0 - 1 ~ exp(-(L/h0 - 1)/alpha)).
TEST(FastFlowSolutions, DilatedLayerUnderALidHoldsItsMass)
{
  const double       alpha = 0.5, rho0 = 0.64, h0 = 1., lid = 3.;
  const DilatedLayer layer(alpha, rho0, h0, lid);
  const unsigned int n    = 20000;
  const double       dy   = lid / n;
  double             mass = 0.;
  for (unsigned int k = 0; k <= n; ++k)
    mass += (k == 0 || k == n ? 1. : k % 2 == 1 ? 4. : 2.) * layer.density(k * dy);
  mass *= dy / 3.;
  EXPECT_NEAR(mass, rho0 * h0, 1e-10 * rho0 * h0);
  for (const double y : {0., 0.4, 1.3, 2.9})
    EXPECT_NEAR(layer.height(layer.density(y)), y, 1e-12);
  // the lid holds the weight of no layer above it: s(0) - s(L) = 1/alpha
  const auto s = [&](const double y) { return layer.density(y) / (rho0 - layer.density(y)); };
  EXPECT_NEAR(s(0.) - s(lid), 1. / alpha, 1e-10 / alpha);
  const DilatedLayer unbounded(alpha, rho0, h0), far(alpha, rho0, h0, 40.);
  EXPECT_GT(std::abs(layer.density(0.5) - unbounded.density(0.5)), 1e-3);
  EXPECT_NEAR(far.density(0.5), unbounded.density(0.5), 1e-14);
  EXPECT_THROW(DilatedLayer(alpha, rho0, h0, 0.9 * h0), std::domain_error);
}

// model.md 4.6: the steady fast chute. The local-equilibrium law at the
// chute's density and Bagnold shear rate gives its pressure, rho g cos
// theta (h - y), and the shear stress that carries the weight of the layer
// above, rho g sin theta (h - y) (the momentum balance along the slope);
// u' = gamma_dot, and eps_eq is linear in the depth below the surface.
TEST(FastFlowSolutions, FastChuteSatisfiesTheBalanceLaws)
{
  FastChute::Constants c;
  c.slope_angle          = 10. * M_PI / 180.;
  c.friction_coefficient = 0.5;
  c.partition_constant   = 1.3;
  c.grain_radius         = 0.01;
  c.close_packing        = 0.64;
  c.grain_density        = 1.;
  c.mass_per_area        = 0.3;
  const FastChute chute(c);
  EXPECT_NEAR(chute.density() * chute.depth(), c.mass_per_area, 1e-15);
  const auto   law = collisional(CollisionalLaw::Closure::local_equilibrium);
  const double h   = chute.depth();
  for (const double y : {0., 0.2 * h, 0.5 * h, 0.9 * h})
    {
      const double      rate = chute.shear_rate(y);
      const LawResponse r =
        law.evaluate(collisional_state(3. / 20. * rate * rate, chute.density(), c.grain_radius));
      const double shear = 3. / 20. * r.chi * rate;
      const double depth = h - y;
      EXPECT_NEAR(r.pressure, chute.pressure(y), 1e-12 * chute.pressure(y));
      EXPECT_NEAR(shear, chute.density() * std::sin(c.slope_angle) * depth, 1e-9 * shear);
      const double step = 1e-6 * h;
      EXPECT_NEAR((chute.velocity(y + step) - chute.velocity(y - (y > 0 ? step : 0.))) /
                    (y > 0 ? 2. * step : step),
                  rate,
                  1e-5 * rate);
      EXPECT_NEAR(chute.fluctuation_energy(y),
                  law.equilibrium_fluctuation_energy(
                    collisional_state(3. / 20. * rate * rate, chute.density(), c.grain_radius)),
                  1e-14);
    }
  c.slope_angle = 40. * M_PI / 180.; // would need phi > 1
  EXPECT_THROW(FastChute{c}, std::domain_error);
}

// The fast regime takes the density from the pressure: density_at_pressure
// inverts the law's p(rho) for both closures, from dilute to 1e-6 below
// close packing, and its derivatives match central differences.
TEST(CollisionalLaw, DensityAtPressureInvertsTheEquationOfState)
{
  for (const auto closure :
       {CollisionalLaw::Closure::local_equilibrium, CollisionalLaw::Closure::fluctuation_energy})
    {
      const CollisionalLaw law = collisional(closure);
      for (const double rho : {0.01, 0.3, 0.6, 0.64 * (1. - 1e-6)})
        {
          LawState state    = collisional_state(2.5, rho, 0.1, 0.02);
          state.pressure    = law.evaluate(state).pressure;
          const auto result = law.density_at_pressure(state);
          EXPECT_NEAR(result.density, rho, 1e-12 * rho) << rho;
          auto density_with = [&](double LawState::*entry, const double h) {
            LawState shifted = state;
            shifted.*entry += h;
            return law.density_at_pressure(shifted).density;
          };
          // h = 1e-3 of the entry: truncation h^2/6 = 2e-7 relative; near
          // close packing a smaller h loses the difference to round-off
          auto central = [&](double LawState::*entry) {
            const double h = 1e-3 * std::max(std::abs(state.*entry), 1e-3);
            return (density_with(entry, h) - density_with(entry, -h)) / (2. * h);
          };
          EXPECT_NEAR(result.d_density_d_pressure,
                      central(&LawState::pressure),
                      1e-6 * std::abs(result.d_density_d_pressure));
          if (closure == CollisionalLaw::Closure::local_equilibrium)
            EXPECT_NEAR(result.d_density_d_omega_hat_squared,
                        central(&LawState::omega_hat_squared),
                        1e-6 * std::abs(result.d_density_d_omega_hat_squared));
          else
            EXPECT_NEAR(result.d_density_d_fluctuation_energy,
                        central(&LawState::fluctuation_energy),
                        1e-6 * std::abs(result.d_density_d_fluctuation_energy));
        }
      // a negative pressure has no density
      LawState state = collisional_state(2.5, 0.3, 0.1, 0.02);
      state.pressure = -1e-3;
      EXPECT_TRUE(std::isnan(law.density_at_pressure(state).density));
    }
}

namespace
{
  /// The plane shear of benchmarks/fast_flow/couette_2d.prm: rho 0.3, gamma 10, a 0.05.
  PlaneShearState couette_shear(const double conductivity = 0.01, const double relaxation = 2.)
  {
    PlaneShearState s;
    s.density         = 0.3;
    s.shear_rate      = 10.;
    s.grain_radius    = 0.05;
    s.conductivity    = conductivity;
    s.relaxation_rate = relaxation;
    return s;
  }

  CollisionalLaw model_collisional(const CollisionalLaw::Closure closure)
  {
    CollisionalLaw::Constants c; // mu 0.5, T_e 1, rho0 0.64, rho_s 1
    c.delta = 1e-6;
    return CollisionalLaw(closure, c);
  }
} // namespace

// Hadamard's test of the local-equilibrium law in plane shear (doc/theory.md,
// "Well-posedness of the fast regime"): at fixed density the pressure grows
// with the shear rate (p ~ omega_hat^2), and through the mass balance this
// acts as a negative viscosity on waves at 45 degrees to the flow, whose
// growth rate then grows as |k|^2 without bound: the equations are
// ill-posed in two dimensions. Waves along y (a layer that varies in depth
// only, as the chutes) stay bounded.
TEST(PlaneShearStability, LocalEquilibriumLawIsIllPosedInPlaneShear)
{
  const auto law   = model_collisional(CollisionalLaw::Closure::local_equilibrium);
  const auto shear = couette_shear();
  const auto rows  = most_unstable_directions(law, shear, {1e3, 1e4, 1e5}, 360);
  for (unsigned int i = 0; i < rows.size(); ++i)
    {
      EXPECT_GT(rows[i].growth.rate, 0.);
      EXPECT_NEAR(rows[i].angle, 45., 1.);
      // |k|^2 to 1 %: the O(gamma) terms are 1e-3 of the rate at |k| = 1e3
      if (i > 0)
        {
          EXPECT_NEAR(rows[i].growth.rate / rows[i - 1].growth.rate, 100., 1.);
        }
    }
  // along y: a decay rate that tends to a constant
  const double along_y_4 = plane_shear_growth_rate(law, shear, 0., 1e4).rate;
  const double along_y_5 = plane_shear_growth_rate(law, shear, 0., 1e5).rate;
  EXPECT_LT(along_y_5, 0.);
  EXPECT_NEAR(along_y_5, along_y_4, 0.01 * std::abs(along_y_4));
}

// The law with fluctuation energy has no pressure that follows the shear
// rate at once: eps relaxes to eps_eq at the finite rate lambda and is
// conducted, so short waves see the pressure of the base state and decay.
// Its growth rate is bounded (the problem is well-posed); it tends to a
// decay rate at large |k|.
TEST(PlaneShearStability, FluctuationEnergyLawIsWellPosedInPlaneShear)
{
  const auto law  = model_collisional(CollisionalLaw::Closure::fluctuation_energy);
  const auto rows = most_unstable_directions(law, couette_shear(), {1e3, 1e4, 1e5}, 360);
  for (const auto &row : rows)
    EXPECT_LT(row.growth.rate, 0.);
  EXPECT_NEAR(rows[2].growth.rate, rows[1].growth.rate, 0.01 * std::abs(rows[1].growth.rate));
}

// As lambda grows, the fluctuation-energy law tends to local equilibrium
// (model.md 3) in the linearized equations too: at |k| = 100 and 45
// degrees, with lambda = 1e8 and no conduction, the growth rate of the
// fluctuation-energy law is the local-equilibrium one within 1e-5 (the
// relaxation's correction is of order rate / lambda = 1e-7). Conduction
// and relaxation bound the ill-posed range: with lambda = 1e4 the waves of
// |k| = 1e3 still grow, those of |k| = 1e5 decay.
TEST(PlaneShearStability, FluctuationEnergyTendsToLocalEquilibriumAsRelaxationGrows)
{
  const auto   equilibrium = model_collisional(CollisionalLaw::Closure::local_equilibrium);
  const auto   fluctuation = model_collisional(CollisionalLaw::Closure::fluctuation_energy);
  const double k           = 100. / std::sqrt(2.);
  const double target      = plane_shear_growth_rate(equilibrium, couette_shear(), k, k).rate;
  const double stiff = plane_shear_growth_rate(fluctuation, couette_shear(0., 1e8), k, k).rate;
  EXPECT_GT(target, 10.);
  EXPECT_NEAR(stiff, target, 1e-5 * target);
  const auto rows =
    most_unstable_directions(fluctuation, couette_shear(0.01, 1e4), {1e3, 1e5}, 360);
  EXPECT_GT(rows[0].growth.rate, 100.);
  EXPECT_LT(rows[1].growth.rate, 0.);
}
