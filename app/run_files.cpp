#include "app/run_files.h"

#include <cerrno>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <utility>

#include "app/csv.h"
#include "sim/world/snapshot.h"
#include "sim/world/world.h"

namespace crowd::app {

namespace fs = std::filesystem;
using namespace crowd::sim;

namespace {

std::string failure(const char* what, const std::string& path, int err) {
    std::string e = what;
    e.append(" ").append(path).append(": ").append(std::strerror(err));
    return e;
}

/// printf onto the end of `out`, however long the result (no fixed buffer cuts it).
[[gnu::format(printf, 2, 3)]] void appendf(std::string& out, const char* format, ...) {
    char small[256];
    va_list args, again;
    va_start(args, format);
    va_copy(again, args);
    const int n = std::vsnprintf(small, sizeof small, format, args);
    va_end(args);
    if (n > 0 && size_t(n) < sizeof small) {
        out.append(small, size_t(n));
    } else if (n > 0) {
        const size_t at = out.size();
        out.resize(at + size_t(n) + 1);
        std::vsnprintf(out.data() + at, size_t(n) + 1, format, again);
        out.resize(at + size_t(n));
    }
    va_end(again);
}

} // namespace

/// An output file; stdio rather than iostreams so that a failed write leaves its errno.
struct RunFiles::File {
    std::string path;
    std::FILE* f = nullptr;
    /// Opens `p` for writing; null with `error` naming it.
    static std::unique_ptr<File> open(const fs::path& p, std::string* error) {
        auto file = std::make_unique<File>();
        file->path = p.string();
        file->f = std::fopen(file->path.c_str(), "wb");
        if (!file->f) {
            *error = failure("cannot write", file->path, errno);
            return nullptr;
        }
        return file;
    }
    /// Closes it (fclose flushes what is buffered: a full disk shows here at the latest);
    /// false with `error` naming it when that or an earlier write failed.
    bool close(std::string* error) {
        if (!f) return true;
        const bool ok = std::ferror(f) == 0;
        const int err = errno;
        if (std::fclose(std::exchange(f, nullptr)) != 0 || !ok) {
            if (error->empty()) *error = failure("failed writing", path, ok ? errno : err);
            return false;
        }
        return true;
    }
    ~File() {
        if (f) std::fclose(f);
    }
};

RunFiles::RunFiles() = default;
RunFiles::~RunFiles() { close(); }

bool RunFiles::write(File& file, const std::string& text) {
    if (!mError.empty()) return false;
    if (!file.f || std::fwrite(text.data(), 1, text.size(), file.f) != text.size()) {
        mError = failure("failed writing", file.path, errno);
        return false;
    }
    return true;
}

std::unique_ptr<RunFiles> RunFiles::open(const std::string& folder, const Scenario& sc,
                                         const Options& options, std::string* error) {
    std::error_code ec;
    fs::create_directories(folder, ec);
    if (ec) {
        *error = "cannot create output folder '" + folder + "': " + ec.message();
        return nullptr;
    }
    const fs::path dir(folder);
    std::unique_ptr<RunFiles> files(new RunFiles());
    files->mFolder = folder;
    files->mOptions = options;
    {
        // The copy's glTF path is relative to the copy, so the run folder's scenario.json loads.
        Scenario copy = sc;
        if (!copy.environmentGltf.empty())
            copy.environmentGltf =
                fs::relative(fs::absolute(fs::path(sc.sourcePath).parent_path() / sc.environmentGltf),
                             fs::absolute(dir), ec)
                    .generic_string();
        std::unique_ptr<File> out = File::open(dir / "scenario.json", error);
        if (!out) return nullptr;
        files->write(*out, scenarioToJson(copy));
        if (!out->close(&files->mError)) {
            *error = files->mError;
            return nullptr;
        }
    }
    if (!(files->mTrajectories = File::open(dir / "trajectories.csv", error)) ||
        !(files->mMetrics = File::open(dir / "metrics.csv", error)) ||
        !(files->mEvents = File::open(dir / "events.jsonl", error)))
        return nullptr;

    for (const Fact& f : sc.facts) files->mFactKeys.push_back(f.key);
    for (const Location& l : sc.locations) files->mLocationNames.push_back(l.name);
    std::string header = "frame,time,active,arrived,mobile,moving,mean_speed,stuck,overlaps_over_5cm,dialogs,"
                         "walking_groups,largest_walking_group";
    std::string column;
    for (const std::string& key : files->mFactKeys) {
        column.assign("knows_").append(key);
        appendCsvField(header += ',', column);
    }
    for (const std::string& name : files->mLocationNames) {
        column.assign("at_").append(name);
        appendCsvField(header += ',', column);
    }
    header += '\n';
    if (!files->write(*files->mTrajectories, "frame,time,agent,x,y,vx,vy,goal\n") ||
        !files->write(*files->mMetrics, header)) {
        *error = files->mError;
        return nullptr;
    }
    return files;
}

bool RunFiles::writeFrame(const World& world) {
    if (!mError.empty()) return false;
    const Scenario& sc = world.scenario();
    const SimState& s = world.state();
    if (mMappedFor != world.scenarioPtr()) {
        // A new scenario (an edit of the running world): find each column's fact and
        // location again by key and name.
        mMappedFor = world.scenarioPtr();
        mFactColumn.clear();
        for (const std::string& key : mFactKeys) mFactColumn.push_back(sc.findFact(key));
        mLocationColumn.clear();
        for (const std::string& name : mLocationNames) mLocationColumn.push_back(sc.findLocation(name));
    }
    const double dt = 1.0 / sc.params.fps;
    const double t = double(s.frame) * dt;
    int active = 0, arrived = 0, mobile = 0, moving = 0;
    double frameSpeed = 0; // summed over the active mobile agents, standing ones included
    mBuffer.clear();
    for (size_t i = 0; i < s.size(); ++i) {
        if (!s.active[i]) continue;
        ++active;
        arrived += s.arrived[i];
        if (sc.agents[i].mobile) {
            ++mobile;
            const double speed = std::sqrt(double(s.vel[i].x) * s.vel[i].x + double(s.vel[i].y) * s.vel[i].y);
            frameSpeed += speed;
            moving += speed > kMovingSpeed;
        }
        if (s.frame % mOptions.every != 0) continue;
        const int g = s.goal[i];
        appendf(mBuffer, "%lld,%.3f,%d,%.4f,%.4f,%.4f,%.4f,", (long long)s.frame, t, sc.agents[i].id,
                s.pos[i].x, s.pos[i].y, s.vel[i].x, s.vel[i].y);
        if (g >= 0) appendCsvField(mBuffer, sc.locations[size_t(g)].name);
        mBuffer += '\n';
    }
    if (!write(*mTrajectories, mBuffer)) return false;
    mBuffer.clear();
    appendf(mBuffer, "%lld,%.3f,%d,%d,%d,%d,%.4f,%d,%lld,%lld", (long long)s.frame, t, active, arrived,
            mobile, moving, mobile ? frameSpeed / mobile : 0.0, world.stuckNow(),
            (long long)s.counters.overlapEvents, (long long)s.counters.dialogs);
    const MetricSample m = sampleMetrics(world);
    mBuffer.append(",").append(std::to_string(m.walkingGroups));
    mBuffer.append(",").append(std::to_string(m.largestGroup));
    for (int f : mFactColumn) {
        mBuffer += ',';
        if (f >= 0) mBuffer += std::to_string(m.factKnowers[size_t(f)]);
    }
    for (int l : mLocationColumn) {
        mBuffer += ',';
        if (l >= 0) mBuffer += std::to_string(m.atLocation[size_t(l)]);
    }
    mBuffer += '\n';
    mSpeedSum += frameSpeed;
    mSpeedCount += mobile;
    return write(*mMetrics, mBuffer);
}

bool RunFiles::writeEvents(const std::vector<WorldEvent>& events) {
    mBuffer.clear();
    for (const WorldEvent& e : events) mBuffer.append(eventJsonLine(e)).append("\n");
    return write(*mEvents, mBuffer);
}

bool RunFiles::flush() {
    for (File* file : {mTrajectories.get(), mMetrics.get(), mEvents.get()})
        if (mError.empty() && file && file->f && std::fflush(file->f) != 0)
            mError = failure("failed writing", file->path, errno);
    return mError.empty();
}

bool RunFiles::close() {
    for (File* file : {mTrajectories.get(), mMetrics.get(), mEvents.get()})
        if (file) file->close(&mError);
    return mError.empty();
}

} // namespace crowd::app
