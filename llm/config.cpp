#include "llm/config.h"

#include <cstdlib>
#include <fstream>

#include <nlohmann/json.hpp>

#include "llm/untrusted.h"

namespace crowd::llm {

using Json = nlohmann::ordered_json;

const char* dialectName(SchemaDialect d) {
    switch (d) {
    case SchemaDialect::Auto: return "auto";
    case SchemaDialect::OpenAI: return "openai";
    case SchemaDialect::Full: return "full";
    }
    return "?";
}

const char* perceptionName(PerceptionMode p) {
    switch (p) {
    case PerceptionMode::Auto: return "auto";
    case PerceptionMode::Text: return "text";
    case PerceptionMode::Image: return "image";
    case PerceptionMode::Both: return "both";
    }
    return "?";
}

namespace {

bool endsWith(const std::string& s, const std::string& tail) {
    return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

} // namespace

SchemaDialect LlmConfig::dialectFor(const Endpoint& endpoint) const {
    if (dialect != SchemaDialect::Auto) return dialect;
    const std::string host = urlHost(endpoint.baseUrl);
    return host == "api.openai.com" || endsWith(host, ".openai.azure.com") ? SchemaDialect::OpenAI : SchemaDialect::Full;
}

SchemaDialect LlmConfig::runDialect() const {
    if (dialect == SchemaDialect::OpenAI) return dialect;
    for (const Endpoint& ep : endpoints)
        if (dialectFor(ep) == SchemaDialect::OpenAI) return SchemaDialect::OpenAI;
    return SchemaDialect::Full;
}

PerceptionMode LlmConfig::perceptionMode() const {
    if (perception != PerceptionMode::Auto) return perception;
    return vision ? PerceptionMode::Both : PerceptionMode::Text;
}

std::vector<std::string> LlmConfig::check() const {
    std::vector<std::string> e;
    if (endpoints.empty())
        e.push_back("no LLM server: set OPENAI_BASE_URL (e.g. http://127.0.0.1:11434/v1 for Ollama) or pass --endpoint URL");
    for (const Endpoint& ep : endpoints) {
        const std::string shown = redactUrl(ep.baseUrl);
        if (ep.baseUrl.rfind("http://", 0) != 0 && ep.baseUrl.rfind("https://", 0) != 0)
            e.push_back("endpoint '" + shown + "' is not an http:// or https:// URL (expected e.g. http://127.0.0.1:8080/v1)");
        if (ep.baseUrl.substr(0, ep.baseUrl.find('?')).find("/chat/completions") != std::string::npos)
            e.push_back("endpoint '" + shown + "' should be the base URL without /chat/completions (e.g. http://127.0.0.1:8080/v1)");
        if (ep.maxInFlight < 1 || ep.maxInFlight > 1024)
            e.push_back("endpoint '" + shown + "': concurrency limit " + std::to_string(ep.maxInFlight) + " is outside 1..1024");
    }
    if (dialogModel.empty() || movementModel.empty())
        e.push_back("no model: pass --model NAME (or --dialog-model and --movement-model), or set CROWD_LLM_MODEL");
    if (!(temperature >= 0 && temperature <= 2)) e.push_back("--temperature must be in 0..2");
    if (maxTokens != 0 && (maxTokens < 16 || maxTokens > 32768)) e.push_back("--max-tokens must be 0 (sized per prompt) or in 16..32768");
    if (contextTokens != 0 && (contextTokens < 512 || contextTokens > 10000000))
        e.push_back("--context must be 0 (unknown) or in 512..10000000 tokens");
    if (imageWidth < 16 || imageWidth > 4096 || imageHeight < 16 || imageHeight > 4096)
        e.push_back("--llm-image-size must be WxH with each side in 16..4096 px");
    if (!imageDetail.empty() && imageDetail != "low" && imageDetail != "high" && imageDetail != "auto")
        e.push_back("--llm-image-detail must be low, high or auto");
    if (!vision && (perception == PerceptionMode::Image || perception == PerceptionMode::Both))
        e.push_back("--perception image|both needs images for the model: add --llm-vision on");
    if (!(maxRetryAfter >= 0 && maxRetryAfter <= 3600)) e.push_back("--max-retry-after must be in 0..3600 s");
    if (maxReplyBytes < 4096 || maxReplyBytes > (int64_t(1) << 30)) e.push_back("--max-reply-bytes must be in 4096..1073741824");
    if (!(connectTimeout >= 0.05 && connectTimeout <= 600)) e.push_back("--connect-timeout must be in 0.05..600 s");
    if (!(totalTimeout >= 0.05 && totalTimeout <= 3600)) e.push_back("--timeout must be in 0.05..3600 s");
    if (maxRetries < 0 || maxRetries > 20) e.push_back("--retries must be in 0..20");
    if (!(backoffBase >= 0 && backoffBase <= 60) || !(backoffMax >= backoffBase))
        e.push_back("backoff: base must be in 0..60 s and the maximum at least the base");
    if (promptDir.empty()) e.push_back("no prompt folder (--prompts DIR)");
    if (budgetUsd < 0) e.push_back("--budget must be >= 0 USD");
    if (budgetUsd > 0)
        for (const std::string& m : {dialogModel, movementModel})
            if (!m.empty() && !prices.count(m))
                e.push_back("--budget needs a price for model '" + m + "': add it to the --prices table");
    for (char c : apiKey)
        if (c == '\r' || c == '\n') {
            e.push_back("OPENAI_API_KEY contains a line break (copy it again without the newline)");
            break;
        }
    return e;
}

Json LlmConfig::toJson() const {
    Json eps = Json::array();
    for (const Endpoint& ep : endpoints)
        eps.push_back({{"base_url", redactUrl(ep.baseUrl)}, {"max_in_flight", ep.maxInFlight}, {"dialect", dialectName(dialectFor(ep))}});
    return Json{{"endpoints", eps},
                {"api_key_set", !apiKey.empty()},
                {"dialog_model", dialogModel},
                {"movement_model", movementModel},
                {"temperature", temperature},
                {"max_tokens", maxTokens},
                {"context_tokens", contextTokens},
                {"seed", seed},
                {"vision", vision},
                {"perception", perceptionName(perceptionMode())},
                {"image_size", {imageWidth, imageHeight}},
                {"image_detail", imageDetail},
                {"structured", structured == StructuredMode::JsonSchema ? "json_schema" : "json_object"},
                {"dialect", dialectName(runDialect())},
                {"repair", repair},
                {"connect_timeout_s", connectTimeout},
                {"timeout_s", totalTimeout},
                {"max_retries", maxRetries},
                {"max_retry_after_s", maxRetryAfter},
                {"max_reply_bytes", maxReplyBytes},
                {"budget_usd", budgetUsd}};
}

LlmConfig configFromEnvironment() {
    LlmConfig c;
    if (const char* v = std::getenv("OPENAI_BASE_URL"); v && *v) {
        std::string url = v;
        while (!url.empty() && url.back() == '/') url.pop_back();
        c.endpoints.push_back({url, 8});
    }
    if (const char* v = std::getenv("OPENAI_API_KEY")) c.apiKey = v;
    if (const char* v = std::getenv("CROWD_LLM_MODEL"); v && *v) c.dialogModel = c.movementModel = v;
    return c;
}

bool loadPrices(const std::string& path, std::map<std::string, Price>& out, std::string* error) {
    std::ifstream in(path);
    if (!in) {
        *error = path + ": cannot open the price table";
        return false;
    }
    nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    if (j.is_discarded() || !j.is_object()) {
        *error = path + ": expected a JSON object {\"model\": {\"input_per_mtok\": N, \"output_per_mtok\": N}}";
        return false;
    }
    for (auto& [model, p] : j.items()) {
        Price price;
        for (const char* f : {"input_per_mtok", "output_per_mtok"}) {
            if (!p.is_object() || !p.contains(f) || !p[f].is_number() || p[f].get<double>() < 0) {
                *error = path + ": /" + model + "/" + f + ": expected a number >= 0 (USD per million tokens)";
                return false;
            }
        }
        price.inputPerMTok = p["input_per_mtok"].get<double>();
        price.outputPerMTok = p["output_per_mtok"].get<double>();
        out[model] = price;
    }
    return true;
}

bool parseEndpoint(const std::string& text, Endpoint& out, std::string* error) {
    out = Endpoint{};
    const size_t comma = text.rfind(',');
    out.baseUrl = text.substr(0, comma);
    while (!out.baseUrl.empty() && out.baseUrl.back() == '/') out.baseUrl.pop_back();
    if (comma != std::string::npos) {
        char* end = nullptr;
        const long v = std::strtol(text.c_str() + comma + 1, &end, 10);
        if (*end || end == text.c_str() + comma + 1 || v < 1 || v > 1024) {
            *error = "--endpoint '" + redactUrl(text) + "': the limit after the comma must be an integer in 1..1024";
            return false;
        }
        out.maxInFlight = int(v);
    }
    if (out.baseUrl.empty()) {
        *error = "--endpoint needs a URL, e.g. http://127.0.0.1:8000/v1 or http://127.0.0.1:8000/v1,16";
        return false;
    }
    return true;
}

} // namespace crowd::llm
