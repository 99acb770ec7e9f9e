cmake_minimum_required(VERSION 3.13.4)

find_package(deal.II 9.4 REQUIRED HINTS ${DEAL_II_DIR} $ENV{DEAL_II_DIR})
deal_ii_initialize_cached_variables()

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Release or Debug" FORCE)
endif()

project(micropolar LANGUAGES CXX)

foreach(_feature MPI TRILINOS P4EST)
  if(NOT DEAL_II_WITH_${_feature})
    message(FATAL_ERROR "micropolar needs deal.II configured with ${_feature}")
  endif()
endforeach()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# One library per layer: core knows nothing of the others, continuum and
# particles know core only, coupling knows the particles.
add_library(micropolar_core
  source/core/input_error.cc
  source/core/summary.cc
  source/core/output_directory.cc
  source/core/run_control.cc
  source/core/parameter_file.cc
  source/core/least_squares.cc)
target_include_directories(micropolar_core PUBLIC ${CMAKE_SOURCE_DIR}/include)
# summary.json is written and read with nlohmann::json (Debian: nlohmann-json3-dev);
# least-squares fits use Eigen (libeigen3-dev)
find_package(nlohmann_json 3 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
target_link_libraries(micropolar_core nlohmann_json::nlohmann_json Eigen3::Eigen)
deal_ii_setup_target(micropolar_core)

add_library(micropolar_continuum
  source/continuum/kinematics.cc
  source/continuum/law_registry.cc
  source/continuum/laws/newtonian_law.cc
  source/continuum/laws/frictional_law.cc
  source/continuum/laws/collisional_law.cc
  source/continuum/laws/inertial_law.cc
  source/continuum/laws/suspension_law.cc
  source/continuum/laws/viscous_law.cc
  source/continuum/fast_flow_solutions.cc
  source/continuum/plane_shear_stability.cc
  source/continuum/parameters.cc
  source/continuum/exact_solution.cc
  source/continuum/time_stepper.cc
  source/continuum/fields.cc
  source/continuum/mesh.cc
  source/continuum/vtu_output.cc
  source/continuum/fluctuation_energy.cc
  source/continuum/problem_setup.cc
  source/continuum/problem_assembly.cc
  source/continuum/problem_assembly_fast.cc
  source/continuum/problem_solve.cc
  source/continuum/problem_checkpoint.cc
  source/continuum/problem_output.cc
  source/continuum/problem_measures.cc
  source/continuum/problem_fast_state.cc
  source/continuum/jobs.cc)
target_include_directories(micropolar_continuum PUBLIC ${CMAKE_SOURCE_DIR}/include)
target_link_libraries(micropolar_continuum micropolar_core)
deal_ii_setup_target(micropolar_continuum)

# The particle module: no mesh, only core; threads over particles with OpenMP.
find_package(OpenMP REQUIRED COMPONENTS CXX)
add_library(micropolar_particles
  source/particles/kernel.cc
  source/particles/sdpd.cc
  source/particles/thermal_sdpd.cc
  source/particles/magnetic.cc
  source/particles/chain_sampler.cc
  source/particles/magnetic_beads.cc
  source/particles/bead_job.cc
  source/particles/thermal_job.cc
  source/particles/rigid_body.cc
  source/particles/contact.cc
  source/particles/contact_parameters.cc
  source/particles/grains.cc
  source/particles/grain_job.cc
  source/particles/run_support.cc
  source/particles/particle_job.cc)
target_include_directories(micropolar_particles PUBLIC ${CMAKE_SOURCE_DIR}/include)
target_link_libraries(micropolar_particles micropolar_core OpenMP::OpenMP_CXX)
deal_ii_setup_target(micropolar_particles)
# the pair loops are the hot path of particle scenes; after deal.II's flags,
# whose -O2 would otherwise come last and win
target_compile_options(micropolar_particles PRIVATE $<$<CONFIG:Release>:-O3>)

# The homogenization interface: particle states to continuum fields; it
# knows the particle module (and, for calibration, the continuum).
add_library(micropolar_coupling
  source/coupling/coarse_graining.cc
  source/coupling/particle_snapshots.cc
  source/coupling/mesh_points.cc
  source/coupling/field_average.cc
  source/coupling/shear_state_coarse_graining.cc
  source/coupling/calibration_job.cc
  source/coupling/suspension_calibration.cc)
target_include_directories(micropolar_coupling PUBLIC ${CMAKE_SOURCE_DIR}/include)
target_link_libraries(micropolar_coupling micropolar_continuum micropolar_particles micropolar_core)
deal_ii_setup_target(micropolar_coupling)
target_compile_options(micropolar_coupling PRIVATE $<$<CONFIG:Release>:-O3>)

add_executable(micropolar source/app/main.cc)
target_link_libraries(micropolar micropolar_coupling micropolar_continuum micropolar_particles micropolar_core)
deal_ii_setup_target(micropolar)

option(MICROPOLAR_BUILD_TESTS "Build the test suite" ON)
if(MICROPOLAR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
