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
set(ROBOPLACE_TEST_LIBS_planner roboplace::planner NLopt::nlopt)
set(ROBOPLACE_TEST_LIBS_report roboplace::report)
set(ROBOPLACE_TEST_LIBS_app roboplace_app)
foreach(module core planner report app)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cc)
  if(NOT sources)
    continue()
  endif()
  add_executable(roboplace_${module}_tests ${sources} ${CMAKE_CURRENT_SOURCE_DIR}/test_support.cc)
  target_include_directories(roboplace_${module}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
    ${PROJECT_SOURCE_DIR}/planner/src)
  target_link_libraries(roboplace_${module}_tests PRIVATE ${ROBOPLACE_TEST_LIBS_${module}}
    GTest::gtest_main GTest::gmock ${orocos_kdl_LIBRARIES} urdfdom::urdfdom_model fmt::fmt
    yaml-cpp nlohmann_json::nlohmann_json)
  target_include_directories(roboplace_${module}_tests PRIVATE ${orocos_kdl_INCLUDE_DIRS})
  target_compile_definitions(roboplace_${module}_tests PRIVATE ${ROBOPLACE_TEST_DEFINITIONS})
  if(module STREQUAL "app")
    add_dependencies(roboplace_${module}_tests roboplace)
  endif()
  gtest_discover_tests(roboplace_${module}_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()
