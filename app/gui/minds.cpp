#include "app/gui/minds.h"

#include <GLFW/glfw3.h>

#include <atomic>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <vector>

#include "app/gui/options.h"
#include "app/vision_worker.h"
#include "llm/llm_brain.h"
#include "sim/minds/rule_brain.h"
#include "sim/world/runner.h"
#include "ui/panels.h"

namespace crowd::app {

namespace fs = std::filesystem;
using namespace crowd::sim;

namespace {

/// Rule brains that write with `words` (--rule-phrases; null: the built-in table).
BrainFactory ruleBrain(std::shared_ptr<const RulePhrases> words) {
    return [words](const Scenario&, uint64_t seed) { return std::make_unique<RuleBrain>(seed, words); };
}

} // namespace

Minds::Minds(GLFWwindow* window, std::mutex& glLock, const GuiOptions& o)
    : mWindow(window), mGlLock(glLock), mLlm(o.llm), mRunFolder(o.out), mStartBrain(o.brain), mRuleWords(o.rulePhrases),
      mPaused(o.paused), mStartWhenSwitched(!o.paused && o.brain != "rule") {}

Minds::~Minds() {
    mVision.reset();
    if (mVisionContext) glfwDestroyWindow(mVisionContext);
}

void Minds::configure(RunnerOptions& ro, ui::UiState& ui) const {
    ro.brain = ruleBrain(mRuleWords);
    ro.brainName = "rule";
    // With another mind asked for, the run waits for it (first UI frame) before playing.
    ro.playing = !mPaused && mStartBrain == "rule";
    ui.llmForm = formOf(mLlm);
    if (mStartBrain != "rule") {
        // The world starts with the rule brain; the first UI frame switches (with the
        // settings checked and any problem shown in the status line).
        if (mStartBrain.rfind("replay:", 0) == 0) ui.replayDir = mStartBrain.substr(7), ui.brainRequest = "replay";
        else ui.brainRequest = mStartBrain;
    }
}

void Minds::update(SimRunner& runner, const Scenario& sc, ui::UiState& ui) {
    if (ui.llmForm.applyRequested) applyForm(ui);
    if (!ui.brainRequest.empty()) {
        const std::string want = ui.brainRequest;
        ui.brainRequest.clear();
        switchBrain(want, runner, sc, ui);
    }
    if (mStartWhenSwitched) {
        mStartWhenSwitched = false;
        runner.play();
    }
    probe(ui);
}

void Minds::applyForm(ui::UiState& ui) {
    ui.llmForm.applyRequested = false;
    LlmOptions lo;
    std::string e;
    if (optionsOf(ui.llmForm, mLlm, &lo, &e)) {
        mLlm = std::move(lo);
        ui.brainRequest = "llm"; // a new mind on the running scene
        return;
    }
    for (size_t a = 0; a < e.size();) {
        const size_t b = std::min(e.find('\n', a), e.size());
        ui.message(2, "LLM settings: " + e.substr(a, b - a));
        a = b + 1;
    }
}

void Minds::switchBrain(const std::string& want, SimRunner& runner, const Scenario& sc, ui::UiState& ui) {
    if (want == "rule") {
        runner.setBrain("rule", ruleBrain(mRuleWords));
        runner.setViewSource(nullptr, false);
    } else if (want == "none") {
        runner.setBrain("none", nullptr);
        runner.setViewSource(nullptr, false);
    } else if (want == "llm") {
        startLlm(runner, sc, ui);
    } else if (want == "replay") {
        startReplay(runner, ui);
    }
}

void Minds::startLlm(SimRunner& runner, const Scenario& sc, ui::UiState& ui) {
    LlmOptions lo = mLlm;
    std::string problem;
    std::vector<std::string> problems;
    if (lo.config.dialogModel.empty()) lo.config.dialogModel = sc.params.llmModel;
    if (lo.config.movementModel.empty()) lo.config.movementModel = sc.params.llmModel;
    if (!lo.finish(&problem)) problems.push_back(problem);
    for (const std::string& p : lo.config.check()) problems.push_back(p);
    if (!problems.empty()) {
        for (const std::string& p : problems) ui.message(2, "LLM: " + p);
        return;
    }
    const llm::LlmConfig cfg = lo.config;
    // One record per mind the runner makes (this switch, then each reset or schedule
    // switch): never truncated, never written by two minds; numbered for the whole session.
    const std::string dir = mRunFolder;
    auto generation = mMindCount;
    runner.setBrain("llm", [cfg, dir, generation](const Scenario&, uint64_t) -> std::unique_ptr<Brain> {
        const std::string genDir = (fs::path(dir) / ("mind-" + std::to_string(++*generation))).string();
        std::error_code ec;
        fs::create_directories(genDir, ec);
        std::string e;
        // The schedule can change under a mind (a rebuild), so the record does not claim one.
        auto b = llm::LlmBrain::create(cfg, genDir, &e, "");
        if (!b) std::fprintf(stderr, "crowdsim gui: the LLM brain cannot start: %s\n", e.c_str());
        return b;
    }, "mind-" + std::to_string(*mMindCount + 1));
    ui.message(0, "LLM brain on; exchanges recorded in " + dir + "/mind-N/llm.jsonl");
    // With vision on, deciding agents perceive through rendered views and the model gets
    // the image; otherwise the geometric perception.
    std::shared_ptr<VisionWorker> v = cfg.vision ? visionFor(cfg.imageWidth, cfg.imageHeight) : nullptr;
    if (cfg.vision && !v) ui.message(2, "LLM: no GL context for the minds' views: they perceive geometrically, without images");
    runner.setViewSource(v, v != nullptr);
}

void Minds::startReplay(SimRunner& runner, ui::UiState& ui) {
    const std::string dir = ui.replayDir, prompts = LlmOptions{}.config.promptDir;
    LlmOptions lo;
    std::string e;
    lo.finish(&e);
    const std::string promptDir = lo.config.promptDir.empty() ? prompts : lo.config.promptDir;
    if (dir.empty()) {
        ui.message(1, "replay: type the folder of a recorded run (it holds llm.jsonl)");
    } else if (!llm::ReplayBrain::create(dir, promptDir, &e)) {
        ui.message(2, "replay: " + e);
    } else {
        runner.setBrain("replay:" + dir, [dir, promptDir](const Scenario&, uint64_t) -> std::unique_ptr<Brain> {
            std::string err;
            return llm::ReplayBrain::create(dir, promptDir, &err);
        });
        runner.reset(); // a replay reproduces a run from its start
        ui.message(0, "replaying " + dir);
    }
}

void Minds::probe(ui::UiState& ui) {
    if (ui.llmProbeRequested && !mProbe.running()) {
        LlmOptions lo;
        std::string e;
        if (!optionsOf(ui.llmForm, mLlm, &lo, &e)) lo = mLlm; // the probe names the problem
        ui.llmProbeRequested = false;
        mProbe.start(std::move(lo));
    }
    mProbe.copyTo(ui);
}

std::shared_ptr<VisionWorker> Minds::visionFor(int width, int height) {
    if (mVision) return mVision;
    glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);
    mVisionContext = glfwCreateWindow(16, 16, "crowdsim minds' views", nullptr, nullptr);
    glfwMakeContextCurrent(mWindow);
    if (!mVisionContext) return nullptr;
    render::VisionOptions vo;
    vo.width = width;
    vo.height = height;
    mVision = std::make_shared<VisionWorker>(mVisionContext, vo, mGlLock);
    return mVision;
}

} // namespace crowd::app
