// Settings of the LLM brain (DESIGN §7): where the servers are, which models, how requests
// are shaped and how hard the client tries. Filled from the environment and the command
// line; check() names every wrong setting before a run starts.
//
// The API key is held only here and in the transport's Authorization header; nothing
// that prints, logs or records a config includes it (toJson() leaves it out).
#pragma once

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace crowd::llm {

/// One OpenAI-compatible server.
struct Endpoint {
    std::string baseUrl;  ///< E.g. "http://127.0.0.1:11434/v1"; requests go to {baseUrl}/chat/completions.
    int maxInFlight = 8;  ///< Requests sent to it at once. [Limit: 1..1024]
};

/// How answers are constrained.
enum class StructuredMode {
    JsonSchema, ///< response_format json_schema, strict, schema under json_schema.schema.
    JsonObject, ///< response_format json_object; the schema is only in the prompt.
};

/// Price of a model [USD per million tokens].
struct Price {
    double inputPerMTok = 0;
    double outputPerMTok = 0;
};

struct LlmConfig {
    std::vector<Endpoint> endpoints; ///< At least one; requests go to the least loaded.
    std::string apiKey;              ///< Sent as "Authorization: Bearer"; may be empty (local servers).
    std::string dialogModel;         ///< Model for the dialog system.
    std::string movementModel;       ///< Model for the movement planner.
    double temperature = 0.7;        ///< [Limit: 0..2]
    int maxTokens = 800;             ///< Completion tokens per answer. [Limit: 16..32768]
    long long seed = -1;             ///< Sent as "seed" when >= 0 (servers that honour it repeat answers).
    bool vision = false;             ///< Send first-person images (image_url data URLs) when a view source gives them.
    StructuredMode structured = StructuredMode::JsonSchema;
    bool repair = false;             ///< One repair retry of an invalid answer, telling the model what was wrong.
    double connectTimeout = 10;      ///< [s] [Limit: 0.05..600]
    double totalTimeout = 120;       ///< Per attempt, connect to last byte [s]. [Limit: 0.05..3600]
    int maxRetries = 4;              ///< Retries of 429, 5xx, timeouts and dropped connections. [Limit: 0..20]
    double backoffBase = 0.5;        ///< First retry delay before jitter [s]; doubles per retry. [Limit: 0..60]
    double backoffMax = 30;          ///< Longest retry delay [s] (a longer Retry-After is honoured). [Limit: >= backoffBase]
    std::string promptDir;           ///< Folder with dialog.v1.txt and movement.v1.txt.
    std::string cacheDir;            ///< Content-addressed answer cache, empty = off.
    std::map<std::string, Price> prices; ///< Per model; models missing cost nothing in the estimate.
    double budgetUsd = 0;            ///< Stop sending new requests past this estimated cost, 0 = no cap.

    /// Every problem with the settings, one line each naming the setting and the fix;
    /// empty when the config is usable.
    std::vector<std::string> check() const;
    /// The settings without the key (for llm.jsonl's header and summary.json).
    nlohmann::ordered_json toJson() const;
};

/// Defaults from the conventional environment: OPENAI_BASE_URL (one endpoint),
/// OPENAI_API_KEY, and CROWD_LLM_MODEL for both models. Unset values stay empty.
LlmConfig configFromEnvironment();

/// Reads a price table: {"model": {"input_per_mtok": 0.15, "output_per_mtok": 0.6}, ...}.
/// Returns false with `error` naming the file and field.
bool loadPrices(const std::string& path, std::map<std::string, Price>& out, std::string* error);

/// Parses "URL" or "URL,LIMIT" (the --endpoint flag). Returns false with `error` set.
bool parseEndpoint(const std::string& text, Endpoint& out, std::string* error);

} // namespace crowd::llm
