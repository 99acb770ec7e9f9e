// Bad input is rejected before any computation, with a message that names
// the parameter (or file) and the allowed values.
#include <micropolar/continuum/jobs.h>
#include <micropolar/core/input_error.h>
#include <micropolar/core/output_directory.h>
#include <micropolar/core/parameter_file.h>
#include <micropolar/core/summary.h>

#include <gtest/gtest.h>

#include "test_support.h"

#include <filesystem>
#include <fstream>

using namespace micropolar;

namespace
{
  /// The Poiseuille scene with one line appended (later lines win).
  std::string write_scene(const std::string &name, const std::string &extra)
  {
    std::filesystem::create_directories("test_input");
    const std::string file = "test_input/" + name + ".prm";
    std::ofstream     out(file);
    out << "include " << micropolar::testing::source_path("prm/micropolar_poiseuille.prm") << "\n"
        << "subsection output\n  set directory = test_output/never_" << name << "\nend\n"
        << extra << "\n";
    return file;
  }

  /// Expects read_and_check to throw InputError naming @p parameter and @p allowed.
  void expect_rejected(const std::string &name,
                       const std::string &extra,
                       const std::string &parameter,
                       const std::string &allowed)
  {
    const std::string file = write_scene(name, extra);
    try
      {
        ParameterHandler handler;
        read_and_check(handler, file);
        FAIL() << "accepted bad input: " << extra;
      }
    catch (const InputError &e)
      {
        const std::string message = e.what();
        EXPECT_NE(message.find(parameter), std::string::npos) << message;
        EXPECT_NE(message.find(allowed), std::string::npos) << message;
      }
    EXPECT_FALSE(std::filesystem::exists("test_output/never_" + name));
  }
} // namespace

TEST(BadInput, GoodSceneIsAccepted)
{
  ParameterHandler handler;
  EXPECT_NO_THROW(read_and_check(handler, write_scene("good", "")));
}

TEST(BadInput, UnknownParameter)
{
  expect_rejected("unknown",
                  "subsection material\n set grain radiuss = 0.1\nend",
                  "grain radiuss",
                  "print-parameters");
}

TEST(BadInput, NonPositiveGrainRadius)
{
  expect_rejected(
    "radius", "subsection material\n set grain radius = 0\nend", "material/grain radius", "> 0");
}

TEST(BadInput, NegativeViscosity)
{
  expect_rejected("chi",
                  "subsection material\n subsection newtonian\n  set chi = -1\n end\nend",
                  "material/newtonian/chi",
                  "a number > 0");
}

TEST(BadInput, DegreeZero)
{
  expect_rejected("degree",
                  "subsection discretization\n set pressure degree = 0\nend",
                  "discretization/pressure degree",
                  "from 1 to 4");
}

TEST(BadInput, UnknownLaw)
{
  expect_rejected(
    "law", "subsection material\n set law = bingham\nend", "material/law", "newtonian");
}

TEST(BadInput, UnknownBoundaryType)
{
  expect_rejected("boundary",
                  "subsection boundary conditions\n set velocity = 2: sticky, 3: no-slip\nend",
                  "boundary conditions/velocity",
                  "no-slip, prescribed, exact, traction-free");
}

TEST(BadInput, BoundaryIdNotInMesh)
{
  expect_rejected("boundary_id",
                  "subsection boundary conditions\n set velocity = 7: no-slip\nend",
                  "boundary conditions/velocity",
                  "boundary ids of the mesh: 0, 1, 2, 3");
}

TEST(BadInput, WrongNumberOfComponents)
{
  expect_rejected(
    "components",
    "subsection verification\n set exact solution = none\n set convergence cycles = 2\nend\n"
    "subsection scene\n set job = run\nend\n"
    "subsection loads\n set body force = 1\nend",
    "loads/body force",
    "2 expressions");
}

TEST(BadInput, UnparsableExpression)
{
  expect_rejected("expression",
                  "subsection scene\n set job = run\nend\nsubsection verification\n set exact "
                  "solution = none\nend\n"
                  "subsection loads\n set body force = sin(x; 0\nend",
                  "loads/body force",
                  "expressions in x, y");
}

TEST(BadInput, MissingParameterFile)
{
  try
    {
      ParameterHandler handler;
      read_and_check(handler, "test_input/does_not_exist.prm");
      FAIL();
    }
  catch (const InputError &e)
    {
      EXPECT_NE(std::string(e.what()).find("does_not_exist.prm"), std::string::npos);
    }
}

TEST(BadInput, MissingMeshFile)
{
  expect_rejected(
    "mesh_missing",
    "subsection geometry\n set mesh source = gmsh\n set mesh file = /nonexistent/channel.msh\nend",
    "geometry/mesh file",
    "an existing, readable Gmsh .msh file");
}

TEST(BadInput, UnparsableMeshFile)
{
  std::filesystem::create_directories("test_input");
  {
    std::ofstream out("test_input/broken.msh");
    out << "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n3\n1 0 0 0\nthis is not a node\n";
  }
  expect_rejected("mesh_broken",
                  "subsection geometry\n set mesh source = gmsh\n set mesh file = " +
                    std::filesystem::absolute("test_input/broken.msh").string() + "\nend",
                  "geometry/mesh file",
                  "Gmsh .msh file");
}

TEST(BadInput, BadGeneratorArguments)
{
  expect_rejected("generator",
                  "subsection geometry\n set generator arguments = 1,8 : 0,-1\nend",
                  "geometry/generator arguments",
                  "GridGenerator");
}

TEST(BadInput, ExistingOutputIsKeptWhenAsked)
{
  // an earlier run: its files and the manifest that lists them
  std::filesystem::remove_all("test_output/keep_me");
  std::filesystem::create_directories("test_output/keep_me");
  {
    std::ofstream out("test_output/keep_me/result.txt");
    out << "earlier result\n";
    std::ofstream("test_output/keep_me/.micropolar-manifest") << "result.txt\n";
  }
  const std::string file = write_scene("keep",
                                       "subsection output\n set directory = test_output/keep_me\n"
                                       " set replace existing output = false\nend");
  ParameterHandler  handler;
  EXPECT_THROW(read_and_check(handler, file), InputError);
  std::ifstream in("test_output/keep_me/result.txt");
  std::string   line;
  std::getline(in, line);
  EXPECT_EQ(line, "earlier result");
}

// A run writes into the staging folder and moves its files in at the end:
// the files of the earlier run (its manifest) are removed, nothing else.
TEST(OutputFolder, ReplacingRemovesOnlyEarlierRunOutput)
{
  namespace fs             = std::filesystem;
  const std::string folder = "test_output/replace_me";
  fs::remove_all(folder);
  fs::create_directories(folder);
  for (const std::string name :
       {"solution_0042.vtu", "profile_0042.csv", "summary.json", "notes.txt", "solutions.xlsx"})
    std::ofstream(folder + "/" + name) << "earlier\n";
  std::ofstream(folder + "/.micropolar-manifest")
    << "profile_0042.csv\nsolution_0042.vtu\nsummary.json\n";
  OutputDirectory::check(folder, true);
  const std::string stage = OutputDirectory::begin(folder);
  // the earlier run is untouched while this one runs
  EXPECT_TRUE(fs::exists(folder + "/solution_0042.vtu"));
  write_file_atomically(stage + "/summary.json", "new\n");
  OutputDirectory::commit(folder);
  EXPECT_FALSE(fs::exists(folder + "/solution_0042.vtu"));
  EXPECT_FALSE(fs::exists(folder + "/profile_0042.csv"));
  EXPECT_EQ(micropolar::testing::read_text(folder + "/summary.json"), "new\n");
  EXPECT_EQ(micropolar::testing::read_text(folder + "/notes.txt"), "earlier\n");
  EXPECT_EQ(micropolar::testing::read_text(folder + "/solutions.xlsx"), "earlier\n");
  EXPECT_EQ(micropolar::testing::read_text(folder + "/.micropolar-manifest"), "summary.json\n");
  EXPECT_FALSE(fs::exists(stage));
}

// A file of a name a run writes that no run of this program wrote (no
// manifest lists it) is the user's: the folder is refused, not overwritten.
TEST(OutputFolder, UsersFilesOfOutputNamesAreRefused)
{
  namespace fs             = std::filesystem;
  const std::string folder = "test_output/users_summary";
  fs::remove_all(folder);
  fs::create_directories(folder);
  std::ofstream(folder + "/summary.json") << "the user's\n";
  EXPECT_THROW(OutputDirectory::check(folder, true), InputError);
  EXPECT_TRUE(OutputDirectory::is_output_name("solution_0003.1.vtu"));
  EXPECT_TRUE(OutputDirectory::is_output_name("state_0002"));
  EXPECT_FALSE(OutputDirectory::is_output_name("solutions.xlsx"));
  EXPECT_FALSE(OutputDirectory::is_output_name("profile_picture.png"));
}

// The module of a file is read with deal.II's comment syntax: a trailing
// comment after 'set module' or after 'end' does not hide the entry (both
// were refused as unknown modules before), an escaped '\#' stays text, and
// a 'set module' inside a subsection is not the file's module.
TEST(ModuleOf, CommentsAndNesting)
{
  std::filesystem::create_directories("test_input");
  auto module_of_text = [](const std::string &name, const std::string &text) {
    const std::string file = "test_input/module_" + name + ".prm";
    std::ofstream(file) << text;
    return module_of(file);
  };
  EXPECT_EQ(module_of_text("trailing", "set module = particles  # SDPD\n"), "particles");
  EXPECT_EQ(module_of_text("end_comment",
                           "subsection scene # the scene\n  set name = x\nend # done\n"
                           "set module = particles\n"),
            "particles");
  EXPECT_EQ(module_of_text("nested", "subsection scene\n  set module = particles\nend\n"),
            "continuum");
  EXPECT_EQ(module_of_text("commented_out", "# set module = particles\n"), "continuum");
  EXPECT_EQ(module_of_text("none", "set dimension = 2\n"), "continuum");
}

// An exact solution by expressions needs its velocity, with one expression
// per component.
TEST(BadInput, ExactSolutionByExpressions)
{
  expect_rejected("exact_missing",
                  "subsection verification\n set exact solution = expressions\nend",
                  "verification/exact velocity",
                  "the exact velocity with exact solution = expressions");
  expect_rejected("exact_components",
                  "subsection verification\n set exact solution = expressions\n"
                  " set exact velocity = y\nend",
                  "verification/exact velocity",
                  "2 expressions separated by ';'");
}
