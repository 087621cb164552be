# bench.cmake: runner_test_bench calls gp_cmd_bench (runner/cli/bench.c), so it
# links the runner library as well as the engine.
if(TARGET runner_test_bench AND TARGET grainpress_runner)
  target_link_libraries(runner_test_bench PRIVATE grainpress_runner)
  target_include_directories(runner_test_bench PRIVATE ${CMAKE_SOURCE_DIR}/runner)
  set_tests_properties(runner_test_bench PROPERTIES TIMEOUT 120)
endif()
