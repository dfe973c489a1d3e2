// sim/minds/rule_phrases: the rule brain's words are data. Every sentence it writes comes
// from the table, a reworded table changes no decision, and a broken table is refused with
// the file, the key and the fix.
#include <doctest/doctest.h>

#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "sim/minds/rule_brain.h"
#include "tests/support.h"

using namespace crowd;
using namespace crowd::sim;

namespace {

std::string shippedTable() {
    std::ifstream in(std::string(CROWD_SOURCE_DIR) + "/prompts/rule_phrases.json", std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

/// The shipped table with every template marked: "§" + the template's {fields} only, so
/// any text without "§" was not written from the table.
std::shared_ptr<const RulePhrases> markedTable() {
    nlohmann::json doc = nlohmann::json::parse(shippedTable());
    for (auto& [key, value] : doc["phrases"].items()) {
        auto mark = [](const std::string& t) {
            std::string out = "§";
            for (size_t i = t.find('{'); i != std::string::npos; i = t.find('{', i + 1)) {
                const size_t close = t.find('}', i);
                if (close == std::string::npos) break;
                out += t.substr(i, close - i + 1);
            }
            return out;
        };
        if (key == "no_opener_words" || key == "preference_stop_words") continue; // word lists, not text
        if (value.is_string()) value = mark(value.get<std::string>());
        else
            for (auto& t : value) t = mark(t.get<std::string>());
    }
    RulePhrasesLoad load = parseRulePhrases(doc.dump(), "marked.json");
    REQUIRE_MESSAGE(load.phrases, load.error);
    return load.phrases;
}

/// What the minds decided and the bodies did, without the words (World::hash also mixes
/// the state text, which a reworded table changes by design).
uint64_t behaviourHash(const SimState& s) {
    uint64_t h = 1469598103934665603ull;
    auto mix = [&h](const void* data, size_t n) {
        const auto* b = static_cast<const unsigned char*>(data);
        for (size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
    };
    for (size_t i = 0; i < s.size(); ++i) {
        mix(&s.pos[i], sizeof(Vec2));
        mix(&s.goal[i], sizeof(int));
        mix(&s.steer[i], sizeof(SteeringParams));
        mix(s.knows[i].data(), s.knows[i].size() * sizeof(int));
        mix(s.cohesion[i].data(), s.cohesion[i].size() * sizeof(int));
    }
    return h;
}

} // namespace

TEST_SUITE("rule_brain") {

TEST_CASE("the shipped phrase table is the built-in one and complete") {
    RulePhrasesLoad load = parseRulePhrases(shippedTable(), "prompts/rule_phrases.json");
    REQUIRE_MESSAGE(load.phrases, load.error);
    const auto builtin = builtinRulePhrases();
    for (size_t k = 0; k < size_t(Phrase::Count); ++k) {
        CAPTURE(phraseKey(Phrase(k)));
        CHECK(load.phrases->lists[k] == builtin->lists[k]);
        CHECK(!builtin->lists[k].empty());
    }
}

TEST_CASE("every word the rule brain writes comes from its table, and no word decides anything") {
    const auto marked = markedTable();
    for (const char* scene : {"club_fair.json", "museum.json"}) {
        CAPTURE(scene);
        const auto sc = test::scene(scene);
        auto a = test::world(sc), b = test::world(sc);
        a->setBrain(std::make_unique<RuleBrain>(sc->params.seed));
        b->setBrain(std::make_unique<RuleBrain>(sc->params.seed, marked));
        std::vector<WorldEvent> log;
        for (int f = 1; f <= 2000; ++f) {
            a->step();
            b->step();
            if (f % 100 == 0) {
                CAPTURE(f);
                REQUIRE(behaviourHash(a->state()) == behaviourHash(b->state()));
            }
            b->drainLog(log);
        }
        int lines = 0, decisions = 0;
        auto fromTable = [](const std::string& text) { return text.empty() || text.find("§") != std::string::npos; };
        for (const WorldEvent& e : log) {
            if (const auto* d = std::get_if<DialogEvent>(&e)) {
                for (const auto& [speaker, text] : d->lines) {
                    CAPTURE(text);
                    CHECK(fromTable(text));
                    ++lines;
                }
                CHECK(fromTable(d->reasoning));
            } else if (const auto* m = std::get_if<DecisionEvent>(&e)) {
                CAPTURE(m->summary);
                CHECK(fromTable(m->summary));
                CHECK(fromTable(m->reasoning));
                CHECK(fromTable(m->state));
                CHECK(fromTable(m->vision));
                ++decisions;
            }
        }
        CHECK(lines > 100);
        CHECK(decisions > 500);
    }
}

TEST_CASE("a broken phrase table is refused with the file, the key and the fix") {
    nlohmann::json doc = nlohmann::json::parse(shippedTable());
    auto error = [](const nlohmann::json& d) {
        RulePhrasesLoad load = parseRulePhrases(d.dump(), "mine.json");
        CHECK(!load.phrases);
        return load.error;
    };
    {
        auto d = doc;
        d["phrases"].erase("greet_friend");
        const std::string e = error(d);
        CHECK(e.find("mine.json") != std::string::npos);
        CHECK(e.find("missing greet_friend") != std::string::npos);
        CHECK(e.find("copy them from prompts/rule_phrases.json") != std::string::npos);
    }
    {
        auto d = doc;
        d["phrases"]["greet_freind"] = "Hi {a}!";
        CHECK(error(d).find("phrases.greet_freind: unknown key") != std::string::npos);
    }
    {
        auto d = doc;
        d["phrases"]["look"] = nlohmann::json::array();
        CHECK(error(d).find("phrases.look: must be a template or a non-empty list") != std::string::npos);
    }
    {
        auto d = doc;
        d["phrases"]["look"] = {"fine", 3};
        CHECK(error(d).find("phrases.look: every template must be a string") != std::string::npos);
    }
    {
        auto d = doc;
        d["version"] = 2;
        CHECK(error(d).find("version: must be 1") != std::string::npos);
    }
    CHECK(parseRulePhrases("{\"version\": 1,", "cut.json").error.find("cut.json: not valid JSON") != std::string::npos);
    CHECK(loadRulePhrases("/nonexistent/words.json").error.find("cannot open") != std::string::npos);
}

} // TEST_SUITE
