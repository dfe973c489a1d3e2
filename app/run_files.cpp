#include "app/run_files.h"

#include <atomic>
#include <cerrno>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <limits>
#include <mutex>
#include <thread>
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

/// Frames and events copied from the world, not yet formatted: what the stepping thread
/// hands the writer.
struct RunFiles::Batch {
    struct Row {
        int agent, goal; ///< Agent id; goal location index in the frame's scenario, -1 none.
        float x, y, vx, vy;
    };
    struct Frame {
        int64_t frame;
        double time, meanSpeed;
        bool rows;                  ///< Whether the frame has trajectory rows.
        size_t rowBegin, rowEnd;    ///< Its rows in `rows`.
        size_t valueBegin, valueEnd; ///< Its metrics integers in `values`.
        size_t realBegin, realEnd;   ///< Its measurement areas' figures in `reals`.
        std::shared_ptr<const Scenario> scenario; ///< For the goals' names.
    };
    /// metrics.csv's integer columns after mean_speed; kEmpty for a fact or place now gone.
    static constexpr long long kEmpty = std::numeric_limits<long long>::min();
    std::vector<Frame> frames;
    std::vector<Row> rows;
    std::vector<long long> values;
    std::vector<double> reals; ///< Per area density and speed; NaN for an area now gone.
    std::vector<WorldEvent> events;
    bool flush = false; ///< Whether the writer hands everything to the system after it.
    bool empty() const { return frames.empty() && events.empty() && !flush; }
};

/// The writer thread: takes batches in order, formats them, writes them.
class RunFiles::Writer {
public:
    explicit Writer(RunFiles& files) : mFiles(files), mThread([this] { loop(); }) {}
    ~Writer() {
        {
            std::lock_guard<std::mutex> lock(mutex);
            mStop = true;
        }
        mWork.notify_one();
        mThread.join(); // after it wrote every batch queued
    }
    void push(std::unique_ptr<Batch> batch) {
        std::unique_lock<std::mutex> lock(mutex);
        mSpace.wait(lock, [&] { return mQueue.size() < size_t(kQueuedBatches); });
        mQueue.push_back(std::move(batch));
        ++mPushed;
        lock.unlock();
        mWork.notify_one();
    }
    /// Waits until every batch pushed so far was written.
    void drain() {
        std::unique_lock<std::mutex> lock(mutex);
        const uint64_t target = mPushed;
        mIdle.wait(lock, [&] { return mDone >= target; });
    }
    /// Set once a write failed; the message is RunFiles::mError, guarded by `mutex`.
    std::atomic<bool> failed{false};
    std::mutex mutex;

private:
    void loop() {
        std::string text;
        for (;;) {
            std::unique_lock<std::mutex> lock(mutex);
            mWork.wait(lock, [&] { return mStop || !mQueue.empty(); });
            if (mQueue.empty()) return;
            std::unique_ptr<Batch> batch = std::move(mQueue.front());
            mQueue.pop_front();
            lock.unlock();
            mSpace.notify_one();
            mFiles.writeBatch(*batch, text);
            lock.lock();
            ++mDone;
            lock.unlock();
            mIdle.notify_all();
        }
    }

    RunFiles& mFiles;
    std::condition_variable mWork, mSpace, mIdle;
    std::deque<std::unique_ptr<Batch>> mQueue;
    uint64_t mPushed = 0, mDone = 0;
    bool mStop = false;
    std::thread mThread; // last: it starts with every other member built
};

RunFiles::RunFiles() = default;
RunFiles::~RunFiles() { close(); }

bool RunFiles::write(File& file, const std::string& text) {
    if (failed()) return false;
    if (!file.f || std::fwrite(text.data(), 1, text.size(), file.f) != text.size()) {
        setError(failure("failed writing", file.path, errno));
        return false;
    }
    return true;
}

void RunFiles::setError(std::string what) {
    if (!mWriter) {
        if (mError.empty()) mError = std::move(what);
        return;
    }
    std::lock_guard<std::mutex> lock(mWriter->mutex);
    if (mError.empty()) mError = std::move(what);
    mWriter->failed = true;
}

bool RunFiles::failed() const { return mWriter ? mWriter->failed.load() : !mError.empty(); }

std::string RunFiles::error() const {
    if (!mWriter) return mError;
    std::lock_guard<std::mutex> lock(mWriter->mutex);
    return mError;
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
    std::string header = "frame,time,active,arrived,mobile,moving,mean_speed,stuck,waiting,overlaps_over_5cm,dialogs,"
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
    for (const MeasurementLine& l : sc.measurementLines) {
        files->mLineNames.push_back(l.name);
        for (const char* dir : {":+", ":-"}) {
            column.assign("line:").append(l.name).append(dir);
            appendCsvField(header += ',', column);
        }
    }
    for (const MeasurementArea& a : sc.measurementAreas) {
        files->mAreaNames.push_back(a.name);
        for (const char* what : {":density", ":speed"}) {
            column.assign("area:").append(a.name).append(what);
            appendCsvField(header += ',', column);
        }
    }
    header += '\n';
    if (!files->write(*files->mTrajectories, "frame,time,agent,x,y,vx,vy,goal\n") ||
        !files->write(*files->mMetrics, header)) {
        *error = files->mError;
        return nullptr;
    }
    for (File* file : {files->mTrajectories.get(), files->mMetrics.get(), files->mEvents.get()})
        std::setvbuf(file->f, nullptr, _IOFBF, 1 << 16); // the writer's rows come a batch at a time
    files->mBatch = std::make_unique<Batch>();
    files->mWriter = std::make_unique<Writer>(*files);
    return files;
}

bool RunFiles::writeFrame(const World& world) {
    if (failed() || !mWriter) return false;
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
        auto indexOf = [](const auto& list, const std::string& name) {
            for (size_t k = 0; k < list.size(); ++k)
                if (list[k].name == name) return int(k);
            return -1;
        };
        mLineColumn.clear();
        for (const std::string& name : mLineNames) mLineColumn.push_back(indexOf(sc.measurementLines, name));
        mAreaColumn.clear();
        for (const std::string& name : mAreaNames) mAreaColumn.push_back(indexOf(sc.measurementAreas, name));
    }
    Batch& b = *mBatch;
    Batch::Frame fr;
    fr.frame = s.frame;
    fr.time = double(s.frame) * (1.0 / sc.params.fps);
    fr.rows = s.frame % mOptions.every == 0;
    fr.rowBegin = b.rows.size();
    fr.scenario = mMappedFor;
    int active = 0, arrived = 0, mobile = 0, moving = 0;
    double frameSpeed = 0; // summed over the active mobile agents, standing ones included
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
        if (fr.rows) b.rows.push_back({sc.agents[i].id, s.goal[i], s.pos[i].x, s.pos[i].y, s.vel[i].x, s.vel[i].y});
    }
    fr.rowEnd = b.rows.size();
    fr.meanSpeed = mobile ? frameSpeed / mobile : 0.0;
    fr.valueBegin = b.values.size();
    const MetricSample m = sampleMetrics(world);
    for (long long v : {(long long)active, (long long)arrived, (long long)mobile, (long long)moving,
                        (long long)world.stuckNow(), (long long)world.waitingNow(),
                        (long long)s.counters.overlapEvents,
                        (long long)s.counters.dialogs, (long long)m.walkingGroups, (long long)m.largestGroup})
        b.values.push_back(v);
    for (int f : mFactColumn) b.values.push_back(f >= 0 ? m.factKnowers[size_t(f)] : Batch::kEmpty);
    for (int l : mLocationColumn) b.values.push_back(l >= 0 ? m.atLocation[size_t(l)] : Batch::kEmpty);
    const Measurements& ms = s.measurements;
    for (int l : mLineColumn) {
        const bool has = l >= 0 && size_t(l) < ms.forward.size();
        b.values.push_back(has ? ms.forward[size_t(l)] : Batch::kEmpty);
        b.values.push_back(has ? ms.backward[size_t(l)] : Batch::kEmpty);
    }
    fr.valueEnd = b.values.size();
    fr.realBegin = b.reals.size();
    for (int a : mAreaColumn) {
        const bool has = a >= 0 && size_t(a) < ms.density.size();
        b.reals.push_back(has ? double(ms.density[size_t(a)]) : std::nan(""));
        b.reals.push_back(has ? double(ms.speed[size_t(a)]) : std::nan(""));
    }
    fr.realEnd = b.reals.size();
    b.frames.push_back(std::move(fr));
    mSpeedSum += frameSpeed;
    mSpeedCount += mobile;
    if (b.frames.size() >= size_t(kBatchFrames)) handOver();
    return !failed();
}

bool RunFiles::writeEvents(const std::vector<WorldEvent>& events) {
    if (failed() || !mWriter) return false;
    mBatch->events.insert(mBatch->events.end(), events.begin(), events.end());
    return true;
}

void RunFiles::handOver() {
    if (mBatch->empty()) return;
    mWriter->push(std::exchange(mBatch, std::make_unique<Batch>()));
}

void RunFiles::writeBatch(const Batch& b, std::string& text) {
    // The same text the rows had when the stepping thread wrote them with printf's "%.4f".
    // Both tables start a frame's rows with "frame,time".
    auto frameAndTime = [](std::string& out, const Batch::Frame& fr) {
        appendInt(out, (long long)fr.frame);
        out += ',';
        appendFixed(out, fr.time, 3);
    };
    text.clear();
    std::string frameTime;
    for (const Batch::Frame& fr : b.frames) {
        frameTime.clear();
        frameAndTime(frameTime, fr);
        frameTime += ',';
        for (size_t r = fr.rowBegin; r < fr.rowEnd; ++r) {
            const Batch::Row& row = b.rows[r];
            text.append(frameTime);
            appendInt(text, row.agent);
            for (float v : {row.x, row.y, row.vx, row.vy}) {
                text += ',';
                appendFixed4(text, v);
            }
            text += ',';
            if (row.goal >= 0) appendCsvField(text, fr.scenario->locations[size_t(row.goal)].name);
            text += '\n';
        }
    }
    if (!write(*mTrajectories, text)) return;
    text.clear();
    for (const Batch::Frame& fr : b.frames) {
        frameAndTime(text, fr);
        size_t v = fr.valueBegin;
        for (int k = 0; k < 4; ++k) { // active, arrived, mobile, moving
            text += ',';
            appendInt(text, b.values[v++]);
        }
        text += ',';
        appendFixed(text, fr.meanSpeed, 4);
        for (; v < fr.valueEnd; ++v) {
            text += ',';
            if (b.values[v] != Batch::kEmpty) appendInt(text, b.values[v]);
        }
        for (size_t r = fr.realBegin; r < fr.realEnd; ++r) {
            text += ',';
            if (!std::isnan(b.reals[r])) appendFixed(text, b.reals[r], 4);
        }
        text += '\n';
    }
    if (!write(*mMetrics, text)) return;
    text.clear();
    for (const WorldEvent& e : b.events) text.append(eventJsonLine(e)).append("\n");
    if (!write(*mEvents, text)) return;
    if (b.flush)
        for (File* file : {mTrajectories.get(), mMetrics.get(), mEvents.get()})
            if (std::fflush(file->f) != 0) return setError(failure("failed writing", file->path, errno));
}

bool RunFiles::flush() {
    if (!mWriter) return mError.empty();
    mBatch->flush = true;
    handOver();
    mWriter->drain();
    return !failed();
}

bool RunFiles::close() {
    if (mWriter) {
        handOver();
        mWriter.reset(); // joins the writer after its last batch: one thread from here on
    }
    for (File* file : {mTrajectories.get(), mMetrics.get(), mEvents.get()})
        if (file) file->close(&mError);
    return mError.empty();
}

} // namespace crowd::app
