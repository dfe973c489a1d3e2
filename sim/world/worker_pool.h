// A fixed set of worker threads for World::parallelFor: started once, woken per call.
// Spawning threads for each of a frame's parallel systems cost more than the work for a
// few thousand agents, and equal contiguous chunks left one thread idle when the other's
// agents had more neighbours. Here the caller and the workers take blocks of agents from
// one counter until none is left, so the faster thread simply does more blocks. Which
// thread computes an agent never changes its result: each block writes only its own
// agents' slots (compute-then-commit), so runs are bit-identical at any thread count.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

namespace crowd::sim {

class WorkerPool {
public:
    /// `threads` in all, the caller included: threads - 1 workers are started. [Limit: 1..64]
    explicit WorkerPool(int threads);
    ~WorkerPool();
    WorkerPool(const WorkerPool&) = delete;
    WorkerPool& operator=(const WorkerPool&) = delete;

    int threads() const { return int(mWorkers.size()) + 1; }

    /// Calls f(b, e) for blocks [b, e) covering [0, n) in steps of `block`, spread over the
    /// pool's threads and the caller's; returns when every block is done.
    template <class F> void run(int n, int block, F& f) {
        dispatch(n, block, [](void* c, int b, int e, int) { (*static_cast<F*>(c))(b, e); }, &f);
    }
    /// As run(), calling f(b, e, thread) with the index of the thread doing the block: 0 the
    /// caller, 1..threads()-1 the workers (for per-thread scratch, such as query lanes).
    template <class F> void runIndexed(int n, int block, F& f) {
        dispatch(n, block, [](void* c, int b, int e, int t) { (*static_cast<F*>(c))(b, e, t); }, &f);
    }

private:
    using Task = void (*)(void*, int, int, int);
    void dispatch(int n, int block, Task task, void* context);
    void work(int index); // a worker's loop
    void drain(int index); // takes blocks of the current job until none is left

    std::vector<std::thread> mWorkers;
    std::mutex mMutex;
    std::condition_variable mWake, mDone;
    // Written under mMutex, also read without it by the short spins that bridge the gaps
    // between a frame's jobs (a sleeping thread takes tens of microseconds to wake here,
    // as long as a small job's whole share).
    std::atomic<uint64_t> mJob{0}; ///< Generation of the current job.
    std::atomic<int> mBusy{0};     ///< Workers still inside the current job.
    bool mStop = false; ///< Under mMutex.
    // The current job: written by the caller before it wakes the workers (under mMutex).
    Task mTask = nullptr;
    void* mContext = nullptr;
    int mN = 0, mBlock = 1;
    std::atomic<int> mNext{0}; ///< First agent of the next block to take.
};

} // namespace crowd::sim
