# grainpress report (report.sh, report_browser.sh): tiny real jobs (about
# 100 grains, seconds), so they run in both presets.  They need bash,
# sqlite3, gnuplot (pngcairo, svg: Debian gnuplot-nox) and xmllint
# (libxml2-utils); the browser test also chromium, and reports skipped
# (exit 77) without it.
find_program(GP_BASH bash)
find_program(GP_SQLITE3 sqlite3)
find_program(GP_GNUPLOT gnuplot)
find_program(GP_XMLLINT xmllint)
if(GP_BASH AND GP_SQLITE3 AND GP_GNUPLOT AND GP_XMLLINT)
  foreach(name report report_browser report_walls)
    add_test(NAME runner_${name}
             COMMAND ${GP_BASH} ${CMAKE_CURRENT_LIST_DIR}/${name}.sh $<TARGET_FILE:grainpress>
                     ${CMAKE_SOURCE_DIR})
    set_tests_properties(runner_${name} PROPERTIES LABELS runner TIMEOUT 900
                         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  endforeach()
  set_tests_properties(runner_report_browser PROPERTIES SKIP_RETURN_CODE 77)
else()
  message(WARNING "bash, sqlite3, gnuplot or xmllint not found: the report tests are not added "
                  "(install sqlite3, gnuplot-nox, libxml2-utils)")
endif()
