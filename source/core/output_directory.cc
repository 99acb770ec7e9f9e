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
    std::filesystem::create_directories(path);
  }
} // namespace micropolar
