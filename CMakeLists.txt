cmake_minimum_required(VERSION 3.25)
project(roboplace VERSION 0.1.0 LANGUAGES CXX)

# Release with -O2 -DNDEBUG unless told otherwise.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG" CACHE STRING "Release flags" FORCE)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(ROBOPLACE_BUILD_TESTS "Build the test suite" ON)
option(ROBOPLACE_BUILD_BENCHMARKS "Build the Google Benchmark binaries" ON)
option(ROBOPLACE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ROBOPLACE_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (clang only)" OFF)

# Sanitized builds (scripts/test-sanitized.sh): every report is fatal, so a test that triggers
# one fails. Use with -DCMAKE_BUILD_TYPE=RelWithDebInfo for readable stack traces.
if(ROBOPLACE_SANITIZE OR ROBOPLACE_BUILD_FUZZERS)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# Fuzzers (scripts/fuzz.sh): the whole tree gets libFuzzer's coverage instrumentation; only the
# fuzz/ executables link its main().
if(ROBOPLACE_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "ROBOPLACE_BUILD_FUZZERS needs clang (libFuzzer): configure with "
                        "-DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Numeric kernels and Eigen without coverage callbacks (the file says why).
  add_compile_options(-fsanitize=fuzzer-no-link
                      -fsanitize-coverage-ignorelist=${PROJECT_SOURCE_DIR}/fuzz/coverage_ignorelist.txt)
endif()

# Dependencies: Debian packages only. Eigen (NO_MODULE) and FCL before CGAL.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fcl REQUIRED)
find_package(Ceres REQUIRED)
find_package(urdfdom REQUIRED)
find_package(NLopt REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(assimp REQUIRED)
find_package(CGAL REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBEDIT REQUIRED IMPORTED_TARGET libedit)

# The Python module (python/, docs/python.md): on by default when Debian's python3-dev,
# python3-numpy and pybind11-dev are installed, off under the sanitizers (an instrumented module
# does not load into an uninstrumented python3). With another python3 first on the PATH (pyenv),
# configure with -DPython3_EXECUTABLE=/usr/bin/python3.
find_package(Python3 COMPONENTS Interpreter Development.Module NumPy QUIET)
if(Python3_FOUND)
  # Only then: without Python3 found, pybind11's config looks for a Python of its own, and fails
  # the configuration where that one is broken.
  find_package(pybind11 CONFIG QUIET)
endif()
if(Python3_FOUND AND pybind11_FOUND AND NOT ROBOPLACE_SANITIZE AND NOT ROBOPLACE_BUILD_FUZZERS)
  set(ROBOPLACE_PYTHON_DEFAULT ON)
else()
  set(ROBOPLACE_PYTHON_DEFAULT OFF)
endif()
option(ROBOPLACE_BUILD_PYTHON "Build the Python module roboplace (pybind11)"
       ${ROBOPLACE_PYTHON_DEFAULT})
if(ROBOPLACE_BUILD_PYTHON AND NOT (Python3_FOUND AND pybind11_FOUND))
  message(FATAL_ERROR "ROBOPLACE_BUILD_PYTHON needs python3-dev, python3-numpy and pybind11-dev "
                      "(scripts/install-deps.sh); Python3 found: ${Python3_FOUND} "
                      "(${Python3_EXECUTABLE}), pybind11 found: ${pybind11_FOUND}")
endif()
if(NOT ROBOPLACE_BUILD_PYTHON)
  message(STATUS "roboplace: the Python module is not built (ROBOPLACE_BUILD_PYTHON is OFF; "
                 "Python3 with NumPy found: ${Python3_FOUND}, tried ${_Python3_EXECUTABLE}; "
                 "pybind11 found: ${pybind11_FOUND}; see docs/python.md)")
endif()

option(ROBOPLACE_WERROR
       "Treat warnings as errors in the libraries, the program, the tests, the benchmarks, the fuzzers and the Python module"
       OFF)
# Every target of the project's own code compiles with these; third-party headers come in as
# system headers (imported targets, SYSTEM include folders), so their warnings stay out.
set(ROBOPLACE_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wno-unused-parameter)
if(ROBOPLACE_WERROR)
  list(APPEND ROBOPLACE_WARNINGS -Werror)
endif()
# The libraries of the planner's inner loop (kinematics, IK, the cost model, the clearance
# queries) build with -O3 in Release: fewer instructions in a plan than with -O2, and the same
# plans to the bit (no option that changes floating-point results).
set(ROBOPLACE_HOT_PATH_OPTIONS $<$<CONFIG:Release>:-O3>)

add_subdirectory(core)
add_subdirectory(planner)
add_subdirectory(report)
add_subdirectory(app)

if(ROBOPLACE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ROBOPLACE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(ROBOPLACE_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
if(ROBOPLACE_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# Installable package: find_package(roboplace) from other C++ code.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
# The static libraries carry their private dependencies to the consumer's link: the package
# config finds each of them (cmake/roboplaceConfig.cmake.in). The shipped scenes, robots and
# tools go to share/roboplace, where the installed binary looks first.
install(TARGETS roboplace_core roboplace_planner_cgal roboplace_planner roboplace_report
        EXPORT roboplaceTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
# The public headers only: MODULE/include/ holds nothing else (internal headers are in MODULE/src/).
install(DIRECTORY core/include/ planner/include/ report/include/
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
install(TARGETS roboplace RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/roboplace)
install(EXPORT roboplaceTargets NAMESPACE roboplace:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/roboplace)
configure_package_config_file(cmake/roboplaceConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/roboplaceConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/roboplace)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/roboplaceConfigVersion.cmake COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/roboplaceConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/roboplaceConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/roboplace)
