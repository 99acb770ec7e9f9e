#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

namespace micropolar
{
  /**
   * The time-step control shared by every time-dependent equation of a
   * scene: BDF1 or variable-step BDF2 coefficients, step cuts on a failed
   * step and regrowth after it, and the record of what it did (steps, cuts,
   * warnings). The equations keep their own histories; the stepper tells
   * them the step and the coefficients
   *   du/dt ~ (c0 u^{n+1} + c1 u^n + c2 u^{n-1}) / dt.
   * It is also the one place a checkpoint has to record (time, step
   * number, last two step sizes).
   */
  class TimeStepper
  {
  public:
    /// No step is tried below this fraction of Settings::time_step: a run
    /// whose steps shrink to it has stalled, and the step fails instead.
    static constexpr double minimum_step_fraction = 1e-10;

    struct Settings
    {
      bool         second_order = false; ///< BDF2 from the second step on
      double       time_step    = 0.;    ///< the step asked for (and the largest)
      double       end_time     = 0.;
      double       cut_factor   = 0.5; ///< a failed step is retried with dt * cut_factor
      unsigned int max_cuts     = 0;   ///< cuts allowed in one step
    };

    /// What an attempt at one step returned.
    struct Attempt
    {
      bool        converged = false;
      std::string reason; ///< why it failed
    };

    /// The outcome of advance().
    struct Outcome
    {
      bool         accepted = false;
      double       time     = 0.; ///< the new time (accepted) or the time of the last try
      double       dt       = 0.; ///< the step taken, or the last one tried
      unsigned int cuts     = 0;  ///< cuts this step needed
      std::string  reason;        ///< why the last try failed
    };

    explicit TimeStepper(const Settings &settings);

    bool         finished() const;
    double       time() const { return current_time; }
    unsigned int steps() const { return step_count; }
    unsigned int total_cuts() const { return cut_count; }

    /// BDF coefficients of a step of size @p dt after the current history.
    std::array<double, 3> coefficients(double dt) const;

    /**
     * Tries the next step with @p attempt(new_time, dt, coefficients),
     * cutting the step while it fails, at most max_cuts times; @p on_cut
     * (if set) is told of each cut (new time, failed dt, reason). The step
     * is not accepted yet: call accept() once the caller has checked the new
     * state, or leave it (the run then ends).
     */
    Outcome
    advance(const std::function<Attempt(double, double, const std::array<double, 3> &)> &attempt,
            const std::function<void(double, double, const std::string &)> &on_cut = {});

    /// Accepts the step of @p outcome: the time moves on, the next step
    /// grows back towards the asked step by 1/cut_factor.
    void accept(const Outcome &outcome);

    /// The next step is at most @p largest (a stability or Courant limit of
    /// the state the step starts from; the asked step still caps it).
    void limit_next_step(double largest);

    /// What an on_cut report prints: "step N at t = T (dt = DT) failed:
    /// REASON; retrying with dt = DT * cut factor".
    std::string cut_message(double time, double dt, const std::string &reason) const;

    /// The message of a step that was not accepted: "step N from t = T
    /// failed after C step cuts (last dt = DT): REASON".
    std::string failure_message(const Outcome &outcome) const;

    /// Everything the stepper carries from step to step (for checkpoints).
    struct State
    {
      double       current_time = 0., next_dt = 0., previous_dt = 0.;
      unsigned int step_count = 0, cut_count = 0, steps_at_cut_limit = 0,
                   first_step_at_cut_limit = 0;
    };
    State state() const;
    void  restore(const State &state);

    /**
     * What the user should know of a run that succeeded: step cuts in at
     * least half as many as the steps taken (the asked step is too large
     * for the nonlinear solver), or a step that needed every cut it was
     * allowed. Empty when the control had an easy time.
     */
    std::vector<std::string> warnings() const;

  private:
    Settings     settings;
    double       current_time            = 0.;
    double       next_dt                 = 0.;
    double       previous_dt             = 0.;
    unsigned int step_count              = 0;
    unsigned int cut_count               = 0;
    unsigned int steps_at_cut_limit      = 0;
    unsigned int first_step_at_cut_limit = 0;
  };
} // namespace micropolar
