#pragma once
// The planner's configuration file (JSON): every field optional, unknown keys and wrong types
// rejected with the key's path, the result validated by PlannerConfig::validate(), and the
// configuration in force written back as JSON (summary.json echoes it).
#include <nlohmann/json.hpp>
#include <string>

#include "csqmi/planning/planner.hpp"

namespace csqmi::app {

/// Applies a JSON object to `config` (fields not given keep their values). Throws
/// InvalidArgument naming the file and the key path ("robot.body.radius_m: expected a number").
void applyPlannerJson(const nlohmann::json& j, const std::string& source,
                      planning::PlannerConfig* config);
/// Reads and applies a JSON file. Throws IoError / ParseError naming the file.
void applyPlannerConfigFile(const std::string& path, planning::PlannerConfig* config);
/// The configuration as JSON, in the file's own schema (so it can be fed back in).
[[nodiscard]] nlohmann::json plannerConfigJson(const planning::PlannerConfig& config);

}  // namespace csqmi::app
