// The LLM window's settings form (ui::LlmForm) against the app's LLM options: the form is
// filled from the options at start, read back with the checks of crowdsim run's flags on
// Apply, and its test-connection button probes what was typed on a thread of its own.
// Thread rule: main thread, except the probe's own thread.
#pragma once

#include <atomic>
#include <mutex>
#include <string>
#include <thread>

#include "app/llm_cli.h"

namespace crowd::ui {
struct LlmForm;
struct UiState;
} // namespace crowd::ui

namespace crowd::app {

/// The form of `lo` (the key is never copied into it).
ui::LlmForm formOf(const LlmOptions& lo);
/// `base` with the form's values on top into `out`; false with `error` naming every wrong
/// setting, one a line (the same checks as crowdsim run's flags).
bool optionsOf(const ui::LlmForm& f, const LlmOptions& base, LlmOptions* out, std::string* error);

/// The test-connection button: crowdsim run's start-up probe of some settings, on a thread
/// of its own so that the UI never waits for a server.
class ConnectionProbe {
public:
    ~ConnectionProbe();
    /// Probes `options` (the previous probe must have finished: see running()).
    void start(LlmOptions options);
    bool running() const { return mRunning; }
    /// The result so far into the LLM window's fields (ui.llmProbe, ui.llmProbing).
    void copyTo(ui::UiState& ui);

private:
    LlmOptions mOptions;
    std::mutex mMutex;
    std::string mResult; // guarded by mMutex
    std::atomic<bool> mRunning{false};
    std::thread mThread;
};

} // namespace crowd::app
