#include "test_support.h"

#include <micropolar/continuum/parameters.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace micropolar::testing
{
  std::string source_path(const std::string &relative)
  {
    return std::string(MICROPOLAR_SOURCE_DIR) + "/" + relative;
  }

  double fast_chute_lid_speed()
  {
    const double pi = 3.141592653589793, theta = 18 * pi / 180, mu = 0.5, a = 0.05, rho0 = 0.64;
    const double rho = std::pow(10 * std::tan(theta) / (3 * std::sqrt(10.) * mu), 3);
    return 2. / 3 * std::sqrt(50 * std::cos(theta) * (rho0 - rho) / (3 * a * a * rho0));
  }

  std::string str(const double x)
  {
    std::ostringstream s;
    s.precision(17);
    s << x;
    return s.str();
  }

  std::string read_text(const std::string &file_name)
  {
    std::ifstream in(file_name);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }

  Profile read_profile(const std::string &file_name)
  {
    Profile       profile;
    std::ifstream in(file_name);
    std::string   line;
    std::getline(in, line); // "# time = ..."
    std::getline(in, profile.header);
    while (std::getline(in, line))
      {
        std::vector<double> row;
        std::stringstream   stream(line);
        std::string         item;
        while (std::getline(stream, item, ','))
          row.push_back(std::stod(item));
        profile.rows.push_back(row);
      }
    return profile;
  }

  std::vector<double> column(const Profile &profile, const std::string &name)
  {
    const auto names = split_list(profile.header, ',');
    const auto it    = std::find(names.begin(), names.end(), name);
    EXPECT_TRUE(it != names.end()) << "no column " << name << " in " << profile.header;
    std::vector<double> values;
    if (it == names.end())
      return values;
    const std::size_t k = it - names.begin();
    for (const auto &row : profile.rows)
      values.push_back(row.at(k));
    return values;
  }

  std::string last_profile(const std::string &folder)
  {
    std::string last;
    for (const auto &entry : std::filesystem::directory_iterator(folder))
      {
        const std::string name = entry.path().filename().string();
        if (name.rfind("profile_", 0) == 0 &&
            name > std::filesystem::path(last).filename().string())
          last = entry.path().string();
      }
    return last;
  }


  Summary run_scene(const std::string                        &prm_file,
                    const std::string                        &name,
                    const std::map<std::string, std::string> &changes,
                    MPI_Comm                                  communicator,
                    int                                      *exit_code)
  {
    dealii::ParameterHandler handler;
    Parameters::declare(handler);
    read_parameter_file(handler, source_path(prm_file));
    set_entry(handler, "output/directory", "test_output/" + name);
    set_entry(handler, "output/progress", "false");
    set_entry(handler, "output/print timings", "false");
    for (const auto &[path, value] : changes)
      set_entry(handler, path, value);
    // each test reads the files of its own run: an earlier run of the test
    // would be kept in place of a failed one (OutputDirectory)
    if (dealii::Utilities::MPI::this_mpi_process(communicator) == 0)
      std::filesystem::remove_all("test_output/" + name);
    MPI_Barrier(communicator);
    const Parameters prm = parse_and_check(handler, source_path(prm_file));
    Summary          summary;
    const int        code = run_continuum_job(prm, handler, communicator, &summary);
    if (exit_code)
      *exit_code = code;
    return summary;
  }
} // namespace micropolar::testing
