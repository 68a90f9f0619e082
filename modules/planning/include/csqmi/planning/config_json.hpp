#pragma once
/// @file The planner's JSON configuration (the file `csqmi plan --config` reads), for library
/// users: load a file, apply JSON text, write a configuration back as JSON.
///
/// Every field is optional (a field not given keeps its value); unknown keys and wrong types are
/// errors naming the source and the key path ("f.json: robot.body.radius_m: expected a number");
/// the result is validated (PlannerConfig::validate()). Reading, writing and the key check are
/// driven by one table of fields per struct (plannerConfigTable), so the three cannot drift
/// apart. The schema is in docs/planning.md ("Configuration file").
///
/// Layers (one rule for a file and command-line flags, or a file and a Python dict): an
/// `overrides` document in the same schema is merged into the file's document before it is read
/// (RFC 7386 merge patch): a key given in `overrides` replaces the file's value at that key path,
/// every other key of the file stays in force, and the merged document is then read once, in
/// table order. So `robot.kind` from a flag selects the kind whose defaults the file's
/// `robot.body` fields then refine, exactly as if the file itself had said that kind.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "csqmi/planning/planner.hpp"

namespace csqmi::planning {

/// The value of one field, by its type (only the member of the field's type is used).
struct ConfigValue {
  double number = 0.0;
  uint64_t count = 0;
  bool flag = false;
  std::string text;
  Eigen::Vector3d vec = Eigen::Vector3d::Zero();
};

/// JSON types of configuration fields. kCheck is no JSON value: a check run after the fields
/// before it were read (e.g. validate()), whose InvalidArgument is reported with the source.
enum class ConfigType { kNumber, kCount, kBool, kString, kVec3, kCheck };

/// One field of a configuration table, bound to a variable by its accessors.
struct ConfigField {
  std::string path;  ///< Dotted key path ("robot.body.radius_m"); for kCheck where errors point.
  ConfigType type = ConfigType::kNumber;
  uint64_t max_count = std::numeric_limits<uint64_t>::max();  ///< kCount: largest value accepted.
  /// Reads the value for writing (nullptr: a field that is read, never written).
  std::function<ConfigValue()> get;
  /// Stores a value read from JSON (nullptr: written, never read). May throw InvalidArgument,
  /// reported as "source: path: message". For kCheck: the check itself.
  std::function<void(const ConfigValue&)> set;
  /// Whether the field is written (nullptr: always).
  std::function<bool()> written;
};
using ConfigTable = std::vector<ConfigField>;

/// Field builders for tables: a finite number, an angle kept in radians and written in degrees,
/// a non-negative whole number of type T (range-checked before narrowing), a boolean, a string,
/// a 3-vector [x, y, z].
[[nodiscard]] ConfigField numberField(std::string path, double* v);
[[nodiscard]] ConfigField degreesField(std::string path, double* rad);
[[nodiscard]] ConfigField boolField(std::string path, bool* v);
[[nodiscard]] ConfigField vec3Field(std::string path, Eigen::Vector3d* v);
template <class T>
[[nodiscard]] ConfigField countField(std::string path, T* v) {
  ConfigField f;
  f.path = std::move(path);
  f.type = ConfigType::kCount;
  f.max_count = static_cast<uint64_t>(std::numeric_limits<T>::max());
  f.get = [v] {
    ConfigValue x;
    x.count = static_cast<uint64_t>(*v);
    return x;
  };
  f.set = [v](const ConfigValue& x) { *v = static_cast<T>(x.count); };
  return f;
}
/// A check run after the fields before it (message reported as "source: message").
[[nodiscard]] ConfigField checkField(std::function<void()> check);

/// Applies the JSON text `json_text` (an object) to the variables of `table`. Throws ParseError
/// ("not valid JSON", naming `source`) for text that is not JSON, and InvalidArgument naming
/// `source` and the key path for an unknown key, a wrong type or a value a field refuses.
void applyConfigJson(const ConfigTable& table, const std::string& json_text,
                     const std::string& source);
/// As applyConfigJson, with `overrides_json` (an object, or empty for none) merged into the
/// document first (RFC 7386: its keys replace the document's at the same path). Errors name
/// `source` for the merged document.
void applyConfigJson(const ConfigTable& table, const std::string& json_text,
                     const std::string& source, const std::string& overrides_json);
/// Reads the file `path` into a string. Throws IoError "path: cannot open the configuration
/// file" when it cannot be read.
[[nodiscard]] std::string readConfigFile(const std::string& path);
/// The variables of `table` as a JSON object (pretty-printed with `indent` spaces; -1: one line).
[[nodiscard]] std::string configTableToJson(const ConfigTable& table, int indent = 2);

/// The table of PlannerConfig, bound to `*config` (which must outlive the table). Its last
/// entry validates the whole configuration.
[[nodiscard]] ConfigTable plannerConfigTable(PlannerConfig* config);

/// Reads a planner configuration file over the defaults. Throws IoError when the file cannot be
/// read, ParseError when it is not JSON, InvalidArgument (naming the file and key path)
/// otherwise.
[[nodiscard]] PlannerConfig loadPlannerConfig(const std::string& path);
/// The configuration for a file and `overrides_json` (a JSON object in the same schema, e.g. the
/// command-line flags; empty: none) layered by the rule in the file comment. `path` empty: no
/// file (the overrides over the defaults, errors naming "overrides").
[[nodiscard]] PlannerConfig loadPlannerConfig(const std::string& path,
                                              const std::string& overrides_json);
/// Applies JSON text to `config` (fields not given keep their values); errors name `source`.
void applyPlannerConfigJson(const std::string& json_text, const std::string& source,
                            PlannerConfig* config);
/// The configuration as JSON in the file's own schema: loadPlannerConfig of it gives the same
/// configuration. (`sensor.name` and `sensor.beams` are written for the reader; on reading,
/// a name selects that preset and the beam count must match the sensor in force.)
[[nodiscard]] std::string toJson(const PlannerConfig& config, int indent = 2);

}  // namespace csqmi::planning
