find_package(GTest REQUIRED)
find_package(orocos_kdl REQUIRED)
include(GoogleTest)

set(ROBOPLACE_TEST_DEFINITIONS
  ROBOPLACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  ROBOPLACE_VENDOR_URDF_DIR="${PROJECT_SOURCE_DIR}/../shared/vendor-urdf"
  ROBOPLACE_BINARY="$<TARGET_FILE:roboplace>")

# One test binary per module: tests/<module>/*_test.cc, linked against that module only, so the
# core tests build without the planner, and only the app tests wait for the executable.
set(ROBOPLACE_TEST_LIBS_core roboplace::core)
set(ROBOPLACE_TEST_LIBS_planner roboplace::planner NLopt::nlopt fcl)
set(ROBOPLACE_TEST_LIBS_report roboplace::report)
set(ROBOPLACE_TEST_LIBS_app roboplace_app)
foreach(module core planner report app)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cc)
  if(NOT sources)
    continue()
  endif()
  add_executable(roboplace_${module}_tests ${sources} ${CMAKE_CURRENT_SOURCE_DIR}/test_support.cc)
  # The tests also reach the libraries' private headers (MODULE/src/), through this path only.
  target_include_directories(roboplace_${module}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
    ${PROJECT_SOURCE_DIR}/core/src ${PROJECT_SOURCE_DIR}/planner/src
    ${PROJECT_SOURCE_DIR}/report/src)
  target_link_libraries(roboplace_${module}_tests PRIVATE ${ROBOPLACE_TEST_LIBS_${module}}
    GTest::gtest_main GTest::gmock ${orocos_kdl_LIBRARIES} urdfdom::urdfdom_model fmt::fmt
    yaml-cpp nlohmann_json::nlohmann_json)
  target_include_directories(roboplace_${module}_tests SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
  target_compile_options(roboplace_${module}_tests PRIVATE ${ROBOPLACE_WARNINGS})
  target_compile_definitions(roboplace_${module}_tests PRIVATE ${ROBOPLACE_TEST_DEFINITIONS})
  if(module STREQUAL "app")
    add_dependencies(roboplace_${module}_tests roboplace)
  endif()
  gtest_discover_tests(roboplace_${module}_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()

# The documentation's links: every file and #heading that README.md and docs/*.md link to exists.
add_test(NAME DocLinks.EveryLinkOfTheDocsNamesAFileOrHeadingThatExists
  COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check-doc-links.sh ${PROJECT_SOURCE_DIR})

# The Slurm job scripts of docs/sweeps.md (scripts/slurm/) under a private one-node Slurm that the
# test starts and stops itself (root only: exit 77, shown as skipped, where it cannot start one).
# PROCESSORS 2: its node has 2 CPUs, and the two tests do not run at once.
add_test(NAME Slurm.SweepArrayMergesToTheOneMachineSweepAndACancelledTaskResumes
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_test.sh sweep $<TARGET_FILE:roboplace>
    ${PROJECT_SOURCE_DIR})
add_test(NAME Slurm.MonteCarloArrayMergesToTheOneMachineStudy
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_test.sh montecarlo
    $<TARGET_FILE:roboplace> ${PROJECT_SOURCE_DIR})
add_test(NAME Slurm.DocsShowTheJobScriptsAsTheyAre
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_test.sh doc ${PROJECT_SOURCE_DIR})
set_tests_properties(Slurm.SweepArrayMergesToTheOneMachineSweepAndACancelledTaskResumes
  Slurm.MonteCarloArrayMergesToTheOneMachineStudy
  PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77 PROCESSORS 2 LABELS slurm)
set_tests_properties(Slurm.DocsShowTheJobScriptsAsTheyAre PROPERTIES TIMEOUT 60 LABELS slurm)
