// Settings of the LLM brain (DESIGN §7): where the servers are, which models, how requests
// are shaped and how hard the client tries. Filled from the environment and the command
// line; check() names every wrong setting before a run starts.
//
// The API key is held only here and in the transport's Authorization header; nothing
// that prints, logs or records a config includes it (toJson() leaves it out).
#pragma once

#include <cstdint>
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

/// Which subset of JSON Schema the structured-output mode of a server takes. OpenAI's strict
/// mode refuses numeric and length keywords; llama.cpp's grammar honours maxLength on strings
/// and minimum/maximum on integers only; vLLM's and Ollama's decoders take the full subset.
enum class SchemaDialect {
    Auto,   ///< OpenAI for api.openai.com and *.openai.azure.com, Full elsewhere.
    OpenAI, ///< No minimum, maximum, maxLength or maxItems (the client clamps instead).
    Full,   ///< Every keyword the answer checker knows (llama.cpp, vLLM, Ollama, LM Studio).
};
const char* dialectName(SchemaDialect d);

/// What a movement request tells the model about what the agent sees.
enum class PerceptionMode {
    Auto,  ///< Both when images go to a model, else text.
    Text,  ///< The list of what is in view, as text.
    Image, ///< The rendered view only (plus what is not visual: profile, memory, dialog, facts).
    Both,  ///< The image and the text list.
};
const char* perceptionName(PerceptionMode p);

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
    int maxTokens = 0;               ///< Cap on completion tokens of every answer; 0: each prompt kind gets
                                     ///< what its schema can need (tokenBudget). [Limit: 0, or 16..32768]
    int contextTokens = 0;           ///< The model's context size [tokens]; 0: unknown, prompts are not trimmed.
                                     ///< [Limit: 0, or 512..10000000]
    long long seed = -1;             ///< Sent as "seed" when >= 0 (servers that honour it repeat answers).
    bool vision = false;             ///< Send first-person images (image_url data URLs) when a view source gives them.
    PerceptionMode perception = PerceptionMode::Auto;
    int imageWidth = 512, imageHeight = 384; ///< Size of the views sent to a model [px]. [Limit: 16..4096]
    std::string imageDetail;         ///< image_url "detail" (low, high, auto); empty: not sent.
    StructuredMode structured = StructuredMode::JsonSchema;
    SchemaDialect dialect = SchemaDialect::Auto;
    bool repair = false;             ///< One repair retry of an invalid answer, telling the model what was wrong.
    double connectTimeout = 10;      ///< [s] [Limit: 0.05..600]
    double totalTimeout = 120;       ///< Per attempt, connect to last byte [s]. [Limit: 0.05..3600]
    int maxRetries = 4;              ///< Retries of 429, 5xx, timeouts and dropped connections. [Limit: 0..20]
    double backoffBase = 0.5;        ///< First retry delay before jitter [s]; doubles per retry. [Limit: 0..60]
    double backoffMax = 30;          ///< Longest retry delay of our own backoff [s]. [Limit: >= backoffBase]
    double maxRetryAfter = 60;       ///< Longest Retry-After honoured [s]; a server asking more waits this. [Limit: 0..3600]
    int64_t maxReplyBytes = 8 << 20; ///< A reply body past this is cut off and fails as reply_too_large [bytes].
                                     ///< [Limit: 4096..1073741824]
    std::string promptDir;           ///< Folder with dialog.v2.txt and movement.v2.txt.
    std::string cacheDir;            ///< Content-addressed answer cache, empty = off.
    std::map<std::string, Price> prices; ///< Per model; models missing cost nothing in the estimate.
    double budgetUsd = 0;            ///< Stop sending new requests past this estimated cost, 0 = no cap.

    /// Every problem with the settings, one line each naming the setting and the fix;
    /// empty when the config is usable.
    std::vector<std::string> check() const;
    /// The settings without the key (for llm.jsonl's header and summary.json); endpoint URLs
    /// with their credentials redacted.
    nlohmann::ordered_json toJson() const;
    /// The dialect of `endpoint` (Auto resolved from its host).
    SchemaDialect dialectFor(const Endpoint& endpoint) const;
    /// The schema subset every request is built in: OpenAI when any endpoint's dialect is
    /// OpenAI (a request may go to any endpoint), else Full.
    SchemaDialect runDialect() const;
    /// Perception resolved: Auto is Both with vision on, else Text.
    PerceptionMode perceptionMode() const;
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
