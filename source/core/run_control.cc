#include <micropolar/core/input_error.h>
#include <micropolar/core/parameter_file.h>
#include <micropolar/core/run_control.h>

#include <csignal>
#include <map>
#include <sstream>

namespace micropolar
{
  namespace
  {
    volatile std::sig_atomic_t received_signal = 0;

    extern "C" void record_signal(const int signal)
    {
      received_signal = signal;
    }

    std::map<std::string, std::string> read_record(const std::string &record)
    {
      std::map<std::string, std::string> entries;
      std::istringstream                 in(record);
      std::string                        line;
      while (std::getline(in, line))
        {
          const auto eq = line.find(" = ");
          if (eq != std::string::npos)
            entries[line.substr(0, eq)] = line.substr(eq + 3);
        }
      return entries;
    }
  } // namespace

  void Interruption::install()
  {
    struct sigaction action = {};
    action.sa_handler       = record_signal;
    sigemptyset(&action.sa_mask);
    sigaction(SIGTERM, &action, nullptr);
    sigaction(SIGINT, &action, nullptr);
  }

  bool Interruption::requested()
  {
    return received_signal != 0;
  }

  bool Interruption::requested(MPI_Comm communicator)
  {
    return dealii::Utilities::MPI::max(int(requested()), communicator) != 0;
  }

  std::string Interruption::signal_name()
  {
    return received_signal == SIGTERM ? "SIGTERM" : received_signal == SIGINT ? "SIGINT" : "";
  }

  void CheckpointSettings::declare(dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("checkpoint");
    prm.declare_entry("interval steps",
                      "0",
                      dealii::Patterns::Anything(),
                      "Write a checkpoint every this many steps (0: not by step count). "
                      "SIGTERM and SIGINT always write one; 'micropolar --resume FILE.prm' "
                      "continues from the last.");
    prm.declare_entry("interval seconds",
                      "600",
                      dealii::Patterns::Anything(),
                      "Write a checkpoint every this many seconds of wall time (0: not by time).");
    prm.leave_subsection();
  }

  void CheckpointSettings::parse(dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("checkpoint");
    interval_steps   = get_count(prm, "checkpoint/", "interval steps", 0, 1000000000);
    interval_seconds = get_number(prm, "checkpoint/", "interval seconds");
    require(interval_seconds >= 0,
            "checkpoint/interval seconds",
            prm.get("interval seconds"),
            ">= 0 (0: not by wall time)");
    prm.leave_subsection();
  }

  bool CheckpointSettings::due(const unsigned long                         step,
                               const std::chrono::steady_clock::time_point last) const
  {
    if (interval_steps > 0 && step % interval_steps == 0)
      return true;
    return interval_seconds > 0 &&
           std::chrono::duration<double>(std::chrono::steady_clock::now() - last).count() >=
             interval_seconds;
  }

  std::string parameter_record(const dealii::ParameterHandler &handler)
  {
    std::ostringstream printed;
    handler.print_parameters(printed,
                             dealii::ParameterHandler::OutputStyle(
                               dealii::ParameterHandler::PRM | dealii::ParameterHandler::Short));
    std::istringstream       in(printed.str());
    std::string              line, record;
    std::vector<std::string> path;
    while (std::getline(in, line))
      {
        const std::string t = trim(line);
        if (t.rfind("subsection ", 0) == 0)
          path.push_back(trim(t.substr(11)));
        else if (t == "end" && !path.empty())
          path.pop_back();
        else if (t.rfind("set ", 0) == 0)
          {
            const auto  eq   = t.find('=');
            std::string name = trim(t.substr(4, eq - 4));
            for (auto it = path.rbegin(); it != path.rend(); ++it)
              name = *it + "/" + name;
            record += name + " = " + trim(t.substr(eq + 1)) + '\n';
          }
      }
    return record;
  }

  void require_same_parameters(const std::string           &saved,
                               const std::string           &current,
                               const std::set<std::string> &free)
  {
    const auto before = read_record(saved), now = read_record(current);
    for (const auto &[name, value] : now)
      {
        if (free.count(name) > 0)
          continue;
        const auto it = before.find(name);
        require(it != before.end() && it->second == value,
                name,
                value,
                "the value the checkpoint was written with, " +
                  (it == before.end() ? std::string("(none)") : "'" + it->second + "'") +
                  " (a resumed run must be the same run; start a new one to change it)");
      }
  }
} // namespace micropolar
