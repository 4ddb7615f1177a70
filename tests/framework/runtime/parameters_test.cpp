// Parameter schema checks: types, ranges, choices, list sizes.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "selfmotion/runtime/parameters.hpp"

namespace selfmotion {
namespace {

ParamSpec number_spec(ParamType type, double min, double max) {
  ParamSpec s;
  s.name = "x";
  s.type = type;
  s.min = min;
  s.max = max;
  return s;
}

TEST(Parameters, DoubleRangeIsInclusive) {
  const ParamSpec s = number_spec(ParamType::kDouble, 0.0, 1.0);
  EXPECT_EQ(check_param(s, ParamValue(0.0)), "");
  EXPECT_EQ(check_param(s, ParamValue(1.0)), "");
  EXPECT_NE(check_param(s, ParamValue(1.0000001)).find("out of range"), std::string::npos);
  EXPECT_NE(check_param(s, ParamValue(std::nan(""))).find("NaN"), std::string::npos);
  EXPECT_NE(check_param(s, ParamValue(std::int64_t{1})).find("expected double"), std::string::npos);
}

TEST(Parameters, IntRange) {
  const ParamSpec s = number_spec(ParamType::kInt, -3, 3);
  EXPECT_EQ(check_param(s, ParamValue(std::int64_t{-3})), "");
  EXPECT_NE(check_param(s, ParamValue(std::int64_t{4})), "");
}

TEST(Parameters, StringChoices) {
  ParamSpec s;
  s.type = ParamType::kString;
  s.choices = {"exact", "paper"};
  EXPECT_EQ(check_param(s, ParamValue(std::string("paper"))), "");
  EXPECT_NE(check_param(s, ParamValue(std::string("other"))).find("expected one of [exact, paper]"), std::string::npos);
}

TEST(Parameters, ListSizeAndElementRange) {
  ParamSpec s = number_spec(ParamType::kDoubleList, -1, 1);
  s.list_size = 3;
  EXPECT_EQ(check_param(s, ParamValue(std::vector<double>{0, 0.5, -1})), "");
  EXPECT_NE(check_param(s, ParamValue(std::vector<double>{0, 0.5})).find("expected 3 elements, got 2"),
            std::string::npos);
  EXPECT_NE(check_param(s, ParamValue(std::vector<double>{0, 2, 0})).find("element 1"), std::string::npos);
}

TEST(Parameters, TypedGetters) {
  Parameters p({{"a", ParamValue(1.5)}, {"b", ParamValue(true)}, {"c", ParamValue(std::string("s"))}});
  EXPECT_DOUBLE_EQ(p.get_double("a"), 1.5);
  EXPECT_TRUE(p.get_bool("b"));
  EXPECT_EQ(p.get_string("c"), "s");
  EXPECT_THROW(p.get_double("missing"), std::out_of_range);
  EXPECT_THROW(p.get_bool("a"), std::bad_variant_access);
}

TEST(Parameters, Rendering) {
  EXPECT_EQ(to_string(ParamValue(std::vector<double>{1, 2.5})), "[1, 2.5]");
  EXPECT_EQ(to_string(ParamValue(false)), "false");
}

}  // namespace
}  // namespace selfmotion
