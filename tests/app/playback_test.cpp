// app/playback and events.jsonl's reader (sim/world/events): a recorded run read back into
// snapshots without simulating, compared with the snapshots the live run published at the
// same frames; every logged event read back gives its line again; hostile lines are named.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "app/playback.h"
#include "app/run_files.h"
#include "sim/minds/rule_brain.h"
#include "sim/world/snapshot.h"
#include "sim/world/world.h"
#include "tests/support.h"

namespace fs = std::filesystem;
using namespace crowd;
using namespace crowd::sim;

namespace {

/// The museum (a painting falls at frame 799) with the rule brain, `frames` frames recorded
/// into `dir`; the live snapshots at `keep` frames are returned.
std::map<int64_t, std::shared_ptr<const Snapshot>> recordMuseum(const fs::path& dir, int64_t frames,
                                                               const std::vector<int64_t>& keep,
                                                               std::vector<std::string>* lines) {
    auto world = test::world(test::scene("museum.json"));
    world->setBrain(std::make_unique<RuleBrain>(world->scenario().params.seed));
    std::string error;
    auto files = app::RunFiles::open(dir.string(), world->scenario(), {}, &error);
    INFO(error);
    REQUIRE(files);
    SnapshotBuilder builder;
    std::map<int64_t, std::shared_ptr<const Snapshot>> kept;
    std::vector<WorldEvent> events;
    for (int64_t f = 0; f <= frames; ++f) {
        if (f > 0) world->step();
        REQUIRE(files->writeFrame(*world));
        events.clear();
        world->drainLog(events);
        REQUIRE(files->writeEvents(events));
        for (const WorldEvent& e : events) lines->push_back(eventJsonLine(e));
        auto snap = builder.build(*world, RunStatus{}, std::vector<WorldEvent>(events));
        if (std::find(keep.begin(), keep.end(), f) != keep.end()) kept[f] = snap;
    }
    REQUIRE(files->close());
    return kept;
}

} // namespace

TEST_SUITE("app") {

TEST_CASE("events.jsonl: every event of a run reads back into the line it was written as") {
    const fs::path dir = fs::temp_directory_path() / ("crowdsim-test-events-" + std::to_string(getpid()));
    fs::remove_all(dir);
    std::vector<std::string> lines;
    recordMuseum(dir, 1200, {}, &lines);
    std::map<std::string, int> types;
    for (const std::string& line : lines) {
        std::string error;
        const auto e = parseEventJsonLine(line, &error);
        INFO(line);
        REQUIRE_MESSAGE(e, error);
        CHECK(eventJsonLine(*e) == line);
        ++types[nlohmann::json::parse(line)["type"].get<std::string>()];
    }
    CHECK(types["dialog"] > 0);
    CHECK(types["decision"] > 0);
    CHECK(types["scenario_event"] >= 1);
    fs::remove_all(dir);
}

TEST_CASE("events.jsonl: a line that is not an event names what is wrong") {
    std::string error;
    CHECK(!parseEventJsonLine("not json", &error));
    CHECK(error == "not a JSON object");
    CHECK(!parseEventJsonLine(R"({"frame":3,"type":"teleport"})", &error));
    CHECK(error == "type: unknown");
    CHECK(!parseEventJsonLine(R"({"frame":3,"type":"decision","agent":"seven"})", &error));
    CHECK(error == "agent: of the wrong type");
    CHECK(!parseEventJsonLine(R"({"type":"command","what":"x"})", &error));
    CHECK(error == "frame: missing");
    CHECK(!parseEventJsonLine(R"({"frame":1,"type":"dialog","agents":[1],"talk":true,"lines":[{"speaker":1}]})", &error));
    CHECK(error == "text: missing");
    CHECK(!parseEventJsonLine(R"({"frame":1,"type":"scenario_event","kind":"object_state","object":"o","state":"s","position":[1],"elevation":0,"tilt":0,"noticed_by":[]})", &error));
    CHECK(error == "position: not two numbers");
}

TEST_CASE("Playback: a recorded run shows at every frame what the live run showed, without simulating") {
    const fs::path dir = fs::temp_directory_path() / ("crowdsim-test-playback-" + std::to_string(getpid()));
    fs::remove_all(dir);
    const std::vector<int64_t> frames = {0, 350, 799, 800, 1001, 1200};
    std::vector<std::string> lines;
    const auto live = recordMuseum(dir, 1200, frames, &lines);
    std::string error;
    auto playback = app::Playback::open(dir.string(), &error);
    INFO(error);
    REQUIRE(playback);
    CHECK(playback->firstFrame() == 0);
    CHECK(playback->lastFrame() == 1200);
    CHECK(playback->eventFrames().size() >= 1);
    // Backwards as well as forwards: each frame stands alone.
    for (auto it = frames.rbegin(); it != frames.rend(); ++it) {
        const Snapshot& want = *live.at(*it);
        const Snapshot& got = *playback->at(*it);
        INFO("frame " << *it);
        REQUIRE(got.frame == want.frame);
        CHECK(got.agentCount() == want.agentCount());
        for (size_t i = 0; i < want.agentCount(); ++i) {
            CHECK(got.active[i] == want.active[i]);
            // trajectories.csv holds 4 decimals: within half the last digit (and a float's step).
            CHECK(std::abs(got.pos[i].x - want.pos[i].x) <= 6e-5f);
            CHECK(std::abs(got.pos[i].y - want.pos[i].y) <= 6e-5f);
            CHECK(std::abs(got.vel[i].x - want.vel[i].x) <= 6e-5f);
            CHECK(got.goal[i] == want.goal[i]);
            CHECK(got.steer[i].pathFollowing == want.steer[i].pathFollowing);
            CHECK(got.steer[i].maxSpeed == want.steer[i].maxSpeed);
            CHECK(got.steer[i].cohesion == want.steer[i].cohesion);
            CHECK(got.cohesion[i] == want.cohesion[i]);
            const MindSnapshot& gm = *got.minds[i];
            const MindSnapshot& wm = *want.minds[i];
            CHECK(gm.state == wm.state);
            CHECK(gm.summary == wm.summary);
            CHECK(gm.reasoning == wm.reasoning);
            CHECK(gm.knows == wm.knows);
            CHECK(gm.lastDialogFrame == wm.lastDialogFrame);
            REQUIRE(gm.lastDialog.size() == wm.lastDialog.size());
            for (size_t l = 0; l < gm.lastDialog.size(); ++l) {
                CHECK(gm.lastDialog[l].speaker == wm.lastDialog[l].speaker);
                CHECK(gm.lastDialog[l].text == wm.lastDialog[l].text);
            }
        }
        CHECK(got.environmentText == want.environmentText);
        REQUIRE(got.objects.size() == want.objects.size());
        for (size_t o = 0; o < got.objects.size(); ++o) {
            CHECK(got.objects[o].state == want.objects[o].state);
            CHECK(std::abs(got.objects[o].tilt - want.objects[o].tilt) <= 1e-3f);
        }
        CHECK(got.locationOpen == want.locationOpen);
        CHECK(got.log->size() == want.log->size());
        CHECK(got.counters.dialogs == want.counters.dialogs);
        CHECK(got.counters.decisions == want.counters.decisions);
        REQUIRE(got.metrics->size() == want.metrics->size());
        for (size_t m = 0; m < got.metrics->size(); ++m) {
            CHECK((*got.metrics)[m].frame == (*want.metrics)[m].frame);
            CHECK((*got.metrics)[m].factKnowers == (*want.metrics)[m].factKnowers);
            CHECK((*got.metrics)[m].walkingGroups == (*want.metrics)[m].walkingGroups);
        }
    }
    // The painting's fall is on the timeline, and the same frame twice is the same snapshot.
    CHECK(std::find(playback->eventFrames().begin(), playback->eventFrames().end(), 799) != playback->eventFrames().end());
    CHECK(playback->at(1200) == playback->at(1200));
    CHECK(playback->at(99999)->frame == 1200);
    fs::remove_all(dir);
}

TEST_CASE("Playback: a folder that is not a run, or a broken file in it, is named") {
    const fs::path dir = fs::temp_directory_path() / ("crowdsim-test-playback-bad-" + std::to_string(getpid()));
    fs::remove_all(dir);
    std::string error;
    CHECK(!app::Playback::open(dir.string(), &error));
    CHECK(error.find("not a folder") != std::string::npos);
    std::vector<std::string> lines;
    recordMuseum(dir, 20, {}, &lines);
    {
        std::ofstream(dir / "events.jsonl", std::ios::app) << "{\"frame\": 20, \"type\": \"decision\"}\n";
    }
    CHECK(!app::Playback::open(dir.string(), &error));
    CHECK(error.find("events.jsonl: line") != std::string::npos);
    CHECK(error.find("agent: missing") != std::string::npos);
    std::ofstream(dir / "trajectories.csv") << "frame,x\n";
    CHECK(!app::Playback::open(dir.string(), &error));
    CHECK(error.find("trajectories.csv: line 1") != std::string::npos);
    fs::remove_all(dir);
}

} // TEST_SUITE
