// Fuzz target: the planner's JSON configuration (planning::loadPlannerConfig, as 'csqmi plan
// --config' and 'csqmi explore --config' read it). Any accepted configuration must pass
// validate(), keep every whole number it was given, and its echo (planning::toJson, as it is)
// must be accepted again. Expected failures are csqmi::Error.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "csqmi/core/error.hpp"
#include "csqmi/planning/config_json.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static csqmi::fuzz::ScratchFile file(".json");
  const std::string& path = file.write(data, size);
  csqmi::planning::PlannerConfig config;
  try {
    config = csqmi::planning::loadPlannerConfig(path);
  } catch (const csqmi::Error&) {
    return 0;
  }
  config.validate();  // throws (uncaught: a bug) if an invalid configuration was accepted
  const std::string echo_text = csqmi::planning::toJson(config);
  const nlohmann::json echo = nlohmann::json::parse(echo_text);
  // Every whole number of the file is in force unchanged (no silent narrowing): compare the
  // file's integer leaves with the echo of the configuration.
  const nlohmann::json given = nlohmann::json::parse(data, data + size).flatten();
  const nlohmann::json echoed = echo.flatten();
  for (auto it = given.begin(); it != given.end(); ++it) {
    if (!it->is_number_integer() || !echoed.contains(it.key())) continue;
    const nlohmann::json& e = echoed[it.key()];
    if (!e.is_number_integer()) continue;  // a real-valued field given as a whole number
    if (e.get<uint64_t>() != it->get<uint64_t>()) {
      std::fprintf(stderr, "%s: given %s, in force %s\n", it.key().c_str(), it->dump().c_str(),
                   e.dump().c_str());
      std::abort();
    }
  }
  // The echoed configuration must be accepted again, as it is.
  csqmi::planning::PlannerConfig again;
  try {
    csqmi::planning::applyPlannerConfigJson(echo_text, "echo", &again);
  } catch (const csqmi::Error& e) {
    std::fprintf(stderr, "echo rejected: %s\n", e.what());
    std::abort();
  }
  return 0;
}
