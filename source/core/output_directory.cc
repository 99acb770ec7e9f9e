#include <deal.II/base/mpi.h>

#include <micropolar/core/input_error.h>
#include <micropolar/core/output_directory.h>
#include <micropolar/core/run_control.h>
#include <micropolar/core/summary.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>
#include <set>
#include <system_error>
#include <unistd.h>

namespace micropolar
{
  namespace fs = std::filesystem;

  namespace
  {
    const std::string staging_name  = ".micropolar-run";
    const std::string manifest_name = ".micropolar-manifest";

    std::set<std::string> read_manifest(const std::string &target)
    {
      std::set<std::string> files;
      std::ifstream         in(fs::path(target) / manifest_name);
      std::string           line;
      while (std::getline(in, line))
        if (!line.empty())
          files.insert(line);
      return files;
    }

    bool writable(const fs::path &folder)
    {
      return ::access(folder.c_str(), W_OK | X_OK) == 0;
    }
  } // namespace

  std::string OutputDirectory::staging(const std::string &target)
  {
    return (fs::path(target) / staging_name).string();
  }

  std::string OutputDirectory::checkpoint(const std::string &target)
  {
    return (fs::path(staging(target)) / "checkpoint").string();
  }

  bool OutputDirectory::has_earlier_run(const std::string &target)
  {
    std::error_code error;
    return fs::exists(fs::path(target) / manifest_name, error);
  }

  bool OutputDirectory::is_output_name(const std::string &name)
  {
    static const std::regex pattern(
      "solution(_[0-9]+(\\.[0-9]+)?\\.(vtu|pvtu)|\\.pvd)|profile(_[0-9]+)?\\.csv|"
      "particles(_[0-9]+\\.vtu|\\.pvd)|statistics\\.csv|samples\\.csv|summary\\.json|"
      "parameters_used\\.prm|state_[0-9]+|initial_state\\.data");
    return std::regex_match(name, pattern);
  }

  void
  OutputDirectory::check(const std::string &target, const bool replace_existing, const bool resume)
  {
    const std::string entry = "output/directory";
    require(!target.empty(), entry, "", "a non-empty folder name");
    std::error_code error;
    if (!fs::exists(target, error))
      {
        require(!resume,
                entry,
                target,
                "the folder of an interrupted run with --resume (it does not exist)");
        // the first ancestor that exists must be a writable folder
        fs::path ancestor = fs::absolute(target).parent_path();
        while (!ancestor.empty() && !fs::exists(ancestor, error) &&
               ancestor != ancestor.root_path())
          ancestor = ancestor.parent_path();
        require(fs::is_directory(ancestor, error),
                entry,
                target,
                "a folder that can be created (" + ancestor.string() + " is not a folder)");
        require(writable(ancestor),
                entry,
                target,
                "a folder that can be created (" + ancestor.string() + " is not writable)");
        return;
      }
    require(fs::is_directory(target, error),
            entry,
            target,
            "a folder (the path exists and is not a folder)");
    require(writable(target), entry, target, "a writable folder");
    if (resume)
      {
        require(fs::is_directory(staging(target), error),
                entry,
                target,
                "the folder of an interrupted run with --resume (it has no " + staging_name +
                  " folder: the run ended, or never started)");
        return;
      }
    const std::set<std::string> ours = read_manifest(target);
    std::string                 foreign;
    for (const auto &item : fs::directory_iterator(target, error))
      {
        const std::string name = item.path().filename().string();
        if (name == staging_name || name == manifest_name || ours.count(name) > 0)
          continue;
        if (is_output_name(name))
          foreign += (foreign.empty() ? "" : ", ") + name;
      }
    require(foreign.empty(),
            entry,
            target,
            "a folder without files of the names a run writes that this program did not write "
            "there (found: " +
              foreign + "); move them, or choose another folder");
    require(replace_existing || ours.empty(),
            entry,
            target,
            "a folder without an earlier run, or 'set replace existing output = true' (the "
            "folder holds earlier output)");
  }

  std::string OutputDirectory::begin(const std::string &target, const bool resume)
  {
    const fs::path stage = staging(target);
    fs::create_directories(target);
    if (!resume)
      {
        fs::remove_all(stage); // what an earlier, killed run left there
        fs::create_directories(stage);
      }
    // a folder that refuses files (read-only, full) fails here, before the first step
    const std::string probe = (stage / ".write-check").string();
    write_file_atomically(probe, "micropolar\n");
    fs::remove(probe);
    return stage.string();
  }

  void OutputDirectory::commit(const std::string &target)
  {
    const fs::path stage = staging(target);
    // the checkpoints (of the run, and of the states of a multi-state run)
    std::vector<fs::path> checkpoints;
    for (const auto &item : fs::recursive_directory_iterator(stage))
      if (item.is_directory() && item.path().filename() == "checkpoint")
        checkpoints.push_back(item.path());
    for (const auto &folder : checkpoints)
      fs::remove_all(folder);
    std::vector<std::string> staged;
    for (auto it = fs::recursive_directory_iterator(stage);
         it != fs::recursive_directory_iterator();
         ++it)
      if (it->is_regular_file() && it->path().extension() != ".partial")
        staged.push_back(fs::relative(it->path(), stage).string());
    std::sort(staged.begin(), staged.end());

    const std::set<std::string> earlier = read_manifest(target);
    for (const auto &name : staged)
      if (earlier.count(name) == 0 && fs::exists(fs::path(target) / name))
        throw std::runtime_error("cannot move " + name + " into " + target +
                                 ": a file of that name is there that this program did not "
                                 "write; this run's output is kept in " +
                                 stage.string());
    for (const auto &name : earlier)
      {
        std::error_code error;
        fs::remove(fs::path(target) / name, error);
        // folders of the earlier run (state_K/) once they are empty
        for (fs::path parent = fs::path(name).parent_path(); !parent.empty();
             parent          = parent.parent_path())
          if (fs::is_empty(fs::path(target) / parent, error))
            fs::remove(fs::path(target) / parent, error);
      }
    std::string manifest;
    for (const auto &name : staged)
      {
        const fs::path destination = fs::path(target) / name;
        fs::create_directories(destination.parent_path());
        fs::rename(stage / name, destination);
        manifest += name + '\n';
      }
    write_file_atomically((fs::path(target) / manifest_name).string(), manifest);
    fs::remove_all(stage);
  }

  void OutputDirectory::finish(const std::string &target, const int code)
  {
    // an input error found after the run began (by the mesh or the setup)
    // produced no result: nothing of it is published
    if (code == exit_input_error)
      {
        // a resumed run's checkpoint stays where --resume finds it
        if (std::filesystem::exists(checkpoint(target)))
          return;
        std::filesystem::remove_all(staging(target));
        // the folder begin() made for it, if nothing else is in it
        if (std::filesystem::is_directory(target) && std::filesystem::is_empty(target))
          std::filesystem::remove(target);
        return;
      }
    if (code == exit_success || (code != exit_interrupted && !has_earlier_run(target)))
      commit(target);
    else if (code != exit_interrupted)
      std::cerr << "micropolar: the earlier run in " << target
                << " is kept; the output of this failed run is in " << staging(target) << std::endl;
  }

  void on_rank_zero(MPI_Comm communicator, const std::function<void()> &action)
  {
    int         kind = 0; // 0 success, 1 input error, 2 other error
    std::string message, parameter;
    if (dealii::Utilities::MPI::this_mpi_process(communicator) == 0)
      try
        {
          action();
        }
      catch (const InputError &e)
        {
          kind = 1, message = e.what(), parameter = e.parameter();
        }
      catch (const std::exception &e)
        {
          kind = 2, message = e.what();
        }
    if (dealii::Utilities::MPI::n_mpi_processes(communicator) > 1)
      {
        kind      = dealii::Utilities::MPI::broadcast(communicator, kind, 0);
        message   = dealii::Utilities::MPI::broadcast(communicator, message, 0);
        parameter = dealii::Utilities::MPI::broadcast(communicator, parameter, 0);
      }
    if (kind == 1)
      throw InputError::with_message(parameter, message);
    if (kind == 2)
      throw std::runtime_error(message);
  }
} // namespace micropolar
