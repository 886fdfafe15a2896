# Included by ctest after the tests are discovered (tests/CMakeLists.txt): gives every
# discovered test its tier's and subsystem's labels (below), and adds the label `slow` to
# the slowest tests (a name that no longer exists is skipped: a renamed test drops out of
# this list). Their labels are rewritten whole: the tier, the subsystem (the name's
# prefix, as catch_discover_tests gives it) and slow.
set(railvib_slow_tests
  "cli/tune --verify runs both vehicles in the time domain at every seed and reports the same interval"
  "cli/the screen memory estimate bounds the run's peak memory, usefully"
  "cli/verify --out writes every output of issue 5, and the sleepers carry the axle load"
  "cli/railvib profile: the PSD of a seeded profile against the site's law, bands, files and a fitted site"
  "cli/verify --profile-out, then verify --profile of that file, reproduces the seeded time-domain run"
  "soil/Moving point load: the transfer's PPV within 2 % of the oracle at 5-200 m and 50-500 km/h"
  "cli/screen on a layered site: the moving axle loads' PPV goes from the bottom material's to the top's with the layer's thickness"
  "soil/Layered mixed-domain transfer inverted over k_x is the point-load G"
  "comparison/Verify vs screening on a layered site: moving constant axle loads agree in PPV and band levels"
  # CLI tests that took over 19 s under the sanitizers (CI of 046f10c, 2026-12-17): each
  # drives library code that the subsystems' unit tests run under the sanitizers too, and
  # they all run in the normal build.
  "cli/screen --criteria FILE replaces the built-in table of its standard"
  "cli/screen --assess reports every criterion in the table, JSON and assessment.csv"
  "cli/verify --assess assesses every path's receivers, and the paths' metrics agree"
  "cli/screen --json is byte-identical for the same inputs and seed"
  "cli/screen --profile-out, then screen --profile of that file, reproduces the seeded run"
  "cli/screen --profile of a sinusoid gives the line f = v / lambda in the contact force and the ground spectrum"
  "cli/tune: the table says how the change compares with the seed-to-seed spread"
  "cli/tune: a converged run with its constraints met exits 0 and reports the interval"
  "cli/tune: a ride constraint that cannot be met exits 1 and names it"
  "cli/tune: a run that does not converge exits 1 and shows what it reached"
  "cli/sensitivity: ranked table, JSON, CSV with units and tornado plots"
  "cli/tune: a running-rms tune of k1,d1,k2,d2,m_w does not freeze"
  "cli/screen: band-max and the dynamic share in the table, summary.csv and JSON"
  "cli/tune and sensitivity: --screening and --set-screening set the screening's settings"
  # Over 19 s under the sanitizers in the fresh-clone CI of 2026-12-17 (cold cache: the
  # half-space's method version 2 is a new cache key); the same reasoning as above.
  "screening/A run over more receivers than it keeps in memory gives the same answers bit for bit"
  "screening/a new Screening reads the transfers an earlier one wrote, and runs identically"
  "screening/cache_stats counts what the caches built: a what-if builds nothing, a new speed or receiver does"
  "screening/a receiver cached by an axle-loads run gains its dynamic lines later"
  "cli/assess: the elasticities of E and rho at the means sum to -1 for every metric (the soil-scale law)"
  "comparison/Verify vs screening: with a small unevenness the nonlinear run reduces to the linear model"
  "comparison/Verify vs screening: moving constant axle loads agree in PPV and band levels"
  "cli/verify reports the flexible section apart from the transitions, the static state, and skips the screening with --no-compare")
# Every discovered test's labels: its tier (unit or integration) and its subsystem
# (catch_discover_tests sets the tier only; its TEST_LIST variables railvib_tests_<sub>
# (unit) and railvib_itests_<sub> (integration) hold the names).
get_cmake_property(railvib_all_variables VARIABLES)
foreach(v IN LISTS railvib_all_variables)
  if(v MATCHES "^railvib_(i?)tests_(.+)$")
    set(sub ${CMAKE_MATCH_2})
    if(CMAKE_MATCH_1)
      set(tier integration)
    else()
      set(tier unit)
    endif()
    foreach(t IN LISTS ${v})
      set_tests_properties("${t}" PROPERTIES LABELS "${tier};${sub}")
    endforeach()
  endif()
endforeach()
# COST: with no timings of an earlier run (a fresh clone), ctest -j starts the tests in
# descending COST, so the slow ones start first instead of leaving one core busy at the end.
foreach(t IN LISTS railvib_slow_tests)
  string(REGEX REPLACE "/.*" "" sub "${t}")
  # (list(FIND), not if(IN_LIST): ctest reads this file without the project's policies.)
  list(FIND railvib_itests_${sub} "${t}" in_integration)
  list(FIND railvib_tests_${sub} "${t}" in_unit)
  if(in_integration GREATER -1)
    set_tests_properties("${t}" PROPERTIES LABELS "integration;${sub};slow" COST 30)
  elseif(in_unit GREATER -1)
    set_tests_properties("${t}" PROPERTIES LABELS "unit;${sub};slow" COST 30)
  endif()
endforeach()
