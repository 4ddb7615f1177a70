// Parameter schema checks: types, ranges, choices, list sizes.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "selfmotion/runtime/manifest.hpp"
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

std::string identity(const std::string& p) { return p; }

std::vector<RuleViolation> violations(const ParamRule& r, std::map<std::string, ParamValue> values) {
  return check_rules({r}, Parameters(std::move(values)), identity);
}

TEST(ParamRules, LessIsStrictAndReportedAtTheFirstParameter) {
  const ParamRule r = rule_less("d_lim", "d_safe");
  EXPECT_TRUE(violations(r, {{"d_lim", 0.01}, {"d_safe", 0.05}}).empty());
  auto v = violations(r, {{"d_lim", 0.05}, {"d_safe", 0.05}});
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].param, "d_lim");
  EXPECT_EQ(v[0].str(), "parameter 'd_lim': expected d_lim < d_safe, got d_lim = 0.05 >= d_safe = 0.05");
  v = violations(r, {{"d_lim", std::int64_t{7}}, {"d_safe", 2.5}});  // ints compare as numbers
  ASSERT_EQ(v.size(), 1u);
  EXPECT_NE(v[0].message.find("got d_lim = 7 >= d_safe = 2.5"), std::string::npos) << v[0].message;
}

TEST(ParamRules, MultipleOfWithAMinimumOfGroups) {
  const ParamRule r = rule_multiple_of("waypoints", 3, 2);
  EXPECT_TRUE(violations(r, {{"waypoints", std::vector<double>(6, 0.0)}}).empty());
  EXPECT_TRUE(violations(r, {{"waypoints", std::vector<double>(9, 0.0)}}).empty());
  for (std::size_t n : {0u, 3u, 5u, 7u}) {
    const auto v = violations(r, {{"waypoints", std::vector<double>(n, 0.0)}});
    ASSERT_EQ(v.size(), 1u) << n;
    EXPECT_EQ(v[0].message, "expected a multiple of 3 values (at least 6), got " + std::to_string(n) + " values");
  }
}

TEST(ParamRules, CountMatchesOnePerSegment) {
  const ParamRule r = rule_count_matches("durations", "waypoints", 3, -1);
  EXPECT_TRUE(violations(r, {{"durations", std::vector<double>{1}}, {"waypoints", std::vector<double>(6, 0.0)}}).empty());
  EXPECT_TRUE(
      violations(r, {{"durations", std::vector<double>{1, 2, 3}}, {"waypoints", std::vector<double>(12, 0.0)}}).empty());
  const auto v = violations(r, {{"durations", std::vector<double>{1, 2}}, {"waypoints", std::vector<double>(6, 0.0)}});
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].str(),
            "parameter 'durations': expected size(durations) == size(waypoints) / 3 - 1, got 2 values for 6 values of "
            "waypoints (expected 1)");
  // Waypoints that are not triples are the other rule's to report, not this one's.
  EXPECT_TRUE(violations(r, {{"durations", std::vector<double>{1, 2}}, {"waypoints", std::vector<double>(5, 0.0)}}).empty());
}

TEST(ParamRules, SkippedWhenAParameterHasNoValueAndThrowsBecomeViolations) {
  // The validator leaves a refused parameter out of the set: its rules are not checked twice.
  EXPECT_TRUE(violations(rule_less("a", "b"), {{"a", 1.0}}).empty());
  EXPECT_TRUE(violations(rule_less("a", "b"), {{"b", 1.0}}).empty());
  ParamRule throws;
  throws.param = "a";
  throws.message = "a file that parses";
  throws.check = [](const Parameters&, const PathResolver&) -> std::string { throw std::runtime_error("x.urdf: bad"); };
  const auto v = violations(throws, {{"a", std::string("x.urdf")}});
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].message, "expected a file that parses, x.urdf: bad");
}

TEST(ParamRules, ARuleReadingARefusedParameterIsSkipped) {
  // One waypoint: the triples rule refuses it; the count rule, which reads it, stays quiet.
  const Parameters p({{"waypoints", std::vector<double>(3, 0.0)}, {"durations", std::vector<double>{1}}});
  const auto v = check_rules({rule_multiple_of("waypoints", 3, 2), rule_count_matches("durations", "waypoints", 3, -1)},
                             p, identity);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].param, "waypoints");
  // Alone, the count rule does see the mismatch (0 segments, 1 duration).
  EXPECT_EQ(check_rules({rule_count_matches("durations", "waypoints", 3, -1)}, p, identity).size(), 1u);
}

TEST(ParamRules, ManifestBuilderRefusesARuleOnAnUndeclaredParameter) {
  ManifestBuilder ok("p", PluginKind::kComponent, "");
  ok.param_double("a", 0.0, 0, 1, "", "").param_double("b", 1.0, 0, 1, "", "").rule_less("a", "b");
  EXPECT_EQ(ok.build().rules.size(), 1u);
  ManifestBuilder bad("p", PluginKind::kComponent, "");
  bad.param_double("a", 0.0, 0, 1, "", "").rule_less("a", "c");
  EXPECT_THROW(bad.build(), std::logic_error);
}

TEST(ParamRules, CheckParamRulesIsInvalidWithEveryViolation) {
  ManifestBuilder b("p", PluginKind::kComponent, "");
  b.param_double("a", 0.0, 0, 1, "", "")
      .param_double("b", 1.0, 0, 1, "", "")
      .param_doubles("w", std::nullopt, std::nullopt, -1, 1, "", "")
      .rule_less("a", "b")
      .rule_multiple_of("w", 3);
  const PluginManifest m = b.build();
  EXPECT_TRUE(check_param_rules(m, Parameters({{"a", 0.0}, {"b", 1.0}, {"w", std::vector<double>(3, 0.0)}})).ok());
  const Status s = check_param_rules(m, Parameters({{"a", 1.0}, {"b", 1.0}, {"w", std::vector<double>(4, 0.0)}}));
  EXPECT_FALSE(s.ok());
  EXPECT_TRUE(s.invalid());
  EXPECT_EQ(s.reason(),
            "parameter 'a': expected a < b, got a = 1 >= b = 1; parameter 'w': expected a multiple of 3 values, got 4 "
            "values");
}

}  // namespace
}  // namespace selfmotion
