# libFuzzer targets (clang only; ROBOPLACE_BUILD_FUZZERS=ON, see docs/hardening.md). The whole
# tree is compiled with -fsanitize=fuzzer-no-link,address,undefined by the top-level
# CMakeLists.txt; only these executables link libFuzzer's main.
foreach(target scene urdf plan_json repl)
  add_executable(roboplace_fuzz_${target} ${target}_fuzzer.cc)
  target_link_options(roboplace_fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_compile_options(roboplace_fuzz_${target} PRIVATE ${ROBOPLACE_WARNINGS})
  target_compile_definitions(roboplace_fuzz_${target} PRIVATE
    ROBOPLACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
target_link_libraries(roboplace_fuzz_scene PRIVATE roboplace::planner)
target_link_libraries(roboplace_fuzz_urdf PRIVATE roboplace::core)
target_link_libraries(roboplace_fuzz_plan_json PRIVATE roboplace::report roboplace::planner)
target_link_libraries(roboplace_fuzz_repl PRIVATE roboplace_app)
