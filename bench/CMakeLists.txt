find_package(benchmark REQUIRED)
file(GLOB ROBOPLACE_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(REMOVE_ITEM ROBOPLACE_BENCH_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/search_bench.cc)
add_executable(roboplace_bench ${ROBOPLACE_BENCH_SOURCES})
target_include_directories(roboplace_bench PRIVATE ${PROJECT_SOURCE_DIR}/planner/src)
target_link_libraries(roboplace_bench PRIVATE roboplace_app benchmark::benchmark_main)
target_compile_definitions(roboplace_bench PRIVATE ROBOPLACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_options(roboplace_bench PRIVATE ${ROBOPLACE_WARNINGS})

# Peer benchmarks (bench/peer/, outside the glob above): our kinematics against orocos KDL and
# Eigen's decompositions in one binary, so both sides are measured in the same run.
find_package(orocos_kdl QUIET)
if(orocos_kdl_FOUND)
  add_executable(roboplace_peer_bench ${CMAKE_CURRENT_SOURCE_DIR}/peer/peer_bench.cc)
  target_include_directories(roboplace_peer_bench SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
  target_link_libraries(roboplace_peer_bench PRIVATE roboplace::core benchmark::benchmark
    ${orocos_kdl_LIBRARIES})
  target_compile_definitions(roboplace_peer_bench PRIVATE ROBOPLACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_compile_options(roboplace_peer_bench PRIVATE ${ROBOPLACE_WARNINGS})
else()
  message(STATUS "orocos_kdl not found: roboplace_peer_bench (bench/peer/) is not built")
endif()

# What the search's parts contribute (search_bench.cc): Ceres polish, CGAL starts, and the
# planner's Nelder-Mead (NLopt's) against the hand-written one of reference/ in the same run.
add_executable(roboplace_search_bench ${CMAKE_CURRENT_SOURCE_DIR}/search_bench.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/reference/hand_nelder_mead.cc)
target_include_directories(roboplace_search_bench PRIVATE ${PROJECT_SOURCE_DIR}/planner/src
  ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(roboplace_search_bench PRIVATE roboplace::planner benchmark::benchmark_main)
target_compile_definitions(roboplace_search_bench PRIVATE ROBOPLACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_options(roboplace_search_bench PRIVATE ${ROBOPLACE_WARNINGS})
