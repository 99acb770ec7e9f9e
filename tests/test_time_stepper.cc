// The shared time-step control: BDF coefficients, cuts, regrowth, warnings.
#include <micropolar/continuum/time_stepper.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace micropolar;

namespace
{
  TimeStepper::Settings settings(const bool second_order)
  {
    TimeStepper::Settings s;
    s.second_order = second_order;
    s.time_step    = 0.1;
    s.end_time     = 1.;
    s.cut_factor   = 0.5;
    s.max_cuts     = 3;
    return s;
  }
} // namespace

// BDF2 with variable steps is exact for quadratics in time: the
// coefficients applied to u = t^2 give du/dt at the new time, for any
// ratio of steps; BDF1 on the first step.
TEST(TimeStepper, VariableStepBdf2IsExactForQuadratics)
{
  TimeStepper stepper(settings(true));
  const auto  first = stepper.coefficients(0.1);
  EXPECT_DOUBLE_EQ(first[0], 1.);
  EXPECT_DOUBLE_EQ(first[1], -1.);
  EXPECT_DOUBLE_EQ(first[2], 0.);
  const auto accept_all = [](double, double, const std::array<double, 3> &) {
    return TimeStepper::Attempt{true, ""};
  };
  stepper.accept(stepper.advance(accept_all)); // t = 0.1
  for (const double dt : {0.1, 0.05, 0.0125})
    {
      const auto   c  = stepper.coefficients(dt);
      const double t1 = stepper.time() + dt, t0 = stepper.time(), tm = stepper.time() - 0.1;
      // u(t_{n-1}) = u(0) is not zero, so every coefficient counts
      auto u = [](const double t) { return t * t + 3. * t + 1.; };
      EXPECT_NEAR((c[0] * u(t1) + c[1] * u(t0) + c[2] * u(tm)) / dt, 2. * t1 + 3., 1e-12)
        << "dt = " << dt;
    }
}

// A failing step is cut by the factor until it converges, the next step
// grows back by 1/factor up to the asked step, the run ends exactly at the
// end time, and a step that fails at every cut is not accepted.
TEST(TimeStepper, CutsRegrowthAndEndTime)
{
  TimeStepper  stepper(settings(false));
  unsigned int calls = 0;
  // converges only for dt <= 0.03
  const auto small_only = [&](double, const double dt, const std::array<double, 3> &) {
    ++calls;
    return TimeStepper::Attempt{dt <= 0.03, "too large"};
  };
  const auto outcome = stepper.advance(small_only);
  EXPECT_TRUE(outcome.accepted);
  EXPECT_EQ(outcome.cuts, 2u); // 0.1 -> 0.05 -> 0.025
  EXPECT_NEAR(outcome.dt, 0.025, 1e-15);
  EXPECT_EQ(calls, 3u);
  stepper.accept(outcome);
  EXPECT_NEAR(stepper.time(), 0.025, 1e-15);
  // the next try is 0.05, cut once to 0.025
  EXPECT_EQ(stepper.advance(small_only).cuts, 1u);

  TimeStepper never(settings(false));
  const auto  failed = never.advance([](double, double, const std::array<double, 3> &) {
    return TimeStepper::Attempt{false, "no"};
  });
  EXPECT_FALSE(failed.accepted);
  EXPECT_EQ(failed.cuts, 3u);
  EXPECT_EQ(failed.reason, "no");

  TimeStepper easy(settings(false));
  while (!easy.finished())
    easy.accept(easy.advance([](double, double, const std::array<double, 3> &) {
      return TimeStepper::Attempt{true, ""};
    }));
  EXPECT_NEAR(easy.time(), 1., 1e-12);
  EXPECT_EQ(easy.steps(), 10u);
  EXPECT_TRUE(easy.warnings().empty());
}

// A run whose steps shrink without end (each step converging only at a
// eighth of the last) stops once the next try would be below 1e-10
// of the time step, with a reason that says so, instead of stalling.
TEST(TimeStepper, StalledRunStopsAtTheStepFloor)
{
  auto s     = settings(false);
  s.max_cuts = 5;
  TimeStepper stepper(s);
  double      allowed   = 0.1;
  const auto  shrinking = [&](double, const double dt, const std::array<double, 3> &) {
    return TimeStepper::Attempt{dt <= allowed, "shrinking"};
  };
  TimeStepper::Outcome outcome;
  unsigned int         steps = 0;
  while (true)
    {
      allowed /= 8.;
      outcome = stepper.advance(shrinking);
      if (!outcome.accepted)
        break;
      stepper.accept(outcome);
      ASSERT_LT(++steps, 100u);
    }
  EXPECT_NE(outcome.reason.find("below 1e-10 of the time step (the run has stalled)"),
            std::string::npos)
    << outcome.reason;
  EXPECT_GE(outcome.dt * s.cut_factor, 0.);
  EXPECT_LT(outcome.dt, 1e-9 * s.time_step);
}

// Warnings: cuts in at least half of the steps, and a step that needed
// every allowed cut, are reported; occasional cuts are not.
TEST(TimeStepper, WarningsForHeavyCutting)
{
  TimeStepper stepper(settings(false));
  // every try of 0.1 fails, 0.05 converges: one cut per step
  const auto half_only = [](double, const double dt, const std::array<double, 3> &) {
    return TimeStepper::Attempt{dt <= 0.05 + 1e-15, "too large"};
  };
  for (int k = 0; k < 4; ++k)
    stepper.accept(stepper.advance(half_only));
  ASSERT_EQ(stepper.warnings().size(), 1u);
  EXPECT_NE(stepper.warnings()[0].find("cut the step"), std::string::npos);

  TimeStepper limit(settings(false));
  limit.accept(limit.advance([](double, const double dt, const std::array<double, 3> &) {
    return TimeStepper::Attempt{dt <= 0.0125 + 1e-15, "too large"}; // three cuts
  }));
  const auto w = limit.warnings();
  ASSERT_EQ(w.size(), 2u);
  EXPECT_NE(w[1].find("every one of the 3 step cuts"), std::string::npos) << w[1];

  TimeStepper rare(settings(false));
  rare.accept(rare.advance(half_only));
  for (int k = 0; k < 5; ++k)
    rare.accept(rare.advance([](double, double, const std::array<double, 3> &) {
      return TimeStepper::Attempt{true, ""};
    }));
  EXPECT_TRUE(rare.warnings().empty()); // 1 cut in 6 steps
}
