// The real inference engine of the LLM suites: tools/llm-engine/server.mjs (node-llama-cpp on
// the random-weight test model in tests/data/models), started as a child process on
// 127.0.0.1 and stopped by closing its stdin. tools/setup.sh installs it.
#pragma once

#include <string>
#include <vector>

#include <sys/types.h>

namespace crowd::test {

class EngineServer {
public:
    /// Starts the engine with `extra` flags (e.g. {"--api-key", "k"}); waits for its
    /// OPENAI_BASE_URL line. ok() is false with error() saying why when it did not start.
    explicit EngineServer(const std::vector<std::string>& extra = {});
    ~EngineServer();
    EngineServer(const EngineServer&) = delete;
    EngineServer& operator=(const EngineServer&) = delete;

    bool ok() const { return !mUrl.empty(); }
    const std::string& error() const { return mError; }
    const std::string& baseUrl() const { return mUrl; } ///< "http://127.0.0.1:PORT/v1"
    /// The engine's /stats counters as JSON text.
    std::string stats() const;
    /// The model name the engine serves.
    static const char* model() { return "llama-2-tiny-random"; }

private:
    pid_t mPid = -1;
    int mStdin = -1;
    std::string mUrl, mError;
};

} // namespace crowd::test
