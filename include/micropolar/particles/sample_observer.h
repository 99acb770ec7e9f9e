#pragma once

#include <micropolar/core/summary.h>

namespace micropolar::particles
{
  template <int dim>
  class GranularSystem;
  template <int dim>
  class SdpdSystem;

  /**
   * A reader of the sampled states of a particle run, for a caller above
   * the particle module (the coupling layer's coarse-graining of a
   * calibration state): for every state of a run (particles/states), the
   * grain and SDPD jobs call start() before its first step, sample() after
   * every sampled step (after their own sampler has recorded it) and
   * report() with that state's summary at its end, if it succeeded; a
   * job's summary over several states averages the observer's measures as
   * it averages its own. It sees only the steps this process runs (a state
   * resumed from its checkpoint starts its samples there).
   */
  class SampleObserver
  {
  public:
    virtual ~SampleObserver() = default;

    /// A new state begins: a fresh series.
    virtual void start() {}

    virtual void sample(const GranularSystem<2> &) {}
    virtual void sample(const GranularSystem<3> &) {}
    virtual void sample(const SdpdSystem<2> &) {}
    virtual void sample(const SdpdSystem<3> &) {}

    /// Adds the observer's measures to the run's @p summary.
    virtual void report(Summary &) const {}
  };
} // namespace micropolar::particles
