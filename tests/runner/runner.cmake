# Runner tests.  The C programs (test_*.c, added by tests/CMakeLists.txt)
# also need the runner library; the shell tests drive the real grainpress
# binary end to end (bash + the sqlite3 command-line tool).
foreach(t runner_test_jobfile runner_test_schema runner_test_queue runner_test_priority
          runner_test_netfs)
  if(TARGET ${t})
    target_link_libraries(${t} PRIVATE grainpress_runner)
    target_include_directories(${t} PRIVATE ${CMAKE_SOURCE_DIR}/runner)
  endif()
endforeach()
if(TARGET runner_test_schema)
  target_compile_definitions(runner_test_schema PRIVATE
    GP_TEST_DATA="${CMAKE_CURRENT_LIST_DIR}/data")
endif()

find_program(GP_BASH bash)
find_program(GP_SQLITE3 sqlite3)
if(GP_BASH AND GP_SQLITE3)
  # kill.sh, failures.sh, stress_disk.sh set GP_FAULT: they run grainpress-fault, the
  # test build with the worker's fault hooks (runner/CMakeLists.txt).
  foreach(name enqueue_cli workers kill resume_signal smoke priority_cancel failures summarize cost
               slurm_script ingest slurm query_readonly db_damaged stress_workers stress_disk
               walls validation_tables validation_arms validation_export validation_inertial_dt bench_resume failed_results validation_overlap_nu)
    if(NOT EXISTS ${CMAKE_CURRENT_LIST_DIR}/${name}.sh)
      continue()
    endif()
    set(bin grainpress)
    if(name STREQUAL "kill" OR name STREQUAL "failures" OR name STREQUAL "stress_disk")
      set(bin grainpress-fault)
    endif()
    add_test(NAME runner_${name}
             COMMAND ${GP_BASH} ${CMAKE_CURRENT_LIST_DIR}/${name}.sh $<TARGET_FILE:${bin}>
                     ${CMAKE_SOURCE_DIR})
    set_tests_properties(runner_${name} PROPERTIES LABELS runner TIMEOUT 600
                         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  endforeach()
  # Every test with cases run as another user (setpriv, as root) again from
  # under a folder only root may enter (in_0700.sh), as a clone in root's
  # home or in mktemp -d is: what that user needs must not depend on the
  # clone's parents.  Found by the word setpriv in the script, so a new
  # such test gets its twin.  SKIPPED when not root.
  file(GLOB gp_shell_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/*.sh)
  foreach(script ${gp_shell_tests})
    get_filename_component(name ${script} NAME_WE)
    file(STRINGS ${script} as_other REGEX "setpriv --reuid")
    if(NOT as_other OR NOT TEST runner_${name})
      continue()
    endif()
    add_test(NAME runner_${name}_0700
             COMMAND ${GP_BASH} ${CMAKE_CURRENT_LIST_DIR}/in_0700.sh ${name}
                     $<TARGET_FILE:grainpress> ${CMAKE_SOURCE_DIR})
    set_tests_properties(runner_${name}_0700 PROPERTIES LABELS runner TIMEOUT 600
                         SKIP_RETURN_CODE 77 WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  endforeach()
  # The build-time revision stamp (cmake/git_revision.cmake) and the binary's use of it.
  add_test(NAME runner_git_revision
           COMMAND ${GP_BASH} ${CMAKE_CURRENT_LIST_DIR}/git_revision.sh
                   ${CMAKE_SOURCE_DIR}/cmake/git_revision.cmake $<TARGET_FILE:grainpress>
                   ${GP_REVISION_HEADER} ${CMAKE_COMMAND})
  set_tests_properties(runner_git_revision PROPERTIES LABELS runner TIMEOUT 60
                       SKIP_RETURN_CODE 77 WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  # Random kills across a sweep (stress_kills.sh KILLS): 10 kills in CI, the
  # 100-kill run labelled stress (ctest -L stress; left out of the presets).
  if(EXISTS ${CMAKE_CURRENT_LIST_DIR}/stress_kills.sh)
    foreach(k 10 100)
      set(tn runner_stress_kills)
      if(k EQUAL 100)
        set(tn runner_stress_kills_100)
      endif()
      add_test(NAME ${tn}
               COMMAND ${GP_BASH} ${CMAKE_CURRENT_LIST_DIR}/stress_kills.sh
                       $<TARGET_FILE:grainpress> ${CMAKE_SOURCE_DIR} ${k})
      set_tests_properties(${tn} PROPERTIES LABELS runner TIMEOUT 900
                           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    endforeach()
    set_tests_properties(runner_stress_kills_100 PROPERTIES LABELS "runner;stress")
  endif()
  # The many-worker and random-kill runs test concurrency, not memory, and
  # take minutes under ASan (263 s for stress_workers): the default preset
  # runs them; the sanitizer preset has every code path they take from the
  # other runner tests (stress_disk included).
  foreach(t runner_stress_workers runner_stress_kills)
    if(TEST ${t})
      set_tests_properties(${t} PROPERTIES LABELS "runner;noasan")
    endif()
  endforeach()
  # The smoke sweep is real physics (about a minute of CPU per job in a
  # release build, several under ASan): the sanitizer preset leaves it out;
  # the other shell tests run the same code paths on smaller jobs there.
  if(TEST runner_smoke)
    set_tests_properties(runner_smoke PROPERTIES LABELS "runner;noasan")
  endif()
  # A real single-host Slurm (tests/runner/slurm_lib.sh) running the smoke
  # sweep: exit 77 is SKIPPED (no root, no Slurm or munge packages, no
  # private network namespace, a daemon that does not come up), with the
  # reason in the output.  Real physics too, so not under the sanitizers.
  if(TEST runner_slurm)
    set_tests_properties(runner_slurm PROPERTIES LABELS "runner;slurm;noasan"
                         SKIP_RETURN_CODE 77 TIMEOUT 540)
  endif()
else()
  message(WARNING "bash or sqlite3 not found: the runner's end-to-end tests are skipped")
endif()

# The base cases against the committed campaign runs (about an hour of one
# core each): on demand, `ctest -L long` (-R base_case: the reduced
# campaign's; -R paper_windows: the paper-windows campaign's).
if(GP_BASH AND GP_SQLITE3)
  foreach(t base_case paper_windows)
    add_test(NAME runner_long_${t}
             COMMAND ${GP_BASH} ${CMAKE_CURRENT_LIST_DIR}/long_${t}.sh $<TARGET_FILE:grainpress>
                     ${CMAKE_SOURCE_DIR})
    set_tests_properties(runner_long_${t} PROPERTIES LABELS long TIMEOUT 14400
                         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  endforeach()
endif()
