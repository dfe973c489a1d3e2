#include "app/gui/llm_form.h"

#include <algorithm>
#include <vector>

#include "llm/probe.h"
#include "ui/panels.h"

namespace crowd::app {

namespace {

// Appends prefix + line to `text` as a line of its own. (Appended piece by piece: GCC 12
// reports a false -Wrestrict in an inlined `"literal" + std::string` here, bug 105329.)
void addLine(std::string& text, const char* prefix, const std::string& line) {
    if (!text.empty()) text += '\n';
    text.append(prefix).append(line);
}

} // namespace

ui::LlmForm formOf(const LlmOptions& lo) {
    const llm::LlmConfig& c = lo.config;
    ui::LlmForm f;
    for (const llm::Endpoint& ep : c.endpoints) f.endpoints += ep.baseUrl + "," + std::to_string(ep.maxInFlight) + "\n";
    f.dialogModel = c.dialogModel;
    f.movementModel = c.movementModel;
    f.keyFromEnvironment = !c.apiKey.empty();
    f.concurrency = lo.concurrency > 0 ? lo.concurrency : 8;
    f.jsonSchema = c.structured == llm::StructuredMode::JsonSchema;
    f.vision = c.vision;
    f.imageWidth = c.imageWidth, f.imageHeight = c.imageHeight;
    f.maxTokens = c.maxTokens;
    f.temperature = float(c.temperature);
    f.context = c.contextTokens;
    return f;
}

bool optionsOf(const ui::LlmForm& f, const LlmOptions& base, LlmOptions* out, std::string* error) {
    LlmOptions lo = base;
    llm::LlmConfig& c = lo.config;
    c.endpoints.clear();
    lo.explicitLimit.clear();
    lo.endpointFlags = true;
    std::string problems;
    size_t at = 0;
    while (at < f.endpoints.size()) {
        const size_t nl = std::min(f.endpoints.find('\n', at), f.endpoints.size());
        std::string line = f.endpoints.substr(at, nl - at);
        at = nl + 1;
        while (!line.empty() && (line.back() == ' ' || line.back() == '\r')) line.pop_back();
        if (line.empty()) continue;
        llm::Endpoint ep;
        std::string e;
        if (!llm::parseEndpoint(line, ep, &e)) problems += (problems.empty() ? "" : "\n") + e;
        c.endpoints.push_back(ep);
        lo.explicitLimit.push_back(line.find(',') != std::string::npos);
    }
    c.dialogModel = f.dialogModel;
    c.movementModel = f.movementModel;
    if (!f.key.empty()) c.apiKey = f.key;
    lo.concurrency = f.concurrency;
    c.structured = f.jsonSchema ? llm::StructuredMode::JsonSchema : llm::StructuredMode::JsonObject;
    c.vision = f.vision;
    c.imageWidth = f.imageWidth, c.imageHeight = f.imageHeight;
    c.maxTokens = f.maxTokens;
    c.temperature = f.temperature;
    c.contextTokens = f.context;
    std::string e;
    if (!lo.finish(&e)) problems += (problems.empty() ? "" : "\n") + e;
    for (const std::string& p : c.check()) problems += (problems.empty() ? "" : "\n") + p;
    if (!problems.empty()) {
        *error = problems;
        return false;
    }
    *out = std::move(lo);
    return true;
}

ConnectionProbe::~ConnectionProbe() {
    if (mThread.joinable()) mThread.join();
}

void ConnectionProbe::start(LlmOptions options) {
    if (mThread.joinable()) mThread.join();
    mOptions = std::move(options);
    mRunning = true;
    mResult = "testing...";
    mThread = std::thread([this] {
        LlmOptions lo = mOptions;
        std::string e, text;
        std::vector<std::string> problems;
        if (!lo.finish(&e)) problems.push_back(e);
        for (const std::string& p : lo.config.check()) problems.push_back(p);
        for (const std::string& p : problems) addLine(text, "", p);
        if (problems.empty()) {
            const llm::ProbeReport rep = llm::probeServers(lo.config);
            for (const std::string& p : rep.passed) addLine(text, "ok: ", p);
            for (const std::string& w : rep.warnings) addLine(text, "warning: ", w);
            if (!rep.ok) addLine(text, "failed: ", rep.error);
        }
        std::lock_guard<std::mutex> lock(mMutex);
        mResult = text;
        mRunning = false;
    });
}

void ConnectionProbe::copyTo(ui::UiState& ui) {
    std::lock_guard<std::mutex> lock(mMutex);
    ui.llmProbe = mResult;
    ui.llmProbing = mRunning;
}

} // namespace crowd::app
