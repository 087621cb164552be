# grainpress: DEM compaction of grains in a Hele-Shaw cell, and the runner for
# whole parameter studies.  engine/ is the physics library, runner/ the CLI.
cmake_minimum_required(VERSION 3.25)
project(grainpress VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(GP_WERROR "Treat compiler warnings as errors" OFF)
option(GP_DEBUG_CHECKS "Expensive global consistency checks (neighbour lists, cells)" OFF)
option(GP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GP_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; use with GP_SANITIZE)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

add_compile_options(-Wall -Wextra -Wshadow -Wstrict-prototypes -Wmissing-prototypes
                    -Wno-unused-parameter)
if(GP_WERROR)
  add_compile_options(-Werror)
endif()
if(GP_SANITIZE)
  # -O1: the physics tests take minutes at -O0 under ASan; -O1 keeps the
  # reports exact (the sanitizers' own recommendation)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -O1)
  add_link_options(-fsanitize=address,undefined)
endif()
if(GP_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link) # coverage for libFuzzer in every library
  # clang only (the fuzz build): a long SQL string split over lines in an
  # array of statements (runner/taskfile.c) is on purpose
  add_compile_options(-Wno-string-concatenation)
endif()
if(GP_DEBUG_CHECKS)
  add_compile_definitions(GP_DEBUG_CHECKS=1)
endif()

find_package(OpenMP REQUIRED COMPONENTS C)
find_package(GSL REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(SQLite3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)

# Provenance: the git revision goes into every checkpoint and job row.  It
# is read at every build (cmake/git_revision.cmake), not at configure time,
# so that a rebuild after a commit does not stamp the older revision; the
# header changes, and so the files that include it recompile, only when the
# revision does.
set(GP_GENERATED_DIR ${CMAKE_BINARY_DIR}/generated)
set(GP_REVISION_HEADER ${GP_GENERATED_DIR}/gp_revision.h)
add_custom_target(gp_revision
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${GP_REVISION_HEADER}
          -P ${CMAKE_SOURCE_DIR}/cmake/git_revision.cmake
  BYPRODUCTS ${GP_REVISION_HEADER}
  COMMENT "Reading the git revision"
  VERBATIM)
# what a target that includes gp_revision.h links: the header's folder and
# its generation before the target compiles
add_library(gp_revision_h INTERFACE)
target_include_directories(gp_revision_h INTERFACE ${GP_GENERATED_DIR})
add_dependencies(gp_revision_h gp_revision)

add_subdirectory(engine)
add_subdirectory(runner)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
if(GP_FUZZ)
  enable_testing() # also with BUILD_TESTING off (the fuzz preset builds only these)
  add_subdirectory(tests/fuzz ${CMAKE_BINARY_DIR}/fuzz)
endif()

# bench/scaling_ceiling: the thread speed-up a perfectly split step loop
# gets on this machine, beside `grainpress bench` (docs/performance.md)
add_executable(scaling_ceiling bench/scaling_ceiling.c)
target_link_libraries(scaling_ceiling PRIVATE OpenMP::OpenMP_C)
