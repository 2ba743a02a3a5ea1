#include "metrics_json.hpp"

#include <cmath>

namespace lpv_tracker {
namespace apps {

nlohmann::ordered_json json_number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return v;
}

void MetricsJson::set(const std::string& key, double v) {
  j_[key] = json_number(v);
  if (!std::isfinite(v)) non_finite_.push_back(key);
}

void MetricsJson::set(const std::string& key, const std::optional<double>& v) {
  if (v)
    set(key, *v);
  else
    j_[key] = nullptr;
}

void MetricsJson::set_in(nlohmann::ordered_json& obj, const std::string& path,
                         const std::string& key, const std::optional<double>& v) {
  if (!v) {
    obj[key] = nullptr;
    return;
  }
  obj[key] = json_number(*v);
  if (!std::isfinite(*v)) non_finite_.push_back(path + "." + key);
}

void MetricsJson::finish() {
  j_["non_finite_metrics"] = non_finite_;
}

}  // namespace apps
}  // namespace lpv_tracker
