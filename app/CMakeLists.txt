# The roboplace executable: the CLI subcommands (commands/) and the REPL (repl/). CLI11 stays in
# app/. Includes are spelt from app/: "cli.h", "commands/plan_options.h", "repl/repl.h".
file(GLOB_RECURSE ROBOPLACE_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(FILTER ROBOPLACE_APP_SOURCES EXCLUDE REGEX ".*/app/main\\.cc$")
add_library(roboplace_app STATIC ${ROBOPLACE_APP_SOURCES})
target_include_directories(roboplace_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(roboplace_app PUBLIC roboplace::report roboplace::planner roboplace::core
  CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json PkgConfig::LIBEDIT Threads::Threads)
target_compile_definitions(roboplace_app PUBLIC ROBOPLACE_VERSION="${PROJECT_VERSION}"
  ROBOPLACE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
target_compile_options(roboplace_app PRIVATE ${ROBOPLACE_WARNINGS})
add_executable(roboplace main.cc)
target_link_libraries(roboplace PRIVATE roboplace_app)
