# railvib: ground vibration from railway rolling stock (see README.md).
cmake_minimum_required(VERSION 3.25)
project(railvib VERSION 0.1.0 DESCRIPTION "Railway ground-vibration screening and verification" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RAILVIB_BUILD_TESTS "Build the Catch2 test suite" ON)
option(RAILVIB_BUILD_BENCH "Build the Google Benchmark programs" ON)
set(RAILVIB_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined")
# The Python module `railvib` (python/, issue 16): AUTO builds it when Python 3's
# development files, NumPy and pybind11 are found; ON requires them; OFF skips it.
set(RAILVIB_BUILD_PYTHON "AUTO" CACHE STRING "Build the Python module railvib: AUTO, ON or OFF")
set_property(CACHE RAILVIB_BUILD_PYTHON PROPERTY STRINGS AUTO ON OFF)
if(NOT RAILVIB_BUILD_PYTHON MATCHES "^(AUTO|ON|OFF)$")
  message(FATAL_ERROR "RAILVIB_BUILD_PYTHON=${RAILVIB_BUILD_PYTHON}: accepted values are AUTO, ON, OFF")
endif()

if(RAILVIB_SANITIZE)
  add_compile_options(-fsanitize=${RAILVIB_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${RAILVIB_SANITIZE})
endif()

include(GNUInstallDirs)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
find_package(Ceres REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(Threads REQUIRED)

# Build time (CI runs two full builds): the command line's, the tests' and the Python
# binding's own code is glue around the layer libraries, so in a Release build it is
# compiled at -O1 (the libraries keep -O3; the numbers do not change), and each of those
# targets precompiles the third-party headers all its files include (CLI11, Catch2,
# pybind11, Eigen). RAILVIB_FAST_BUILD=OFF compiles everything as the libraries are.
option(RAILVIB_FAST_BUILD "Glue code (CLI, tests, Python binding) at -O1 with precompiled headers" ON)
function(railvib_glue_target target)
  if(RAILVIB_FAST_BUILD)
    target_compile_options(${target} PRIVATE $<$<CONFIG:Release>:-O1>)
    target_precompile_headers(${target} PRIVATE ${ARGN})
  endif()
endfunction()

# One library per layer (docs/architecture.md). Which layers each one links is read from
# cmake/layers.txt, the one written layering, which the ctest test layering/includes
# also checks every #include against; here only the third-party libraries are added.
include(cmake/RailvibLayers.cmake)

railvib_add_layer(core PUBLIC_DEPS Eigen3::Eigen Threads::Threads PRIVATE_DEPS PkgConfig::FFTW3)
# Physics, each on core (vehicle also on contact, layers.txt says why).
railvib_add_layer(contact)
railvib_add_layer(vehicle)
railvib_add_layer(track)
railvib_add_layer(unevenness)
railvib_add_layer(soil)
# Closed-form solutions (header-only) for the tests and `railvib validate`: test code,
# kept with the tests (tests/oracles/, included as "oracles/..."), not installed.
railvib_add_layer(oracles INTERNAL ${CMAKE_CURRENT_SOURCE_DIR}/tests)
# The site and the case description both paths share.
railvib_add_layer(site)
# The two paths, which never include each other.
railvib_add_layer(screening)
# `#pragma omp simd` in the screening's inner loops (vectorised reductions); the
# flag enables only those pragmas, no OpenMP runtime or threads.
target_compile_options(railvib_screening PRIVATE -fopenmp-simd)
railvib_add_layer(timedomain)
# Above both paths: their comparison (`railvib verify`), and the fits and tuning.
railvib_add_layer(comparison)
railvib_add_layer(optimisation PUBLIC_DEPS Ceres::ceres)
# The standards' metrics and criteria (issue 19): signal processing on velocity
# histories, needing only core; io reads their criteria files, cli reports them.
railvib_add_layer(assessment)
railvib_add_layer(io PRIVATE_DEPS tomlplusplus::tomlplusplus)
# The validation runner of `railvib validate` (src/validation/, private headers included
# as "validation/..."): linked into the executable, not installed.
railvib_add_layer(validation INTERNAL ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(railvib_validation PRIVATE RAILVIB_VERSION="${PROJECT_VERSION}")
# The studies the commands run and the reports they write (screen's and verify's CSV and
# JSON, the receivers' criteria, the realisations, the uncertainty study of `assess`):
# shared by the CLI and the Python module, so both give the same files. Glue around the
# layers below it (their libraries do the numerics), compiled like the CLI.
railvib_add_layer(study)
railvib_glue_target(railvib_study <Eigen/Dense> <filesystem> <sstream> <string> <vector>)
railvib_check_layers_defined()

# Built-in presets are compiled into the io library, so a preset name works
# wherever the binary runs (build tree or installed).
include(cmake/EmbedPresets.cmake)
railvib_embed_presets(railvib_io ${CMAKE_CURRENT_SOURCE_DIR}/presets)

file(GLOB RAILVIB_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/cli/*.cpp)
add_executable(railvib ${RAILVIB_CLI_SOURCES})
railvib_layer_links(cli railvib_cli_links)
target_link_libraries(railvib PRIVATE ${railvib_cli_links} CLI11::CLI11)
target_compile_definitions(railvib PRIVATE RAILVIB_VERSION="${PROJECT_VERSION}")
railvib_glue_target(railvib <CLI/CLI.hpp> <Eigen/Dense> <cmath> <filesystem> <iostream> <sstream> <string> <vector>)
# The installed validation cases relative to the installed binary (`railvib validate`
# finds them from its own path, whatever the prefix given to `cmake --install`).
file(RELATIVE_PATH RAILVIB_VALIDATION_FROM_BINDIR "/prefix/${CMAKE_INSTALL_BINDIR}"
     "/prefix/${CMAKE_INSTALL_DATADIR}/railvib/validation")
target_compile_definitions(railvib PRIVATE RAILVIB_VALIDATION_FROM_BINDIR="${RAILVIB_VALIDATION_FROM_BINDIR}")

if(RAILVIB_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  add_subdirectory(validation)
endif()
if(NOT RAILVIB_BUILD_PYTHON STREQUAL "OFF")
  add_subdirectory(python)
endif()
if(RAILVIB_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  else()
    message(STATUS "Google Benchmark not found: bench/ is not built")
  endif()
endif()

# ---- install: CLI, libraries, headers, presets and a CMake package config ----
install(TARGETS railvib RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS ${RAILVIB_LAYER_TARGETS} EXPORT railvibTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/railvib DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY presets/ DESTINATION ${CMAKE_INSTALL_DATADIR}/railvib/presets)
# The validation cases, for `railvib validate` of the installed binary.
install(DIRECTORY validation/ DESTINATION ${CMAKE_INSTALL_DATADIR}/railvib/validation
        PATTERN CMakeLists.txt EXCLUDE PATTERN report EXCLUDE)
install(EXPORT railvibTargets NAMESPACE railvib:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/railvib)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/railvibConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/railvibConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/railvib)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/railvibConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/railvibConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/railvibConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/railvib)

# ---- libFuzzer targets (docs/robustness.md, scripts/fuzz.sh) ----
# Needs clang: CC=clang CXX=clang++ cmake -B build-fuzz -DRAILVIB_BUILD_FUZZERS=ON
# -DRAILVIB_SANITIZE=address,undefined (fuzz/CMakeLists.txt says what is built).
option(RAILVIB_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (clang only)" OFF)
if(RAILVIB_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "RAILVIB_BUILD_FUZZERS needs clang (got ${CMAKE_CXX_COMPILER_ID}): "
                        "configure a fresh build directory with CC=clang CXX=clang++")
  endif()
  add_subdirectory(fuzz)
endif()
