#include <micropolar/core/input_error.h>
#include <micropolar/core/output_directory.h>

#include <filesystem>
#include <system_error>

namespace micropolar
{
  void OutputDirectory::check(const std::string &path, const bool replace_existing)
  {
    namespace fs = std::filesystem;
    require(!path.empty(), "output/directory", "", "a non-empty folder name");
    std::error_code error;
    if (fs::exists(path, error))
      {
        require(fs::is_directory(path, error),
                "output/directory",
                path,
                "a folder (the path exists and is not a folder)");
        require(replace_existing || fs::is_empty(path, error),
                "output/directory",
                path,
                "an empty or new folder, or 'set replace existing output = "
                "true' (the folder holds earlier output)");
      }
  }

  void OutputDirectory::create(const std::string &path)
  {
    namespace fs = std::filesystem;
    fs::create_directories(path);
    // Replacing earlier output: remove the files a run writes, so that no
    // stale step of an earlier, longer run is mistaken for this run's;
    // other files in the folder are left alone.
    for (const auto &entry : fs::directory_iterator(path))
      {
        const std::string name = entry.path().filename().string();
        const bool        ours = name.rfind("solution", 0) == 0 || name.rfind("profile_", 0) == 0 ||
                          name == "statistics.csv" || name == "summary.json" ||
                          name == "parameters_used.prm";
        if (ours && entry.is_regular_file())
          fs::remove(entry.path());
      }
  }
} // namespace micropolar
