# `railvib validate` from an installed binary (issue 14): `cmake --install` into a
# temporary prefix, then the installed binary, run from outside the source tree, finds
# its installed validation cases; `validate --out` refuses an earlier report without
# --force and replaces the cases run with it; a directory of foreign files is refused.
# Run by ctest as: cmake -DBUILD_DIR=... -DWORK_DIR=... -P validate_installed.cmake
# One quick case (the closed-form oracles, about 1 s) keeps the test to seconds.
set(case oracles_closed_form)
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
set(prefix "${WORK_DIR}/prefix")

function(run expected_rc what)
  execute_process(COMMAND ${ARGN} WORKING_DIRECTORY "${WORK_DIR}" RESULT_VARIABLE rc OUTPUT_VARIABLE out
                  ERROR_VARIABLE err)
  if(NOT rc STREQUAL "${expected_rc}")
    message(FATAL_ERROR "${what}: exit ${rc}, expected ${expected_rc}\nstdout:\n${out}\nstderr:\n${err}")
  endif()
  set(last_out "${out}" PARENT_SCOPE)
  set(last_err "${err}" PARENT_SCOPE)
endfunction()

run(0 "cmake --install" "${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${prefix}")
find_program(railvib NAMES railvib PATHS "${prefix}/bin" NO_DEFAULT_PATH REQUIRED)
file(GLOB installed_cases "${prefix}/share/railvib/validation/*/case.toml")
list(LENGTH installed_cases n)
if(n LESS 8)
  message(FATAL_ERROR "cmake --install installed ${n} validation cases, expected the 8 of validation/")
endif()
if(EXISTS "${prefix}/share/railvib/validation/CMakeLists.txt")
  message(FATAL_ERROR "the build's validation/CMakeLists.txt was installed with the cases")
endif()
# The test and validation code is not the library's API: no oracle headers (tests/oracles/)
# and no validation runner (src/validation/) among the installed headers, libraries and
# exported targets.
file(GLOB_RECURSE shipped_test_code "${prefix}/*railvib_oracles*" "${prefix}/*railvib_validation*")
file(GLOB_RECURSE exported "${prefix}/*railvibTargets*.cmake")
set(exported_text "")
foreach(f IN LISTS exported)
  file(READ "${f}" t)
  string(APPEND exported_text "${t}")
endforeach()
if(NOT EXISTS "${prefix}/include/railvib/core/types.hpp" OR NOT exported)
  message(FATAL_ERROR "cmake --install installed no headers or no exported targets under ${prefix}")
endif()
if(IS_DIRECTORY "${prefix}/include/railvib/oracles" OR IS_DIRECTORY "${prefix}/include/oracles"
   OR IS_DIRECTORY "${prefix}/include/railvib/validation" OR shipped_test_code
   OR exported_text MATCHES "oracles|railvib_validation|railvib::validation")
  message(FATAL_ERROR "the install ships test or validation code: ${shipped_test_code}")
endif()

set(report "${WORK_DIR}/report")
run(0 "installed validate" "${railvib}" validate ${case} --quick --out "${report}")
if(NOT EXISTS "${report}/${case}/report.md" OR NOT EXISTS "${report}/index.md")
  message(FATAL_ERROR "installed validate wrote no report.md/index.md into ${report}")
endif()
file(READ "${report}/index.md" index)
if(NOT index MATCHES "share/railvib/validation" OR NOT index MATCHES "installed cases of railvib")
  message(FATAL_ERROR "index.md does not name the installed cases:\n${index}")
endif()

# An earlier report: refused without --force, naming --force; replaced with it.
file(WRITE "${report}/${case}/stale.txt" "from an earlier run\n")
run(2 "validate over an earlier report without --force" "${railvib}" validate ${case} --quick --out "${report}")
if(NOT last_err MATCHES "--force")
  message(FATAL_ERROR "the refusal does not name --force:\n${last_err}")
endif()
if(NOT EXISTS "${report}/${case}/stale.txt")
  message(FATAL_ERROR "a refused validate changed the earlier report")
endif()
run(0 "validate --force" "${railvib}" validate ${case} --quick --out "${report}" --force)
if(EXISTS "${report}/${case}/stale.txt")
  message(FATAL_ERROR "validate --force left the earlier case report's files beside the new ones")
endif()

# A directory of files railvib did not write: refused, even with --force.
file(WRITE "${WORK_DIR}/foreign/keep.txt" "mine\n")
run(2 "validate into a foreign directory" "${railvib}" validate ${case} --quick --out "${WORK_DIR}/foreign" --force)
if(NOT EXISTS "${WORK_DIR}/foreign/keep.txt")
  message(FATAL_ERROR "validate --force removed files it did not write")
endif()
file(REMOVE_RECURSE "${WORK_DIR}")
