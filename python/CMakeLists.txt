# The Python module `roboplace` (docs/python.md): pybind11 bindings of roboplace::planner and
# roboplace::core, built against Debian's pybind11-dev and python3-dev. The top-level
# CMakeLists.txt finds Python3 (Interpreter, Development.Module, NumPy) and pybind11 and adds this
# folder when ROBOPLACE_BUILD_PYTHON is on; with another python3 first on the PATH (pyenv),
# configure with -DPython3_EXECUTABLE=/usr/bin/python3 so that the module is built for Debian's.

# Where `cmake --install` puts the module, relative to the prefix: Debian's python3 reads
# /usr/lib/python3/dist-packages, so a --prefix /usr install needs no PYTHONPATH; any other prefix
# needs PYTHONPATH=PREFIX/lib/python3/dist-packages.
set(ROBOPLACE_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
    "Install folder of the Python module, relative to CMAKE_INSTALL_PREFIX")

# NO_EXTRAS: no link-time optimisation (a slower link for little gain) and no
# stripping.
pybind11_add_module(roboplace_python MODULE NO_EXTRAS module.cc conversions.cc bind_robot.cc
                    bind_scene.cc bind_plan.cc bind_sweep.cc)
# The file Python imports is roboplace.cpython-311-x86_64-linux-gnu.so, alone in this folder so
# that PYTHONPATH can point at it.
set_target_properties(roboplace_python PROPERTIES OUTPUT_NAME roboplace
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/module)
target_link_libraries(roboplace_python PRIVATE roboplace::planner roboplace::core fmt::fmt)
target_compile_definitions(roboplace_python PRIVATE ROBOPLACE_VERSION="${PROJECT_VERSION}")
target_compile_options(roboplace_python PRIVATE ${ROBOPLACE_WARNINGS})
# The static libraries' symbols stay inside the module: no other extension module in the same
# interpreter can bind to them, nor they to another copy of Ceres, FCL or fmt.
target_link_options(roboplace_python PRIVATE -Wl,--exclude-libs,ALL)

install(TARGETS roboplace_python LIBRARY DESTINATION ${ROBOPLACE_PYTHON_INSTALL_DIR})

# The pytest suite (python/tests), run by ctest with the module built here first on the path.
# ROBOPLACE_BINARY lets the tests compare the module with the roboplace program.
if(ROBOPLACE_BUILD_TESTS)
  add_test(NAME Python.PytestSuiteOfTheModule
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
      ${CMAKE_CURRENT_SOURCE_DIR}/tests
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set(environment PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}/module
      ROBOPLACE_BINARY=$<TARGET_FILE:roboplace> ROBOPLACE_SOURCE_DIR=${PROJECT_SOURCE_DIR})
  set_tests_properties(Python.PytestSuiteOfTheModule PROPERTIES TIMEOUT 600
    ENVIRONMENT "${environment}")
endif()
