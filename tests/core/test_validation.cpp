#include <gtest/gtest.h>

#include "carenav/core/validation.hpp"

namespace carenav {
namespace {

struct Inner {
  double speed = 1.0;
  void validate(Validator& v) const { v.check(speed > 0.0, "speed", speed, "must be > 0"); }
};

struct Outer {
  int beams = 10;
  Inner inner;
  void validate(Validator& v) const {
    v.check(beams >= 2, "beams", beams, "must be >= 2");
    v.nested("inner", inner);
  }
};

TEST(Validator, NamesKeyPathValueAndRule) {
  Outer o;
  o.beams = 1;
  o.inner.speed = -3.5;
  Validator v("robot");
  o.validate(v);
  ASSERT_EQ(v.issues().size(), 2u);
  EXPECT_EQ(v.issues()[0].key, "robot.beams");
  EXPECT_EQ(v.issues()[1].key, "robot.inner.speed");
  try {
    throw_if_invalid(v, "sim.yaml");
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "sim.yaml: robot.beams = 1: must be >= 2\nsim.yaml: robot.inner.speed = -3.5: must be > 0");
  }
}

TEST(Validator, ValidStructDoesNotThrow) {
  Validator v;
  Outer{}.validate(v);
  EXPECT_NO_THROW(throw_if_invalid(v, "x"));
}

}  // namespace
}  // namespace carenav
