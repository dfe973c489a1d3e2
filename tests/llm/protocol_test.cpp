// crowd_llm's prompts, schemas and answer checks (llm/protocol.h), without a server.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>

#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_WRITE_STATIC
#include <stb/stb_image_write.h>

#include <nlohmann/json.hpp>

#include "llm/digest.h"
#include "llm/protocol.h"
#include "sim/perception/view_source.h"
#include "tests/llm/llm_test_support.h"

using namespace crowd;
using Json = nlohmann::ordered_json;

namespace {

llm::LlmConfig offlineConfig() {
    llm::LlmConfig c;
    c.endpoints.push_back({"http://127.0.0.1:9/v1", 4});
    c.dialogModel = c.movementModel = "m";
    c.promptDir = std::string(CROWD_SOURCE_DIR) + "/prompts";
    return c;
}

llm::Templates templates() {
    llm::Templates t;
    std::string error;
    INFO(error);
    REQUIRE(llm::loadTemplates(std::string(CROWD_SOURCE_DIR) + "/prompts", t, &error));
    return t;
}

sim::MovementRequest annRequest() {
    sim::MovementRequest r;
    r.frame = 100;
    r.environment = "A small gallery.";
    r.self.agent = 0;
    r.self.id = 1;
    r.self.name = "Ann";
    r.self.role = "visitor";
    r.self.friends = {1};
    r.visibleAgents = {2};
    r.perception = "I see Cat (agent 3).";
    return r;
}

// A 4×3 RGB PNG made here, so the vision path is tested without the renderer.
std::shared_ptr<sim::Image> smallPng() {
    auto img = std::make_shared<sim::Image>();
    img->width = 4, img->height = 3;
    unsigned char px[4 * 3 * 3];
    for (int i = 0; i < 36; ++i) px[i] = static_cast<unsigned char>(i * 7);
    stbi_write_png_to_func(
        [](void* ctx, void* data, int n) {
            auto* v = static_cast<std::vector<uint8_t>*>(ctx);
            v->insert(v->end(), static_cast<uint8_t*>(data), static_cast<uint8_t*>(data) + n);
        },
        &img->png, 4, 3, 3, px, 4 * 3);
    return img;
}

} // namespace

TEST_SUITE("llm_protocol") {

TEST_CASE("sha256 and base64 match their standard test vectors") {
    CHECK(llm::sha256Hex("") == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
    CHECK(llm::sha256Hex("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    CHECK(llm::sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq") ==
          "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
    CHECK(llm::sha256Hex(std::string(1000, 'a')) == "41edece42d63e8d9bf515a9ba6932e1c20cbc9f5a5d134645adb5db1b9737ea3");
    CHECK(llm::base64("") == "");
    CHECK(llm::base64("f") == "Zg==");
    CHECK(llm::base64("fo") == "Zm8=");
    CHECK(llm::base64("foobar") == "Zm9vYmFy");
}

TEST_CASE("sha256 of large inputs and base64 of every padding case and alphabet end") {
    // 1 MiB covering every byte value, (31 i + 7) mod 256; its digest is sha256sum's.
    std::string mib(size_t(1) << 20, '\0');
    for (size_t i = 0; i < mib.size(); ++i) mib[i] = char((i * 31 + 7) % 256);
    CHECK(llm::sha256Hex(mib) == "06b7bbfb7824aa03382051691630eb26de85102d1b08a81e907ec0744cd8a286");
    // FIPS 180-4's long message: one million 'a'.
    CHECK(llm::sha256Hex(std::string(1000000, 'a')) == "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
    // RFC 4648 §10: no padding, two '=' and one '=' in turn.
    CHECK(llm::base64("foo") == "Zm9v");
    CHECK(llm::base64("foob") == "Zm9vYg==");
    CHECK(llm::base64("fooba") == "Zm9vYmE=");
    // Bytes that are not text, a NUL among them, and the alphabet's last two characters.
    CHECK(llm::base64(std::string_view("\0", 1)) == "AA==");
    CHECK(llm::base64("\xff\xff") == "//8=");
    CHECK(llm::base64(std::string_view("\x00\xff\xfe\xfb\xef\xbe", 6)) == "AP/+++++");
    CHECK(llm::base64(mib).size() == (mib.size() + 2) / 3 * 4);
}

TEST_CASE("a template with an unknown placeholder or no [user] part is refused with file and line") {
    const auto dir = std::filesystem::temp_directory_path() / "crowdsim-prompts-bad";
    std::filesystem::create_directories(dir);
    for (const char* f : {"dialog.v2.txt", "movement.v2.txt", "repair.v2.txt"})
        std::filesystem::copy_file(std::string(CROWD_SOURCE_DIR) + "/prompts/" + f, dir / f,
                                   std::filesystem::copy_options::overwrite_existing);
    { std::ofstream(dir / "movement.v2.txt") << "# comment\n[system]\nYou are {{agnet}}.\n[user]\nHi\n"; }
    llm::Templates t;
    std::string error;
    CHECK_FALSE(llm::loadTemplates(dir.string(), t, &error));
    CHECK(error.find("movement.v2.txt:3") != std::string::npos);
    CHECK(error.find("{{agnet}}") != std::string::npos);
    { std::ofstream(dir / "movement.v2.txt") << "[system]\nOnly a system part.\n"; }
    CHECK_FALSE(llm::loadTemplates(dir.string(), t, &error));
    CHECK(error.find("no [user] section") != std::string::npos);
    std::filesystem::remove_all(dir);
}

TEST_CASE("the movement schema lists the scene's names and the steering limits; strict json_schema placement") {
    auto sc = test::inlineScene(test::kLlmRoom);
    const llm::BuiltRequest b = llm::buildMovement(offlineConfig(), templates(), *sc, annRequest());
    const Json& rf = b.body["response_format"];
    CHECK(rf["type"] == "json_schema");
    CHECK(rf["json_schema"]["strict"] == true);
    CHECK(rf["json_schema"]["schema"] == b.schema);
    CHECK(b.schema["properties"]["goal"]["enum"] == Json::array({"keep", "none", "desk", "window"}));
    // Friend Ben (2) and the visible Cat (3); never Ann herself.
    CHECK(b.schema["properties"]["cohesion"]["items"]["enum"] == Json::array({2, 3}));
    const Json& ms = b.schema["properties"]["steering"]["properties"]["max_speed"];
    CHECK(ms["minimum"] == 0.0);
    CHECK(ms["maximum"] == 3.0);
    CHECK(b.schema["properties"]["steering"]["properties"]["max_force"]["minimum"] == 0.1);
    // Describe, then reason, then decide: the property order constrained decoders follow.
    auto it = b.schema["properties"].begin();
    CHECK(it.key() == "observation");
    CHECK((++it).key() == "reasoning");
    const std::string system = b.body["messages"][0]["content"];
    CHECK(system.find("ROLE") != std::string::npos);
    CHECK(system.find("TASK") != std::string::npos);
    CHECK(system.find("INSTRUCTIONS") != std::string::npos);
    const std::string user = b.body["messages"][1]["content"];
    CHECK(user.find("ANSWER FORMAT") != std::string::npos);
    // Prefix-cache order: the scene's fixed text first, what changes each tick last.
    CHECK(user.find("THE PLACE") < user.find("YOU\n"));
    CHECK(user.find("YOU\n") < user.find("TIME"));
    CHECK(user.find("TIME") < user.find("WHAT YOU SEE"));
    // The system message is the same for every agent and tick.
    sim::MovementRequest other = annRequest();
    other.frame = 900;
    other.self.id = 2;
    CHECK(llm::buildMovement(offlineConfig(), templates(), *sc, other).body["messages"][0]["content"] == system);
    CHECK(user.find("I see Cat (agent 3).") != std::string::npos);
    CHECK(user.find("- window: (18.0, 5.0)") != std::string::npos);
    CHECK(b.hash == llm::sha256Hex(b.text));
}

TEST_CASE("json_object mode sends no schema field but quotes the schema in the prompt") {
    auto sc = test::inlineScene(test::kLlmRoom);
    llm::LlmConfig c = offlineConfig();
    c.structured = llm::StructuredMode::JsonObject;
    c.seed = 7;
    const llm::BuiltRequest b = llm::buildMovement(c, templates(), *sc, annRequest());
    CHECK(b.body["response_format"] == Json{{"type", "json_object"}});
    CHECK(b.body["seed"] == 7);
    const std::string user = b.body["messages"][1]["content"];
    CHECK(user.find(b.schema.dump(2)) != std::string::npos);
}

TEST_CASE("the dialog schema allows the members as speakers and the facts they know") {
    auto sc = test::inlineScene(test::kLlmRoom);
    sim::DialogRequest r;
    r.frame = 10;
    r.environment = "A small gallery.";
    for (int a : {0, 1}) {
        sim::MindProfile p;
        p.agent = a;
        p.id = sc->agents[size_t(a)].id;
        p.name = sc->agents[size_t(a)].name;
        if (a == 0) p.knownFacts = {0};
        r.members.push_back(p);
    }
    const llm::BuiltRequest b = llm::buildDialog(offlineConfig(), templates(), *sc, r);
    CHECK(b.schema["properties"]["lines"]["items"]["properties"]["speaker"]["enum"] == Json::array({1, 2}));
    CHECK(b.schema["properties"]["facts_shared"]["items"]["enum"] == Json::array({"secret"}));
    const llm::Checked ok = llm::checkAnswer(
        b, R"({"observation":"two friends","reasoning":"they like each other","talk":true,
              "lines":[{"speaker":1,"text":"Hi Ben! The window is the best view."},{"speaker":2,"text":"Let's go."}],
              "facts_shared":["secret"]})");
    REQUIRE(ok.ok);
    CHECK(ok.dialog.talk);
    REQUIRE(ok.dialog.lines.size() == 2);
    CHECK(ok.dialog.lines[1].speaker == 1); // agent index of id 2
    CHECK(ok.dialog.factsShared == std::vector<int>{0});
    const llm::Checked stranger = llm::checkAnswer(
        b, R"({"observation":"","reasoning":"","talk":true,"lines":[{"speaker":3,"text":"Hi"}],"facts_shared":[]})");
    CHECK_FALSE(stranger.ok);
    CHECK(stranger.kind == "unknown_name");
    CHECK(stranger.error.find("/lines/0/speaker") != std::string::npos);
}

TEST_CASE("answers are checked against schema and scene; each invalid kind is named") {
    auto sc = test::inlineScene(test::kLlmRoom);
    const llm::BuiltRequest b = llm::buildMovement(offlineConfig(), templates(), *sc, annRequest());
    const std::string good = test::exampleOf(b.schema, 3).dump();
    const llm::Checked c = llm::checkAnswer(b, good);
    REQUIRE(c.ok);
    CHECK(llm::checkAnswer(b, "```json\n" + good + "\n```").ok);

    Json v = Json::parse(good);
    v["goal"] = "window";
    v["cohesion"] = {2};
    v["steering"]["max_speed"] = 2.5;
    const llm::Checked w = llm::checkAnswer(b, v.dump());
    REQUIRE(w.ok);
    CHECK(w.movement.goal == 1);
    CHECK(w.movement.cohesion == std::vector<int>{1});
    CHECK(w.movement.steering.maxSpeed == 2.5f);

    auto kindOf = [&](const std::string& text) { return llm::checkAnswer(b, text).kind; };
    CHECK(kindOf("") == "empty_content");
    CHECK(kindOf("   \n") == "empty_content");
    CHECK(kindOf("{\"goal\": \"desk\", ") == "malformed_json");
    Json x = v;
    x["goal"] = "Nowhere Hall";
    CHECK(kindOf(x.dump()) == "unknown_name");
    x = v;
    x["cohesion"] = {99};
    CHECK(kindOf(x.dump()) == "unknown_name");
    x = v;
    x.erase("summary");
    CHECK(kindOf(x.dump()) == "schema");
    // Out of range is mended, not refused: llama.cpp's grammar does not bound numbers.
    x = v;
    x["steering"]["max_speed"] = 7;
    x["steering"]["max_force"] = -1;
    const llm::Checked clamped = llm::checkAnswer(b, x.dump());
    REQUIRE(clamped.ok);
    CHECK(clamped.clamped == 2);
    CHECK(clamped.movement.steering.maxSpeed == 3.0f);
    CHECK(clamped.movement.steering.maxForce == 0.1f);
    x = v;
    x["state"] = std::string(500, 'a') + "\xc3\xa9";
    const llm::Checked cut = llm::checkAnswer(b, x.dump());
    REQUIRE(cut.ok);
    CHECK(cut.clamped == 1);
    CHECK(cut.movement.state.size() == 120);
    x = v;
    x["steering"]["avoidance"] = "high";
    CHECK(kindOf(x.dump()) == "schema");
    x = v;
    x["mood"] = "fine";
    CHECK(kindOf(x.dump()) == "schema");
    CHECK(kindOf("[1, 2]") == "schema");
    CHECK(kindOf(std::string(100000, '[') + std::string(100000, ']')) == "malformed_json");
    // Reasoning models think first; json_object servers may fence the object in prose.
    CHECK(llm::checkAnswer(b, "<think>Where to go? {not json}</think>\n" + good).ok);
    CHECK(llm::checkAnswer(b, "Here is my answer:\n```json\n" + good + "\n```\nHope it helps.").ok);
    CHECK(kindOf("<think>I never finish thinking") == "empty_content");
}

TEST_CASE("token limits are sized per prompt kind from the schema, under the user's cap") {
    auto sc = test::inlineScene(test::kLlmRoom);
    const llm::BuiltRequest move = llm::buildMovement(offlineConfig(), templates(), *sc, annRequest());
    CHECK(move.maxTokens == llm::tokenBudget(move.schema));
    CHECK(move.body["max_tokens"] == move.maxTokens);
    // Every free text is bounded, so a constrained decoder stops in time.
    for (const char* f : {"observation", "reasoning", "state", "summary"}) CHECK(move.schema["properties"][f].contains("maxLength"));
    auto dialogOf = [&](int n) {
        sim::DialogRequest r;
        for (int a = 0; a < n; ++a) {
            sim::MindProfile p;
            p.agent = a % 3;
            p.id = 100 + a;
            r.members.push_back(p);
        }
        return llm::buildDialog(offlineConfig(), templates(), *sc, r);
    };
    const llm::BuiltRequest two = dialogOf(2), six = dialogOf(6);
    CHECK(six.schema["properties"]["lines"]["maxItems"] == 12);
    CHECK(six.maxTokens > two.maxTokens);
    CHECK(six.maxTokens > move.maxTokens);
    llm::LlmConfig capped = offlineConfig();
    capped.maxTokens = 64;
    CHECK(llm::buildMovement(capped, templates(), *sc, annRequest()).body["max_tokens"] == 64);
}

TEST_CASE("each endpoint gets the schema dialect it accepts; the checker keeps every limit") {
    auto sc = test::inlineScene(test::kLlmRoom);
    llm::LlmConfig c = offlineConfig();
    c.endpoints[0].baseUrl = "https://api.openai.com/v1";
    CHECK(c.runDialect() == llm::SchemaDialect::OpenAI);
    const llm::BuiltRequest b = llm::buildMovement(c, templates(), *sc, annRequest());
    const std::string sent = b.body["response_format"]["json_schema"]["schema"].dump();
    for (const char* k : {"maxLength", "minimum", "maximum", "maxItems"}) CHECK(sent.find(k) == std::string::npos);
    CHECK(sent.find("\"enum\"") != std::string::npos);
    CHECK(b.schema.dump().find("maxLength") != std::string::npos);
    c.endpoints[0].baseUrl = "http://127.0.0.1:8080/v1";
    CHECK(c.runDialect() == llm::SchemaDialect::Full);
    c.dialect = llm::SchemaDialect::OpenAI;
    CHECK(c.runDialect() == llm::SchemaDialect::OpenAI);
}

TEST_CASE("a prompt is trimmed to the model's context, oldest memory first, and the trim is counted") {
    auto sc = test::inlineScene(test::kLlmRoom);
    sim::MovementRequest r = annRequest();
    for (int k = 0; k < 50; ++k) r.self.history.push_back(sim::textEntry(k * 100, sim::EventKind::Position, "event number " + std::to_string(k) + std::string(200, '.')));
    llm::LlmConfig c = offlineConfig();
    const llm::BuiltRequest full = llm::buildMovement(c, templates(), *sc, r);
    CHECK(full.trimmedEvents == 0);
    c.contextTokens = full.promptTokensEstimate / 2 + full.maxTokens;
    const llm::BuiltRequest fit = llm::buildMovement(c, templates(), *sc, r);
    CHECK(fit.trimmedEvents > 0);
    CHECK(fit.trimmedEvents < 50);
    CHECK(fit.promptTokensEstimate + fit.maxTokens <= c.contextTokens);
    const std::string user = fit.body["messages"][1]["content"];
    CHECK(user.find("event number 49") != std::string::npos);
    CHECK(user.find("event number 0.") == std::string::npos);
}

TEST_CASE("perception image: the view without the list of what is in view; text: no image") {
    auto sc = test::inlineScene(test::kLlmRoom);
    sim::MovementRequest r = annRequest();
    r.image = smallPng();
    llm::LlmConfig c = offlineConfig();
    c.vision = true;
    c.imageDetail = "low";
    c.perception = llm::PerceptionMode::Image;
    const llm::BuiltRequest b = llm::buildMovement(c, templates(), *sc, r);
    const Json& content = b.body["messages"][1]["content"];
    REQUIRE(content.is_array());
    CHECK(content[0]["text"].get<std::string>().find("I see Cat") == std::string::npos);
    CHECK(content[1]["image_url"]["detail"] == "low");
    // Ids of people it only sees are not offered: it sees them, it is not told who they are.
    CHECK(b.schema["properties"]["cohesion"]["items"]["enum"] == Json::array({2}));
    c.perception = llm::PerceptionMode::Both;
    const llm::BuiltRequest both = llm::buildMovement(c, templates(), *sc, r);
    CHECK(both.body["messages"][1]["content"][0]["text"].get<std::string>().find("I see Cat") != std::string::npos);
    c.perception = llm::PerceptionMode::Text;
    CHECK(llm::buildMovement(c, templates(), *sc, r).body["messages"][1]["content"].is_string());
    CHECK(llm::LlmConfig{}.perceptionMode() == llm::PerceptionMode::Text);
}

TEST_CASE("vision on: the view goes as a PNG data URL; off or without an image: text only") {
    auto sc = test::inlineScene(test::kLlmRoom);
    sim::MovementRequest r = annRequest();
    auto png = smallPng();
    REQUIRE(png->png.size() > 8);
    r.image = png;
    llm::LlmConfig c = offlineConfig();
    c.vision = true;
    const llm::BuiltRequest b = llm::buildMovement(c, templates(), *sc, r);
    const Json& content = b.body["messages"][1]["content"];
    REQUIRE(content.is_array());
    CHECK(content[0]["type"] == "text");
    CHECK(content[0]["text"].get<std::string>().find("attached image") != std::string::npos);
    CHECK(content[1]["type"] == "image_url");
    const std::string url = content[1]["image_url"]["url"];
    const std::string bytes(png->png.begin(), png->png.end());
    CHECK(url == "data:image/png;base64," + llm::base64(bytes));
    CHECK(url.rfind("data:image/png;base64,iVBORw0KGgo", 0) == 0); // the PNG signature
    CHECK(b.imageHash == llm::sha256Hex(bytes));
    // The record keeps the hash, not the pixels.
    CHECK(llm::recordedBody(b)["messages"][1]["content"][1]["image_url"]["url"] == "image:" + b.imageHash);

    c.vision = false;
    const llm::BuiltRequest t = llm::buildMovement(c, templates(), *sc, r);
    CHECK(t.body["messages"][1]["content"].is_string());
    CHECK(t.imageHash.empty());
    c.vision = true;
    r.image.reset();
    CHECK(llm::buildMovement(c, templates(), *sc, r).body["messages"][1]["content"].is_string());
}

TEST_CASE("config check names each wrong setting and its fix") {
    llm::LlmConfig c;
    auto joined = [](const std::vector<std::string>& v) {
        std::string s;
        for (const std::string& l : v) s += l + "\n";
        return s;
    };
    const std::string e = joined(c.check());
    CHECK(e.find("OPENAI_BASE_URL") != std::string::npos);
    CHECK(e.find("--model") != std::string::npos);
    c = offlineConfig();
    CHECK(c.check().empty());
    c.endpoints[0].baseUrl = "127.0.0.1:8080";
    CHECK(joined(c.check()).find("not an http:// or https:// URL") != std::string::npos);
    c = offlineConfig();
    c.endpoints[0].baseUrl = "http://h/v1/chat/completions";
    CHECK(joined(c.check()).find("without /chat/completions") != std::string::npos);
    c = offlineConfig();
    c.budgetUsd = 1;
    CHECK(joined(c.check()).find("needs a price for model 'm'") != std::string::npos);
    c.apiKey = "sk-abc\n";
    CHECK(joined(c.check()).find("line break") != std::string::npos);
    CHECK(c.toJson().dump().find("sk-abc") == std::string::npos);
    llm::Endpoint ep;
    std::string error;
    CHECK(llm::parseEndpoint("http://a:1/v1,16", ep, &error));
    CHECK(ep.baseUrl == "http://a:1/v1");
    CHECK(ep.maxInFlight == 16);
    CHECK_FALSE(llm::parseEndpoint("http://a:1/v1,0", ep, &error));
}

} // TEST_SUITE
