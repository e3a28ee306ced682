// Units and dimensions: the table of the language and the canonical SI spelling.
#include <catch2/catch.hpp>

#include <cmath>

#include "mmca/ir/units.hpp"

using namespace mmca::ir;

TEST_CASE("lookup_unit knows every unit of the language with its SI factor", "[units]") {
  struct Row {
    const char* name;
    const char* dim;
    double to_si;
  };
  // Factors from the SI brochure (9th ed.): 1 deg = pi/180 rad, 1 N = 1 kg m s^-2, 1 Hz = 1 s^-1.
  const Row rows[] = {{"1", "1", 1.0},   {"m", "m", 1.0},        {"mm", "m", 0.001},
                      {"cm", "m", 0.01}, {"rad", "rad", 1.0},    {"deg", "rad", M_PI / 180},
                      {"s", "s", 1.0},   {"ms", "s", 0.001},     {"Hz", "1/s", 1.0},
                      {"kg", "kg", 1.0}, {"N", "kg*m/s^2", 1.0}, {"Nm", "kg*m^2/s^2", 1.0}};
  for (const auto& r : rows) {
    INFO(r.name);
    auto u = lookup_unit(r.name);
    REQUIRE(u);
    CHECK(to_string(u->dim) == r.dim);
    CHECK(u->to_si == Approx(r.to_si).epsilon(1e-15));
  }
  CHECK(lookup_unit("deg")->to_si * 180.0 == Approx(M_PI).epsilon(1e-16));
  CHECK_FALSE(lookup_unit("ft"));
  CHECK_FALSE(lookup_unit(""));
  CHECK_FALSE(lookup_unit("M"));  // case-sensitive
}

TEST_CASE("to_string spells dimensions canonically", "[units]") {
  CHECK(to_string(Dim::none()) == "1");
  CHECK(to_string(Dim::length()) == "m");
  CHECK(to_string(Dim::angle() / Dim::time()) == "rad/s");
  CHECK(to_string(Dim::none() / Dim::time()) == "1/s");
  CHECK(to_string(Dim::length() / Dim::time()) == "m/s");
  CHECK(to_string(Dim::mass() * Dim::length().pow(2) / Dim::time().pow(2)) == "kg*m^2/s^2");
  CHECK(to_string(Dim::mass() / Dim::length() / Dim::time().pow(2)) == "kg/m/s^2");
  CHECK(to_string(Dim::length() * Dim::angle()) == "m*rad");
  CHECK(to_string(Dim::time().pow(-3)) == "1/s^3");
}

TEST_CASE("parse_dim inverts to_string for every dimension in a grid", "[units]") {
  int checked = 0;
  for (int m = -3; m <= 3; ++m)
    for (int kg = -2; kg <= 2; ++kg)
      for (int s = -4; s <= 4; ++s)
        for (int rad = -2; rad <= 2; ++rad) {
          Dim d{{static_cast<std::int8_t>(m), static_cast<std::int8_t>(kg),
                 static_cast<std::int8_t>(s), static_cast<std::int8_t>(rad)}};
          const std::string text = to_string(d);
          auto back = parse_dim(text);
          INFO(text);
          REQUIRE(back);
          CHECK(*back == d);
          ++checked;
        }
  CHECK(checked == 7 * 5 * 9 * 5);
}

TEST_CASE("parse_dim accepts free order and spaces, rejects what is not a dimension", "[units]") {
  CHECK(parse_dim("m/s*kg") == Dim::mass() * Dim::length() / Dim::time());
  CHECK(parse_dim(" kg * m ^ 2 / s ^ 2 ") == lookup_unit("Nm")->dim);
  CHECK(parse_dim("s^-1") == Dim::none() / Dim::time());
  CHECK(parse_dim("1") == Dim::none());
  CHECK(parse_dim("m/m") == Dim::none());
  CHECK_FALSE(parse_dim(""));
  CHECK_FALSE(parse_dim("N"));  // only SI base units in the IR
  CHECK_FALSE(parse_dim("m/"));
  CHECK_FALSE(parse_dim("m^"));
  CHECK_FALSE(parse_dim("m^x"));
  CHECK_FALSE(parse_dim("m s"));
  CHECK_FALSE(parse_dim("m^200"));
  CHECK_FALSE(parse_dim("m^99999999999"));
}

TEST_CASE("Dim arithmetic", "[units]") {
  const Dim n = lookup_unit("N")->dim;
  CHECK(n * Dim::length() == lookup_unit("Nm")->dim);
  CHECK((n / n).dimensionless());
  CHECK(Dim::length().pow(3) / Dim::length() == Dim::length().pow(2));
  CHECK_FALSE(Dim::angle() == Dim::none());  // 90 deg is not 90
}
