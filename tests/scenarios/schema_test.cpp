// Every scenario file under scenarios/ validates against scenarios/schema.json AND loads;
// and the schema and the loader agree on what they reject.
#include "sim/scenario/scenario.h"

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

// g++ 12 reports false -Wmaybe-uninitialized (std::regex, used by valijson) and -Wrestrict
// (std::string::replace inlined into valijson's JSON pointer code) at -O2/-O3; silence them
// for these headers only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wrestrict"
#include <regex>
#include <valijson/adapters/nlohmann_json_adapter.hpp>
#include <valijson/schema.hpp>
#include <valijson/schema_parser.hpp>
#include <valijson/validator.hpp>
#pragma GCC diagnostic pop

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

using namespace crowd::sim;
namespace fs = std::filesystem;

namespace {

const fs::path kScenarioDir = fs::path(CROWD_SOURCE_DIR) / "scenarios";
const fs::path kSchemaPath = kScenarioDir / "schema.json";

std::string readText(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream out;
    out << in.rdbuf();
    return out.str();
}

/// The schema, parsed once.
const valijson::Schema& schema() {
    static const std::unique_ptr<valijson::Schema> parsed = [] {
        auto s = std::make_unique<valijson::Schema>();
        const nlohmann::json doc = nlohmann::json::parse(readText(kSchemaPath));
        valijson::SchemaParser parser(valijson::SchemaParser::kDraft7);
        valijson::adapters::NlohmannJsonAdapter adapter(doc);
        parser.populateSchema(adapter, *s);
        return s;
    }();
    return *parsed;
}

/// Empty when `doc` is valid; otherwise one line per schema violation.
std::string schemaErrors(const nlohmann::json& doc) {
    valijson::Validator validator(valijson::Validator::kStrongTypes);
    valijson::ValidationResults results;
    valijson::adapters::NlohmannJsonAdapter adapter(doc);
    if (validator.validate(schema(), adapter, &results))
        return "";
    std::string out;
    valijson::ValidationResults::Error error;
    while (results.popError(error)) {
        std::string where;
        for (const std::string& c : error.context)
            where += c;
        out += "  " + where + ": " + error.description + "\n";
    }
    return out.empty() ? "  (invalid, no details)\n" : out;
}

std::string loaderErrors(const ScenarioLoad& r) {
    std::string out;
    for (const ScenarioError& e : r.errors)
        out += "  " + e.text() + "\n";
    return out;
}

std::vector<fs::path> scenarioFiles() {
    std::vector<fs::path> files;
    if (!fs::is_directory(kScenarioDir))
        return files;
    for (const auto& entry : fs::recursive_directory_iterator(kScenarioDir)) {
        if (!entry.is_regular_file() || entry.path().extension() != ".json")
            continue;
        if (fs::equivalent(entry.path(), kSchemaPath))
            continue;
        files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
    return files;
}

const char* kBase = R"({"version": 1, "name": "t",
  "environment": {"bounds": {"min": [0, 0], "max": [10, 10]},
                  "locations": [{"name": "door", "position": [1, 1]}],
                  "objects": [{"name": "vase", "position": [5, 5]}]}})";

/// kBase with one more top-level member spliced in.
std::string withMember(const std::string& member) {
    std::string text = kBase;
    return text.substr(0, text.size() - 1) + ", " + member + "}";
}

} // namespace

TEST_SUITE("scenarios") {

    TEST_CASE("the schema itself is a valid draft-07 schema that valijson accepts") {
        REQUIRE(fs::exists(kSchemaPath));
        CHECK_NOTHROW(schema());
    }

    TEST_CASE("the schema's steering limits and defaults are the steering table's (sim/steering/params.h)") {
        const nlohmann::json doc = nlohmann::json::parse(readText(kSchemaPath));
        const nlohmann::json& props = doc["definitions"]["steering"]["properties"];
        CHECK(props.size() == kSteeringLimits.size());
        const SteeringParams defaults;
        for (const SteeringLimit& l : kSteeringLimits) {
            CAPTURE(l.key);
            REQUIRE(props.contains(l.key));
            CHECK(props[l.key]["minimum"].get<double>() == l.lo);
            CHECK(props[l.key]["maximum"].get<double>() == l.hi);
            CHECK(props[l.key]["default"].get<double>() == doctest::Approx(defaults.*l.field));
        }
    }

    TEST_CASE("every scenario file validates against the schema and loads") {
        const std::vector<fs::path> files = scenarioFiles();
        REQUIRE_MESSAGE(!files.empty(), "no *.json scenario found under " << kScenarioDir.string());
        for (const fs::path& file : files) {
            const std::string name = fs::relative(file, kScenarioDir).string();
            INFO("scenario file: ", name);
            nlohmann::json doc;
            try {
                doc = nlohmann::json::parse(readText(file));
            } catch (const nlohmann::json::exception& e) {
                FAIL_CHECK(name << " is not JSON: " << e.what());
                continue;
            }
            const std::string bySchema = schemaErrors(doc);
            CHECK_MESSAGE(bySchema.empty(), name << " does not match schema.json:\n" << bySchema);
            const ScenarioLoad r = loadScenarioFile(file.string());
            CHECK_MESSAGE(r.ok, name << " does not load:\n" << loaderErrors(r));
            CHECK_MESSAGE(r.errors.empty(), name << " has errors:\n" << loaderErrors(r));
            if (r.ok) {
                // What we write is in the format too.
                const std::string bySchemaOut =
                    schemaErrors(nlohmann::json::parse(scenarioToJson(r.scenario)));
                CHECK_MESSAGE(bySchemaOut.empty(), "scenarioToJson("
                                                       << name << ") does not match schema.json:\n"
                                                       << bySchemaOut);
            }
        }
    }

    TEST_CASE("every JSON example in scenarios/README.md validates and loads") {
        const std::string readme = readText(kScenarioDir / "README.md");
        const std::string open = "```json\n", close = "```";
        int examples = 0;
        for (size_t at = readme.find(open); at != std::string::npos; at = readme.find(open, at)) {
            at += open.size();
            const size_t end = readme.find(close, at);
            REQUIRE(end != std::string::npos);
            const std::string text = readme.substr(at, end - at);
            at = end + close.size();
            ++examples;
            INFO("README example ", examples, ":\n", text);
            nlohmann::json doc;
            REQUIRE_NOTHROW(doc = nlohmann::json::parse(text));
            CHECK_MESSAGE(schemaErrors(doc).empty(), schemaErrors(doc));
            const ScenarioLoad r = loadScenarioText(text, "README.md");
            CHECK_MESSAGE(r.ok, loaderErrors(r));
        }
        CHECK(examples >= 2);
    }

    TEST_CASE("schema and loader accept the same valid documents") {
        const std::vector<std::string> valid = {
            kBase,
            withMember(R"("$schema": "../schema.json")"),
            withMember(
                R"("parameters": {"fps": 10, "seed": 9223372036854775807, "dialog_radius": 0.1})"),
            withMember(R"("agents": [{"id": 0, "position": [0, 10], "goal": null, "mbti": "ENTJ"},
                                 {"id": 1, "position": [5, 5], "goal": "door", "friends": [0], "cohesion_neighbours": [0],
                                  "steering": {"max_speed": 0}, "body": {"radius": 0.5}}])"),
            withMember(
                R"("spawn_groups": [{"count": 3, "first_id": 5, "area": {"min": [1, 1], "max": [2, 2]},
                                        "mbti": {"INTJ": 0.5}, "goals": ["door"]},
                                       {"count": 1, "first_id": 0, "area": {"min": [1, 1], "max": [2, 2]}, "mbti": "uniform"}])"),
            R"({"version": 1, "name": "t",
                "environment": {"bounds": {"min": [0, 0], "max": [10, 10]},
                  "locations": [{"name": "door", "position": [1, 1]}],
                  "objects": [{"name": "The Starry Night", "kind": "painting", "position": [5, 9.5],
                               "size": [0.92, 0.74], "elevation": 1.6, "facing": -90,
                               "state": "on the wall", "description": "Van Gogh"},
                              {"name": "vase", "position": [5, 5], "size": [0.01, 20], "elevation": 0}]},
                "facts": [{"id": "free_tshirts", "text": "Free T-shirts at the door.", "location": "door", "known_by": [0]},
                          {"id": "x_2", "text": "t", "location": null}],
                "agents": [{"id": 0, "position": [1, 1], "preferences": "cubism", "knows": ["x_2"]}],
                "spawn_groups": [{"count": 2, "first_id": 1, "area": {"min": [1, 1], "max": [2, 2]},
                                  "preferences": ["a", "b"], "knows": ["free_tshirts"]}],
                "events": [{"frame": 0, "kind": "environment", "text": ""},
                           {"frame": 5, "kind": "object_state", "object": "vase", "state": "broken",
                            "position": [5, 4], "elevation": 0, "description": "Shards."},
                           {"frame": 5, "kind": "object_state", "object": "vase", "state": "swept up"},
                           {"frame": 9, "kind": "announcement", "text": "Hello", "position": [1, 1], "radius": 1000, "speaker": 2},
                           {"frame": 9, "kind": "announcement", "text": "Hi", "position": [1, 1], "radius": 0.1},
                           {"frame": 10, "kind": "location", "location": "door", "open": false}]})",
        };
        for (const std::string& text : valid) {
            INFO("document: ", text);
            CHECK_MESSAGE(schemaErrors(nlohmann::json::parse(text)).empty(),
                          schemaErrors(nlohmann::json::parse(text)));
            const ScenarioLoad r = loadScenarioText(text, "inline.json");
            CHECK_MESSAGE(r.ok, loaderErrors(r));
        }
    }

    TEST_CASE("schema and loader reject the same structural mistakes") {
        const std::vector<std::string> invalid = {
            R"({"version": 1, "name": "t", "environment": {"bounds": {"min": [0, 0], "max": [10, 10]}, "locatons": []}})",
            withMember(R"("parameters": {"fps": 500})"),
            withMember(R"("parameters": {"fps": 50.5})"),
            withMember(R"("parameters": {"seed": -1})"),
            withMember(R"("parameters": {"seed": 9223372036854775808})"),
            withMember(R"("steering_defaults": {"max_speed": 3.5})"),
            withMember(R"("body_defaults": {"radius": 0.05})"),
            withMember(R"("agents": [{"id": 0, "position": [1, 1], "mbti": "intj"}])"),
            withMember(R"("agents": [{"id": 0, "position": [1, 1, 1]}])"),
            withMember(R"("agents": [{"id": 0}])"),
            withMember(R"("agents": [{"id": -4, "position": [1, 1]}])"),
            withMember(
                R"("agents": [{"id": 0, "position": [1, 1], "friends": [1, 1]}, {"id": 1, "position": [1, 1]}])"),
            withMember(
                R"("spawn_groups": [{"count": 0, "first_id": 0, "area": {"min": [1, 1], "max": [2, 2]}}])"),
            withMember(
                R"("spawn_groups": [{"count": 2, "first_id": 0, "area": {"min": [1, 1], "max": [2, 2]}, "mbti": {"XXXX": 1}}])"),
            withMember(
                R"("spawn_groups": [{"count": 2, "first_id": 0, "area": {"min": [1, 1], "max": [2, 2]}, "mbti": "random"}])"),
            R"({"version": 2, "name": "t", "environment": {"bounds": {"min": [0, 0], "max": [10, 10]}}})",
            R"({"version": 1, "environment": {"bounds": {"min": [0, 0], "max": [10, 10]}}})",
            R"({"version": 1, "name": "t", "environment": {"bounds": {"min": [0, 0], "max": [10, 10]},
            "walls": [{"points": [[1, 1]]}]}})",
            R"({"version": 1, "name": "t", "environment": {"bounds": {"min": [0, 0], "max": [10, 10]},
            "obstacles": [{"name": "box", "center": [1, 1], "size": [0, 1]}]}})",
            R"({"version": 1, "name": "t", "environment": {"bounds": {"min": [0, 0], "max": [10, 10]},
            "locations": [{"name": "", "position": [1, 1]}]}})",
            // Objects.
            R"({"version": 1, "name": "t", "environment": {"bounds": {"min": [0, 0], "max": [10, 10]},
            "objects": [{"name": "vase", "position": [1, 1], "size": [0, 1]}]}})",
            R"({"version": 1, "name": "t", "environment": {"bounds": {"min": [0, 0], "max": [10, 10]},
            "objects": [{"name": "vase", "position": [1, 1], "elevation": 25}]}})",
            R"({"version": 1, "name": "t", "environment": {"bounds": {"min": [0, 0], "max": [10, 10]},
            "objects": [{"position": [1, 1]}]}})",
            R"({"version": 1, "name": "t", "environment": {"bounds": {"min": [0, 0], "max": [10, 10]},
            "objects": [{"name": "vase", "position": [1, 1], "colour": "red"}]}})",
            // Facts, knows, preferences.
            withMember(R"("facts": [{"id": "Free T", "text": "t"}])"),
            withMember(R"("facts": [{"id": "a"}])"),
            withMember(R"("facts": [{"id": "a", "text": ""}])"),
            withMember(R"("facts": [{"id": "a", "text": "t", "known": [0]}])"),
            withMember(
                R"("facts": [{"id": "a", "text": "t"}], "agents": [{"id": 0, "position": [1, 1], "knows": ["a", "a"]}])"),
            withMember(R"("agents": [{"id": 0, "position": [1, 1], "preferences": ["cubism"]}])"),
            withMember(
                R"("spawn_groups": [{"count": 2, "first_id": 0, "area": {"min": [1, 1], "max": [2, 2]}, "preferences": "x"}])"),
            // Events: keys that belong to another kind, missing keys per kind, bad values.
            withMember(
                R"("events": [{"frame": 1, "kind": "environment", "text": "t", "radius": 3}])"),
            withMember(
                R"("events": [{"frame": 1, "kind": "object_state", "object": "vase", "state": "s", "text": "t"}])"),
            withMember(
                R"("events": [{"frame": 1, "kind": "location", "location": "door", "open": true, "state": "s"}])"),
            withMember(
                R"("events": [{"frame": 1, "kind": "announcement", "text": "t", "position": [1, 1], "radius": 1, "open": true}])"),
            withMember(R"("events": [{"frame": 1, "kind": "environment"}])"),
            withMember(R"("events": [{"frame": 1, "kind": "object_state", "object": "vase"}])"),
            withMember(
                R"("events": [{"frame": 1, "kind": "announcement", "text": "t", "position": [1, 1]}])"),
            withMember(
                R"("events": [{"frame": 1, "kind": "announcement", "text": "", "position": [1, 1], "radius": 1}])"),
            withMember(
                R"("events": [{"frame": 1, "kind": "announcement", "text": "t", "position": [1, 1], "radius": 0}])"),
            withMember(R"("events": [{"frame": 1, "kind": "location", "location": "door"}])"),
            withMember(
                R"("events": [{"frame": 1, "kind": "location", "location": "door", "open": "yes"}])"),
            withMember(R"("events": [{"frame": 1, "kind": "anouncement", "text": "t"}])"),
            withMember(R"("events": [{"frame": -1, "kind": "environment", "text": "t"}])"),
            withMember(R"("events": [{"frame": 1.5, "kind": "environment", "text": "t"}])"),
            withMember(R"("events": [{"kind": "environment", "text": "t"}])"),
            withMember(R"("events": [{"frame": 1, "text": "t"}])"),
            withMember(R"("events": [{"frame": 1, "kind": "environment", "txt": "t"}])"),
            withMember(
                R"("events": [{"frame": 1, "kind": "object_state", "object": "vase", "state": "s", "elevation": 21}])"),
        };
        for (const std::string& text : invalid) {
            INFO("document: ", text);
            CHECK_FALSE(schemaErrors(nlohmann::json::parse(text)).empty());
            const ScenarioLoad r = loadScenarioText(text, "inline.json");
            CHECK_FALSE(r.ok);
            CHECK_FALSE(r.errors.empty());
        }
    }

} // TEST_SUITE
