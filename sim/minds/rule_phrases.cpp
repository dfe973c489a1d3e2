#include "sim/minds/rule_phrases.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace crowd::sim {

/// prompts/rule_phrases.json, compiled in by sim/CMakeLists.txt.
extern const char* const kBuiltinRulePhrases;

namespace {

constexpr const char* kKeys[] = {
#define CROWD_PHRASE_NAME(name) #name,
    CROWD_RULE_PHRASES(CROWD_PHRASE_NAME)
#undef CROWD_PHRASE_NAME
};
static_assert(std::size(kKeys) == size_t(Phrase::Count));

} // namespace

const char* phraseKey(Phrase p) { return size_t(p) < size_t(Phrase::Count) ? kKeys[size_t(p)] : "?"; }

RulePhrasesLoad parseRulePhrases(std::string_view text, const std::string& file) {
    RulePhrasesLoad out;
    using Json = nlohmann::json;
    Json doc = Json::parse(text.begin(), text.end(), nullptr, false);
    if (doc.is_discarded()) {
        out.error = file + ": not valid JSON; fix its syntax (compare with prompts/rule_phrases.json)";
        return out;
    }
    if (!doc.is_object() || !doc.contains("version") || doc["version"] != 1) {
        out.error = file + ": version: must be 1";
        return out;
    }
    const auto it = doc.find("phrases");
    if (it == doc.end() || !it->is_object()) {
        out.error = file + ": phrases: missing; it must be an object of key -> list of templates";
        return out;
    }
    auto table = std::make_shared<RulePhrases>();
    std::string missing;
    for (size_t k = 0; k < size_t(Phrase::Count); ++k) {
        const auto v = it->find(kKeys[k]);
        if (v == it->end()) {
            missing += missing.empty() ? "" : ", ";
            missing += kKeys[k];
            continue;
        }
        const std::string at = file + ": phrases." + kKeys[k];
        if (v->is_string()) {
            table->lists[k].push_back(v->get<std::string>());
        } else if (v->is_array() && !v->empty()) {
            for (const Json& t : *v) {
                if (!t.is_string()) {
                    out.error = at + ": every template must be a string";
                    return out;
                }
                table->lists[k].push_back(t.get<std::string>());
            }
        } else {
            out.error = at + ": must be a template or a non-empty list of templates";
            return out;
        }
    }
    if (!missing.empty()) {
        out.error = file + ": phrases: missing " + missing + "; copy them from prompts/rule_phrases.json";
        return out;
    }
    for (const auto& [key, value] : it->items()) {
        bool known = false;
        for (const char* k : kKeys) known = known || key == k;
        if (!known) {
            out.error = file + ": phrases." + key + ": unknown key; the keys are those of prompts/rule_phrases.json";
            return out;
        }
    }
    out.phrases = std::move(table);
    return out;
}

RulePhrasesLoad loadRulePhrases(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        RulePhrasesLoad out;
        out.error = path + ": cannot open; give the path of a phrase table (like prompts/rule_phrases.json)";
        return out;
    }
    std::ostringstream text;
    text << in.rdbuf();
    return parseRulePhrases(text.str(), path);
}

std::shared_ptr<const RulePhrases> builtinRulePhrases() {
    static const std::shared_ptr<const RulePhrases> table = [] {
        RulePhrasesLoad load = parseRulePhrases(kBuiltinRulePhrases, "prompts/rule_phrases.json (built in)");
        // The build embeds the file it tests; a broken one is a build defect, never user input.
        if (!load.phrases) throw std::logic_error(load.error);
        return load.phrases;
    }();
    return table;
}

} // namespace crowd::sim
