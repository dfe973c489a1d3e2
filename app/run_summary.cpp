#include "app/run_summary.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "sim/world/world.h"

namespace crowd::app {

namespace fs = std::filesystem;
using namespace crowd::sim;
using Json = nlohmann::ordered_json;

void addWorldFigures(Json& summary, const World& world) {
    const Scenario& sc = world.scenario();
    const SimState& s = world.state();
    int arrived = 0, active = 0;
    for (size_t i = 0; i < s.size(); ++i) {
        active += s.active[i];
        arrived += s.active[i] && s.arrived[i];
    }
    summary["overlaps_deeper_than_5cm"] = s.counters.overlapEvents;
    summary["max_overlap_m"] = s.counters.maxOverlap;
    summary["stuck_agents"] = world.stuckNow();
    summary["stuck_episodes"] = s.counters.stuckEpisodes;
    summary["waiting_agents"] = world.waitingNow();
    summary["waiting_episodes"] = s.counters.waitingEpisodes;
    summary["unreachable_goals"] = s.counters.unreachableGoals;
    summary["arrived_agents"] = arrived;
    summary["active_agents"] = active;
    summary["exited_agents"] = s.counters.exited;
    summary["replans"] = s.counters.replans;
    summary["stray_replans"] = s.counters.strayReplans;
    summary["path_failures"] = s.counters.pathFailures;
    summary["numeric_resets"] = s.counters.numericResets;
    summary["dialogs"] = s.counters.dialogs;
    summary["decisions"] = s.counters.decisions;
    summary["mind_failures"] = s.counters.mindFailures;
    summary["view_failures"] = s.counters.viewFailures;
    Json knowledge = Json::object();
    for (size_t f = 0; f < sc.facts.size(); ++f) {
        int c = 0;
        for (const auto& k : s.knows) c += std::binary_search(k.begin(), k.end(), int(f));
        knowledge[sc.facts[f].key] = c;
    }
    summary["fact_knowers"] = knowledge;
    // Provenance tree of each fact: who knew it at the start (the roots) and every telling
    // (an edge from teller to listener, at a frame), in the order they happened.
    Json provenance = Json::object();
    for (size_t f = 0; f < sc.facts.size(); ++f) {
        Json roots = Json::array(), told = Json::array();
        for (int a : sc.facts[f].knowers) roots.push_back(sc.agents[size_t(a)].id);
        for (const auto& t : s.factLog)
            if (t.fact == int(f))
                told.push_back({{"from", sc.agents[size_t(t.from)].id}, {"to", sc.agents[size_t(t.to)].id}, {"frame", t.frame}});
        provenance[sc.facts[f].key] = {{"known_at_start", roots}, {"told", told}};
    }
    summary["fact_provenance"] = provenance;
    // Agents entering over time (sources), when the scene has any.
    if (std::any_of(sc.agents.begin(), sc.agents.end(), [](const AgentDef& a) { return a.enterFrame >= 0; })) {
        int waiting = 0;
        for (uint8_t w : s.waitingEntry) waiting += w;
        summary["entered_agents"] = s.counters.entered;
        summary["waiting_to_enter"] = waiting;
        summary["entry_delay_frames"] = s.counters.entryDelays;
    }
    // Measurement lines and areas, when the scene has any: crossings over the run per
    // direction; each area's mean and highest density per frame and mean speed inside.
    const Measurements& ms = s.measurements;
    if (!sc.measurementLines.empty()) {
        Json lines = Json::object();
        for (size_t l = 0; l < sc.measurementLines.size(); ++l) {
            const bool has = l < ms.forwardTotal.size();
            lines[sc.measurementLines[l].name] = {{"+", has ? ms.forwardTotal[l] : 0},
                                                  {"-", has ? ms.backwardTotal[l] : 0}};
        }
        summary["measurement_lines"] = lines;
    }
    if (!sc.measurementAreas.empty()) {
        Json areas = Json::object();
        for (size_t a = 0; a < sc.measurementAreas.size(); ++a) {
            const bool has = a < ms.densitySum.size() && ms.frames > 0;
            areas[sc.measurementAreas[a].name] = {
                {"mean_density_per_m2", has ? ms.densitySum[a] / double(ms.frames) : 0.0},
                {"max_density_per_m2", has ? ms.densityMax[a] : 0.0f},
                {"mean_speed_mps", has && ms.agentFrames[a] ? ms.speedSum[a] / double(ms.agentFrames[a]) : 0.0}};
        }
        summary["measurement_areas"] = areas;
    }
    summary["navmesh_build_ms"] = world.navMesh().info().buildMs;
    summary["navmesh_polygons"] = world.navMesh().info().polygons;
    char hash[32];
    std::snprintf(hash, sizeof hash, "%016llx", (unsigned long long)world.hash());
    summary["state_hash"] = hash;
    Json times;
    for (int k = 0; k < SystemTimes::Count; ++k) times[SystemTimes::name(k)] = world.times().total[k];
    summary["system_ms"] = times;
}

bool writeSummary(const std::string& folder, const Json& summary, std::string* error) {
    const fs::path dir(folder), tmp = dir / "summary.json.tmp", final = dir / "summary.json";
    std::error_code ignored;
    std::FILE* out = std::fopen(tmp.c_str(), "wb");
    if (!out) return *error = final.string() + ": " + std::strerror(errno), false;
    const std::string text = summary.dump(2) + "\n";
    // The write, the flush at close and the rename each may fail (a full disk shows at
    // close): any failure leaves neither file.
    bool ok = std::fwrite(text.data(), 1, text.size(), out) == text.size();
    int cause = ok ? 0 : errno;
    if (std::fclose(out) != 0 && ok) ok = false, cause = errno;
    if (!ok) {
        fs::remove(tmp, ignored);
        return *error = final.string() + ": " + std::strerror(cause ? cause : EIO), false;
    }
    std::error_code ec;
    fs::rename(tmp, final, ec);
    if (ec) {
        fs::remove(tmp, ignored);
        return *error = final.string() + ": " + ec.message(), false;
    }
    return true;
}

namespace {
// Files only a run writes: a folder with any of them holds a run (finished or not).
constexpr const char* kRunFiles[] = {"summary.json", "scenario.json", "trajectories.csv",
                                     "metrics.csv", "events.jsonl", "llm.jsonl"};

bool holdsRun(const fs::path& dir) {
    std::error_code ec;
    for (const char* f : kRunFiles)
        if (fs::exists(dir / f, ec)) return true;
    return false;
}
} // namespace

bool checkOutputFolder(const std::string& folder, bool force, std::string* error) {
    if (folder.empty()) return *error = "--out needs a folder name", false;
    const fs::path dir(folder);
    std::error_code ec;
    if (!fs::exists(dir, ec)) return true;
    if (!fs::is_directory(dir, ec)) return *error = folder + " exists and is not a folder; choose another --out", false;
    // Empty, or only the log a sweep redirects the run's output to (DIR/run-NNNN/run.log).
    bool onlyLog = true;
    for (const auto& e : fs::directory_iterator(dir, ec))
        if (e.path().filename() != "run.log") onlyLog = false;
    if (!ec && onlyLog) return true;
    if (!holdsRun(dir))
        return *error = folder + " is not empty and holds no run; choose a new or empty folder with --out", false;
    // --force removes the folder: never the working folder or a folder above it.
    const fs::path here = fs::weakly_canonical(fs::current_path(ec), ec);
    const fs::path target = fs::weakly_canonical(dir, ec);
    const auto mismatch = std::mismatch(target.begin(), target.end(), here.begin(), here.end());
    if (mismatch.first == target.end())
        return *error = folder + " is the working folder or holds it; choose another --out", false;
    if (!force)
        return *error = folder + " holds a previous run (" +
                        std::string(fs::exists(dir / "summary.json", ec) ? "finished" : "unfinished") +
                        "); --force replaces it, or choose another --out", false;
    return true;
}

bool prepareOutputFolder(const std::string& folder, bool force, std::string* error) {
    const fs::path dir(folder);
    std::error_code ec;
    if (force && fs::exists(dir, ec) && holdsRun(dir)) {
        // summary.json first: a folder left half-cleared by a file that cannot be removed
        // must not claim a finished run. Then the rest, deepest first, so the message
        // names the file that stayed.
        auto cannot = [&](const fs::path& p) {
            return *error = "cannot remove the previous run in " + folder + ": " + p.string() + ": " + ec.message(), false;
        };
        if (fs::remove(dir / "summary.json", ec), ec) return cannot(dir / "summary.json");
        std::vector<fs::path> entries;
        for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
             it.increment(ec))
            entries.push_back(it->path());
        if (ec) return cannot(dir);
        std::sort(entries.begin(), entries.end(), [](const fs::path& a, const fs::path& b) {
            return std::distance(a.begin(), a.end()) > std::distance(b.begin(), b.end());
        });
        for (const fs::path& p : entries)
            if (fs::remove(p, ec), ec) return cannot(p);
    }
    fs::create_directories(dir, ec);
    if (ec) return *error = "cannot create output folder '" + folder + "': " + ec.message(), false;
    return true;
}

bool writeScenarioCopy(const Scenario& sc, const std::string& path, std::string* error) {
    Scenario copy = sc;
    std::error_code ec;
    if (!copy.environmentGltf.empty())
        copy.environmentGltf = fs::relative(fs::absolute(fs::path(sc.sourcePath).parent_path() / sc.environmentGltf),
                                            fs::absolute(fs::path(path).parent_path()), ec)
                                   .generic_string();
    std::ofstream out(path);
    out << scenarioToJson(copy);
    if (!out) return *error = "failed writing " + path, false;
    return true;
}

} // namespace crowd::app
