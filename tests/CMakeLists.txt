find_package(GTest REQUIRED)
find_package(MPI REQUIRED)

add_library(micropolar_test_support STATIC test_support.cc gtest_mpi_main.cc)
target_link_libraries(micropolar_test_support micropolar_continuum micropolar_core GTest::gtest)
target_compile_definitions(micropolar_test_support PUBLIC MICROPOLAR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
deal_ii_setup_target(micropolar_test_support)

foreach(_name kinematics laws parameters verification frictional inertial fluctuation_energy fast_flow mpi_consistency)
  add_executable(test_${_name} test_${_name}.cc)
  target_link_libraries(test_${_name} micropolar_test_support micropolar_continuum micropolar_core GTest::gtest)
  deal_ii_setup_target(test_${_name})
endforeach()

add_executable(test_particles test_particles.cc)
find_package(ZLIB REQUIRED) # to read back the compressed particle snapshots
target_link_libraries(test_particles micropolar_test_support micropolar_particles micropolar_core GTest::gtest ZLIB::ZLIB)
deal_ii_setup_target(test_particles)

# the small pure-C++ tests of core and the time stepper in one executable
add_executable(test_core test_summary.cc test_least_squares.cc test_time_stepper.cc)
target_link_libraries(test_core micropolar_continuum micropolar_core GTest::gtest GTest::gtest_main)
deal_ii_setup_target(test_core)

add_executable(test_lubrication test_lubrication.cc)
target_link_libraries(test_lubrication micropolar_particles GTest::gtest GTest::gtest_main)

add_executable(test_grains test_grains.cc)
target_link_libraries(test_grains micropolar_test_support micropolar_particles micropolar_core GTest::gtest)
deal_ii_setup_target(test_grains)

add_executable(test_coupling test_coupling.cc)
target_link_libraries(test_coupling micropolar_coupling micropolar_particles GTest::gtest GTest::gtest_main)
deal_ii_setup_target(test_coupling)

add_executable(test_calibration test_calibration.cc)
target_link_libraries(test_calibration micropolar_test_support micropolar_coupling micropolar_particles micropolar_continuum micropolar_core GTest::gtest)
deal_ii_setup_target(test_calibration)

add_executable(test_contacts test_contacts.cc)
target_link_libraries(test_contacts micropolar_particles GTest::gtest GTest::gtest_main)

add_executable(test_magnetic test_magnetic.cc)
target_link_libraries(test_magnetic micropolar_particles GTest::gtest GTest::gtest_main)

add_executable(test_magnetic_beads test_magnetic_beads.cc)
target_link_libraries(test_magnetic_beads micropolar_test_support micropolar_particles micropolar_core GTest::gtest)
deal_ii_setup_target(test_magnetic_beads)

add_executable(test_thermal_sdpd test_thermal_sdpd.cc)
target_link_libraries(test_thermal_sdpd micropolar_test_support micropolar_particles micropolar_core GTest::gtest)
deal_ii_setup_target(test_thermal_sdpd)

set(_work ${CMAKE_CURRENT_BINARY_DIR})
# Every GoogleTest case is its own ctest entry (ctest -j 2 runs them side
# by side, a failure names the case).
# The particle cases run on one OpenMP thread each (MICROPOLAR_TEST_THREADS:
# their results do not depend on the thread count), so that ctest -j 2 runs
# two side by side; two-thread runs side by side would oversubscribe the
# machine, and OpenMP's barriers then spin (a 4x slow-down measured). The
# regression scenes of the particle module set one thread in their files.
include(GoogleTest)
foreach(_name kinematics laws parameters verification frictional inertial fluctuation_energy fast_flow lubrication contacts coupling core)
  gtest_discover_tests(test_${_name}
    WORKING_DIRECTORY ${_work}
    TEST_PREFIX "${_name}."
    PROPERTIES TIMEOUT 1800
    DISCOVERY_TIMEOUT 60)
endforeach()
gtest_discover_tests(test_particles
  WORKING_DIRECTORY ${_work}
  TEST_PREFIX "particles."
  PROPERTIES TIMEOUT 1800 ENVIRONMENT MICROPOLAR_TEST_THREADS=1
  DISCOVERY_TIMEOUT 60)
gtest_discover_tests(test_grains
  WORKING_DIRECTORY ${_work}
  TEST_PREFIX "grains."
  PROPERTIES TIMEOUT 1800 ENVIRONMENT MICROPOLAR_TEST_THREADS=1
  DISCOVERY_TIMEOUT 60)
gtest_discover_tests(test_magnetic
  WORKING_DIRECTORY ${_work}
  TEST_PREFIX "magnetic."
  PROPERTIES TIMEOUT 1800 ENVIRONMENT MICROPOLAR_TEST_THREADS=1
  DISCOVERY_TIMEOUT 60)
gtest_discover_tests(test_magnetic_beads
  WORKING_DIRECTORY ${_work}
  TEST_PREFIX "magnetic_beads."
  PROPERTIES TIMEOUT 1800
  DISCOVERY_TIMEOUT 60)
gtest_discover_tests(test_thermal_sdpd
  WORKING_DIRECTORY ${_work}
  TEST_PREFIX "thermal_sdpd."
  PROPERTIES TIMEOUT 1800 ENVIRONMENT MICROPOLAR_TEST_THREADS=1
  DISCOVERY_TIMEOUT 60)
gtest_discover_tests(test_calibration
  WORKING_DIRECTORY ${_work}
  TEST_PREFIX "calibration."
  PROPERTIES TIMEOUT 1800 ENVIRONMENT MICROPOLAR_TEST_THREADS=1
  DISCOVERY_TIMEOUT 60)

# Regression scenes (tests/regression/README.md): each runs the executable
# and compares its summary.json with the stored one.
add_executable(compare_summary compare_summary.cc)
target_link_libraries(compare_summary micropolar_core)
deal_ii_setup_target(compare_summary)
file(GLOB _regression_scenes ${CMAKE_CURRENT_SOURCE_DIR}/regression/*.prm)
foreach(_scene ${_regression_scenes})
  get_filename_component(_name ${_scene} NAME_WE)
  add_test(NAME regression.${_name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/regression/run.sh $<TARGET_FILE:micropolar>
                   $<TARGET_FILE:compare_summary> ${_scene}
                   ${CMAKE_CURRENT_SOURCE_DIR}/regression/expected/${_name}.json
           WORKING_DIRECTORY ${_work})
  set_tests_properties(regression.${_name} PROPERTIES TIMEOUT 900)
endforeach()

# The same scene on 1 and 2 MPI ranks.
find_program(MPIEXEC_PROGRAM NAMES mpirun mpiexec REQUIRED)
add_test(NAME mpi_consistency_np2
         COMMAND ${MPIEXEC_PROGRAM} --oversubscribe -np 2 $<TARGET_FILE:test_mpi_consistency>
         WORKING_DIRECTORY ${_work})
set_tests_properties(mpi_consistency_np2 PROPERTIES
  ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1"
  TIMEOUT 900 PROCESSORS 2)

# Independent particle states over two ranks.
add_test(NAME particle_states_np2
         COMMAND ${MPIEXEC_PROGRAM} --oversubscribe -np 2 $<TARGET_FILE:test_particles> --gtest_filter=SdpdStates.*
         WORKING_DIRECTORY ${_work})
set_tests_properties(particle_states_np2 PROPERTIES
  ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1"
  TIMEOUT 900 PROCESSORS 2)

# Every parameter file of prm/ and benchmarks/ parses and checks.
file(GLOB_RECURSE _prm_files RELATIVE ${CMAKE_SOURCE_DIR}
     ${CMAKE_SOURCE_DIR}/prm/*.prm ${CMAKE_SOURCE_DIR}/benchmarks/*.prm)
list(FILTER _prm_files EXCLUDE REGEX "/results/")
foreach(_file ${_prm_files})
  string(REPLACE "/" "_" _test ${_file})
  add_test(NAME check_${_test} COMMAND micropolar --check ${CMAKE_SOURCE_DIR}/${_file}
           WORKING_DIRECTORY ${_work})
endforeach()

# The executable on bad input: exit code 2, a message naming the parameter,
# no output folder created or changed.
add_test(NAME bad_input_executable
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bad_input.sh $<TARGET_FILE:micropolar> ${CMAKE_SOURCE_DIR}
         WORKING_DIRECTORY ${_work})

# Reliability: the cases that ran silently wrong, crashed, hung under MPI or
# lost a user's files (tests/reliability.sh lists them).
add_test(NAME reliability_executable
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/reliability.sh $<TARGET_FILE:micropolar> ${CMAKE_SOURCE_DIR} ${MPIEXEC_PROGRAM}
         WORKING_DIRECTORY ${_work})
set_tests_properties(reliability_executable PROPERTIES
  ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1"
  TIMEOUT 900 PROCESSORS 2)

# Checkpoint and restart: killed with SIGKILL and resumed, a run ends
# identical to the uninterrupted one, on 1 and 2 ranks.
foreach(_ranks 1 2)
  add_test(NAME kill_resume_np${_ranks}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/kill_resume.sh $<TARGET_FILE:micropolar> ${CMAKE_SOURCE_DIR} ${_ranks} ${MPIEXEC_PROGRAM}
           WORKING_DIRECTORY ${_work})
  set_tests_properties(kill_resume_np${_ranks} PROPERTIES
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1"
    TIMEOUT 900 PROCESSORS ${_ranks})
endforeach()
