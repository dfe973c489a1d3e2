#include "llm/protocol.h"

#include <algorithm>
#include <functional>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

#include "llm/digest.h"
#include "llm/untrusted.h"
#include "sim/perception/view_source.h"

namespace crowd::llm {

using Json = nlohmann::ordered_json;
using sim::DialogRequest;
using sim::MindProfile;
using sim::MovementRequest;
using sim::Scenario;

namespace {

const std::set<std::string> kDialogNames = {"time", "environment", "locations", "members", "facts", "speaker_ids", "schema"};
const std::set<std::string> kMovementNames = {"time",     "environment", "locations", "agent",     "history", "perception",
                                              "dialog",   "steering",    "cohesion",  "known_ids", "limits",  "schema"};
const std::set<std::string> kRepairNames = {"error"};

bool readTemplate(const std::string& path, const std::set<std::string>& names, Template& out, std::string* error) {
    std::ifstream in(path);
    if (!in) {
        *error = path + ": cannot read the prompt template (is --prompts pointing at the project's prompts folder?)";
        return false;
    }
    out = Template{};
    out.file = path;
    std::string line, *section = nullptr;
    bool sawUser = false;
    int lineNo = 0;
    while (std::getline(in, line)) {
        ++lineNo;
        if (line == "[system]") {
            section = &out.system;
            continue;
        }
        if (line == "[user]") {
            section = &out.user;
            sawUser = true;
            continue;
        }
        if (!section) {
            if (line.empty() || line[0] == '#') continue;
            *error = path + ":" + std::to_string(lineNo) + ": text before the first [system] or [user] line (comments start with '#')";
            return false;
        }
        *section += line + "\n";
        for (size_t p = line.find("{{"); p != std::string::npos; p = line.find("{{", p + 2)) {
            const size_t q = line.find("}}", p);
            const std::string name = q == std::string::npos ? "" : line.substr(p + 2, q - p - 2);
            if (!names.count(name)) {
                std::string known;
                for (const std::string& n : names) known += (known.empty() ? "" : ", ") + n;
                *error = path + ":" + std::to_string(lineNo) + ": unknown placeholder {{" + name + "}} (known: " + known + ")";
                return false;
            }
        }
    }
    while (!out.system.empty() && out.system.back() == '\n') out.system.pop_back();
    while (!out.user.empty() && out.user.back() == '\n') out.user.pop_back();
    if (!sawUser || out.user.empty()) {
        *error = path + ": no [user] section (a template needs a line [user] followed by the user message)";
        return false;
    }
    return true;
}

std::string render(const std::string& text, const std::map<std::string, std::string>& values) {
    std::string out;
    size_t i = 0;
    while (i < text.size()) {
        const size_t p = text.find("{{", i);
        if (p == std::string::npos) break;
        const size_t q = text.find("}}", p);
        out.append(text, i, p - i);
        auto it = values.find(text.substr(p + 2, q - p - 2));
        if (it != values.end()) out += it->second;
        i = q + 2;
    }
    out.append(text, i, std::string::npos);
    return out;
}

std::string fmt(double v, int digits = 1) {
    char b[48];
    std::snprintf(b, sizeof b, "%.*f", digits, v);
    return b;
}

std::string timeText(const Scenario& sc, int64_t frame) {
    return "Frame " + std::to_string(frame) + " (" + fmt(double(frame) / sc.params.fps) + " s after the start).";
}

std::string locationsText(const Scenario& sc) {
    std::string t;
    for (const sim::Location& l : sc.locations)
        t += "- " + l.name + ": (" + fmt(l.position.x) + ", " + fmt(l.position.y) + ")" +
             (l.description.empty() ? "" : ", " + l.description) + (l.exit ? " (an exit: whoever arrives leaves)" : "") + "\n";
    if (!t.empty()) t.pop_back();
    return t.empty() ? "(none)" : t;
}

std::string idList(const Scenario& sc, const std::vector<int>& agents) {
    std::string t;
    for (int a : agents) t += (t.empty() ? "" : ", ") + std::to_string(sc.agents[a].id);
    return t.empty() ? "nobody" : t;
}

std::string historyText(const std::vector<sim::HistoryEvent>& h, const std::string& indent) {
    std::string t;
    for (const sim::HistoryEvent& e : h)
        t += indent + "[frame " + std::to_string(e.frame) + ", " + sim::eventKindName(e.kind) + "] " + e.text + "\n";
    if (!t.empty()) t.pop_back();
    return t.empty() ? indent + "(nothing yet)" : t;
}

std::string profileText(const Scenario& sc, const MindProfile& p, const std::vector<int>& here) {
    std::string t = "Agent " + std::to_string(p.id) + ", " + p.name + ": " + p.role + ", personality " +
                    (p.mbti >= 0 && p.mbti < 16 ? sim::kMbtiTypes[size_t(p.mbti)] : "unknown") +
                    (p.mobile ? ", walks about" : ", stays at their post (does not move)") + ".\n";
    t += "State of mind: " + (p.state.empty() ? std::string("calm") : p.state) + ".\n";
    if (p.goal >= 0 && p.goal < int(sc.locations.size()))
        t += "Goal: " + sc.locations[size_t(p.goal)].name + (p.arrived ? " (arrived, standing there)" : " (walking there)") + ".\n";
    else
        t += "Goal: none.\n";
    std::vector<int> near, far;
    for (int f : p.friends) (std::find(here.begin(), here.end(), f) != here.end() ? near : far).push_back(f);
    if (!here.empty()) t += "Friends here: " + idList(sc, near) + ". Other friends: " + idList(sc, far) + ".\n";
    else t += "Friends: " + idList(sc, p.friends) + ".\n";
    if (!p.preferences.empty()) t += "Preferences: " + p.preferences + ".\n";
    std::string facts;
    for (int f : p.knownFacts) facts += (facts.empty() ? "" : ", ") + sc.facts[size_t(f)].key;
    t += "Knows: " + (facts.empty() ? std::string("no particular facts") : facts) + ".";
    return t;
}

std::string steeringText(const sim::SteeringParams& d) {
    return "path_following " + fmt(d.pathFollowing, 2) + ", avoidance " + fmt(d.avoidance, 2) + ", cohesion " +
           fmt(d.cohesion, 2) + ", alignment " + fmt(d.alignment, 2) + ", separation " + fmt(d.separation, 2) +
           ", max_force " + fmt(d.maxForce, 2) + " m/s², max_speed " + fmt(d.maxSpeed, 2) + " m/s";
}

// The environment text with the closed locations named, as the movement prompt shows it.
std::string environmentText(const Scenario& sc, const sim::MovementRequest& r) {
    std::string t = r.environment;
    for (int l : r.closed)
        if (l >= 0 && l < int(sc.locations.size())) t += " The " + sc.locations[size_t(l)].name + " is closed.";
    return t;
}

std::string limitsText() {
    std::string t;
    for (const sim::SteeringLimit& l : sim::kSteeringLimits) {
        std::string meaning = l.meaning;
        if (*l.unit) meaning += std::string(" [") + l.unit + "]";
        if (*l.advice) meaning += std::string("; ") + l.advice;
        t += std::string(t.empty() ? "" : "; ") + l.key + " " + fmt(l.lo, 1) + ".." + fmt(l.hi, 1) + " (" + meaning + ")";
    }
    return t;
}

Json enumArray(const Json& itemType, const Json& values) {
    Json a{{"type", "array"}};
    if (values.empty()) {
        a["items"] = itemType;
        a["maxItems"] = 0;
    } else {
        Json items = itemType;
        items["enum"] = values;
        a["items"] = items;
    }
    return a;
}

Json strictObject(Json properties) {
    Json required = Json::array();
    for (auto& [k, v] : properties.items()) required.push_back(k);
    return Json{{"type", "object"}, {"properties", std::move(properties)}, {"required", required}, {"additionalProperties", false}};
}

// Longest free texts of an answer [characters]. The limits go into the schema (maxLength), so
// a constrained decoder stops a rambling model in time, and size its token budget.
constexpr int kObservationChars = 400, kReasoningChars = 600, kStateChars = 120, kSummaryChars = 240, kLineChars = 240;

Json text(int maxChars) { return Json{{"type", "string"}, {"maxLength", maxChars}}; }

// What the prompt's text costs [tokens], estimated at 3 bytes a token: English runs near 4,
// numbers and JSON nearer 2.5, so this errs towards trimming a little early. An image is
// counted as a flat 800 (OpenAI's high-detail tile count of a 512x384 view is 765).
constexpr double kBytesPerToken = 3.0;
constexpr int kImageTokens = 800;

int estimateTokens(const Json& messages) {
    size_t bytes = 0;
    int images = 0;
    for (const Json& m : messages) {
        const Json& c = m["content"];
        if (c.is_string()) bytes += c.get_ref<const std::string&>().size();
        else
            for (const Json& part : c) {
                if (part.value("type", "") == "text") bytes += part["text"].get_ref<const std::string&>().size();
                else ++images;
            }
        bytes += 8; // role and message framing
    }
    return int(double(bytes) / kBytesPerToken) + images * kImageTokens;
}

Json requestBody(const LlmConfig& c, const std::string& model, const std::string& name, const Json& schema,
                 int maxTokens, Json messages) {
    Json b{{"model", model}, {"messages", std::move(messages)}, {"temperature", c.temperature}, {"max_tokens", maxTokens}};
    if (c.seed >= 0) b["seed"] = c.seed;
    if (c.structured == StructuredMode::JsonSchema)
        b["response_format"] = Json{{"type", "json_schema"},
                                    {"json_schema", {{"name", name}, {"strict", true}, {"schema", schemaForDialect(schema, c.runDialect())}}}};
    else
        b["response_format"] = Json{{"type", "json_object"}};
    return b;
}

void finish(BuiltRequest& r) {
    r.text = r.body.dump();
    r.hash = sha256Hex(r.text);
}

Json messagesOf(const std::string& system, Json user) {
    Json m = Json::array();
    if (!system.empty()) m.push_back({{"role", "system"}, {"content", system}});
    m.push_back({{"role", "user"}, {"content", std::move(user)}});
    return m;
}

// --- Answer checking against the schema subset this file emits. ---

const char* typeName(const Json& v) {
    if (v.is_object()) return "an object";
    if (v.is_array()) return "an array";
    if (v.is_string()) return "a string";
    if (v.is_boolean()) return "a boolean";
    if (v.is_number()) return "a number";
    return "null";
}

bool isInteger(const Json& v) {
    if (v.is_number_integer() || v.is_number_unsigned()) return true;
    if (!v.is_number_float()) return false;
    const double d = v.get<double>();
    return std::isfinite(d) && std::floor(d) == d && std::fabs(d) < 9e15;
}

// Code points in a UTF-8 string (what JSON Schema's maxLength counts).
size_t codePoints(const std::string& s) {
    size_t n = 0;
    for (unsigned char c : s) n += (c & 0xC0) != 0x80;
    return n;
}

// The first `n` code points of `s`.
std::string firstCodePoints(const std::string& s, size_t n) {
    size_t i = 0;
    for (size_t seen = 0; i < s.size(); ++i) {
        if ((static_cast<unsigned char>(s[i]) & 0xC0) != 0x80 && seen++ == n) break;
    }
    return s.substr(0, i);
}

// Checks `v` against the schema subset this file emits. Returns false with kind/error set;
// enum violations are the scene's ("unknown_name"). What a decoder could not be made to
// respect (llama.cpp ignores number limits; OpenAI's strict mode takes no length keywords)
// is mended in place and counted in `clamped`: numbers out of range are clamped, strings
// past maxLength cut, arrays past maxItems shortened.
bool conforms(const Json& schema, Json& v, const std::string& path, std::string& kind, std::string& error, int& clamped) {
    auto fail = [&](const char* k, std::string e) {
        kind = k;
        error = (path.empty() ? std::string("/") : path) + ": " + e;
        return false;
    };
    const std::string type = schema.value("type", "");
    if (type == "object") {
        if (!v.is_object()) return fail("schema", std::string("expected an object, got ") + typeName(v));
        const Json& props = schema["properties"];
        for (const auto& req : schema["required"])
            if (!v.contains(req.get<std::string>())) return fail("schema", "missing field \"" + req.get<std::string>() + "\"");
        for (auto& [k, sub] : v.items()) {
            if (!props.contains(k)) return fail("schema", "unexpected field \"" + utf8Cut(k, 60) + "\"");
            if (!conforms(props[k], sub, path + "/" + k, kind, error, clamped)) return false;
        }
        return true;
    }
    if (type == "array") {
        if (!v.is_array()) return fail("schema", std::string("expected an array, got ") + typeName(v));
        if (schema.contains("maxItems") && v.size() > schema["maxItems"].get<size_t>()) {
            if (schema["maxItems"].get<size_t>() == 0)
                return fail("unknown_name", "must be empty here (nothing in the scene to name), got " + utf8Cut(v.dump(), 200));
            v.erase(v.begin() + std::ptrdiff_t(schema["maxItems"].get<size_t>()), v.end());
            ++clamped;
        }
        for (size_t i = 0; i < v.size(); ++i)
            if (!conforms(schema["items"], v[i], path + "/" + std::to_string(i), kind, error, clamped)) return false;
        return true;
    }
    if (type == "string" && !v.is_string()) return fail("schema", std::string("expected a string, got ") + typeName(v));
    if (type == "boolean" && !v.is_boolean()) return fail("schema", std::string("expected true or false, got ") + typeName(v));
    if (type == "integer" && !isInteger(v)) return fail("schema", std::string("expected an integer, got ") + utf8Cut(v.dump(), 60));
    if (type == "number" && (!v.is_number() || !std::isfinite(v.get<double>())))
        return fail("schema", std::string("expected a number, got ") + typeName(v));
    if (schema.contains("enum")) {
        bool found = false;
        for (const auto& e : schema["enum"])
            if (type == "integer" ? isInteger(v) && e.get<long long>() == v.get<long long>() : e == v) found = true;
        if (!found) {
            std::string allowed;
            for (const auto& e : schema["enum"]) allowed += (allowed.empty() ? "" : ", ") + e.dump();
            return fail("unknown_name", utf8Cut(v.dump(), 100) + " is not in the scene (allowed: " + utf8Cut(allowed, 300) + ")");
        }
    }
    if (schema.contains("minimum") && v.get<double>() < schema["minimum"].get<double>()) v = schema["minimum"], ++clamped;
    if (schema.contains("maximum") && v.get<double>() > schema["maximum"].get<double>()) v = schema["maximum"], ++clamped;
    if (schema.contains("maxLength") && v.is_string() && codePoints(v.get_ref<const std::string&>()) > schema["maxLength"].get<size_t>()) {
        v = firstCodePoints(v.get<std::string>(), schema["maxLength"].get<size_t>());
        ++clamped;
    }
    return true;
}

void trim(std::string& t) {
    const size_t a = t.find_first_not_of(" \t\r\n");
    if (a == std::string::npos) return t.clear();
    t = t.substr(a, t.find_last_not_of(" \t\r\n") - a + 1);
}

// The JSON text of an answer. Reasoning models put <think>...</think> before it (an
// unclosed one means the answer never came); json_object servers may wrap it in a code
// fence, with or without words around the fence.
std::string extractJson(std::string s) {
    for (size_t a = s.find("<think>"); a != std::string::npos; a = s.find("<think>", a)) {
        const size_t b = s.find("</think>", a);
        if (b == std::string::npos) {
            s.resize(a);
            break;
        }
        s.erase(a, b + 8 - a);
    }
    trim(s);
    if (!s.empty() && s[0] == '{') return s;
    const size_t fence = s.find("```");
    if (fence == std::string::npos) return s;
    const size_t nl = s.find('\n', fence);
    if (nl == std::string::npos) return s;
    const size_t close = s.find("```", nl);
    std::string inner = s.substr(nl + 1, close == std::string::npos ? std::string::npos : close - nl - 1);
    trim(inner);
    return inner;
}

} // namespace

bool loadTemplates(const std::string& dir, Templates& out, std::string* error) {
    return readTemplate(dir + "/dialog.v2.txt", kDialogNames, out.dialog, error) &&
           readTemplate(dir + "/movement.v2.txt", kMovementNames, out.movement, error) &&
           readTemplate(dir + "/repair.v2.txt", kRepairNames, out.repair, error);
}

Json schemaForDialect(const Json& schema, SchemaDialect d) {
    if (d != SchemaDialect::OpenAI) return schema;
    if (schema.is_array()) {
        Json a = Json::array();
        for (const Json& x : schema) a.push_back(schemaForDialect(x, d));
        return a;
    }
    if (!schema.is_object()) return schema;
    Json out = Json::object();
    for (auto& [k, v] : schema.items()) {
        if (k == "minimum" || k == "maximum" || k == "maxLength" || k == "maxItems") continue;
        // "enum" and "required" hold data, the rest may hold sub-schemas.
        out[k] = k == "enum" || k == "required" ? v : schemaForDialect(v, d);
    }
    return out;
}

int tokenBudget(const Json& schema) {
    // The longest answer the schema allows [bytes], with room for JSON's own characters and
    // the whitespace a grammar lets through; then two bytes a token (tokens of free text in
    // constrained decoding are often short) and a margin.
    std::function<double(const Json&)> bytes = [&](const Json& sc) -> double {
        const std::string type = sc.value("type", "");
        if (sc.contains("enum")) {
            size_t longest = 0;
            for (const Json& e : sc["enum"]) longest = std::max(longest, e.dump().size());
            return double(longest) + 2;
        }
        if (type == "object") {
            double n = 4;
            for (auto& [k, sub] : sc["properties"].items()) n += double(k.size()) + 6 + bytes(sub);
            return n;
        }
        if (type == "array") return 4 + double(sc.value("maxItems", 8)) * (bytes(sc["items"]) + 3);
        if (type == "string") return double(sc.value("maxLength", 400)) * 1.1 + 4;
        if (type == "number" || type == "integer") return 24;
        return 8;
    };
    return std::min(32768, int(std::ceil(bytes(schema) / 2)) + 64);
}

namespace {

// The completion tokens a request may use: what its schema can need, under the user's cap.
int completionTokens(const LlmConfig& c, const Json& schema) {
    const int need = tokenBudget(schema);
    return c.maxTokens > 0 ? std::min(need, c.maxTokens) : need;
}

// Builds with `history` events dropped from the oldest end until the prompt fits the
// context (config.contextTokens, less the completion budget); `build(drop)` makes the
// messages with the `drop` oldest events left out and returns how many events it had.
template <class Build>
Json fitToContext(const LlmConfig& c, int completion, int* dropped, Build&& build) {
    int total = 0;
    Json messages = build(0, &total);
    *dropped = 0;
    if (c.contextTokens <= 0) return messages;
    const int allowed = c.contextTokens - completion;
    // Each round drops a share of what is left in proportion to the excess: a few rounds.
    while (*dropped < total) {
        const int tokens = estimateTokens(messages);
        if (tokens <= allowed) break;
        const int left = total - *dropped;
        const int step = std::max(1, int(std::ceil(double(left) * double(tokens - allowed) / double(std::max(tokens, 1)))));
        *dropped = std::min(total, *dropped + step);
        messages = build(*dropped, &total);
    }
    return messages;
}

// The memories of a group with the `drop` oldest events (over all members) left out.
std::vector<std::vector<sim::HistoryEvent>> trimmedHistories(const std::vector<MindProfile>& members, int drop) {
    std::vector<std::vector<sim::HistoryEvent>> h;
    for (const MindProfile& m : members) h.push_back(m.history);
    for (int k = 0; k < drop; ++k) {
        int oldest = -1;
        for (size_t i = 0; i < h.size(); ++i)
            if (!h[i].empty() && (oldest < 0 || h[i].front().frame < h[size_t(oldest)].front().frame)) oldest = int(i);
        if (oldest < 0) break;
        h[size_t(oldest)].erase(h[size_t(oldest)].begin());
    }
    return h;
}

} // namespace

BuiltRequest buildDialog(const LlmConfig& c, const Templates& t, const Scenario& sc, const DialogRequest& r) {
    BuiltRequest b;
    b.kind = BuiltRequest::Dialog;
    Json speakers = Json::array(), factKeys = Json::array();
    std::vector<int> here;
    std::set<int> known;
    for (const MindProfile& m : r.members) {
        here.push_back(m.agent);
        b.agents.push_back(m.agent);
        speakers.push_back(m.id);
        b.ids[m.id] = m.agent;
        known.insert(m.knownFacts.begin(), m.knownFacts.end());
    }
    std::string factsText;
    for (int f : known) {
        factKeys.push_back(sc.facts[size_t(f)].key);
        b.facts[sc.facts[size_t(f)].key] = f;
        factsText += "- " + sc.facts[size_t(f)].key + ": " + sc.facts[size_t(f)].text + "\n";
    }
    if (!factsText.empty()) factsText.pop_back();
    // Two lines a speaker: a greeting and an answer each, enough for the paper's dialogs.
    const int maxLines = int(std::max<size_t>(2, 2 * r.members.size()));
    Json line = strictObject(Json{{"speaker", {{"type", "integer"}, {"enum", speakers}}}, {"text", text(kLineChars)}});
    b.schema = strictObject(Json{{"observation", text(kObservationChars)},
                                 {"reasoning", text(kReasoningChars)},
                                 {"talk", {{"type", "boolean"}}},
                                 {"lines", {{"type", "array"}, {"items", line}, {"maxItems", maxLines}}},
                                 {"facts_shared", enumArray(Json{{"type", "string"}}, factKeys)}});
    const Json sentSchema = schemaForDialect(b.schema, c.runDialect());
    b.maxTokens = completionTokens(c, b.schema);
    auto build = [&](int drop, int* total) {
        const auto histories = trimmedHistories(r.members, drop);
        *total = 0;
        for (const MindProfile& m : r.members) *total += int(m.history.size());
        std::string members;
        for (size_t k = 0; k < r.members.size(); ++k)
            members += (members.empty() ? "" : "\n\n") + profileText(sc, r.members[k], here) + "\nMemory (oldest first):\n" +
                       historyText(histories[k], "  ");
        const std::map<std::string, std::string> values = {
            {"time", timeText(sc, r.frame)},  {"environment", r.environment}, {"locations", locationsText(sc)},
            {"members", members},             {"facts", factsText.empty() ? "(none)" : factsText},
            {"speaker_ids", speakers.dump()}, {"schema", sentSchema.dump(2)}};
        return messagesOf(render(t.dialog.system, values), render(t.dialog.user, values));
    };
    Json messages = fitToContext(c, b.maxTokens, &b.trimmedEvents, build);
    b.body = requestBody(c, c.dialogModel, "dialog", b.schema, b.maxTokens, std::move(messages));
    b.promptTokensEstimate = estimateTokens(b.body["messages"]);
    finish(b);
    return b;
}

BuiltRequest buildMovement(const LlmConfig& c, const Templates& t, const Scenario& sc, const MovementRequest& r) {
    BuiltRequest b;
    b.kind = BuiltRequest::Movement;
    b.agents.push_back(r.self.agent);
    Json goals = Json::array({"keep"});
    b.goals["keep"] = sim::MovementResult::kKeepGoal;
    if (r.self.mobile) {
        goals.push_back("none");
        b.goals["none"] = -1;
        for (size_t l = 0; l < sc.locations.size(); ++l) {
            goals.push_back(sc.locations[l].name);
            b.goals[sc.locations[l].name] = int(l);
        }
    }
    const PerceptionMode mode = c.perceptionMode();
    const bool sendImage = c.vision && mode != PerceptionMode::Text && r.image && !r.image->png.empty();
    // Without an image to look at, the text list stands in, whatever the mode.
    const bool sendList = !sendImage || mode != PerceptionMode::Image;
    // Cohesion neighbours: whom it knows (friends, current companions, who just spoke) or,
    // when the list of what is in view goes along, sees.
    std::set<int> candidates(r.self.friends.begin(), r.self.friends.end());
    if (sendList) candidates.insert(r.visibleAgents.begin(), r.visibleAgents.end());
    candidates.insert(r.cohesion.begin(), r.cohesion.end());
    for (const sim::DialogLine& l : r.dialog) candidates.insert(l.speaker);
    candidates.erase(r.self.agent);
    std::map<long long, int> byId;
    for (int a : candidates)
        if (a >= 0 && a < int(sc.agents.size())) byId[sc.agents[size_t(a)].id] = a;
    Json ids = Json::array();
    for (auto& [id, a] : byId) ids.push_back(id);
    b.ids = byId;
    Json steering = Json::object();
    for (const sim::SteeringLimit& l : sim::kSteeringLimits)
        steering[l.key] = Json{{"type", "number"}, {"minimum", l.lo}, {"maximum", l.hi}};
    b.schema = strictObject(Json{{"observation", text(kObservationChars)},
                                 {"reasoning", text(kReasoningChars)},
                                 {"goal", {{"type", "string"}, {"enum", goals}}},
                                 {"steering", strictObject(steering)},
                                 {"cohesion", enumArray(Json{{"type", "integer"}}, ids)},
                                 {"state", text(kStateChars)},
                                 {"summary", text(kSummaryChars)}});
    const Json sentSchema = schemaForDialect(b.schema, c.runDialect());
    b.maxTokens = completionTokens(c, b.schema);
    std::string dialog;
    for (const sim::DialogLine& l : r.dialog)
        dialog += (dialog.empty() ? "" : "\n") + std::string("Agent ") +
                  (l.speaker >= 0 && l.speaker < int(sc.agents.size()) ? std::to_string(sc.agents[size_t(l.speaker)].id) : "?") +
                  ": \"" + l.text + "\"";
    std::string perception;
    if (sendList) perception = r.perception.empty() ? "Nothing in particular." : r.perception;
    if (sendImage) perception += std::string(perception.empty() ? "" : "\n") + "The attached image is your first-person view right now.";
    std::string png, dataUrl;
    if (sendImage) {
        b.image = r.image;
        png.assign(r.image->png.begin(), r.image->png.end());
        b.imageHash = sha256Hex(png);
        dataUrl = "data:image/png;base64," + base64(png);
    }
    auto build = [&](int drop, int* total) {
        *total = int(r.self.history.size());
        const std::vector<sim::HistoryEvent> history(r.self.history.begin() + std::min<std::ptrdiff_t>(drop, *total),
                                                     r.self.history.end());
        const std::map<std::string, std::string> values = {
            {"time", timeText(sc, r.frame)},
            {"environment", environmentText(sc, r)},
            {"locations", locationsText(sc)},
            {"agent", profileText(sc, r.self, {})},
            {"history", historyText(history, "")},
            {"perception", perception},
            {"dialog", dialog.empty() ? "(no dialog)" : dialog},
            {"steering", steeringText(r.steering)},
            {"cohesion", idList(sc, r.cohesion)},
            {"known_ids", ids.dump()},
            {"limits", limitsText()},
            {"schema", sentSchema.dump(2)}};
        Json user = render(t.movement.user, values);
        if (sendImage) {
            Json url{{"url", dataUrl}};
            if (!c.imageDetail.empty()) url["detail"] = c.imageDetail;
            user = Json::array({Json{{"type", "text"}, {"text", user.get<std::string>()}},
                                Json{{"type", "image_url"}, {"image_url", std::move(url)}}});
        }
        return messagesOf(render(t.movement.system, values), std::move(user));
    };
    Json messages = fitToContext(c, b.maxTokens, &b.trimmedEvents, build);
    b.body = requestBody(c, c.movementModel, "movement", b.schema, b.maxTokens, std::move(messages));
    b.promptTokensEstimate = estimateTokens(b.body["messages"]);
    finish(b);
    return b;
}

BuiltRequest buildRepair(const Templates& t, const BuiltRequest& original, const std::string& content,
                         const std::string& error) {
    BuiltRequest b = original;
    b.body["messages"].push_back({{"role", "assistant"}, {"content", content}});
    b.body["messages"].push_back({{"role", "user"}, {"content", render(t.repair.user, {{"error", error}})}});
    finish(b);
    return b;
}

Json recordedBody(const BuiltRequest& r) {
    Json body = r.body;
    for (Json& m : body["messages"]) {
        if (!m["content"].is_array()) continue;
        for (Json& part : m["content"])
            if (part.value("type", "") == "image_url") part["image_url"]["url"] = "image:" + r.imageHash;
    }
    return body;
}

Checked checkAnswer(const BuiltRequest& r, const std::string& content) {
    Checked c;
    const std::string text = extractJson(content);
    if (text.empty()) {
        c.kind = "empty_content";
        c.error = "the answer has no content";
        return c;
    }
    Json v = parseUntrusted(text);
    if (v.is_discarded()) {
        c.kind = "malformed_json";
        c.error = jsonNestingWithin(text) ? "the answer is not valid JSON" : "the answer nests deeper than 64 levels";
        return c;
    }
    if (!conforms(r.schema, v, "", c.kind, c.error, c.clamped)) return c;
    if (r.kind == BuiltRequest::Dialog) {
        c.dialog.talk = v["talk"].get<bool>();
        for (const Json& l : v["lines"])
            c.dialog.lines.push_back({r.ids.at(l["speaker"].get<long long>()), l["text"].get<std::string>()});
        for (const Json& f : v["facts_shared"]) c.dialog.factsShared.push_back(r.facts.at(f.get<std::string>()));
        c.dialog.reasoning = v["reasoning"].get<std::string>();
    } else {
        sim::MovementResult& m = c.movement;
        m.goal = r.goals.at(v["goal"].get<std::string>());
        for (const sim::SteeringLimit& l : sim::kSteeringLimits)
            m.steering.*l.field = float(v["steering"][l.key].get<double>());
        for (const Json& id : v["cohesion"]) m.cohesion.push_back(r.ids.at(id.get<long long>()));
        m.state = v["state"].get<std::string>();
        m.summary = v["summary"].get<std::string>();
        m.vision = v["observation"].get<std::string>();
        m.reasoning = v["reasoning"].get<std::string>();
    }
    c.ok = true;
    return c;
}

} // namespace crowd::llm
