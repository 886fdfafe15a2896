# libFuzzer targets (RAILVIB_BUILD_FUZZERS=ON, clang only; scripts/fuzz.sh,
# docs/robustness.md).
#
# The targets need only the preset and CSV readers: the io files below, the
# parameter structs' Serialize/Validate (src/*/*_params.cpp, the screening settings'
# src/screening/screening_settings.cpp) and core's error, format and atomic_file.
# They are compiled here into railvib_fuzz_io with coverage instrumentation
# (-fsanitize=fuzzer-no-link), instead of linking railvib_io, which would
# rebuild every layer with clang (minutes in CI for code the targets never
# call). If a *_params.cpp ever calls model code, the link fails with an
# undefined reference: add that file below, or configure with
# -DRAILVIB_FUZZ_LINK_ALL_LAYERS=ON to link the full railvib_io instead.
#
# toml++ is compiled from its headers (TOML_HEADER_ONLY=1) so that its parser is
# instrumented too; Debian ships it as a g++-built shared library that neither
# libFuzzer nor ASan could see into.
option(RAILVIB_FUZZ_LINK_ALL_LAYERS "Link the fuzz targets against the full railvib_io" OFF)

if(RAILVIB_FUZZ_LINK_ALL_LAYERS)
  foreach(t IN LISTS RAILVIB_LAYER_TARGETS)
    get_target_property(type ${t} TYPE)
    if(NOT type STREQUAL "INTERFACE_LIBRARY")
      target_compile_options(${t} PRIVATE -fsanitize=fuzzer-no-link)
    endif()
  endforeach()
  set(fuzz_io railvib_io)
else()
  file(GLOB param_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*/*_params.cpp)
  add_library(railvib_fuzz_io STATIC
    ${PROJECT_SOURCE_DIR}/src/core/atomic_file.cpp
    ${PROJECT_SOURCE_DIR}/src/core/error.cpp
    ${PROJECT_SOURCE_DIR}/src/core/format.cpp
    ${PROJECT_SOURCE_DIR}/src/io/atomic_file.cpp
    ${PROJECT_SOURCE_DIR}/src/io/csv.cpp
    ${PROJECT_SOURCE_DIR}/src/io/preset_loader.cpp
    ${PROJECT_SOURCE_DIR}/src/io/toml_archive.cpp
    ${PROJECT_SOURCE_DIR}/src/screening/screening_settings.cpp
    ${PROJECT_BINARY_DIR}/generated/builtin_presets_data.cpp
    ${param_sources})
  target_include_directories(railvib_fuzz_io PUBLIC ${PROJECT_SOURCE_DIR}/include
    $<TARGET_PROPERTY:tomlplusplus::tomlplusplus,INTERFACE_INCLUDE_DIRECTORIES>)
  # fuzz/toml_release_asserts.hpp says why toml++'s assertions are disarmed.
  target_compile_definitions(railvib_fuzz_io PRIVATE TOML_HEADER_ONLY=1)
  target_compile_options(railvib_fuzz_io PRIVATE -include ${CMAKE_CURRENT_SOURCE_DIR}/toml_release_asserts.hpp)
  target_link_libraries(railvib_fuzz_io PUBLIC Eigen3::Eigen)
  target_compile_options(railvib_fuzz_io PRIVATE -fsanitize=fuzzer-no-link -Wall -Wextra -Wpedantic)
  set(fuzz_io railvib_fuzz_io)
endif()

foreach(target fuzz_preset_loader fuzz_csv_reader)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE ${fuzz_io})
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
