// Numbers as text (core/format.hpp): the shortest form reads back exactly, the others
// are the printf conversions they name.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>

#include "railvib/core/format.hpp"

using namespace railvib;

TEST_CASE("ShortestNumber reads back to the same double, and is no longer than %.17g", "[core][format]") {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-300, 300);
  std::vector<double> values = {0.1, 1.0 / 3.0, 2.0 / 3.0, 1e300, -1e-300, 5e-324, std::numeric_limits<double>::max(),
                                std::numeric_limits<double>::min(), 123456789012345680.0, 0.0};
  for (int i = 0; i < 2000; ++i) values.push_back(std::ldexp(mantissa(rng), exponent(rng)));
  for (double v : values) {
    const std::string s = ShortestNumber(v);
    INFO(s);
    CHECK(std::strtod(s.c_str(), nullptr) == v);  // exact: a round trip loses nothing
    CHECK(s.size() <= FormatNumber("%.17g", v).size());
  }
}

TEST_CASE("ShortestNumber and ShortestFloatNumber on integers, signs and non-finite values", "[core][format]") {
  CHECK(ShortestNumber(1.0) == "1");
  CHECK(ShortestNumber(-0.0) == "-0");
  CHECK(ShortestNumber(0.1) == "0.1");
  CHECK(ShortestNumber(1e300) == "1e+300");
  CHECK(ShortestNumber(std::numeric_limits<double>::infinity()) == "inf");
  CHECK(ShortestFloatNumber(1.0) == "1.0");
  CHECK(ShortestFloatNumber(-250.0) == "-250.0");
  CHECK(ShortestFloatNumber(0.25) == "0.25");
  CHECK(ShortestFloatNumber(1e300) == "1e+300");
  CHECK(ShortestFloatNumber(std::nan("")) == "nan");
}

TEST_CASE("GeneralNumber prints six significant digits, as %g", "[core][format]") {
  CHECK(GeneralNumber(1.0 / 3.0) == "0.333333");
  CHECK(GeneralNumber(0.1) == "0.1");
  CHECK(GeneralNumber(1e7) == "1e+07");
  CHECK(GeneralNumber(250.0) == "250");
  for (double v : {3.14159265, -2.5e-8, 6.02214076e23, 42.0}) CHECK(GeneralNumber(v) == FormatNumber("%g", v));
}

TEST_CASE("FormatNumber: one printf conversion, however long", "[core][format]") {
  CHECK(FormatNumber("%.2f", 3.14159) == "3.14");
  CHECK(FormatNumber("%.1f kN", 70.25) == "70.2 kN");
  CHECK(FormatNumber("%.3e", 12345.0) == "1.234e+04");
  // Longer than a 64-character buffer: not cut.
  const std::string big = FormatNumber("%.1f", 1e100);
  CHECK(big.size() == 103);
  CHECK(std::strtod(big.c_str(), nullptr) == 1e100);
}
