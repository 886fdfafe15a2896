# Included by ctest after the tests are discovered (tests/CMakeLists.txt): adds the label
# `slow` to the slowest unit tests (ctest ignores a name that no longer exists: a renamed
# test drops out of this list). Their labels are rewritten whole: unit, the subsystem (the
# name's prefix, as catch_discover_tests gives it) and slow.
set(railvib_slow_tests
  "cli/tune --verify runs both vehicles in the time domain at every seed and reports the same interval"
  "cli/the screen memory estimate bounds the run's peak memory, usefully"
  "cli/verify --out writes every output of issue 5, and the sleepers carry the axle load"
  "cli/railvib profile: the PSD of a seeded profile against the site's law, bands, files and a fitted site"
  "cli/verify --profile-out, then verify --profile of that file, reproduces the seeded time-domain run"
  "soil/Moving point load: the transfer's PPV within 2 % of the oracle at 5-200 m and 50-500 km/h"
  "cli/screen on a layered site: the moving axle loads' PPV goes from the bottom material's to the top's with the layer's thickness"
  "soil/Layered mixed-domain transfer inverted over k_x is the point-load G")
foreach(t IN LISTS railvib_slow_tests)
  string(REGEX REPLACE "/.*" "" sub "${t}")
  set_tests_properties("${t}" PROPERTIES LABELS "unit;${sub};slow")
endforeach()
