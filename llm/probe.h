// The start-up probe of the LLM brain: before a run sends its first request, prove against
// each server that the URL, the key, the models, the structured-output mode and (with
// vision on) images work, so a wrong setting fails at once with what to fix instead of as
// hundreds of failed requests. `crowdsim run` and the app's test-connection button share it.
#pragma once

#include <string>
#include <vector>

#include "llm/config.h"

namespace crowd::llm {

struct ProbeReport {
    bool ok = false;
    std::string error;                 ///< The first check that failed and what to fix; empty when ok.
    std::vector<std::string> warnings; ///< Not fatal (a /models list without the model, say).
    std::vector<std::string> passed;   ///< One line per check that passed, for the app's window.
};

/// For every endpoint: GET {base}/models (reachable, key accepted, models listed), then per
/// distinct model one chat completion of 1 token in the run's structured mode and schema
/// dialect (llama-server's /models accepts any key; a completion does not), then with
/// vision on one of 1 token carrying a 32x32 PNG (a text-only server refuses it). Blocks
/// for at most a few seconds per check (the config's timeouts, capped at 60 s).
ProbeReport probeServers(const LlmConfig& config);

} // namespace crowd::llm
