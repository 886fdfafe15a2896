// RAILVIB_DEMAND's message (core/error.hpp): it says what broke and where in the
// source, by file name only: a user must not see the build machine's directories
// (issue 15).
#include <catch2/catch.hpp>

#include <string>

#include "railvib/core/error.hpp"

TEST_CASE("an internal error names the source file, not its path on the build machine", "[core][error]") {
  std::string what;
  try {
    RAILVIB_DEMAND(1 + 1 == 3, "arithmetic is broken");
  } catch (const railvib::InternalError& e) {
    what = e.what();
  }
  REQUIRE_FALSE(what.empty());
  CHECK(what.find("internal error (please report): arithmetic is broken [1 + 1 == 3] at test_error.cpp:") == 0);
  CHECK(what.find('/') == std::string::npos);
  CHECK(what.find(RAILVIB_SOURCE_DIR) == std::string::npos);
}
