# Particle snapshots end to end (snapshot.sh): the grainpress binary in its
# test build grainpress-fault (the test kills a worker with GP_FAULT),
# sqlite3 for the database checks and hdf5-tools (h5dump, h5diff) to read
# the snapshot file without going through the engine.  A small job (about
# 90 grains, seconds), so it runs in both presets.
find_program(GP_BASH bash)
find_program(GP_SQLITE3 sqlite3)
find_program(GP_H5DUMP h5dump)
find_program(GP_H5DIFF h5diff)
if(GP_BASH AND GP_SQLITE3 AND GP_H5DUMP AND GP_H5DIFF)
  add_test(NAME runner_snapshot
           COMMAND ${GP_BASH} ${CMAKE_CURRENT_LIST_DIR}/snapshot.sh $<TARGET_FILE:grainpress-fault>
                   ${CMAKE_SOURCE_DIR})
  set_tests_properties(runner_snapshot PROPERTIES LABELS runner TIMEOUT 600
                       WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
else()
  message(STATUS "bash, sqlite3, h5dump or h5diff not found: runner_snapshot not added "
                 "(install sqlite3 and hdf5-tools)")
endif()
