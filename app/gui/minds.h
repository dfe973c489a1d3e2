// The app's minds: which brain the run has (rule, none, llm or replay, picked in the run
// panel or by --brain), the LLM window's Apply and test-connection button, the record
// folder of every LLM mind the app makes, and the minds' first-person views
// (--llm-vision on). Settings are checked here, on the UI thread, so a bad one is a
// message in the status line, not a silent mind-less world; a mind that fails to start
// leaves the run the one it had. Thread rule: main thread only.
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <string>

#include "app/gui/llm_form.h"
#include "app/llm_cli.h"

struct GLFWwindow;

namespace crowd::sim {
struct RulePhrases;
class SimRunner;
struct RunnerOptions;
struct Scenario;
} // namespace crowd::sim
namespace crowd::ui {
struct UiState;
}

namespace crowd::app {

struct GuiOptions;
class VisionWorker;

class Minds {
public:
    /// `window`: the app's window, whose context is made current again after the minds'
    /// hidden one is made; `glLock`: the GL lock the minds' view thread shares with the UI.
    Minds(GLFWwindow* window, std::mutex& glLock, const GuiOptions& options);
    /// Stops the minds' view thread and destroys its window: call after the runner is gone
    /// (its world may wait on that thread).
    ~Minds();
    Minds(const Minds&) = delete;
    Minds& operator=(const Minds&) = delete;

    /// The run starts with the rule brain, playing unless paused; another brain asked for
    /// is made at the first UI frame (update()), which then starts play. Fills the LLM
    /// window's form and that first request into `ui`.
    void configure(sim::RunnerOptions& ro, ui::UiState& ui) const;
    /// Once per UI frame: the LLM form's Apply, a brain picked in the run panel, play after
    /// the first switch, the test-connection probe.
    void update(sim::SimRunner& runner, const sim::Scenario& sc, ui::UiState& ui);

private:
    void applyForm(ui::UiState& ui);
    void switchBrain(const std::string& want, sim::SimRunner& runner, const sim::Scenario& sc, ui::UiState& ui);
    void startLlm(sim::SimRunner& runner, const sim::Scenario& sc, ui::UiState& ui);
    void startReplay(sim::SimRunner& runner, ui::UiState& ui);
    void probe(ui::UiState& ui);
    std::shared_ptr<VisionWorker> visionFor(int width, int height);

    GLFWwindow* mWindow;
    std::mutex& mGlLock;
    LlmOptions mLlm;          ///< The settings of the next LLM mind (flags, then each Apply).
    std::string mRunFolder; ///< The session's run folder (--out): mind-N/ records go in it.
    std::shared_ptr<std::atomic<int>> mMindCount = std::make_shared<std::atomic<int>>(0); ///< LLM minds made.
    std::string mStartBrain;  ///< --brain.
    std::shared_ptr<const sim::RulePhrases> mRuleWords; ///< --rule-phrases (null: built in).
    bool mPaused;
    bool mStartWhenSwitched;  ///< Play once the first switch is done.
    ConnectionProbe mProbe;
    // The minds' first-person views: made when a vision mind first starts, kept for the session.
    GLFWwindow* mVisionContext = nullptr;
    std::shared_ptr<VisionWorker> mVision;
};

} // namespace crowd::app
