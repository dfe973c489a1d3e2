// Dear ImGui tool windows of the desktop app (DESIGN §10). Each panel is a free function of
// (snapshot, command sink, UI state, bool* open): it reads the immutable snapshot and never
// writes simulation data; every edit is a command posted to the sim thread, which applies it
// at the next frame. Thread rule: main thread only (ImGui calls).
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "render/composite.h"
#include "sim/world/snapshot.h"

namespace crowd::sim {
class SimRunner;
}

namespace crowd::ui {

struct ItemRects; // ui/editor.h

/// Which overlays the viewport draws.
struct Overlays {
    bool paths = false, goals = true, cohesionLinks = true, dialogGroups = true, trails = false;
    bool idLabels = true, speechBubbles = true, navmesh = false, locations = true;
    bool legend = true; ///< What the colours and rings mean, at the view's bottom-left.
};

/// One dialog, indexed from the run's events once.
struct DialogEntry {
    int64_t frame = 0;
    std::vector<int> agents;                         ///< Agent indices.
    std::vector<std::pair<int, std::string>> lines;  ///< (agent index, text).
    std::vector<std::string> factsTold;              ///< "fact: from -> to".
    std::string reasoning;
    float height = 0; ///< Its block's height in the Conversations list when last drawn [px], 0 unknown.
};

/// One applied movement decision, indexed from the run's events once.
struct DecisionEntry {
    int agent = -1;           ///< Agent index now (the event names it by id).
    sim::DecisionEvent event;
};

/// Everything the run's events say that panels show, indexed incrementally.
struct LogIndex {
    uint64_t generation = ~0ull;
    /// The scenario the entries' agent indices are into (an edit re-indexes them by id).
    std::shared_ptr<const sim::Scenario> scenario;
    size_t parsed = 0;               ///< Events read so far.
    std::vector<DialogEntry> dialogs;
    std::vector<DecisionEntry> decisions;
    std::vector<std::pair<int64_t, std::string>> events;   ///< Scenario events: (frame, text).
    std::vector<std::pair<int64_t, std::string>> failures; ///< Mind/view failures: (frame, text).
    /// Reads the lines `snap` has that were not read yet (starts over on a new generation).
    void update(const sim::Snapshot& snap);
};

/// State of the UI between frames (selection, toggles, filters, messages). Main thread.
/// The LLM settings as the LLM window edits them (plain values: crowd_ui does not depend on
/// crowd_llm; the app turns them into its LLM options and checks them on Apply).
struct LlmForm {
    std::string endpoints;          ///< One base URL per line, optionally ",LIMIT" (requests in flight).
    std::string dialogModel, movementModel;
    std::string key;                ///< Typed into a masked field; kept in memory only, never written anywhere.
    bool keyFromEnvironment = false; ///< OPENAI_API_KEY was set at start (used when `key` is empty).
    int concurrency = 8;            ///< Limit of endpoints given without one. [Limit: 1..1024]
    bool jsonSchema = true;         ///< Structured mode: json_schema, else json_object.
    bool vision = false;            ///< Send first-person views as images.
    int imageWidth = 512, imageHeight = 384; ///< Views sent to the model [px]. [Limit: 16..4096]
    int maxTokens = 0;              ///< 0: sized per prompt from its schema. [Limit: 0, 16..32768]
    float temperature = 0.7f;       ///< [Limit: 0..2]
    int context = 0;                ///< The model's context [tokens]; 0 unknown. [Limit: 0, 512..]
    bool applyRequested = false;    ///< Set by Apply: the app restarts the mind with these settings.
    bool shown = false;             ///< The form was open last frame (the window grows once when it opens).
};

/// A recorded run played back (File > Open run...): the app reads the run folder and hands the
/// panels its snapshots; the panel sets the frame, the playing flag and the speed, and asks
/// for the rest through the request fields. Plain values: crowd_ui does not read run folders.
struct PlaybackUi {
    bool active = false;            ///< A run is shown instead of the live one.
    std::string folder;
    int64_t first = 0, last = 0;    ///< Recorded frames.
    double frame = 0;               ///< Shown frame (fractional while playing).
    bool playing = false;
    float speed = 1.0f;             ///< Recorded seconds per wall second. [Limit: 0.1..20]
    int fps = 50;                   ///< Of the recorded run.
    std::vector<int64_t> markers;   ///< Frames of the recorded scenario events.
    std::string openRequest;        ///< Set by the panels: a run folder to open.
    bool openDialog = false;        ///< The Open run dialog is shown.
    std::string openPath;           ///< What it holds.
    bool closeRequested = false;    ///< Back to the live run.
    bool continueRequested = false; ///< A live run from the shown frame.
    std::string note;               ///< What the app says of the record (limits, continue).
};

struct UiState {
    PlaybackUi playback;
    int selected = -1;              ///< Agent index, -1 none.
    uint64_t selectedGeneration = 0;
    int hovered = -1;
    int focusGroupAgent = -1;       ///< Set by Conversations: the viewport frames this agent.
    bool follow = false;            ///< Camera follows the selected agent.
    bool topDown = false;           ///< The camera looks straight down, north up (perspective).
    bool planView = false;          ///< The 2D editing view: orthographic, straight down, north up, with a metric grid.
    bool frameRequested = false;    ///< Home or View > Frame the scene: the camera frames the whole scene.
    /// ImGuiWindowFlags of the panel drawn next: a panel in one of the app's bars neither
    /// moves nor resizes (the bar places it). Set by the app around each panel.
    int panelWindowFlags = 0;
    Overlays overlays;
    int colorBy = 0;                ///< render::ColorBy: 0 role, 1 state, 2 group, 3 MBTI, 4 knows a fact.
    int knowsFact = 0;              ///< The fact "colour by who knows" shows (scenario fact index).
    int conversationFilter = -1;    ///< Agent index, -1 all.
    std::string conversationSearch; ///< Words the shown dialogs must contain (dialogMatches).
    /// The run (generation and scenario) the agent indices above are into; followEdits keeps
    /// them on the same agents when an edit renumbers them.
    std::shared_ptr<const sim::Scenario> seenScenario;
    uint64_t seenGeneration = 0;
    float uiScale = 1.0f;
    LogIndex log;
    /// Status messages, newest last (warnings and errors from commands, the sim, the minds).
    std::deque<std::pair<int, std::string>> messages; ///< (0 info, 1 warning, 2 error, text).
    void message(int level, std::string text);
    /// The first-person view texture of the selected agent (ImTextureID as an integer), 0 none.
    uint64_t viewTexture = 0;
    int viewWidth = 0, viewHeight = 0;
    int64_t viewFrame = -1;
    /// Set by the run-controls panel when the user picks a brain; the app builds it.
    std::string brainRequest;
    std::string replayDir;          ///< Run folder the run panel's "replay" brain reads.
    bool replayPicking = false;     ///< The run panel shows the replay folder field.
    /// The LLM panel's test-connection result (written by the app's probe thread, read here;
    /// the app guards it with its own mutex and copies it in once per frame).
    std::string llmProbe;
    bool llmProbing = false;
    bool llmProbeRequested = false; ///< Set by the LLM panel's button; the app starts the probe.
    LlmForm llmForm;                ///< The LLM window's settings (the app fills them at start).
    /// The image of an exchange the inspector shows: it asks for a PNG file, the app loads it
    /// into a texture (ImTextureID as an integer) and names the file it holds.
    std::string sentImageWanted, sentImageLoaded;
    uint64_t sentImageTexture = 0;
    int sentImageWidth = 0, sentImageHeight = 0;
    double fps = 0;                 ///< UI frames per second (shown in the status line).
};

/// Keeps the agent indices the UI holds (selection, hover, group focus, conversation filter)
/// on the same agents, by id, when an edit of the running world adds, removes or renumbers
/// agents; an agent that is gone is deselected. Call once per UI frame with the snapshot the
/// panels will show, before them.
void followEdits(const sim::Snapshot& snap, UiState& ui);

/// Play, pause, step, step to the next tick, speed, reset and seed, brain and schedule, and
/// a timeline with the frame, simulated time, the next decision tick and event markers.
/// `items`: where a UI script finds run/play (Play or Pause).
void runControls(const sim::Snapshot& snap, sim::SimRunner& runner, UiState& ui, ItemRects& items, bool* open);

/// The recorded run's timeline: play, pause, speed, step, a slider to scrub any frame with
/// the scenario events marked, "Continue from here" and "Back to live run"; and the Open run
/// dialog (shown whenever `ui.playback.openDialog`, even while no run is played).
/// `items`: where a UI script finds playback/play, playback/back, playback/next,
/// playback/continue and playback/markers (a click on the markers line jumps to the event nearest to it).
void playbackControls(const sim::Snapshot& snap, UiState& ui, ItemRects& items, bool* open);

/// The selected agent: profile, state, goal and path, steering weights and cohesion
/// neighbours (editable live), history, latest dialog and decision texts, first-person view,
/// decisions with the before -> after steering diff.
/// `items`: where a UI script finds its LLM widgets (agent/llm-exchanges, agent/exchange,
/// agent/image-sent: the newest exchange of the agent).
void agentInspector(const sim::Snapshot& snap, sim::SimRunner& runner, UiState& ui, ItemRects& items, bool* open);

/// Every dialog (frame, participants, lines), filtered by agent and by a search of its words
/// (dialogMatches); a click focuses the group.
void conversations(const sim::Snapshot& snap, UiState& ui, ItemRects& items, bool* open);

/// Live plots: knowledge of each fact, walking groups, occupancy of locations, mean speed.
void metricsPanel(const sim::Snapshot& snap, UiState& ui, bool* open);

/// The language model: endpoints and models, whether a key is set (never the key), requests
/// in flight, latency p50/p95, tokens and cost, failures by kind, cache hits, and a
/// test-connection button.
/// `items`: where a UI script finds the settings' widgets (llm/settings, llm/endpoints,
/// llm/dialog-model, llm/movement-model, llm/key, llm/vision, llm/apply, llm/test).
void llmPanel(const sim::Snapshot& snap, UiState& ui, ItemRects& items, bool* open);

/// The framebuffer rectangles [px, y up] that this frame's top-level windows paint fully
/// (menu bar, status line, panels; not popups, tooltips or collapsed windows), shrunk to
/// whole pixels inside them: what the 3D view need not be drawn under. Call after
/// ImGui::Render(); `scaleX`, `scaleY` are framebuffer pixels per window unit. The window
/// background must be opaque (setOpaqueWindows).
std::vector<render::PixelRect> opaqueWindowRects(float scaleX, float scaleY, int framebufferHeight);
/// Makes window backgrounds opaque, so that the 3D view is not composited under panels.
void setOpaqueWindows();

/// One line at the bottom: frame, time, FPS, counters and the latest warning or error.
void statusLine(const sim::Snapshot& snap, UiState& ui);

/// "gamma: pull along the path to the goal, 0..5": a steering slider's tooltip.
std::string steeringTooltip(const sim::SteeringLimit& l);

/// A name for agent i: "#id name".
std::string agentLabel(const sim::Scenario& sc, int agent);
/// Whether agent `agent` matches a picker's search text: every word of `query` (case
/// ignored) is in its label (#id name), its role or its MBTI type. An empty query matches.
bool agentMatches(const sim::Scenario& sc, int agent, const std::string& query);
/// Whether a dialog matches the Conversations search: every word of `query` (case
/// ignored) is in one of its lines, its speakers' labels or the facts told.
bool dialogMatches(const sim::Scenario& sc, const DialogEntry& d, const std::string& query);

} // namespace crowd::ui
