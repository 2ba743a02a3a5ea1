// metrics.json's number rule (src/apps/metrics_json.hpp, docs/outputs.md): non-finite metrics
// are the strings "nan", "inf", "-inf" and are listed in non_finite_metrics; null stays "not
// applicable".
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <optional>

#include "metrics_json.hpp"

namespace lpv_tracker {
namespace apps {
namespace {

TEST(MetricsJson, NonFiniteValuesAreStringsAndListed) {
  nlohmann::ordered_json j;
  j["scenario"] = "x";
  MetricsJson m(j);
  m.set("rms_e1", 0.25);
  m.set("rms_e2", std::nan(""));
  m.set("rms_e3", std::numeric_limits<double>::infinity());
  m.set("max_abs_e2", -std::numeric_limits<double>::infinity());
  m.set("recovery_time", std::optional<double>());
  m.set("pitch_reconvergence_time", std::optional<double>(std::nan("")));
  m.finish();
  EXPECT_EQ(j["rms_e1"], 0.25);
  EXPECT_EQ(j["rms_e2"], "nan");
  EXPECT_EQ(j["rms_e3"], "inf");
  EXPECT_EQ(j["max_abs_e2"], "-inf");
  EXPECT_TRUE(j["recovery_time"].is_null());
  EXPECT_EQ(j["pitch_reconvergence_time"], "nan");
  EXPECT_EQ(j["non_finite_metrics"],
            nlohmann::ordered_json({"rms_e2", "rms_e3", "max_abs_e2", "pitch_reconvergence_time"}));
  // The text never holds a null for a number that is not a number.
  const std::string text = j.dump(2);
  EXPECT_NE(text.find("\"rms_e2\": \"nan\""), std::string::npos) << text;
  EXPECT_EQ(nlohmann::json::parse(text)["rms_e3"], "inf");
}

TEST(MetricsJson, AllFiniteGivesAnEmptyList) {
  nlohmann::ordered_json j;
  MetricsJson m(j);
  m.set("rms_e1", 0.0);
  m.set("recovery_time", std::optional<double>(1.5));
  m.finish();
  ASSERT_TRUE(j["non_finite_metrics"].is_array());
  EXPECT_TRUE(j["non_finite_metrics"].empty());
  EXPECT_EQ(j["recovery_time"], 1.5);
}

TEST(MetricsJson, JsonNumber) {
  EXPECT_EQ(json_number(1e308), 1e308);
  EXPECT_EQ(json_number(-0.0), 0.0);
  EXPECT_EQ(json_number(std::nan("")), "nan");
  EXPECT_EQ(json_number(-std::numeric_limits<double>::infinity()), "-inf");
}

}  // namespace
}  // namespace apps
}  // namespace lpv_tracker
