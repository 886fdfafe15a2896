# One Catch2 executable per subsystem folder of tests/unit/ and tests/integration/ (the
# two tiers, below), registered test by test with catch_discover_tests. The oracles (closed-form
# solutions, the layer `oracles`: target railvib_oracles, not installed) live in
# tests/oracles/, tested in tests/unit/soil/test_oracles.cpp and beside their users.
find_package(Catch2 2 REQUIRED)
include(Catch)

add_library(railvib_test_main OBJECT test_main.cpp)
target_link_libraries(railvib_test_main PUBLIC Catch2::Catch2)
# Catch2's runner (CATCH_CONFIG_MAIN): the costliest file of the build at -O3, and none of
# its speed matters.
target_compile_options(railvib_test_main PRIVATE -O0)
# tests/support/ (the CLI runner): header-only, no railvib layer.
add_library(railvib_test_support INTERFACE)
target_include_directories(railvib_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(railvib_test_support INTERFACE Catch2::Catch2)

# Two tiers, one Catch2 binary per subsystem folder in each:
#  - tests/unit/<subsystem>/ -> test_<subsystem>: links its own layer railvib_<subsystem>
#    (and so the layers below it) and nothing else of railvib but the oracles (test code,
#    tests/oracles/) and the header-only CLI runner (tests/support/); a unit test that
#    reaches upward or sideways is a link error. The CLI's tests link no layer (they run
#    the executable). Without io, these binaries keep no tables between processes.
#  - tests/integration/<subsystem>/ -> test_<subsystem>_integration: the tests of a
#    subsystem that need more than it: the presets and criteria files (io) or a higher
#    layer (e.g. the track's beam checked through the screening's receptance). They link
#    railvib_io, which reaches every layer below the study layer, and install io's
#    directory store as the program's default store, as the CLI does.
# Test names are "<subsystem>/<name>" in both tiers; the labels are the tier (unit or
# integration), the subsystem, and slow for the slowest (tests/slow_tests.cmake).
function(railvib_add_test_binary tier sub dir)
  file(GLOB srcs CONFIGURE_DEPENDS ${dir}/test_*.cpp)
  if(NOT srcs)
    return()
  endif()
  if(tier STREQUAL "unit")
    set(target test_${sub})
    set(links railvib_oracles railvib_test_support)
    if(TARGET railvib_${sub})
      list(PREPEND links railvib_${sub})
    endif()
    if(sub STREQUAL "cli")
      set(links railvib_test_support)
    endif()
    set(list_var railvib_tests_${sub})
  else()
    set(target test_${sub}_integration)
    set(links railvib_io railvib_oracles railvib_test_support)
    set(list_var railvib_itests_${sub})
  endif()
  add_executable(${target} ${srcs} $<TARGET_OBJECTS:railvib_test_main>)
  target_link_libraries(${target} PRIVATE ${links} Catch2::Catch2)
  # Binaries that link io install io's directory store as the program's default store
  # (core/blob_store.hpp), as the CLI does; the others build their tables in-process.
  if("railvib_io" IN_LIST links OR sub STREQUAL "io")
    target_sources(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support/default_store.cpp)
  endif()
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
  target_compile_definitions(${target} PRIVATE
    RAILVIB_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    RAILVIB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    RAILVIB_BINARY="$<TARGET_FILE:railvib>")
  add_dependencies(${target} railvib)
  set(pch <catch2/catch.hpp> <cmath> <string> <vector>)
  if(NOT sub STREQUAL "cli")  # a layer, and so Eigen
    list(APPEND pch <Eigen/Dense>)
  endif()
  railvib_glue_target(${target} ${pch})
  # --warn NoTests: a test whose name ctest cannot pass back to Catch (a name with a
  # ';', which catch_discover_tests cuts there) fails instead of running nothing.
  # The tier's label; the subsystem's label is added by name after discovery
  # (tests/slow_tests.cmake, from the list TEST_LIST names): a list value in PROPERTIES
  # reaches the generated file unquoted ("LABELS unit soil"), which sets `unit` only.
  catch_discover_tests(${target} TEST_PREFIX "${sub}/" EXTRA_ARGS --warn NoTests TEST_LIST ${list_var}
                       PROPERTIES LABELS ${tier})
endfunction()

foreach(tier IN ITEMS unit integration)
  file(GLOB subsystems LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/${tier}/*)
  foreach(dir IN LISTS subsystems)
    if(IS_DIRECTORY ${dir})
      get_filename_component(sub ${dir} NAME)
      railvib_add_test_binary(${tier} ${sub} ${dir})
    endif()
  endforeach()
endforeach()

# The layering (cmake/layers.txt, docs/architecture.md): every #include of include/ and
# src/ against it fails layering/includes; layering/checker tests the check itself.
find_program(RAILVIB_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(RAILVIB_PYTHON3 NAMES python3)
if(RAILVIB_PYTHON3)
  add_test(NAME layering/includes
    COMMAND ${RAILVIB_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/check_layers.py --root ${PROJECT_SOURCE_DIR})
  add_test(NAME layering/checker
    COMMAND ${RAILVIB_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/layering/test_check_layers.py
            ${PROJECT_SOURCE_DIR}/scripts/check_layers.py)
  set_tests_properties(layering/includes layering/checker PROPERTIES LABELS "unit;layering" TIMEOUT 60)
else()
  message(STATUS "python3 not found: the layering tests (layering/includes, layering/checker) are not registered")
endif()

# `railvib validate` of an installed binary: cmake --install into a temporary prefix
# (tests/install/validate_installed.cmake; a few seconds).
add_test(NAME install/validate_from_installed_binary
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_test
          -P ${CMAKE_CURRENT_SOURCE_DIR}/install/validate_installed.cmake)
set_tests_properties(install/validate_from_installed_binary PROPERTIES LABELS "unit;install" TIMEOUT 300)

# The slowest unit tests (over 10 s each here) carry the label `slow` as well, so that the
# sanitizer stage (scripts/sanitize.sh, `-LE slow`) keeps to its budget; the normal build
# runs them all. Set after test discovery, by name (tests/slow_tests.cmake).
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_SOURCE_DIR}/slow_tests.cmake)
