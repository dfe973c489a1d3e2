// app: the desktop app as a user starts it. Under Xvfb (a real X server and a GLX context on
// Mesa's software renderer): open the club fair, run frames, select an agent, show the
// inspector, save the window, exit cleanly; then check that the picture holds the scene and
// the panel. Without a display: the app says so and runs the scene headless.
#include <doctest/doctest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "render/image.h"
#include "sim/scenario/scenario.h"
#include "tests/llm/fake_server.h"

#include "tests/app/xvfb.h"
#include "tests/shell.h"
namespace fs = std::filesystem;

namespace {

struct Run {
    int code;
    std::string out;
};

Run shell(const std::string& cmd) {
    crowd::test::ShellResult r = crowd::test::shell(cmd);
    return {r.code, std::move(r.out)};
}

fs::path tempDir(const std::string& name) {
    fs::path d = fs::temp_directory_path() / ("crowdsim-gui-" + name + "-" + std::to_string(getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

// Share of pixels in the rectangle whose colour satisfies `pred`.
template <class P>
double share(const crowd::render::Pixels& img, int x0, int y0, int x1, int y1, P pred) {
    long hit = 0, all = 0;
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x, ++all) {
            const uint8_t* p = &img.data[(size_t(y) * img.width + x) * img.channels];
            hit += pred(p[0], p[1], p[2]);
        }
    return all ? double(hit) / double(all) : 0;
}


// Runs the app under Xvfb on `scene` with a UI script; HOME is the test's folder, so the
// recent-files list lands there.
Run scripted(const fs::path& dir, const std::string& scene, const std::string& script, const std::string& flags = "") {
    const fs::path file = dir / "script.txt";
    FILE* f = std::fopen(file.string().c_str(), "w");
    REQUIRE(f);
    std::fputs(script.c_str(), f);
    std::fclose(f);
    return shell("HOME=" + dir.string() + " XDG_CONFIG_HOME= ASAN_OPTIONS=\"${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0\" "
                 "xvfb-run -a -s '-screen 0 1600x900x24' " + std::string(CROWDSIM_EXE) + " gui " +
                 std::string(CROWD_SOURCE_DIR) + "/scenarios/" + scene + " --size 1600x900 --script " +
                 file.string() + " " + flags);
}

// The museum run headless for 1200 frames (past the painting's fall at 799) into dir/rec.
fs::path recordMuseum(const fs::path& dir) {
    const fs::path rec = dir / "rec";
    const Run r = shell(std::string(CROWDSIM_EXE) + " run " + std::string(CROWD_SOURCE_DIR) +
                        "/scenarios/museum.json --frames 1200 --quiet --out " + rec.string());
    INFO(r.out);
    REQUIRE(r.code == 0);
    return rec;
}

} // namespace

TEST_SUITE("gui") {

TEST_CASE("under Xvfb: club fair, select an agent, inspector, screenshot, clean exit") {
    REQUIRE_MESSAGE(shell("command -v xvfb-run").code == 0, "xvfb-run is missing: install xvfb (tools/setup.sh does)");
    const fs::path dir = tempDir("smoke");
    const fs::path png = dir / "shot.png";
    // Leak checking is off for this one process (ASan's other checks stay on): Mesa's GL
    // driver, loaded by GLX and unloaded at exit, leaves allocations whose frames
    // LeakSanitizer can only show as an unknown module, so they cannot be suppressed by name.
    const std::string cmd = "ASAN_OPTIONS=\"${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0\" "
                            "xvfb-run -a -s '-screen 0 1280x720x24' " + std::string(CROWDSIM_EXE) + " gui " +
                            std::string(CROWD_SOURCE_DIR) + "/scenarios/club_fair.json --size 1280x720 --smoke " +
                            png.string() + " --frames 300 --select 25";
    const Run r = shell(cmd);
    INFO(r.out);
    REQUIRE(r.code == 0);
    CHECK(r.out.find("agent #25") != std::string::npos);
    crowd::render::Pixels img;
    std::string error;
    REQUIRE_MESSAGE(crowd::render::readPng(png.string(), img, &error), error);
    REQUIRE(img.width == 1280);
    REQUIRE(img.height == 720);
    // The inspector stands in the right bar: ImGui's dark window body.
    const double panel = share(img, 1280 - 400, 60, 1280 - 20, 400, [](int r, int g, int b) {
        return r < 60 && g < 60 && b < 70 && std::abs(r - g) < 12;
    });
    // The scene fills the part the bars leave (the middle third, above the bottom bar): the
    // hall floor, agents and labels, many colours.
    const double floor = share(img, 480, 90, 800, 370, [](int r, int g, int b) {
        return r > 120 && g > 110 && r < 235 && r > b + 8; // beige, not the bluish sky
    });
    std::set<int> colours;
    for (int y = 90; y < 370; y += 3)
        for (int x = 480; x < 800; x += 3) {
            const uint8_t* p = &img.data[(size_t(y) * img.width + x) * img.channels];
            colours.insert((p[0] >> 3) << 10 | (p[1] >> 3) << 5 | (p[2] >> 3));
        }
    MESSAGE("panel share " << panel << ", floor share " << floor << ", " << colours.size() << " colours in the scene");
    CHECK(panel > 0.4);
    CHECK(floor > 0.3);
    CHECK(colours.size() > 40);
    fs::remove_all(dir);
}

TEST_CASE("under Xvfb: a timed run with an agent selected, the realtime schedule and a fixed 3D resolution") {
    REQUIRE_MESSAGE(shell("command -v xvfb-run").code == 0, "xvfb-run is missing: install xvfb (tools/setup.sh does)");
    const std::string app = "ASAN_OPTIONS=\"${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0\" xvfb-run -a -s '-screen 0 1280x720x24' " +
                            std::string(CROWDSIM_EXE) + " gui " + std::string(CROWD_SOURCE_DIR) + "/scenarios/club_fair.json --size 1280x720 ";
    const Run r = shell(app + "--quit-after 3 --select 21 --schedule realtime --render-scale 50");
    INFO(r.out);
    REQUIRE(r.code == 0);
    // The exit report: frame times, the resolution kept as asked, CPU and panel figures.
    CHECK(r.out.find("UI frames, median") != std::string::npos);
    CHECK(r.out.find("3D view at 50% of the window") != std::string::npos);
    CHECK(r.out.find("CPU per UI frame") != std::string::npos);
    CHECK(r.out.find("triangles") != std::string::npos);
    CHECK(r.out.find("realtime schedule, selected #21") != std::string::npos);
    const Run bad = shell(app + "--schedule sometimes");
    CHECK(bad.code == 2);
    CHECK(bad.out.find("--schedule expects lockstep or realtime, got 'sometimes'") != std::string::npos);
    const Run badScale = shell(app + "--render-scale 10");
    CHECK(badScale.code == 2);
    CHECK(badScale.out.find("--render-scale expects an integer in 25..100, got '10'") != std::string::npos);
}

TEST_CASE("under Xvfb: the club fair with an LLM that sees: deciding agents' rendered views go with their requests") {
    REQUIRE_MESSAGE(shell("command -v xvfb-run").code == 0, "xvfb-run is missing: install xvfb (tools/setup.sh does)");
    crowd::test::FakeLlmServer server;
    const fs::path dir = tempDir("llm-vision");
    // Then the inspector shows the image that went out with the agent's latest request (a
    // tall window, so the inspector's LLM section is on screen).
    const fs::path file = dir / "script.txt";
    {
        // The LLM window closed: the inspector then has the right bar to itself.
        std::ofstream(file) << "wait 5\nclick menu/windows\nclick windows/llm\nwait-sim 230\nclick agent/llm-exchanges\nwait 3\nclick agent/exchange\nwait 3\n"
                               "click agent/image-sent\nwait 10\nscreenshot " + (dir / "shot.png").string() + "\nquit\n";
    }
    const Run r = shell("cd " + dir.string() + " && OPENAI_BASE_URL=" + server.baseUrl() +
                        " ASAN_OPTIONS=\"${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0\" xvfb-run -a -s '-screen 0 1600x1800x24' " +
                        std::string(CROWDSIM_EXE) + " gui " + std::string(CROWD_SOURCE_DIR) +
                        "/scenarios/club_fair.json --size 1600x1800 --brain llm --model fake-vision --llm-vision on --select 21 "
                        "--script " + file.string());
    INFO(r.out);
    REQUIRE(r.code == 0);
    CHECK(server.imageRequests() > 0);
    // Each mind's record has the views it sent, at the size a vision model gets by default.
    int images = 0;
    for (const auto& e : fs::recursive_directory_iterator(dir / "out"))
        if (e.path().extension() == ".png" && e.path().parent_path().filename() == "llm_images") {
            ++images;
            crowd::render::Pixels px;
            std::string error;
            REQUIRE(crowd::render::readPng(e.path().string(), px, &error));
            CHECK(px.width == 512);
            CHECK(px.height == 384);
        }
    CHECK(images > 0);
    CHECK(images <= server.imageRequests());
    CHECK(r.out.find("inspector: cannot read") == std::string::npos);
    CHECK(fs::exists(dir / "shot.png"));
    fs::remove_all(dir);
}

TEST_CASE("under Xvfb: the LLM window's settings start a mind on the running scene; the typed key goes only to the server") {
    REQUIRE_MESSAGE(shell("command -v xvfb-run").code == 0, "xvfb-run is missing: install xvfb (tools/setup.sh does)");
    const std::string key = "sk-typed-0123TYPEDSECRET";
    crowd::test::FakeLlmOptions opt;
    opt.requireKey = key;
    crowd::test::FakeLlmServer server(opt);
    const fs::path dir = tempDir("llm-settings");
    const std::string script = std::string(crowd::test::kClearView) + "click menu/windows\nclick windows/llm\nwait 5\nclick llm/settings\nwait 5\n"
                               "click llm/endpoints\nkey ctrl+a\ntype " + server.baseUrl() + "\n"
                               "click llm/dialog-model\nkey ctrl+a\ntype fake-model\n"
                               "click llm/movement-model\nkey ctrl+a\ntype fake-model\n"
                               "click llm/key\ntype " + key + "\nclick llm/apply\nwait 5\nclick run/play\nwait-sim 250\nquit\n";
    const fs::path file = dir / "script.txt";
    {
        std::ofstream(file) << script;
    }
    // In a folder of its own (the app writes out/ below the working folder), with no LLM
    // settings from the environment: only what is typed.
    const Run r = shell("cd " + dir.string() + " && unset OPENAI_BASE_URL OPENAI_API_KEY CROWD_LLM_MODEL && HOME=" + dir.string() +
                        " ASAN_OPTIONS=\"${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0\" xvfb-run -a -s '-screen 0 1600x900x24' " +
                        std::string(CROWDSIM_EXE) + " gui " + std::string(CROWD_SOURCE_DIR) +
                        "/scenarios/club_fair.json --size 1600x900 --paused --script " + file.string());
    INFO(r.out);
    REQUIRE(r.code == 0);
    CHECK(server.requests() > 0);
    CHECK(server.authorizations() == std::vector<std::string>{"Bearer " + key});
    CHECK(r.out.find("TYPEDSECRET") == std::string::npos);
    int records = 0;
    for (const auto& e : fs::recursive_directory_iterator(dir))
        if (e.is_regular_file() && e.path() != file) { // the script itself types the key
            std::ifstream in(e.path(), std::ios::binary);
            const std::string body((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
            CHECK_MESSAGE(body.find("TYPEDSECRET") == std::string::npos, e.path().string());
            records += e.path().filename() == "llm.jsonl";
        }
    CHECK(records == 1);
    fs::remove_all(dir);
}

TEST_CASE("under Xvfb: a click on an agent in the viewport selects it") {
    REQUIRE_MESSAGE(shell("command -v xvfb-run").code == 0, "xvfb-run is missing: install xvfb (tools/setup.sh does)");
    const fs::path dir = tempDir("pick");
    // Paused at frame 0: visitor #21 (Aiden) stands at its spawn point (1.2, 7.5), in view
    // once the panels over the hall's west side are closed. `before`: what is done just
    // before the click.
    auto clickAiden = [&](const std::string& before) {
        return scripted(dir, "club_fair.json", "wait 10\nclick menu/windows\nclick windows/conversations\n"
                                               "click menu/windows\nclick windows/metrics\n" + before +
                                               "click-world 1.2 7.5\nwait 10\nquit\n", "--paused");
    };
    for (const char* before : {"", "click menu/view\n"}) {
        // The second: a click on the view that closes an open menu still selects (it was
        // swallowed).
        const Run r = clickAiden(before);
        INFO(before);
        INFO(r.out);
        REQUIRE(r.code == 0);
        CHECK(r.out.find("selected #21 Aiden") != std::string::npos);
    }
    fs::remove_all(dir);
}

TEST_CASE("without a display the app says so and runs the scene headless") {
    const fs::path dir = tempDir("headless");
    const Run r = shell("cd " + dir.string() + " && env -u DISPLAY -u WAYLAND_DISPLAY " + std::string(CROWDSIM_EXE));
    INFO(r.out);
    CHECK(r.code == 0);
    CHECK(r.out.find("no display") != std::string::npos);
    CHECK(r.out.find("headless") != std::string::npos);
    // Into a run folder of its own (out/gui-club_fair-<date>-<time>), named on the last line,
    // so a second start never meets the first one's results.
    int folders = 0;
    for (const auto& e : fs::directory_iterator(dir / "out")) {
        CHECK(e.path().filename().string().rfind("gui-club_fair-", 0) == 0);
        CHECK(fs::exists(e.path() / "summary.json"));
        CHECK(r.out.find("output: " + fs::canonical(e.path()).string() + "/") != std::string::npos);
        ++folders;
    }
    CHECK(folders == 1);
    fs::remove_all(dir);
}

TEST_CASE("under Xvfb: the editor places an agent, edits a friendship, saves and reloads") {
    const fs::path dir = tempDir("editor");
    const fs::path saved = dir / "edited fair.json";
    const std::string script = std::string(crowd::test::kClearView) + R"(click menu/editor
click editor/people
click tool/agent
click-world 18 9
wait 3
click menu/editor
click editor/relations
click relations/filter
type 1
wait 3
drag 800 589 800 150
wait 3
click relations/cell 51 1
wait 3
click menu/file
click file/save as
click file/path
key ctrl+a
type )" + saved.string() + R"(
click file/confirm save
wait 3
click menu/file
click file/open
click file/path
key ctrl+a
type )" + saved.string() + R"(
click file/confirm open
wait 10
screenshot )" + (dir / "shot.png").string() + R"(
quit
)";
    const Run r = scripted(dir, "club_fair.json", script, "--paused");
    INFO(r.out);
    REQUIRE(r.code == 0);
    // The reopened file is the document at exit, with nothing unsaved.
    CHECK(r.out.find("scene " + saved.string() + ": 51 agents, saved") != std::string::npos);
    CHECK(r.out.find("screenshot") != std::string::npos);
    crowd::sim::ScenarioLoad load = crowd::sim::loadScenarioFile(saved.string());
    REQUIRE(load.ok);
    const crowd::sim::Scenario& sc = load.scenario;
    REQUIRE(sc.agents.size() == 51);
    const crowd::sim::AgentDef& added = sc.agents.back();
    CHECK(added.id == 51);
    // Placed where the click landed on the floor (to a few centimetres).
    CHECK(std::abs(added.position.x - 18.0f) < 0.1f);
    CHECK(std::abs(added.position.y - 9.0f) < 0.1f);
    // The friendship is directed: 51 -> 1 only.
    REQUIRE(added.friends.size() == 1);
    CHECK(sc.agents[added.friends[0]].id == 1);
    for (int f : sc.agents[0].friends) CHECK(sc.agents[f].id != 51);
    // The glTF environment still loads from the new folder, and the file is in the recent list.
    CHECK(sc.envMesh);
    std::ifstream recent(dir / ".config" / "crowdsim" / "recent.txt");
    std::string first;
    std::getline(recent, first);
    CHECK(first == saved.string());
    fs::remove_all(dir);
}

// Paused at start, so the clicks land at frame 0 however slow the machine draws; the run
// then plays to frame 150 and the session ends long before the scheduled fall at 799.
TEST_CASE("under Xvfb: the museum's painting falls when injected from the events panel, before its frame") {
    const fs::path dir = tempDir("inject");
    const std::string script = std::string(crowd::test::kClearView) + R"(click menu/editor
click editor/events
wait 5
click events/marker 0
click events/inject
wait 5
click run/play
wait-sim 150
quit
)";
    const Run r = scripted(dir, "museum.json", script, "--paused");
    INFO(r.out);
    REQUIRE(r.code == 0);
    // Frame 799 is not reached: the only fired event is the injected one.
    CHECK(r.out.find("1 scenario events (1 injected)") != std::string::npos);
    fs::remove_all(dir);
}

// Every run in the app is a run folder with its interventions; `crowdsim replay` simulates
// it again bit for bit (lockstep): here with an event injected by hand mid-run.
TEST_CASE("under Xvfb: a run in the app, with an injected event, is recorded and replays identically") {
    const fs::path dir = tempDir("record");
    const fs::path out = dir / "run";
    const std::string script = std::string(crowd::test::kClearView) + R"(wait-sim 120
click menu/editor
click editor/events
wait 5
click events/marker 0
click events/inject
wait-sim 400
quit
)";
    Run r = scripted(dir, "museum.json", script, "--out " + out.string());
    INFO(r.out);
    REQUIRE(r.code == 0);
    CHECK(r.out.find("run recorded in " + out.string()) != std::string::npos);
    for (const char* f : {"scenario.json", "run.json", "trajectories.csv", "metrics.csv", "events.jsonl",
                          "interventions.jsonl", "summary.json"})
        CHECK_MESSAGE(fs::exists(out / f), f);
    std::ifstream in(out / "interventions.jsonl");
    std::string line, all;
    while (std::getline(in, line)) all += line + "\n";
    CHECK(all.find("\"kind\":\"inject\"") != std::string::npos);
    r = shell(std::string(CROWDSIM_EXE) + " replay " + out.string());
    INFO(r.out);
    CHECK(r.code == 0);
    CHECK(r.out.find("replay: trajectories identical") != std::string::npos);
    fs::remove_all(dir);
}

// A recorded run played back in the app without simulating: the timeline jumps to the
// painting's fall and steps on, the scene shows what the record says, the live run behind
// it stays where it was.
TEST_CASE("under Xvfb: a recorded run is played back from its folder, scrubbed to its event and stepped") {
    const fs::path dir = tempDir("playback");
    const fs::path rec = recordMuseum(dir);
    Run r;
    const std::string script = R"(wait 5
click playback/markers
wait 2
click playback/next
click playback/next
wait 2
screenshot )" + (dir / "playback.png").string() + R"(
quit
)";
    r = scripted(dir, "museum.json", script, "--paused --play " + rec.string() + " --out " + (dir / "live").string());
    INFO(r.out);
    REQUIRE(r.code == 0);
    // The marker of the fall (frame 799: the painting, the surroundings and an announcement)
    // shows from frame 800; two steps on: 802.
    CHECK(r.out.find("playback of " + rec.string() + " at frame 802 of 0-1200") != std::string::npos);
    CHECK(r.out.find("3 scenario events, 1 objects changed") != std::string::npos);
    // Nothing was simulated behind it: the live run is still at its first frame.
    CHECK(r.out.find("run at frame 0:") != std::string::npos);
    CHECK(fs::file_size(dir / "playback.png") > 0);
    // A folder that is not a run is named in the status line and the live run is shown.
    r = scripted(dir, "museum.json", "wait 5\nquit\n", "--paused --play " + (dir / "nothing").string() +
                                                          " --out " + (dir / "live2").string());
    INFO(r.out);
    CHECK(r.code == 0);
    CHECK(r.out.find("playback of") == std::string::npos);
    fs::remove_all(dir);
}

// "Continue from here": a live run from the played-back frame, the record simulated again up
// to it; its own run folder says so, and replay simulates both parts bit for bit.
TEST_CASE("under Xvfb: a played-back run continues live from the shown frame and replays identically") {
    const fs::path dir = tempDir("continue");
    const fs::path rec = recordMuseum(dir);
    Run r;
    const std::string script = R"(wait 5
click playback/markers
wait 2
click playback/continue
wait 5
click run/play
wait-sim 1000
quit
)";
    const fs::path live = dir / "live";
    r = scripted(dir, "museum.json", script, "--paused --play " + rec.string() + " --out " + live.string());
    INFO(r.out);
    REQUIRE(r.code == 0);
    const fs::path continued = dir / "live-from-800";
    REQUIRE(fs::exists(continued / "run.json"));
    const nlohmann::json start = nlohmann::json::parse(crowd::test::readAll(continued / "run.json"));
    CHECK(start["continued_from"]["frame"] == 800);
    // The continued run's rows start at the frame it continued from, and match the record
    // there: the same world.
    const std::string recorded = crowd::test::readAll(rec / "trajectories.csv"), ours = crowd::test::readAll(continued / "trajectories.csv");
    const std::string row800 = "\n800,16.000,";
    REQUIRE(recorded.find(row800) != std::string::npos);
    REQUIRE(ours.find(row800) != std::string::npos);
    CHECK(recorded.substr(recorded.find(row800), 2000) == ours.substr(ours.find(row800), 2000));
    r = shell(std::string(CROWDSIM_EXE) + " replay " + continued.string());
    INFO(r.out);
    CHECK(r.code == 0);
    CHECK(r.out.find("replay: trajectories identical") != std::string::npos);
    fs::remove_all(dir);
}

// View > colour by: MBTI types and who knows a fact, each with its legend (the exit report
// prints the legend's colour lines).
TEST_CASE("under Xvfb: the view colours agents by who knows a fact, then by MBTI type, with a legend") {
    const fs::path dir = tempDir("colours");
    Run r = scripted(dir, "club_fair.json", R"(wait 5
click menu/view
click view/colour by who knows
click view/knows free_tshirts
wait 3
quit
)", "--paused");
    INFO(r.out);
    REQUIRE(r.code == 0);
    // Seven staff know the secret at the start.
    CHECK(r.out.find("colours: knows \"free_tshirts\" (7); does not (43)") != std::string::npos);
    r = scripted(dir, "club_fair.json", "wait 5\nclick menu/view\nclick view/colour by MBTI type\nwait 3\nquit\n", "--paused --select 3");
    INFO(r.out);
    REQUIRE(r.code == 0);
    const size_t at = r.out.find("colours: ");
    REQUIRE(at != std::string::npos);
    const std::string legend = r.out.substr(at, r.out.find('\n', at) - at);
    // Every type present with its count; the counts add up to the 50 agents.
    int total = 0;
    for (size_t p = legend.find(" ("); p != std::string::npos; p = legend.find(" (", p + 1)) total += std::stoi(legend.substr(p + 2));
    CHECK(total == 50);
    CHECK(legend.find("ISTP (") != std::string::npos);
    // Help: both windows open from the menu (a script click on a missing item fails the run).
    r = scripted(dir, "club_fair.json", "wait 5\nclick menu/help\nclick help/getting started\nwait 2\nclick menu/help\n"
                                        "click help/keyboard and mouse\nwait 2\nquit\n", "--paused");
    INFO(r.out);
    CHECK(r.code == 0);
    fs::remove_all(dir);
}

} // TEST_SUITE
