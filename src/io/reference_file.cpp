// Strict loader of reference-only files (see reference_file.hpp).
#include "lpv_tracker/io/reference_file.hpp"

#include "reference_section.hpp"
#include "strict_yaml_reader.hpp"

namespace lpv_tracker {
namespace io {

ReferenceTrajectoryConfig<double> load_reference_file(const std::string& path) {
  const detail::StrictReader rd(path);
  const YAML::Node root = rd.load_root();  // a mapping
  for (const auto& kv : root) {  // a scenario's keys, named with where they belong
    if (!kv.first.IsScalar()) rd.fail(kv.first, "", "keys must be plain strings");
    const std::string k = kv.first.Scalar();
    if (k != "reference")
      rd.fail(kv.first, k,
              "unknown key: a reference file holds only `reference` (a simulation's keys "
              "belong in a scenario file)");
  }
  rd.check_keys(root, "", {"reference"});
  return detail::read_reference_section(rd, root["reference"]);
}

}  // namespace io
}  // namespace lpv_tracker
