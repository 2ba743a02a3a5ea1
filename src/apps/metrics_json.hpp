// metrics.json values that stay honest (docs/outputs.md): a non-finite metric is written as the
// string "nan", "inf" or "-inf" (nlohmann_json would write null, which means "not applicable")
// and its name is listed in the top-level "non_finite_metrics".
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace lpv_tracker {
namespace apps {

/// A number as JSON: itself when finite, else "nan", "inf" or "-inf".
nlohmann::ordered_json json_number(double v);

/// Fills metric keys of a JSON object and remembers the non-finite ones.
class MetricsJson {
 public:
  explicit MetricsJson(nlohmann::ordered_json& j) : j_(j) {}
  /// j[key] = json_number(v).
  void set(const std::string& key, double v);
  /// null when absent ("not applicable"), else as set(key, double).
  void set(const std::string& key, const std::optional<double>& v);
  /// obj[key] = json_number(v) in a nested object; a non-finite v is listed as "path.key".
  void set_in(nlohmann::ordered_json& obj, const std::string& path, const std::string& key,
              const std::optional<double>& v);
  /// Adds "non_finite_metrics": the keys set to a non-finite value, in order (maybe []).
  void finish();

 private:
  nlohmann::ordered_json& j_;
  std::vector<std::string> non_finite_;
};

}  // namespace apps
}  // namespace lpv_tracker
