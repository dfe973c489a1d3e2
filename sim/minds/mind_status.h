// A mind's live status for the UI (the LLM window and the inspector's exchanges): typed and
// bounded. A brain builds it on the sim thread; snapshots share it; the exchanges are shared
// pointers, made once each, so a new status copies pointers, never prompts.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace crowd::sim {

/// One exchange with a language model, as the inspector shows it.
struct MindExchange {
    /// Prompt, reply and parsed texts are cut to this many bytes (at a UTF-8 boundary).
    static constexpr size_t kMaxText = 64 * 1024;
    uint64_t request = 0;
    bool dialog = false;            ///< A dialog request, else a movement request.
    std::vector<int> agents;        ///< Agent ids it was about.
    int64_t issuedFrame = 0;
    int64_t appliedFrame = -1;      ///< -1: not applied.
    std::string status;             ///< "ok", or the failure kind.
    double latencyMs = -1;          ///< Of the last HTTP exchange [ms]; -1 unknown.
    int64_t promptTokens = 0, completionTokens = 0;
    std::string error;              ///< Empty when it succeeded.
    std::string prompt;             ///< The messages' text ("[role]" lines; images named).
    std::string reply;              ///< The raw reply content.
    std::string parsed;             ///< The reply as indented JSON, empty when it was not JSON.
    std::string imageFile;          ///< The PNG sent with it (absolute path), or empty.
};

/// What a language-model mind shows about itself.
struct MindStatus {
    static constexpr size_t kMaxRecent = 100; ///< Exchanges kept, newest last.
    bool replay = false;            ///< A replay of a record, not a live model.
    std::string dialogModel, movementModel;
    bool keySet = false;            ///< An API key is set (the key itself is never here).
    struct Endpoint {
        std::string url;            ///< Credentials redacted.
        int limit = 0, inFlight = 0;
    };
    std::vector<Endpoint> endpoints;
    int inFlight = 0;
    double latencyP50Ms = 0, latencyP95Ms = 0;
    size_t latencySamples = 0;
    int64_t requests = 0, answered = 0, failed = 0, retries = 0, repairs = 0, cacheHits = 0;
    int64_t promptTokens = 0, completionTokens = 0;
    double costUsd = 0;
    bool budgetStopped = false;
    std::vector<std::pair<std::string, int64_t>> failures; ///< By kind.
    int64_t replayMismatches = 0;
    std::string firstMismatch;      ///< Replay: the first request that differed, or empty.
    std::vector<std::shared_ptr<const MindExchange>> recent; ///< At most kMaxRecent, oldest first.
};

} // namespace crowd::sim
