# roboplace::core: robot model, kinematics, IK, dexterity criteria.
file(GLOB ROBOPLACE_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(roboplace_core ${ROBOPLACE_CORE_SOURCES})
add_library(roboplace::core ALIAS roboplace_core)
set_target_properties(roboplace_core PROPERTIES EXPORT_NAME core)
target_include_directories(roboplace_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(roboplace_core
  PUBLIC Eigen3::Eigen
  PRIVATE urdfdom::urdfdom_model yaml-cpp assimp::assimp NLopt::nlopt fmt::fmt)
target_compile_options(roboplace_core PRIVATE ${ROBOPLACE_WARNINGS} ${ROBOPLACE_HOT_PATH_OPTIONS})
