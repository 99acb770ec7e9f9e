#include <micropolar/continuum/time_stepper.h>

#include <algorithm>
#include <sstream>

namespace micropolar
{
  TimeStepper::TimeStepper(const Settings &settings)
      : settings(settings)
      , next_dt(settings.time_step)
      , previous_dt(settings.time_step)
  {
  }

  bool TimeStepper::finished() const
  {
    return !(current_time < settings.end_time * (1. - 1e-12));
  }

  std::array<double, 3> TimeStepper::coefficients(const double dt) const
  {
    if (!settings.second_order || step_count == 0)
      return {{1., -1., 0.}};
    // variable-step BDF2, ratio of the new step to the old one
    const double r = dt / previous_dt;
    return {{(1. + 2. * r) / (1. + r), -(1. + r), r * r / (1. + r)}};
  }

  TimeStepper::Outcome TimeStepper::advance(
    const std::function<Attempt(double, double, const std::array<double, 3> &)> &attempt,
    const std::function<void(double, double, const std::string &)>              &on_cut)
  {
    Outcome outcome;
    double  dt = std::min(next_dt, settings.end_time - current_time);
    while (true)
      {
        const Attempt a = attempt(current_time + dt, dt, coefficients(dt));
        outcome.time    = current_time + dt;
        outcome.dt      = dt;
        if (a.converged)
          {
            outcome.accepted = true;
            outcome.reason.clear();
            break;
          }
        outcome.reason = a.reason;
        if (outcome.cuts == settings.max_cuts)
          break;
        // a step below this floor is a stalled run, not a result: stop
        if (dt * settings.cut_factor < minimum_step_fraction * settings.time_step)
          {
            std::ostringstream why;
            why << "; the next try would be below " << minimum_step_fraction
                << " of the time step (the run has stalled)";
            outcome.reason += why.str();
            break;
          }
        ++outcome.cuts;
        ++cut_count;
        if (on_cut)
          on_cut(current_time + dt, dt, a.reason);
        dt *= settings.cut_factor;
      }
    return outcome;
  }

  void TimeStepper::limit_next_step(const double largest)
  {
    if (largest > 0.)
      next_dt = std::min(next_dt, largest);
  }

  void TimeStepper::accept(const Outcome &outcome)
  {
    current_time += outcome.dt;
    previous_dt = outcome.dt;
    ++step_count;
    if (outcome.cuts == settings.max_cuts && outcome.cuts > 0)
      {
        if (steps_at_cut_limit == 0)
          first_step_at_cut_limit = step_count;
        ++steps_at_cut_limit;
      }
    next_dt = std::min(settings.time_step, outcome.dt / settings.cut_factor);
  }

  std::vector<std::string> TimeStepper::warnings() const
  {
    std::vector<std::string> list;
    if (cut_count > 0 && 2 * cut_count >= step_count)
      {
        std::ostringstream s;
        s << "the time-step control cut the step " << cut_count << " times in " << step_count
          << " steps: the asked time step is above what the nonlinear solver can take, and "
          << "the results are those of the smaller steps actually taken";
        list.push_back(s.str());
      }
    if (steps_at_cut_limit > 0)
      {
        std::ostringstream s;
        s << steps_at_cut_limit << " step(s) needed every one of the " << settings.max_cuts
          << " step cuts allowed (first: step " << first_step_at_cut_limit
          << "); one more failure would have ended the run";
        list.push_back(s.str());
      }
    return list;
  }
  TimeStepper::State TimeStepper::state() const
  {
    return {current_time,
            next_dt,
            previous_dt,
            step_count,
            cut_count,
            steps_at_cut_limit,
            first_step_at_cut_limit};
  }

  void TimeStepper::restore(const State &state)
  {
    current_time            = state.current_time;
    next_dt                 = state.next_dt;
    previous_dt             = state.previous_dt;
    step_count              = state.step_count;
    cut_count               = state.cut_count;
    steps_at_cut_limit      = state.steps_at_cut_limit;
    first_step_at_cut_limit = state.first_step_at_cut_limit;
  }
  std::string
  TimeStepper::cut_message(const double time, const double dt, const std::string &reason) const
  {
    std::ostringstream s;
    s << "step " << step_count + 1 << " at t = " << time << " (dt = " << dt
      << ") failed: " << reason << "; retrying with dt = " << dt * settings.cut_factor;
    return s.str();
  }

  std::string TimeStepper::failure_message(const Outcome &outcome) const
  {
    std::ostringstream s;
    s << "step " << step_count + 1 << " from t = " << current_time << " failed after "
      << outcome.cuts << " step cuts (last dt = " << outcome.dt << "): " << outcome.reason;
    return s.str();
  }
} // namespace micropolar
