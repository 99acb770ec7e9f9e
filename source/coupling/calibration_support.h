#pragma once

#include <deal.II/base/mpi.h>
#include <deal.II/base/parameter_handler.h>

#include <micropolar/core/least_squares.h>
#include <micropolar/core/parameter_file.h>
#include <micropolar/core/summary.h>
#include <micropolar/coupling/calibration_job.h>
#include <micropolar/coupling/shear_state_coarse_graining.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <iomanip>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

// Helpers shared by the two calibration jobs (grains: calibration_job.cc,
// suspensions: suspension_calibration.cc); not part of the public headers.
namespace micropolar::coupling::internal
{
  /// The path of @p name relative to the folder of @p file (absolute names as they are).
  inline std::string beside(const std::string &file, const std::string &name)
  {
    const std::filesystem::path path(name);
    if (path.is_absolute())
      return name;
    return (std::filesystem::path(file).parent_path() / path).lexically_normal().string();
  }

  /// A state's numbers by their names in its state file: (name, member of State).
  template <typename State, std::size_t N>
  using MeasureTable = std::array<std::pair<const char *, double State::*>, N>;

  /**
   * The state file of @p state: status, the nominal state value under
   * @p nominal_name, the seed, the members of @p table and whether the
   * state is steady (State::steady).
   */
  template <typename State, std::size_t N>
  Summary state_file(const MeasureTable<State, N> &table,
                     const State                  &state,
                     const std::string            &nominal_name,
                     const double                  nominal,
                     const std::uint64_t           seed)
  {
    Summary s;
    s.set("status", "success");
    s.set_measure(nominal_name, nominal);
    s.set_measure("seed", seed);
    for (const auto &[name, member] : table)
      s.set_measure(name, state.*member);
    s.set_measure("steady", state.steady ? 1. : 0.);
    return s;
  }

  /// The members of @p table (its first @p count) from the measures of @p s into @p state.
  template <typename State, std::size_t N>
  void read_measures(const Summary                &s,
                     const MeasureTable<State, N> &table,
                     State                        &state,
                     const std::size_t             count = N)
  {
    for (std::size_t k = 0; k < count; ++k)
      state.*table[k].second = s.measure(table[k].first);
  }

  /// The state of a state file written by state_file().
  template <typename State, std::size_t N>
  State read_state_file(const Summary &s, const MeasureTable<State, N> &table)
  {
    State state;
    read_measures(s, table, state);
    state.steady = s.measure("steady") > 0.5;
    return state;
  }

  /**
   * Sets the function constants @p values (name, value) in @p handler's
   * loads, replacing those of the same names and keeping the others.
   */
  void set_function_constants(dealii::ParameterHandler                          &handler,
                              const std::vector<std::pair<std::string, double>> &values);

  /**
   * Runs the continuum cell of state @p k: the continuum scene with
   * @p entries and the function constants @p constants set, quietly, into
   * the job's continuum_NN folder, on one rank; @p code gets its exit code.
   */
  Summary run_continuum_cell(const CalibrationParameters                            &parameters,
                             unsigned int                                            k,
                             const std::vector<std::pair<std::string, std::string>> &entries,
                             const std::vector<std::pair<std::string, double>>      &constants,
                             int                                                    &code);

  /// @p row with the coarse-grained @p measures added (coarse_grained_NAME
  /// and coarse_grained_NAME_standard_error).
  std::map<std::string, double> with_coarse_grained(const CoarseGrainedMeasures  &measures,
                                                    std::map<std::string, double> row);

  /// The coarse-grained @p names of @p measures as CSV columns (value,
  /// error; empty where a state was not coarse-grained), each after a comma.
  void write_coarse_grained(const CoarseGrainedMeasures    &measures,
                            const std::vector<std::string> &names,
                            std::ostream                   &csv);

  /**
   * The coarse-grained measure @p name of @p measures (value, standard
   * error) for the fits of calibration/fitted measures = homogenization
   * interface; a std::runtime_error naming @p state if it is missing (a
   * state run without coarse-graining, or resumed from one).
   */
  std::array<double, 2> coarse_grained(const CoarseGrainedMeasures &measures,
                                       const std::string           &name,
                                       const std::string           &state);

  /// The provenance comment of calibrated.prm saying which measures were fitted.
  std::string fitted_measures_comment(const CalibrationParameters &parameters);

  /**
   * The saturating friction c0 + (c1 - c0) x / (x + c2) of c = {c0, c1, c2}
   * and its gradient: mu(I) of the grains (mu_s, mu_2, I_0) and the contact
   * part of mu(J) (mu_1, mu_2, J_0).
   */
  inline double
  saturating_friction(const std::vector<double> &c, const double x, std::vector<double> &gradient)
  {
    const double f = x / (x + c[2]);
    gradient       = {1. - f, f, -(c[1] - c[0]) * x / ((x + c[2]) * (x + c[2]))};
    return c[0] + (c[1] - c[0]) * f;
  }

  /**
   * The weighted fit of saturating_friction to (@p x, @p y) with standard
   * errors @p error by Levenberg-Marquardt, from c0 = @p start, c1 0.1 above
   * the largest y and c2 at the geometric mean of x.
   */
  inline LeastSquaresFit fit_saturating_friction(const std::vector<double> &x,
                                                 const std::vector<double> &y,
                                                 const std::vector<double> &error,
                                                 const double               start)
  {
    double log_mean = 0.;
    for (const double v : x)
      log_mean += std::log(v) / x.size();
    const double high = *std::max_element(y.begin(), y.end());
    return fit_nonlinear_least_squares(
      saturating_friction, {start, high + 0.1, std::exp(log_mean)}, x, y, error);
  }

  /// Whether @p dir holds files a calibration writes.
  inline bool holds_a_calibration(const std::string &dir)
  {
    for (const char *name : {"calibrated.prm", "calibration.csv", "summary.json", "state_00.json"})
      if (std::filesystem::exists(dir + "/" + name))
        return true;
    return false;
  }

  /// state_NN, the name of state @p k's file and folder.
  inline std::string state_name(const unsigned int k)
  {
    std::ostringstream name;
    name << "state_" << std::setw(2) << std::setfill('0') << k;
    return name.str();
  }

  /// @p x with all its digits (a parameter file's value).
  inline std::string number(const double x)
  {
    std::ostringstream out;
    out << std::setprecision(17) << x;
    return out.str();
  }

  /// @p x to @p digits significant digits (a message's value).
  inline std::string rounded(const double x, const int digits = 4)
  {
    std::ostringstream out;
    out << std::setprecision(digits) << x;
    return out.str();
  }

  /// chi^2 per degree of freedom of a weighted fit (0 without degrees of freedom).
  inline double chi_squared_per_degree_of_freedom(const LeastSquaresFit &f)
  {
    return f.degrees_of_freedom > 0 ? f.residual_norm * f.residual_norm / f.degrees_of_freedom : 0.;
  }
  /// Multiplies the count @p path ("subsection/entry") of @p handler by @p factor (at least 1).
  inline void
  scale_count(dealii::ParameterHandler &handler, const std::string &path, const double factor)
  {
    const auto slash = path.rfind('/');
    handler.enter_subsection(path.substr(0, slash));
    const double value = std::stod(handler.get(path.substr(slash + 1)));
    handler.leave_subsection();
    set_entry(handler, path, std::to_string(std::max(1l, std::lround(value * factor))));
  }

  /// A state's or cell's run writes into @p directory, quietly, replacing what was there.
  inline void quiet_output_into(dealii::ParameterHandler &handler, const std::string &directory)
  {
    set_entry(handler, "output/directory", directory);
    set_entry(handler, "output/replace existing output", "true");
    set_entry(handler, "output/progress", "false");
  }

  /**
   * Runs @p attempt(extension, steady) for extension = 0, 1, ...,
   * @p max_extensions (the state's run doubled that many times) until it
   * reports a steady state; @p wall_time gets the time of all attempts.
   * Returns the first exit code that is not exit_success, else that.
   */
  int run_until_steady(unsigned int max_extensions,
                       const std::function<int(unsigned int extension, bool &steady)> &attempt,
                       double                                                         &wall_time);

  /// One panel of calibration.png: the columns of calibration.csv it draws.
  struct FigurePanel
  {
    std::string x, y, error, continuum; ///< calibration.csv columns
    std::string curve;                  ///< the fitted curve's column in calibration_curve.csv
    std::string x_label, y_label;
    bool        log_x = false;
  };

  /**
   * The figure of a calibration: calibration_curve.csv (the fitted curve,
   * first column x, then one column per @p curve_names), and
   * plot_calibration.py, which draws calibration.png from it and
   * calibration.csv (particle points with error bars, the fitted curve, the
   * continuum cells), run with /usr/bin/python3 (python3-matplotlib). The
   * summary records the figure, or a warning saying why it was not drawn
   * (the job's results stand without it).
   */
  void write_figure(const std::string                      &directory,
                    const std::vector<FigurePanel>         &panels,
                    const std::vector<std::string>         &curve_names,
                    const std::vector<std::vector<double>> &curve_rows,
                    Summary                                &summary);

  /// What a closure's job gives the driver of its states.
  struct StateRunner
  {
    /// "I = 0.1": how messages name state k
    std::function<std::string(unsigned int k)> label;
    /// whether a state file found on --resume stands (same state, steady)
    std::function<bool(const Summary &state_file, unsigned int k)> reusable;
    /// runs state k to its steady state, fills its state file; an ExitCode
    std::function<int(unsigned int k, Summary &state_file)> run;
    /// on rank 0 with every state file: checks, fits, writes calibrated.prm,
    /// runs the continuum cells, fills the summary; throws
    /// std::runtime_error when a state is not steady or the closure does not fit
    std::function<void(const std::vector<Summary> &state_files, Summary &summary)> conclude;
  };

  /**
   * The part every calibration shares: the states round robin over the
   * ranks of @p communicator (their files kept as state_NN.json; with
   * --resume a file that @p runner accepts is read back), then on rank 0
   * the conclusion into summary.json (status, message, run times). Returns
   * an ExitCode, the same on every rank.
   */
  int run_states_and_conclude(const CalibrationParameters &parameters,
                              unsigned int                 n_states,
                              const StateRunner           &runner,
                              MPI_Comm                     communicator,
                              Summary                     *summary);
} // namespace micropolar::coupling::internal
