# One Catch2 executable per subsystem folder tests/unit/<subsystem>/test_*.cpp,
# registered test by test with catch_discover_tests. Oracles (closed-form
# solutions) live in include/railvib/oracles/ with their own tests.
find_package(Catch2 2 REQUIRED)
include(Catch)

add_library(railvib_test_main OBJECT test_main.cpp)
target_link_libraries(railvib_test_main PUBLIC Catch2::Catch2)

file(GLOB subsystems LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/unit/*)
foreach(dir IN LISTS subsystems)
  if(IS_DIRECTORY ${dir})
    get_filename_component(sub ${dir} NAME)
    file(GLOB srcs CONFIGURE_DEPENDS ${dir}/test_*.cpp)
    if(srcs)
      add_executable(test_${sub} ${srcs} $<TARGET_OBJECTS:railvib_test_main>)
      target_link_libraries(test_${sub} PRIVATE railvib_io Catch2::Catch2)
      target_include_directories(test_${sub} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
      target_compile_definitions(test_${sub} PRIVATE
        RAILVIB_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
        RAILVIB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
        RAILVIB_BINARY="$<TARGET_FILE:railvib>")
      add_dependencies(test_${sub} railvib)
      # --warn NoTests: a test whose name ctest cannot pass back to Catch (a name with a
      # ';', which catch_discover_tests cuts there) fails instead of running nothing.
      catch_discover_tests(test_${sub} TEST_PREFIX "${sub}/" EXTRA_ARGS --warn NoTests PROPERTIES LABELS "unit;${sub}")
    endif()
  endif()
endforeach()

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
