#include "llm/probe.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <thread>

#include <nlohmann/json.hpp>

#include "llm/protocol.h"
#include "llm/transport.h"
#include "llm/untrusted.h"

namespace crowd::llm {

using Json = nlohmann::ordered_json;

namespace {

// A 32x32 mid-grey PNG: big enough for vision encoders with a minimum patch size.
constexpr const char* kProbePng =
    "iVBORw0KGgoAAAANSUhEUgAAACAAAAAgCAIAAAD8GO2jAAAAJklEQVR42u3NMQ0AAAwDoEqv9KrYsQQMkB6LQCAQCAQCgUAg+BIMLd4AWwUPN68AAAAASUVORK5CYII=";

// A schema with each keyword our answers use, so a server that refuses one of them says so
// now, naming it.
Json probeSchema() {
    return Json{{"type", "object"},
                {"properties",
                 {{"note", {{"type", "string"}, {"maxLength", 20}}},
                  {"goal", {{"type", "string"}, {"enum", {"keep", "none"}}}},
                  {"speed", {{"type", "number"}, {"minimum", 0}, {"maximum", 3}}},
                  {"ids", {{"type", "array"}, {"items", {{"type", "integer"}, {"enum", {1, 2}}}}, {"maxItems", 2}}}}},
                {"required", {"note", "goal", "speed", "ids"}},
                {"additionalProperties", false}};
}

Json chatBody(const LlmConfig& c, const std::string& model, bool structured, bool image) {
    Json content = "Reply with a JSON object.";
    if (image) {
        Json url{{"url", std::string("data:image/png;base64,") + kProbePng}};
        if (!c.imageDetail.empty()) url["detail"] = c.imageDetail;
        content = Json::array({Json{{"type", "text"}, {"text", "What colour is this image? One word."}},
                               Json{{"type", "image_url"}, {"image_url", url}}});
    }
    Json b{{"model", model}, {"messages", Json::array({Json{{"role", "user"}, {"content", content}}})}, {"max_tokens", 1},
           {"temperature", 0}};
    if (structured) {
        if (c.structured == StructuredMode::JsonSchema)
            b["response_format"] = Json{{"type", "json_schema"},
                                        {"json_schema", {{"name", "probe"}, {"strict", true}, {"schema", schemaForDialect(probeSchema(), c.runDialect())}}}};
        else
            b["response_format"] = Json{{"type", "json_object"}};
    }
    return b;
}

bool isChatCompletion(const std::string& body) {
    const Json j = parseUntrusted(body);
    return j.is_object() && j.contains("choices") && j["choices"].is_array() && !j["choices"].empty() &&
           j["choices"][0].is_object() && j["choices"][0].contains("message");
}

bool mentionsSchema(const std::string& text) {
    std::string t = text;
    std::transform(t.begin(), t.end(), t.begin(), [](unsigned char ch) { return char(std::tolower(ch)); });
    for (const char* w : {"schema", "response_format", "json_schema", "grammar", "keyword"})
        if (t.find(w) != std::string::npos) return true;
    return false;
}

// A request with the run's retry rules: a server that is still loading (503) or busy
// (429, 5xx, a timeout) gets the retries a request would get. `all5xx` false: only 429 and
// 503 are retried (a 500 to an image means no images, and asking again will not change it).
HttpReply completion(const LlmConfig& c, const std::string& url, const std::string* body, double timeout, bool all5xx) {
    HttpReply r;
    for (int attempt = 0;; ++attempt) {
        r = httpRequest(c, url, body, timeout);
        const bool transient = !r.reached || r.status == 429 || r.status == 503 || r.status == 408 ||
                               (all5xx && r.status >= 500);
        if (!transient || attempt >= c.maxRetries) return r;
        const double delay = std::min(c.backoffMax, c.backoffBase * std::ldexp(1.0, attempt));
        std::this_thread::sleep_for(std::chrono::microseconds(int64_t(delay * 1e6)));
    }
}

} // namespace

ProbeReport probeServers(const LlmConfig& c) {
    ProbeReport rep;
    const double timeout = std::min(c.totalTimeout, 60.0);
    auto fail = [&](std::string e) {
        rep.error = std::move(e);
        return rep;
    };
    for (const Endpoint& ep : c.endpoints) {
        const std::string shown = redactUrl(ep.baseUrl);
        // A server still loading its model answers 503 to everything: wait as a request would.
        const HttpReply models = completion(c, joinUrl(ep.baseUrl, "/models"), nullptr, std::min(timeout, 10.0), false);
        if (!models.reached)
            return fail("cannot reach the LLM server at " + shown + ": " + models.error +
                        " (is it running? is OPENAI_BASE_URL right, including /v1?)");
        if (models.status == 401 || models.status == 403)
            return fail("the LLM server at " + shown + " refused the API key (HTTP " + std::to_string(models.status) +
                        "): check OPENAI_API_KEY");
        std::vector<std::string> listed;
        bool haveList = false;
        if (models.status >= 200 && models.status < 300) {
            const Json j = parseUntrusted(models.body);
            if (j.is_object() && j.contains("data") && j["data"].is_array()) {
                haveList = true;
                for (const Json& m : j["data"])
                    if (m.is_object() && m.contains("id") && m["id"].is_string()) listed.push_back(m["id"].get<std::string>());
            }
        }
        if (!haveList)
            rep.warnings.push_back(shown + "/models gave no model list (HTTP " + std::to_string(models.status) +
                                   "); the model names are checked by a completion instead");
        else
            rep.passed.push_back(shown + "/models lists " + std::to_string(listed.size()) + " model(s)");

        std::vector<std::string> distinct{c.dialogModel};
        if (c.movementModel != c.dialogModel) distinct.push_back(c.movementModel);
        for (const std::string& model : distinct) {
            if (haveList && std::find(listed.begin(), listed.end(), model) == listed.end()) {
                std::string names;
                for (const std::string& n : listed) names += (names.empty() ? "" : ", ") + n;
                rep.warnings.push_back("model '" + model + "' is not listed by " + shown + "/models (it lists: " +
                                       utf8Cut(names.empty() ? std::string("nothing") : names, 300) + ")");
            }
            const std::string body = chatBody(c, model, true, false).dump();
            const HttpReply r = completion(c, joinUrl(ep.baseUrl, "/chat/completions"), &body, timeout, true);
            const std::string mode = c.structured == StructuredMode::JsonSchema
                                         ? std::string("json_schema (") + dialectName(c.runDialect()) + " dialect)" : "json_object";
            if (!r.reached) return fail("a 1-token completion to " + shown + " with model '" + model + "' failed: " + r.error);
            const std::string said = serverMessage(r.body);
            if (r.status == 401 || r.status == 403)
                return fail("the LLM server at " + shown + " refused the API key for a completion (HTTP " +
                            std::to_string(r.status) + "): check OPENAI_API_KEY (its /models accepts any key)");
            if (r.status == 404)
                return fail("model '" + model + "' is not served at " + shown + " (HTTP 404" + said +
                            "): check --model, or the base URL");
            if ((r.status == 400 || r.status == 422) && mentionsSchema(said))
                return fail("the LLM server at " + shown + " refused the structured-output request in mode " + mode + said +
                            ": try --structured json_object" +
                            (c.runDialect() == SchemaDialect::Full ? std::string(" or --schema-dialect openai") : std::string()));
            if (r.status < 200 || r.status >= 300)
                return fail("the LLM server at " + shown + " answered a 1-token completion with model '" + model + "' with HTTP " +
                            std::to_string(r.status) + said);
            if (!isChatCompletion(r.body))
                return fail(shown + "/chat/completions did not answer with an OpenAI chat completion (no choices[0].message): " +
                            "is it an OpenAI-compatible server?");
            rep.passed.push_back("model '" + model + "' answers in " + mode);
        }
        if (c.vision) {
            const std::string body = chatBody(c, c.movementModel, false, true).dump();
            const HttpReply r = completion(c, joinUrl(ep.baseUrl, "/chat/completions"), &body, timeout, false);
            if (!r.reached) return fail("a 1-token completion with an image to " + shown + " failed: " + r.error);
            if (r.status < 200 || r.status >= 300 || !isChatCompletion(r.body))
                return fail("this model does not take images: --llm-vision off (model '" + c.movementModel + "' at " + shown +
                            " answered HTTP " + std::to_string(r.status) + serverMessage(r.body) + ")");
            rep.passed.push_back("model '" + c.movementModel + "' takes images");
        }
    }
    rep.ok = true;
    return rep;
}

} // namespace crowd::llm
