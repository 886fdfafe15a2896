# The validation suite (STYLE.md section 7; `railvib validate`): each case of
# validation/<case_id>/ is a CTest test with the label `validation`, run with
# --quick (the CI subset: coarser grids; on-demand cases exit 77 = skipped).
# `railvib validate all` (without --quick) runs everything, including the
# time-domain verification case.
set(RAILVIB_VALIDATION_CASES
  kouroussis2015_tab2_modes
  kouroussis2015_fig5_6_receptance
  kouroussis2015_fig8_rail_deflection
  kouroussis2015_fig9_10_ground_10m
  kouroussis2015_fig11_12_ppv_distance
  kouroussis2015_fig13_ppv_speed
  kouroussis2015_verification_time_domain
  oracles_closed_form)
foreach(id IN LISTS RAILVIB_VALIDATION_CASES)
  add_test(NAME validation/${id}
    COMMAND $<TARGET_FILE:railvib> validate ${id} --quick
            --cases ${CMAKE_CURRENT_SOURCE_DIR} --out ${CMAKE_BINARY_DIR}/validation-report --force)
  set_tests_properties(validation/${id} PROPERTIES LABELS validation SKIP_RETURN_CODE 77 TIMEOUT 600)
endforeach()
# The longest tests of a fresh clone's ctest (cold cache: about 100 s and 25 s) start first
# (tests/slow_tests.cmake says why).
set_tests_properties(validation/kouroussis2015_fig11_12_ppv_distance PROPERTIES COST 100)
set_tests_properties(validation/kouroussis2015_fig13_ppv_speed PROPERTIES COST 30)
