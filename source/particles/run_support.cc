#include <deal.II/base/data_out_base.h>
#include <deal.II/base/utilities.h>

#include <micropolar/core/binary_io.h>
#include <micropolar/core/input_error.h>
#include <micropolar/core/output_directory.h>
#include <micropolar/core/parameter_file.h>
#include <micropolar/core/run_control.h>
#include <micropolar/particles/run_support.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

namespace micropolar::particles::run_support
{
  using namespace dealii;

  std::pair<double, double> block_average(const std::vector<double> &values,
                                          const unsigned int         blocks)
  {
    const std::size_t   length = values.size() / blocks;
    std::vector<double> means(blocks, 0.);
    for (unsigned int b = 0; b < blocks; ++b)
      {
        for (std::size_t k = 0; k < length; ++k)
          means[b] += values[b * length + k];
        means[b] /= length;
      }
    double mean = 0., square = 0.;
    for (const double m : means)
      mean += m / blocks;
    for (const double m : means)
      square += (m - mean) * (m - mean);
    return {mean, std::sqrt(square / (blocks * (blocks - 1.)))};
  }

  double drift_between_halves(const std::vector<double> &values, const unsigned int blocks)
  {
    const unsigned int        half   = blocks / 2;
    const std::size_t         length = values.size() / blocks * half;
    const std::vector<double> first(values.begin(), values.begin() + length),
      second(values.begin() + length, values.begin() + 2 * length);
    const auto   a     = block_average(first, half);
    const auto   b     = block_average(second, half);
    const double error = std::sqrt(a.second * a.second + b.second * b.second);
    return error > 0. ? (b.first - a.first) / error : 0.;
  }

  std::array<double, 2> ratio_of_means(const std::vector<double> &a,
                                       const std::vector<double> &b,
                                       const unsigned int         blocks)
  {
    const std::size_t   per = a.size() / blocks;
    std::vector<double> x(blocks, 0.), y(blocks, 0.);
    double              x_mean = 0., y_mean = 0.;
    for (std::size_t k = 0; k < blocks * per; ++k)
      x[k / per] += a[k] / per, y[k / per] += b[k] / per;
    for (unsigned int k = 0; k < blocks; ++k)
      x_mean += x[k] / blocks, y_mean += y[k] / blocks;
    double var_x = 0., var_y = 0., covariance = 0.;
    for (unsigned int k = 0; k < blocks; ++k)
      {
        var_x += (x[k] - x_mean) * (x[k] - x_mean) / (blocks * (blocks - 1.));
        var_y += (y[k] - y_mean) * (y[k] - y_mean) / (blocks * (blocks - 1.));
        covariance += (x[k] - x_mean) * (y[k] - y_mean) / (blocks * (blocks - 1.));
      }
    const double ratio = x_mean / y_mean;
    const double relative =
      var_x / (x_mean * x_mean) + var_y / (y_mean * y_mean) - 2. * covariance / (x_mean * y_mean);
    return {{ratio, per >= 2 ? std::abs(ratio) * std::sqrt(std::max(relative, 0.)) : 0.}};
  }

  double peak_memory_mb()
  {
    std::ifstream status("/proc/self/status");
    std::string   line;
    while (std::getline(status, line))
      if (line.rfind("VmHWM:", 0) == 0)
        return std::stod(line.substr(6)) / 1024.;
    return 0.;
  }

  int fail(Summary &summary, const std::string &message)
  {
    summary.set("status", "failed");
    summary.set("message", message);
    std::cerr << "micropolar: " << message << std::endl;
    return exit_numerical_failure;
  }

  int interrupted(Summary &summary, const unsigned long step, const std::string &dir)
  {
    summary.set("status", "interrupted");
    summary.set("message",
                Interruption::signal_name() + " at step " + std::to_string(step) +
                  ": checkpoint written; continue with micropolar --resume");
    summary.set_measure("steps_done", step);
    std::cerr << "micropolar: " << Interruption::signal_name() << " at step " << step
              << ": checkpoint written in " << dir
              << "/checkpoint; continue with micropolar --resume" << std::endl;
    return exit_interrupted;
  }

  void record_parameters(const ParameterHandler      &handler,
                         const std::string           &dir,
                         const bool                   resume,
                         const std::set<std::string> &free,
                         const std::string           &extra)
  {
    std::filesystem::create_directories(dir);
    const std::string record      = parameter_record(handler) + extra;
    const std::string record_file = dir + "/checkpoint/parameters.txt";
    if (resume && std::filesystem::exists(record_file))
      {
        std::ifstream      in(record_file);
        std::ostringstream saved;
        saved << in.rdbuf();
        require_same_parameters(saved.str(), record, free);
      }
    else
      {
        std::filesystem::create_directories(dir + "/checkpoint");
        write_file_atomically(record_file, record);
      }
    std::ostringstream used;
    handler.print_parameters(used, ParameterHandler::PRM);
    write_file_atomically(dir + "/parameters_used.prm", used.str());
  }

  template <int dim>
  std::string points_vtu(const std::vector<double>    &positions,
                         const std::vector<double>    &velocity,
                         const std::vector<PointData> &data,
                         const unsigned int            n)
  {
    std::vector<DataOutBase::Patch<0, dim>> patches(n);
    for (unsigned int i = 0; i < n; ++i)
      {
        auto &patch = patches[i];
        for (unsigned int d = 0; d < dim; ++d)
          patch.vertices[0][d] = positions[dim * i + d];
        patch.patch_index = i;
        patch.data.reinit(dim + data.size(), 1);
        for (unsigned int d = 0; d < dim; ++d)
          patch.data(d, 0) = velocity[dim * i + d];
        for (unsigned int k = 0; k < data.size(); ++k)
          patch.data(dim + k, 0) = data[k].values[i];
      }
    std::vector<std::string> names(dim, "velocity");
    for (const auto &column : data)
      names.push_back(column.name);
    const std::vector<std::tuple<unsigned int,
                                 unsigned int,
                                 std::string,
                                 DataComponentInterpretation::DataComponentInterpretation>>
      vectors = {
        {0, dim - 1, "velocity", DataComponentInterpretation::component_is_part_of_vector}};
    DataOutBase::VtkFlags flags;
    flags.compression_level   = DataOutBase::VtkFlags::best_speed;
    flags.print_date_and_time = false; // a resumed run writes the same bytes
    std::ostringstream out;
    DataOutBase::write_vtu(patches, names, vectors, flags, out);
    return out.str();
  }

  template std::string points_vtu<2>(const std::vector<double> &,
                                     const std::vector<double> &,
                                     const std::vector<PointData> &,
                                     unsigned int);
  template std::string points_vtu<3>(const std::vector<double> &,
                                     const std::vector<double> &,
                                     const std::vector<PointData> &,
                                     unsigned int);

  Snapshots::Snapshots(const std::string &dir)
      : dir(dir)
  {
  }

  void Snapshots::write(const double time, const std::string &vtu)
  {
    const std::string name = "particles_" + Utilities::int_to_string(list.size(), 4) + ".vtu";
    write_file_atomically(dir + "/" + name, vtu);
    list.emplace_back(time, name);
  }

  void Snapshots::save(std::ostream &out) const
  {
    binary::write(out, list);
  }

  void Snapshots::load(std::istream &in)
  {
    binary::read(in, list);
  }

  void Snapshots::finish(Summary &summary) const
  {
    if (list.empty())
      return;
    std::ostringstream pvd;
    DataOutBase::write_pvd_record(pvd, list);
    write_file_atomically(dir + "/particles.pvd", without_generation_date(pvd.str()));
    summary.set_measure("snapshots", list.size());
  }

  int run_on_rank_zero(const std::string                                        &target,
                       const bool                                                resume,
                       const ParameterHandler                                   &handler,
                       const std::set<std::string>                              &free,
                       MPI_Comm                                                  comm,
                       Summary                                                  *summary_out,
                       const std::function<void(Summary &)>                     &header,
                       const std::function<int(const std::string &, Summary &)> &body)
  {
    Summary summary;
    int     code = exit_success;
    on_rank_zero(comm, [&]() {
      const std::string dir   = OutputDirectory::begin(target, resume);
      const auto        start = std::chrono::steady_clock::now();
      header(summary);
      summary.set("status", "success");
      record_parameters(handler, dir, resume, free);
      try
        {
          code = body(dir, summary);
        }
      catch (const InputError &)
        {
          OutputDirectory::finish(target, exit_input_error);
          throw;
        }
      catch (const std::exception &e)
        {
          code = exit_internal_error;
          summary.set("status", "failed");
          summary.set("message", e.what());
          std::cerr << "micropolar: " << e.what() << std::endl;
        }
      summary.set("wall_time_s",
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      summary.write(dir + "/summary.json");
      OutputDirectory::finish(target, code);
    });
    code = Utilities::MPI::broadcast(comm, code, 0);
    if (summary_out)
      *summary_out = summary;
    return code;
  }

  void declare_output(ParameterHandler &prm, const std::string &snapshots)
  {
    prm.declare_entry("directory", "output", Patterns::Anything(), "Folder for all output.");
    prm.declare_entry("replace existing output",
                      "true",
                      Patterns::Bool(),
                      "false: refuse to write into a non-empty folder.");
    prm.declare_entry("progress", "true", Patterns::Bool(), "Print progress lines.");
    prm.declare_entry("snapshot interval",
                      "0",
                      Patterns::Anything(),
                      "Steps between snapshots particles_NNNN.vtu (" + snapshots +
                        ") listed in particles.pvd for ParaView; 0: none.");
  }

  void parse_output(ParameterHandler   &prm,
                    const unsigned long steps,
                    std::string        &directory,
                    bool               &replace_existing_output,
                    bool               &progress,
                    unsigned int       &snapshot_interval)
  {
    directory               = trim(prm.get("directory"));
    replace_existing_output = prm.get_bool("replace existing output");
    progress                = prm.get_bool("progress");
    snapshot_interval       = get_count(prm, "output/", "snapshot interval", 0, 1000000000);
    require(steps == 0 || snapshot_interval == 0 || steps / snapshot_interval <= 100000,
            "output/snapshot interval",
            prm.get("snapshot interval"),
            "0 or an interval that writes at most 100000 snapshots");
  }

  void parse_sampling_window(ParameterHandler   &prm,
                             const unsigned long steps,
                             unsigned int       &start,
                             unsigned int       &interval)
  {
    start    = get_count(prm, "sampling/", "start", 0, 1000000000);
    interval = get_count(prm, "sampling/", "interval", 1, 1000000000);
    require(start < steps,
            "sampling/start",
            prm.get("start"),
            "a step before time stepping/steps = " + std::to_string(steps));
  }

  void write_checkpoint(const std::string &dir, const std::function<void(std::ostream &)> &write)
  {
    std::ostringstream out(std::ios::binary);
    write(out);
    std::filesystem::create_directories(dir + "/checkpoint");
    write_file_atomically(dir + "/checkpoint/state.bin", out.str());
  }

  unsigned long
  first_step_after_checkpoint(const std::string                                  &dir,
                              const bool                                          resume,
                              const bool                                          progress,
                              Summary                                            &summary,
                              const std::function<std::uint64_t(std::istream &)> &read)
  {
    const std::string file = dir + "/checkpoint/state.bin";
    if (!resume || !std::filesystem::exists(file))
      return 1;
    std::ifstream       in(file, std::ios::binary);
    const unsigned long first = read(in) + 1;
    summary.set_measure("resumed_at_step", first);
    if (progress)
      std::cout << "resuming " << dir << " at step " << first << std::endl;
    return first;
  }

  void declare_lattice(ParameterHandler &prm)
  {
    prm.declare_entry("box",
                      "20, 20",
                      Patterns::Anything(),
                      "Box lengths, one per dimension, each a multiple of the lattice "
                      "spacing and at least three kernel cut-offs.");
    prm.declare_entry("lattice spacing", "1", Patterns::Anything(), "Initial spacing (> 0).");
    prm.declare_entry("kernel", "lucy", Patterns::Anything(), "lucy or wendland (Wendland C2).");
    prm.declare_entry(
      "cutoff", "3", Patterns::Anything(), "Kernel cut-off over the spacing (1.5..6).");
  }

  int checkpoint_after_step(const unsigned long                    step,
                            const unsigned long                    steps,
                            const CheckpointSettings              &checkpoint,
                            std::chrono::steady_clock::time_point &last,
                            const std::function<void()>           &save,
                            Summary                               &summary,
                            const std::string                     &dir)
  {
    if (Interruption::requested())
      {
        save();
        return interrupted(summary, step, dir);
      }
    if (step < steps && checkpoint.due(step, last))
      {
        save();
        last = std::chrono::steady_clock::now();
      }
    return -1;
  }
} // namespace micropolar::particles::run_support
