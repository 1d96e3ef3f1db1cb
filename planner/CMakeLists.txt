# roboplace::planner: scenes, the cost Q, optimizers, workspace hulls, clearance, verification.
# CGAL (slow to compile, needs -frounding-math) lives in its own privately linked target.
file(GLOB ROBOPLACE_PLANNER_CGAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/cgal/*.cc)
add_library(roboplace_planner_cgal STATIC ${ROBOPLACE_PLANNER_CGAL_SOURCES})
set_target_properties(roboplace_planner_cgal PROPERTIES EXPORT_NAME planner_cgal)
target_include_directories(roboplace_planner_cgal PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(roboplace_planner_cgal PUBLIC roboplace::core PRIVATE CGAL::CGAL)
target_compile_options(roboplace_planner_cgal PRIVATE -frounding-math ${ROBOPLACE_WARNINGS})

file(GLOB_RECURSE ROBOPLACE_PLANNER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
list(FILTER ROBOPLACE_PLANNER_SOURCES EXCLUDE REGEX "/src/cgal/")
add_library(roboplace_planner ${ROBOPLACE_PLANNER_SOURCES})
add_library(roboplace::planner ALIAS roboplace_planner)
set_target_properties(roboplace_planner PROPERTIES EXPORT_NAME planner)
target_include_directories(roboplace_planner PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/core/src)
target_link_libraries(roboplace_planner
  PUBLIC roboplace::core nlohmann_json::nlohmann_json
  PRIVATE roboplace_planner_cgal Ceres::ceres NLopt::nlopt fcl yaml-cpp fmt::fmt Threads::Threads
    urdfdom::urdfdom_model)  # urdfdom_model: its TinyXML, for the cell URDF (io/cell_urdf.cc)
target_compile_options(roboplace_planner PRIVATE ${ROBOPLACE_WARNINGS} ${ROBOPLACE_HOT_PATH_OPTIONS})
