// One-off overrides of a scenario file (`crowdsim run --set KEY=VALUE`, and sweeps): KEY is a
// JSON pointer ("/parameters/decision_interval") or a dotted path ("parameters.seed",
// "agents.3.mbti": numbers index arrays); VALUE is JSON when it parses as JSON (numbers,
// true, false, null, "quoted", [..], {..}), else the text itself. The result is then
// validated like any scenario file, so a wrong value is named by the loader.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace crowd::app {

/// Applies each "KEY=VALUE" to `doc` in order. An object member that does not exist is
/// added (the loader then refuses it if the format has no such field); an array element
/// must exist, or be the one just past the end. False with `error` naming the setting.
bool applySets(nlohmann::ordered_json& doc, const std::vector<std::string>& sets, std::string* error);

} // namespace crowd::app
