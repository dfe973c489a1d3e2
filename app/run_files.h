// The files a run writes into its folder (DESIGN §13): scenario.json, trajectories.csv,
// metrics.csv and events.jsonl. `crowdsim run` writes them through this class and so can
// any other driver of a World (the desktop app): nothing here touches GL, the UI or a
// terminal. summary.json stays with the driver, which alone knows how the run went.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sim/world/events.h" // sim::WorldEvent is a variant alias: it cannot be forward-declared

namespace crowd::sim {
struct Scenario;
class World;
} // namespace crowd::sim

namespace crowd::app {

/// metrics.csv's `moving` counts the mobile agents faster than this [m/s]: a walker is well
/// above it (1.3 m/s preferred), an agent standing at its goal or waiting in a crowd below.
inline constexpr double kMovingSpeed = 0.1;

/// One run folder's output files, open for writing.
/// Thread rule: one thread at a time, the one that steps the World it reads (writeFrame
/// reads the world's state, which only its owning thread may do while it runs). Behind it,
/// a writer thread of its own formats the rows and writes them: the stepping thread only
/// copies a frame's numbers (a few microseconds), so neither number formatting nor a slow
/// or full disk holds up the simulation. At most kQueuedBatches batches of kBatchFrames
/// frames wait for the writer; past that the stepping thread waits, so nothing is dropped.
class RunFiles {
public:
    struct Options {
        int64_t every = 1; ///< Trajectory rows every N-th frame (metrics: every frame). [Limit: >= 1]
    };

    /// Creates `folder` (and its parents), writes scenario.json (the scenario as run; its
    /// glTF path, relative to Scenario::sourcePath's folder, made relative to `folder`, so
    /// the copy loads again) and opens the other files with their header rows. The
    /// metrics columns are the facts and locations of `sc`, then two per measurement line
    /// (`line:<name>:+`, `line:<name>:-`: crossings this frame) and two per measurement area
    /// (`area:<name>:density` [1/m²], `area:<name>:speed` [m/s]); a later frame of a world whose
    /// scenario was edited fills them by fact key and location name (empty when gone).
    /// Null with `error` naming the folder or file on failure.
    static std::unique_ptr<RunFiles> open(const std::string& folder, const sim::Scenario& sc,
                                          const Options& options, std::string* error);
    ~RunFiles();
    RunFiles(const RunFiles&) = delete;
    RunFiles& operator=(const RunFiles&) = delete;

    /// Appends the world's current frame: its rows of trajectories.csv (on every N-th
    /// frame) and its metrics.csv row. False once a file failed (error() names it).
    bool writeFrame(const sim::World& world);
    /// Appends events as events.jsonl lines (the ones drained from the world this frame).
    bool writeEvents(const std::vector<sim::WorldEvent>& events);
    /// Hands everything written so far to the operating system (a reader sees whole rows).
    bool flush();
    /// Flushes and closes every file; false when any write failed. Idempotent.
    bool close();

    /// The first write error, naming the file ("failed writing DIR/metrics.csv: No space
    /// left on device"); empty while all is well. The writer finds errors a little after
    /// the frame that caused them; flush() and close() wait for it, so after them this is
    /// the whole truth.
    std::string error() const;
    const std::string& folder() const { return mFolder; }
    /// Mean speed over the agent-frames written so far of active mobile agents [m/s]
    /// (0 before any): the run's mean_speed_mps.
    double meanSpeed() const { return mSpeedCount ? mSpeedSum / double(mSpeedCount) : 0.0; }

    static constexpr int kBatchFrames = 32;  ///< Frames handed to the writer at once.
    static constexpr int kQueuedBatches = 8; ///< Batches that may wait for the writer.

private:
    struct File;
    struct Batch;
    class Writer;
    RunFiles();
    bool write(File& file, const std::string& text);
    /// Records the first error (from either thread).
    void setError(std::string what);
    bool failed() const;
    /// Formats and writes a batch (on the writer thread; `text` is its scratch buffer).
    void writeBatch(const Batch& b, std::string& text);
    /// Hands the open batch to the writer (waiting while kQueuedBatches are queued).
    void handOver();

    std::string mFolder;
    std::string mError; ///< Before the writer starts, and the writer's own (see Writer).
    Options mOptions;
    std::unique_ptr<File> mTrajectories, mMetrics, mEvents;
    std::unique_ptr<Batch> mBatch; ///< Frames and events not yet handed over.
    std::unique_ptr<Writer> mWriter;
    std::vector<std::string> mFactKeys, mLocationNames; ///< metrics.csv's columns, in order.
    /// The scenario the column maps below were made for, held so its address stays unique.
    std::shared_ptr<const sim::Scenario> mMappedFor;
    std::vector<int> mFactColumn, mLocationColumn; ///< Column -> its index there, -1 gone.
    /// Measurement lines and areas of metrics.csv's last columns, and their indices in the
    /// frame's scenario (-1 gone).
    std::vector<std::string> mLineNames, mAreaNames;
    std::vector<int> mLineColumn, mAreaColumn;
    double mSpeedSum = 0;  ///< Speeds summed over agent-frames of active mobile agents [m/s].
    int64_t mSpeedCount = 0;
};

} // namespace crowd::app
