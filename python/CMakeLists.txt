# The Python module `railvib` (issue 16): a pybind11 binding of the railvib libraries,
# built against Debian's Python 3 and numpy (python3-dev, pybind11-dev, python3-numpy).
#
# The package is laid out in the build tree as ${CMAKE_BINARY_DIR}/python/railvib/
# (__init__.py and the extension _core), so `PYTHONPATH=build/python python3 -c "import
# railvib"` works without installing; `cmake --install` puts it under
# RAILVIB_PYTHON_INSTALL_DIR (relative to the prefix).

# Debian's interpreter is the one with numpy (python3-numpy); a PATH python3 from pyenv or
# a venv may have neither numpy nor the development files. -DPython3_EXECUTABLE=... picks
# another.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python 3 interpreter the railvib module is built for")
endif()

# A sanitized extension module cannot be imported by a plain interpreter (the sanitizer
# runtime must be loaded first), so the sanitizer builds leave it out unless asked.
if(RAILVIB_SANITIZE AND RAILVIB_BUILD_PYTHON STREQUAL "AUTO")
  message(STATUS "RAILVIB_SANITIZE=${RAILVIB_SANITIZE}: the Python module is not built (RAILVIB_BUILD_PYTHON=ON builds it)")
  return()
endif()

if(RAILVIB_BUILD_PYTHON STREQUAL "ON")
  set(railvib_python_required REQUIRED)
endif()
find_package(Python3 3.9 COMPONENTS Interpreter Development.Module NumPy ${railvib_python_required})
if(Python3_FOUND)
  find_package(pybind11 2.6 CONFIG ${railvib_python_required})
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "Python 3 development files, NumPy or pybind11 not found: the Python module is not built "
                 "(Debian: bash scripts/install-deps.sh installs python3-dev python3-numpy pybind11-dev)")
  return()
endif()
message(STATUS "Python module railvib: ${Python3_EXECUTABLE} (${Python3_VERSION}), pybind11 ${pybind11_VERSION}")

file(GLOB railvib_python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# NO_EXTRAS: no link-time optimisation (a slow link for nothing: the module only calls
# into the static libraries) and no stripping.
# The reports and studies are the study layer's, which the CLI uses too: write_screen(),
# ScreenResult.to_json() and railvib.assess() give the CLI's files.
pybind11_add_module(railvib_python MODULE NO_EXTRAS ${railvib_python_sources})
# Its layer `python` (cmake/layers.txt): the study layer and everything below it.
railvib_layer_links(python railvib_python_links)
target_link_libraries(railvib_python PRIVATE ${railvib_python_links})
target_include_directories(railvib_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(railvib_python PRIVATE RAILVIB_VERSION="${PROJECT_VERSION}")
railvib_glue_target(railvib_python <pybind11/pybind11.h> <pybind11/numpy.h> <pybind11/stl.h> <Eigen/Dense>)
set_target_properties(railvib_python PROPERTIES
  OUTPUT_NAME _core
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/railvib)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/railvib/__init__.py ${CMAKE_BINARY_DIR}/python/railvib/__init__.py COPYONLY)

# Debian's python3 searches <prefix>/lib/python3.X/dist-packages for both /usr/local (the
# default prefix) and /usr; for another prefix, put that directory on PYTHONPATH.
set(RAILVIB_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
  CACHE STRING "Where `cmake --install` puts the Python package railvib, relative to the prefix")
install(TARGETS railvib_python LIBRARY DESTINATION ${RAILVIB_PYTHON_INSTALL_DIR}/railvib)
install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/railvib/__init__.py DESTINATION ${RAILVIB_PYTHON_INSTALL_DIR}/railvib)

# pytest from ctest (label `python`), one test per file, with Debian's interpreter and
# the build tree's package; each file runs the CLI too, for the comparisons.
if(RAILVIB_BUILD_TESTS)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest" RESULT_VARIABLE railvib_no_pytest
                  OUTPUT_QUIET ERROR_QUIET)
  if(railvib_no_pytest)
    message(STATUS "pytest not found for ${Python3_EXECUTABLE}: the Python tests are not registered "
                   "(Debian: python3-pytest)")
  else()
    file(GLOB railvib_python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
    foreach(test_file IN LISTS railvib_python_tests)
      get_filename_component(name ${test_file} NAME_WE)
      add_test(NAME python/${name}
        COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test_file}
        WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/tests)
      # COST 30: each file is a whole pytest session of up to a minute, started early
      # (tests/slow_tests.cmake says why).
      set_tests_properties(python/${name} PROPERTIES
        LABELS python
        COST 30
        TIMEOUT 900
        ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;RAILVIB_BINARY=$<TARGET_FILE:railvib>;RAILVIB_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
    endforeach()
  endif()
endif()
