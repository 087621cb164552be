# The grainpress command: queue, workers, store, reports.  Links the engine;
# the engine never links back.
file(GLOB GP_RUNNER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
list(FILTER GP_RUNNER_SOURCES EXCLUDE REGEX ".*/main\\.c$")
if(GP_RUNNER_SOURCES)
  add_library(grainpress_runner STATIC ${GP_RUNNER_SOURCES})
  target_include_directories(grainpress_runner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(grainpress_runner PRIVATE
    GP_VERSION="${PROJECT_VERSION}" GP_GIT_REVISION="${GP_GIT_REVISION}"
    GP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  target_link_libraries(grainpress_runner PUBLIC grainpress_engine SQLite::SQLite3 PkgConfig::INIH)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/main.c)
  add_executable(grainpress main.c)
  target_link_libraries(grainpress PRIVATE grainpress_runner)
  set_target_properties(grainpress PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
endif()
