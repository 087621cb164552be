# Fuzz targets (GP_FUZZ=ON, clang only: libFuzzer): the job-file parser, a
# --set value, the snapshot-list syntax and the checkpoint loader.  Built
# with ASan + UBSan (GP_SANITIZE) and coverage in the libraries
# (-fsanitize=fuzzer-no-link, top-level CMakeLists.txt).  ctest replays the
# corpus (tests/fuzz/corpus/<target>/: seeds and every regression input);
# tests/fuzz/run.sh fuzzes each target for a while (CI: 30 s).
if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "GP_FUZZ needs clang (libFuzzer); configure with CC=clang "
                      "(cmake --preset fuzz)")
endif()
foreach(t jobfile set snaplist checkpoint)
  add_executable(fuzz_${t} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${t}.c)
  target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${t} PRIVATE grainpress_runner)
  add_test(NAME fuzz_replay_${t}
           COMMAND fuzz_${t} -runs=0 -timeout=10 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t})
  set_tests_properties(fuzz_replay_${t} PROPERTIES LABELS fuzz TIMEOUT 300
                       ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1;UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
endforeach()
add_executable(fuzz_seed_checkpoint ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_seed_checkpoint.c)
target_link_libraries(fuzz_seed_checkpoint PRIVATE grainpress_engine)
