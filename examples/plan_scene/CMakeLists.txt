# A program outside the roboplace tree, built against the installed package:
#   cmake -S examples/plan_scene -B build-example -DCMAKE_PREFIX_PATH=/where/roboplace/is/installed
cmake_minimum_required(VERSION 3.20)
project(plan_scene LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(roboplace REQUIRED)
add_executable(plan_scene plan_scene.cc)
target_link_libraries(plan_scene PRIVATE roboplace::planner)
