# One Catch2 executable per subsystem folder tests/unit/<subsystem>/test_*.cpp,
# registered test by test with catch_discover_tests. The oracles (closed-form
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

# Each test binary links its own layer, railvib_<subsystem> (cli: none; its tests run the
# executable). Where a subsystem's tests reach beyond it, what they use is listed here,
# so that a new cross-layer use is a link error: the presets (io::Load*, which links
# everything below io), the oracles, the CLI runner, and a few uses of higher layers.
set(railvib_test_links_assessment railvib_io)                      # io/criteria_loader
set(railvib_test_links_cli railvib_test_support)
set(railvib_test_links_comparison railvib_io)                      # presets
set(railvib_test_links_optimisation railvib_io railvib_test_support)  # presets; `railvib fit`
set(railvib_test_links_plot railvib_io)                            # io/plot (no layer of its own)
set(railvib_test_links_screening railvib_io railvib_oracles)       # presets; Winkler oracle
set(railvib_test_links_soil railvib_oracles railvib_test_support)  # oracles; `railvib greens`
set(railvib_test_links_timedomain railvib_io railvib_oracles railvib_screening)  # presets; SDOF oracle; track receptance
set(railvib_test_links_track railvib_oracles railvib_screening)    # Winkler beam; screening's track receptance
set(railvib_test_links_unevenness railvib_io railvib_optimisation) # profile CSV; the PSD fit
set(railvib_test_links_vehicle railvib_io railvib_screening)       # presets; coupled bogie

file(GLOB subsystems LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/unit/*)
foreach(dir IN LISTS subsystems)
  if(IS_DIRECTORY ${dir})
    get_filename_component(sub ${dir} NAME)
    file(GLOB srcs CONFIGURE_DEPENDS ${dir}/test_*.cpp)
    if(srcs)
      add_executable(test_${sub} ${srcs} $<TARGET_OBJECTS:railvib_test_main>)
      set(links ${railvib_test_links_${sub}})
      if(TARGET railvib_${sub})
        list(PREPEND links railvib_${sub})
      endif()
      target_link_libraries(test_${sub} PRIVATE ${links} Catch2::Catch2)
      # Binaries that link io install io's directory store as the program's default store
      # (core/blob_store.hpp), as the CLI does; the others build their tables in-process.
      if(sub STREQUAL "io" OR "railvib_io" IN_LIST links)
        target_sources(test_${sub} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support/default_store.cpp)
      endif()
      target_include_directories(test_${sub} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
      target_compile_definitions(test_${sub} PRIVATE
        RAILVIB_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
        RAILVIB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
        RAILVIB_BINARY="$<TARGET_FILE:railvib>")
      add_dependencies(test_${sub} railvib)
      set(pch <catch2/catch.hpp> <cmath> <string> <vector>)
      foreach(l IN LISTS links)  # a layer, and so Eigen (not the CLI's tests)
        if(l IN_LIST RAILVIB_LAYER_TARGETS AND NOT "<Eigen/Dense>" IN_LIST pch)
          list(APPEND pch <Eigen/Dense>)
        endif()
      endforeach()
      railvib_glue_target(test_${sub} ${pch})
      # --warn NoTests: a test whose name ctest cannot pass back to Catch (a name with a
      # ';', which catch_discover_tests cuts there) fails instead of running nothing.
      # The label `unit`; the subsystem's label is added by name after discovery
      # (tests/slow_tests.cmake, from the list TEST_LIST names): a list value in PROPERTIES
      # reaches the generated file unquoted ("LABELS unit soil"), which sets `unit` only.
      catch_discover_tests(test_${sub} TEST_PREFIX "${sub}/" EXTRA_ARGS --warn NoTests TEST_LIST railvib_tests_${sub}
                           PROPERTIES LABELS unit)
    endif()
  endif()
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
