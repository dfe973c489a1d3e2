#include "sim/world/worker_pool.h"

#include <algorithm>
#include <chrono>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace crowd::sim {

namespace {

// How long a thread spins for the next job (a worker) or for the last worker (the caller)
// before it sleeps. A frame's parallel jobs come a few microseconds to a millisecond
// apart, and a futex wake-up costs tens of microseconds here: spinning that long keeps a
// small job (a frame's path plans: a fraction of a millisecond) from being mostly
// wake-up. Bounded, so an idle world's threads sleep.
constexpr auto kSpin = std::chrono::microseconds(100);

inline void relax() {
#if defined(__x86_64__) || defined(__i386__)
    _mm_pause();
#else
    std::this_thread::yield();
#endif
}

/// Spins until done() or kSpin has passed; true when done().
template <class Done> bool spinUntil(Done done) {
    const auto until = std::chrono::steady_clock::now() + kSpin;
    for (int k = 0;; ++k) {
        if (done()) return true;
        relax();
        if ((k & 63) == 63 && std::chrono::steady_clock::now() > until) return false;
    }
}

} // namespace

WorkerPool::WorkerPool(int threads) {
    const int workers = std::clamp(threads, 1, 64) - 1;
    mWorkers.reserve(size_t(workers));
    for (int k = 0; k < workers; ++k) mWorkers.emplace_back([this, k] { work(k + 1); });
}

WorkerPool::~WorkerPool() {
    {
        std::lock_guard<std::mutex> lock(mMutex);
        mStop = true;
    }
    mWake.notify_all();
    for (auto& t : mWorkers) t.join();
}

void WorkerPool::drain(int index) {
    for (;;) {
        const int b = mNext.fetch_add(mBlock, std::memory_order_relaxed);
        if (b >= mN) return;
        mTask(mContext, b, std::min(mN, b + mBlock), index);
    }
}

void WorkerPool::dispatch(int n, int block, Task task, void* context) {
    if (n <= 0) return;
    {
        std::lock_guard<std::mutex> lock(mMutex);
        mTask = task;
        mContext = context;
        mN = n;
        mBlock = std::max(1, block);
        mNext.store(0, std::memory_order_relaxed);
        mBusy.store(int(mWorkers.size()));
        mJob.fetch_add(1);
    }
    mWake.notify_all();
    drain(0);
    // The job's state must outlive every worker's last block: wait until all have left it.
    if (spinUntil([this] { return mBusy.load() == 0; })) return;
    std::unique_lock<std::mutex> lock(mMutex);
    mDone.wait(lock, [this] { return mBusy.load() == 0; });
}

void WorkerPool::work(int index) {
    uint64_t seen = 0;
    for (;;) {
        spinUntil([&] { return mJob.load() != seen; });
        {
            std::unique_lock<std::mutex> lock(mMutex);
            mWake.wait(lock, [&] { return mStop || mJob.load() != seen; });
            if (mStop) return;
            seen = mJob.load();
        }
        drain(index);
        bool last;
        {
            // Under the mutex, so the caller cannot test mBusy, find it non-zero and sleep
            // between this decrement and the notify.
            std::lock_guard<std::mutex> lock(mMutex);
            last = mBusy.fetch_sub(1) == 1;
        }
        if (last) mDone.notify_one();
    }
}

} // namespace crowd::sim
