// The rate-dependent laws of model.md 3b. The mu(I) law of dry grains in
// Kanatani's structure (material/law = inertial): its stress ratio in simple shear against
// mu_s + (mu_2 - mu_s)/(1 + I_0/I) through the solver's own kinematics, its
// derivatives (the Newton tangent) against finite differences, a Couette
// cell solved by the continuum at three inertial numbers, and the steady
// chute against the exact Bagnold profile of uniform I, with the error set
// by the couple-stress length a/h (second order in the velocity).
#include <deal.II/base/tensor.h>

#include <micropolar/continuum/kinematics.h>
#include <micropolar/continuum/laws/inertial_law.h>
#include <micropolar/continuum/laws/viscous_law.h>

#include <gtest/gtest.h>

#include "test_support.h"

#include <cmath>
#include <optional>

using namespace micropolar;
using micropolar::testing::column;
using micropolar::testing::last_profile;
using micropolar::testing::read_profile;
using micropolar::testing::run_scene;
using micropolar::testing::str;

namespace
{
  InertialLaw::Constants glass_beads(const double delta)
  {
    InertialLaw::Constants k;
    k.static_friction                        = 0.38;
    k.limiting_friction                      = 0.64;
    k.reference_inertial_number              = 0.28;
    k.grain_density                          = 2.5;
    k.dilatancy                              = true;
    k.solid_fraction_at_rest                 = 0.6;
    k.solid_fraction_at_unit_inertial_number = 0.3;
    k.delta                                  = delta;
    return k;
  }

  /// The law's state in simple shear du/dy = rate with the spin at half the
  /// vorticity (R = 0), through the kinematics the assembly uses.
  LawState simple_shear(const double rate, const double pressure, const double a)
  {
    Tensor<2, 3> grad_v;
    grad_v[0][1] = rate;
    Tensor<1, 3> spin;
    spin[2]              = -0.5 * rate;
    const RateMeasures m = rate_measures(grad_v, spin, Tensor<2, 3>());
    LawState           state;
    state.omega_hat_squared = omega_hat_squared(a, m);
    state.pressure          = pressure;
    state.grain_radius      = a;
    return state;
  }

  /// A law's response at a state and central differences of its chi and
  /// density in omega_hat^2 and p, with relative steps 1e-4.
  struct CentralDifferences
  {
    LawResponse exact;
    double      hs = 0., hp = 0.; ///< the steps in omega_hat^2 and p
    double      chi_s = 0., chi_p = 0., density_s = 0., density_p = 0.;
  };

  CentralDifferences central_differences(const ConstitutiveLaw &law, const LawState &state)
  {
    CentralDifferences d;
    d.exact     = law.evaluate(state);
    d.hs        = 1e-4 * state.omega_hat_squared;
    d.hp        = 1e-4 * state.pressure;
    LawState up = state, down = state;
    up.omega_hat_squared += d.hs;
    down.omega_hat_squared -= d.hs;
    const LawResponse rs_up = law.evaluate(up), rs_down = law.evaluate(down);
    up = down = state;
    up.pressure += d.hp;
    down.pressure -= d.hp;
    const LawResponse rp_up = law.evaluate(up), rp_down = law.evaluate(down);
    d.chi_s     = (rs_up.chi - rs_down.chi) / (2. * d.hs);
    d.chi_p     = (rp_up.chi - rp_down.chi) / (2. * d.hp);
    d.density_s = (rs_up.density - rs_down.density) / (2. * d.hs);
    d.density_p = (rp_up.density - rp_down.density) / (2. * d.hp);
    return d;
  }

  /// A difference quotient @p fd against the derivative @p exact: 1e-6
  /// relative plus 1e-12, plus 4 eps v / h, the round-off of a central
  /// difference quotient of a value v over a step h (a few ulps of each
  /// evaluation), where @p value and @p step are given.
  void expect_near_difference(const double fd,
                              const double exact,
                              const char  *what,
                              const double value = 0.,
                              const double step  = 1.)
  {
    EXPECT_NEAR(fd, exact, 1e-6 * std::abs(exact) + 1e-12 + 9e-16 * value / step) << what;
  }

  // the steady chute of prm/chute_inertial.prm: uniform I at tan theta
  constexpr double theta = 24. * M_PI / 180.;
  double           chute_inertial_number()
  {
    const double t = std::tan(theta);
    return 0.28 * (t - 0.38) / (0.64 - t);
  }

  std::string chute_constants(const double d)
  {
    return "g=1, theta_deg=24, pi=3.141592653589793, d=" + str(d) +
           ", mus=0.38, mu2=0.64, I0=0.28, phimax=0.6, phimin=0.3, rhos=1";
  }
} // namespace

// The shear stress of the law, chi (3/10 E_xy - 1/2 r_z) with r = 0, over p
// is mu_eff(I) at I = 2a gamma_dot / sqrt(p / rho_s): this checks the two
// factors of model.md 3b (m = sqrt(10)/3 mu_eff, gamma_dot = sqrt(20/3)
// omega_hat) against the kinematics. Error budget: delta = 1e-9 shifts
// omega_hat by delta^2 / (2 omega_hat^2) < 1e-12 relative here.
TEST(InertialLaw, StressRatioOfSimpleShearIsMuOfI)
{
  const InertialLaw law(glass_beads(1e-9));
  const double      a = 0.05, p = 2., rho_s = 2.5;
  for (const double I : {1e-3, 1e-2, 0.1, 0.5, 1., 10.})
    {
      const double   rate  = I * std::sqrt(p / rho_s) / (2. * a);
      const LawState state = simple_shear(rate, p, a);
      EXPECT_NEAR(law.inertial_number(state), I, 1e-9 * I);
      const double shear_stress = law.evaluate(state).chi * 0.3 * 0.5 * rate;
      EXPECT_NEAR(shear_stress / p, law.stress_ratio(I), 1e-9) << "I = " << I;
      EXPECT_NEAR(law.evaluate(state).density, rho_s * law.solid_fraction(I), 1e-9) << I;
    }
  EXPECT_NEAR(law.stress_ratio(0.), 0.38, 1e-15);
  EXPECT_NEAR(law.stress_ratio(0.28), 0.5 * (0.38 + 0.64), 1e-15);
  EXPECT_NEAR(law.stress_ratio(1e12), 0.64, 1e-10);
  EXPECT_EQ(*law.repose_angle_tangent(), 0.38);
  // no tension: chi and its derivatives vanish at p <= 0, the density is rho_s phi_min
  const LawResponse tension = law.evaluate(simple_shear(1., -1., a));
  EXPECT_EQ(tension.chi, 0.);
  EXPECT_EQ(tension.d_chi_d_pressure, 0.);
  EXPECT_NEAR(tension.density, rho_s * 0.3, 1e-15);
}

// The derivatives the Newton tangent uses, against central differences,
// at rates and pressures spanning slow (I = 1e-3), dense and collisional
// (I > 1: phi = phi_min, no density derivative) states. Budget: central
// differences with relative step 1e-4 are exact to about 1e-8 relative
// (truncation) and 1e-7 (round-off of rho ~ 1 over a step of 1e-11).
TEST(InertialLaw, DerivativesMatchFiniteDifferences)
{
  for (const double alpha : {1., 0.7, 1.6}) // linear, and the power form bent both ways
    {
      InertialLaw::Constants constants = glass_beads(1e-3);
      constants.dilatancy_exponent     = alpha;
      const InertialLaw law(constants);
      const double      a = 0.05;
      for (const double rate : {1e-3, 0.05, 1., 20.})
        for (const double p : {0.01, 1., 50.})
          {
            const LawState           state = simple_shear(rate, p, a);
            const CentralDifferences d     = central_differences(law, state);
            const LawResponse       &r     = d.exact;
            SCOPED_TRACE("alpha " + str(alpha) + ", rate " + str(rate) + ", p " + str(p));
            expect_near_difference(d.chi_s, r.d_chi_d_omega_hat_squared, "dchi/ds");
            expect_near_difference(d.chi_p, r.d_chi_d_pressure, "dchi/dp");
            if (law.inertial_number(state) < 0.99 || law.inertial_number(state) > 1.01)
              {
                // the round-off term: at I ~ 4e-4 with alpha = 1.6, rho =
                // 1.5 changes by 3e-11 over the step
                expect_near_difference(
                  d.density_s, r.d_density_d_omega_hat_squared, "drho/ds", r.density, d.hs);
                expect_near_difference(d.density_p, r.d_density_d_pressure, "drho/dp");
              }
          }
    }
}

// prm/inertial_couette.prm solved by the continuum (Newton from a curved
// profile without spin) at lid speeds giving I = 0.01, 0.1 and 0.5: the
// volume means of shear stress and pressure give mu_eff(I), the mass gives
// rho_s phi(I). Budget: delta = 1e-4 against omega_hat^2 = 0.15 U^2 shifts
// the stress ratio by at most delta^2 / (0.3 U^2) = 3.3e-6 relative at
// U = 0.1; the uniform state is exact in the discrete spaces.
TEST(InertialCouette, StressRatioAndSolidFractionAtThreeInertialNumbers)
{
  const InertialLaw law(glass_beads(1e-4));
  for (const double U : {0.1, 1., 5.})
    {
      const double  I    = 2. * 0.05 * U; // p0 = rho_s = 1
      int           code = -1;
      const Summary s =
        run_scene("prm/inertial_couette.prm",
                  "inertial_couette_" + str(U),
                  {{"loads/function constants", "shear_rate=" + str(U) + ", pressure=1"}},
                  MPI_COMM_WORLD,
                  &code);
      ASSERT_EQ(code, micropolar::exit_success);
      const double ratio = s.measure("mean_shear_stress") / s.measure("mean_pressure");
      EXPECT_NEAR(s.measure("mean_pressure"), 1., 1e-12);
      EXPECT_NEAR(s.measure("mean_shear_rate"), U, 1e-10 * U);
      EXPECT_NEAR(ratio, law.stress_ratio(I), 1e-5 * law.stress_ratio(I)) << "I = " << I;
      // the cell's area is 0.125
      EXPECT_NEAR(s.measure("mass") / 0.125, 1. * law.solid_fraction(I), 1e-6) << "I = " << I;
      EXPECT_LE(s.measure("nonlinear_iterations"), 12.);
    }
}

// The Newton tangent of the whole weak form with the dilatant density
// (body force and inertia depend on I through rho_s phi(I)): the assembled
// Jacobian against a central difference of the residual, on the Couette
// cell and in the first steps of the chute from rest (linear, and the
// power form with alpha = 1.4).
TEST(InertialLaw, AssembledTangentIsExact)
{
  for (const auto &[file, changes] :
       std::vector<std::pair<std::string, std::map<std::string, std::string>>>{
         {"prm/inertial_couette.prm", {}},
         {"prm/chute_inertial.prm",
          {{"time stepping/end time", "1"}, {"output/vtu", "false"}, {"output/profile", ""}}},
         {"prm/chute_inertial.prm",
          {{"time stepping/end time", "1"},
           {"output/vtu", "false"},
           {"output/profile", ""},
           {"material/inertial/dilatancy", "power"},
           {"material/inertial/dilatancy exponent", "1.4"}}}})
    {
      auto with_check                               = changes;
      with_check["nonlinear solver/check jacobian"] = "true";
      int           code                            = -1;
      const Summary s                               = run_scene(file,
                                  "inertial_jacobian_" + std::to_string(file.size()) + "_" +
                                    std::to_string(changes.size()),
                                  with_check,
                                  MPI_COMM_WORLD,
                                  &code);
      ASSERT_EQ(code, micropolar::exit_success) << file;
      EXPECT_LT(s.measure("jacobian_relative_difference"), 1e-6) << file;
    }
}

namespace
{
  /// Boyer et al.'s (2011) constants, eta_f = 0.1, particles twice as dense as the fluid.
  ViscousLaw::Constants boyer_suspension(const double delta)
  {
    ViscousLaw::Constants k;
    k.static_friction          = 0.32;
    k.limiting_friction        = 0.7;
    k.reference_viscous_number = 0.005;
    k.critical_solid_fraction  = 0.585;
    k.fluid_viscosity          = 0.1;
    k.fluid_density            = 1.;
    k.particle_density         = 2.;
    k.delta                    = delta;
    return k;
  }
} // namespace

// The mu(J) law of dense suspensions (material/law = viscous, model.md 3b):
// its shear stress over p in simple shear is mu_eff(J) at J = eta_f
// gamma_dot / p, through the solver's kinematics (the factors m = sqrt(10)/3
// mu_eff and gamma_dot = sqrt(20/3) omega_hat), from J = 1e-4 (contacts
// carry it) to 10 (the fluid does); the bulk density is rho_f + (rho_p -
// rho_f) phi(J). At no particle pressure the stress is the fluid's eta_f
// gamma_dot (mu p -> J p). Budget as for mu(I): delta = 1e-9.
TEST(ViscousLaw, StressRatioOfSimpleShearIsMuOfJ)
{
  const ViscousLaw law(boyer_suspension(1e-9));
  const double     a = 0.05, p = 2., eta_f = 0.1;
  for (const double J : {1e-4, 1e-3, 5e-3, 0.1, 1., 10.})
    {
      const double   rate  = J * p / eta_f;
      const LawState state = simple_shear(rate, p, a);
      EXPECT_NEAR(law.viscous_number(state), J, 1e-9 * J);
      const double shear_stress = law.evaluate(state).chi * 0.3 * 0.5 * rate;
      EXPECT_NEAR(shear_stress / p, law.stress_ratio(J), 1e-9 * law.stress_ratio(J)) << J;
      EXPECT_NEAR(law.evaluate(state).density, 1. + law.solid_fraction(J), 1e-9) << J;
    }
  EXPECT_NEAR(law.stress_ratio(0.), 0.32, 1e-15);
  EXPECT_NEAR(
    law.stress_ratio(0.005), 0.5 * (0.32 + 0.7) + 0.005 + 2.5 * 0.585 * std::sqrt(0.005), 1e-15);
  EXPECT_NEAR(law.solid_fraction(1.), 0.585 / 2., 1e-15);
  EXPECT_EQ(*law.repose_angle_tangent(), 0.32);
  // no particle pressure: the fluid's viscosity, the fluid's density
  const double      rate = 3.;
  const LawResponse free = law.evaluate(simple_shear(rate, 0., a));
  EXPECT_NEAR(free.chi * 0.3 * 0.5 * rate, eta_f * rate, 1e-9 * eta_f * rate);
  EXPECT_EQ(free.d_chi_d_pressure, 0.);
  EXPECT_EQ(free.density, 1.);
}

// The derivatives the Newton tangent uses, against central differences,
// from contact-dominated (J = 5e-6) to fluid-dominated (J = 200) states.
// Budget as for mu(I): 1e-6 relative (truncation 1e-8, round-off 1e-7).
TEST(ViscousLaw, DerivativesMatchFiniteDifferences)
{
  const ViscousLaw law(boyer_suspension(1e-3));
  const double     a = 0.05;
  for (const double rate : {1e-3, 0.05, 1., 20.})
    for (const double p : {0.01, 1., 50.})
      {
        const CentralDifferences d = central_differences(law, simple_shear(rate, p, a));
        const LawResponse       &r = d.exact;
        SCOPED_TRACE("rate " + str(rate) + ", p " + str(p));
        expect_near_difference(d.chi_s, r.d_chi_d_omega_hat_squared, "dchi/ds");
        expect_near_difference(d.chi_p, r.d_chi_d_pressure, "dchi/dp");
        expect_near_difference(
          d.density_s, r.d_density_d_omega_hat_squared, "drho/ds", r.density, d.hs);
        expect_near_difference(d.density_p, r.d_density_d_pressure, "drho/dp", r.density, d.hp);
      }
}

// prm/viscous_couette.prm solved by the continuum (Newton from a curved
// profile without spin) at lid speeds giving J = 0.01, 0.1 and 1 (eta_f =
// 0.1, p0 = 1): the volume means of shear stress and pressure give
// mu_eff(J), the mass rho_f + (rho_p - rho_f) phi(J); the jacobian check
// of the assembled tangent at J = 0.1. Budget: delta = 1e-4 against
// omega_hat^2 = 0.15 U^2 shifts the stress ratio by at most delta^2 /
// (0.3 U^2) = 3.3e-6 relative at U = 0.1; the uniform state is exact in
// the discrete spaces.
TEST(ViscousCouette, StressRatioAndSolidFractionAtThreeViscousNumbers)
{
  const ViscousLaw law(boyer_suspension(1e-4));
  for (const double U : {0.1, 1., 10.})
    {
      const double                       J = 0.1 * U;
      std::map<std::string, std::string> changes{
        {"loads/function constants", "shear_rate=" + str(U) + ", pressure=1"}};
      if (U == 1.)
        changes["nonlinear solver/check jacobian"] = "true";
      int           code = -1;
      const Summary s    = run_scene(
        "prm/viscous_couette.prm", "viscous_couette_" + str(U), changes, MPI_COMM_WORLD, &code);
      ASSERT_EQ(code, micropolar::exit_success);
      const double ratio = s.measure("mean_shear_stress") / s.measure("mean_pressure");
      EXPECT_NEAR(s.measure("mean_pressure"), 1., 1e-12);
      EXPECT_NEAR(s.measure("mean_shear_rate"), U, 1e-10 * U);
      EXPECT_NEAR(ratio, law.stress_ratio(J), 1e-5 * law.stress_ratio(J)) << "J = " << J;
      // the cell's area is 0.125
      EXPECT_NEAR(s.measure("mass") / 0.125, 1. + law.solid_fraction(J), 1e-6) << "J = " << J;
      EXPECT_LE(s.measure("nonlinear_iterations"), 12.);
      if (U == 1.)
        {
          EXPECT_LT(s.measure("jacobian_relative_difference"), 1e-6);
        }
    }
}

// prm/chute_inertial.prm from rest to the steady state: the stress ratio is
// tan theta and the density rho_s phi(I_theta) in the bulk; the velocity
// and spin errors against the exact profile of the a/h -> 0 limit fall as
// (a/h)^2 and a/h when the grains shrink (measured: 1.10e-3 and 2.83e-4 for
// the velocity at a = 0.01 and 0.005, 32 cells) and do not depend on the
// mesh (16 and 64 cells within 15 %): the couple-stress length sets them.
TEST(InertialChute, ApproachesBagnoldAsTheGrainsShrink)
{
  const double              I = chute_inertial_number(), phi = 0.6 - 0.3 * I;
  std::map<double, Summary> runs;
  for (const double a : {0.01, 0.005})
    {
      int code = -1;
      runs.emplace(a,
                   run_scene("prm/chute_inertial.prm",
                             "chute_inertial_" + str(a),
                             {{"material/grain radius", str(a)},
                              {"loads/function constants", chute_constants(2. * a)},
                              {"output/vtu", "false"}},
                             MPI_COMM_WORLD,
                             &code));
      ASSERT_EQ(code, micropolar::exit_success);
      const auto profile = read_profile(last_profile("test_output/chute_inertial_" + str(a)));
      const auto y       = column(profile, "y");
      const auto ratio   = column(profile, "stress_ratio");
      const auto density = column(profile, "density");
      for (unsigned int k = 0; k < y.size(); ++k)
        if (y[k] > 0.1 && y[k] < 0.9)
          {
            EXPECT_NEAR(ratio[k], std::tan(theta), 2e-3) << "y = " << y[k];
            EXPECT_NEAR(density[k], phi, 1e-3) << "y = " << y[k];
          }
    }
  const double velocity_coarse = runs.at(0.01).measure("velocity_l2_relative_error");
  const double velocity_fine   = runs.at(0.005).measure("velocity_l2_relative_error");
  const double spin_coarse     = runs.at(0.01).measure("spin_l2_relative_error");
  const double spin_fine       = runs.at(0.005).measure("spin_l2_relative_error");
  EXPECT_LT(velocity_coarse, 2e-3);
  EXPECT_GT(velocity_coarse / velocity_fine, 3.);
  EXPECT_LT(velocity_coarse / velocity_fine, 5.5);
  EXPECT_GT(spin_coarse / spin_fine, 1.6);
  EXPECT_LT(spin_coarse / spin_fine, 2.5);

  for (const unsigned int cells : {16u, 64u})
    {
      int           code = -1;
      const Summary s =
        run_scene("prm/chute_inertial.prm",
                  "chute_inertial_cells_" + std::to_string(cells),
                  {{"geometry/generator arguments",
                    "1," + std::to_string(cells) + " : 0,0 : " + str(1. / cells) + ",1 : true"},
                   {"output/vtu", "false"},
                   {"output/profile", ""}},
                  MPI_COMM_WORLD,
                  &code);
      ASSERT_EQ(code, micropolar::exit_success);
      EXPECT_NEAR(s.measure("velocity_l2_relative_error"), velocity_coarse, 0.15 * velocity_coarse)
        << cells << " cells";
    }
}

namespace
{
  /// The number after "set KEY =" in @p text (fails the test if there is
  /// none and @p fallback is not given; else returns it).
  double entry_of(const std::string          &text,
                  const std::string          &key,
                  const std::optional<double> fallback = std::nullopt)
  {
    const auto at = text.find("set " + key);
    if (at == std::string::npos)
      {
        EXPECT_TRUE(fallback.has_value()) << key;
        return fallback.value_or(0.);
      }
    const auto equals = text.find('=', at);
    return std::stod(text.substr(equals + 1));
  }
} // namespace

// prm/calibrated_chute.prm, the continuum prediction of the grain chute
// with the law of prm/calibrated/chute_grains.prm (calibrated from simple
// shear): from rest it reaches a steady state whose bulk is on the
// calibrated law (stress ratio tan theta within 2e-3, density rho_s
// phi(I_theta) within 0.5 %: the spin departs from half the vorticity in
// layers of a few a = 0.5 at the no-spin base and the free surface, which
// shift the density by up to 0.9 % at 0.2 h and 0.8 % at 0.88 h), and
// its mean velocity is converged in the mesh (24 and 48 cells: 0.664653
// and 0.664996 measured with the calibration of 2026-12-25, bound 2e-3
// relative; 96 and 192 cells agree to 4e-5 in benchmarks/calibration). The
// depth is the particle chute's mass at the calibrated density, and phi(I)
// takes the calibration's exponent (a wrong one, 2, fails the density
// check at every row).
TEST(CalibratedChute, SteadyOnTheCalibratedLawAndConvergedInTheMesh)
{
  const std::string law = micropolar::testing::read_text(
    micropolar::testing::source_path("prm/calibrated/chute_grains.prm"));
  const double mu_s = entry_of(law, "static friction"), mu_2 = entry_of(law, "limiting friction");
  const double I_0     = entry_of(law, "reference inertial number");
  const double phi_max = entry_of(law, "solid fraction at rest");
  const double phi_min = entry_of(law, "solid fraction at unit inertial number");
  // the linear form has no exponent entry
  const double alpha = entry_of(law, "dilatancy exponent", 1.);
  const double t = std::tan(24. * M_PI / 180.), I = I_0 * (t - mu_s) / (mu_2 - t);
  const double rho = 6. / M_PI * (phi_max - (phi_max - phi_min) * std::pow(I, alpha));
  // the particle chute's mass per base area, 1000 spheres of <d^3> = 1.01
  // on 10 x 10 d (benchmarks/calibration/run.sh), at the calibrated density
  const double                   depth = 10.1 / rho;
  std::map<unsigned int, double> velocity;
  for (const unsigned int cells : {24u, 48u})
    {
      const std::string name  = "calibrated_chute_" + std::to_string(cells);
      const double      width = depth / cells;
      int               code  = -1;
      const Summary     s     = run_scene(
        "prm/calibrated_chute.prm",
        name,
        {{"geometry/generator arguments",
                  "1," + std::to_string(cells) + " : 0,0 : " + str(width) + "," + str(depth) + " : true"},
                 {"loads/function constants", "g=1, theta_deg=24, pi=3.141592653589793, h=" + str(depth)},
                 {"output/vtu", "false"},
                 {"output/profile",
                  str(width / 2) + ",0 : " + str(width / 2) + "," + str(depth) + " : 97"}},
        MPI_COMM_WORLD,
        &code);
      ASSERT_EQ(code, micropolar::exit_success);
      EXPECT_LT(std::abs(s.measure("slab_acceleration")), 1e-5);
      velocity[cells]    = s.measure("slab_mean_velocity");
      const auto profile = read_profile(last_profile("test_output/" + name));
      const auto y       = column(profile, "y");
      const auto ratio   = column(profile, "stress_ratio");
      const auto density = column(profile, "density");
      for (unsigned int k = 0; k < y.size(); ++k)
        if (y[k] > 0.3 * depth && y[k] < 0.8 * depth)
          {
            EXPECT_NEAR(ratio[k], t, 2e-3) << "y = " << y[k];
            EXPECT_NEAR(density[k], rho, 5e-3 * rho) << "y = " << y[k];
          }
    }
  EXPECT_NEAR(velocity[24], velocity[48], 2e-3 * velocity[48]);
}
