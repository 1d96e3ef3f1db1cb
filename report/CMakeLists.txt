# roboplace::report: pure functions from plan, sweep and study results to self-contained HTML/SVG.
file(GLOB ROBOPLACE_REPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(roboplace_report ${ROBOPLACE_REPORT_SOURCES})
add_library(roboplace::report ALIAS roboplace_report)
set_target_properties(roboplace_report PROPERTIES EXPORT_NAME report)
target_include_directories(roboplace_report PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(roboplace_report PUBLIC roboplace::planner nlohmann_json::nlohmann_json PRIVATE fmt::fmt)
target_compile_options(roboplace_report PRIVATE ${ROBOPLACE_WARNINGS})
