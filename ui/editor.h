// The scenario editor's panels (DESIGN §10): files, environment, people, friendships,
// facts and events. They edit a ScenarioDocument (every change one undoable step); the
// app hands each valid new version to the running world as one command (SimRunner::edit),
// and injected events as another (SimRunner::inject). Panels never touch the world.
// Thread rule: main thread only (ImGui calls).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "sim/edit/edit.h"
#include "sim/world/snapshot.h"

namespace crowd::sim {
class SimRunner;
}

namespace crowd::ui {

struct UiState;

/// What a click in the viewport does. Select: the camera and agent picking as when watching;
/// Move: drag agents, locations, obstacles, objects and wall points; Measure: the distance
/// between two clicked floor points.
enum class Tool : uint8_t { Select, Move, AddAgent, AddLocation, AddObstacle, AddObject, DrawWall, Measure };

/// What the editor has selected (besides agents, which UiState::selected holds).
enum class Pick : uint8_t { None, Location, Obstacle, Object, Wall };

/// Screen rectangles of named widgets, recorded while a UI script runs so that it can click
/// them by name (the app's GUI tests drive the real widgets through ImGui's input).
struct ItemRects {
    bool recording = false;
    std::map<std::string, std::pair<float, float>> centre; ///< Name -> centre [px].
    /// Records the last ImGui item under `name` (when recording).
    void note(const std::string& name);
};

/// Editor state between frames. Main thread.
struct EditorState {
    sim::ScenarioDocument doc;
    uint64_t sentRevision = 0;  ///< doc.revision() last handed to the running world.
    /// A new or opened document waits to be loaded by the run. A flag, not a revision: every
    /// fresh document starts at the same revision, so File > New as the first action would
    /// look like no change at all.
    bool reloadRun = false;
    bool live = true;           ///< Edits apply to the running simulation at once.
    Tool tool = Tool::Select;
    Pick pick = Pick::None;
    int pickIndex = -1;
    std::vector<sim::Vec2> wallDraft; ///< Points of the wall being drawn [m].
    /// The grid the viewport tools' points snap to [m]: 0 (off), 0.1, 0.5 or 1.
    float snap = 0;
    /// The floor point under the mouse this UI frame as the tool would take it (snapped, and
    /// clamped to the bounds for the tools that place things) [m]; valid when cursorOnFloor.
    sim::Vec2 cursor;
    bool cursorOnFloor = false;
    /// The measure tool's points [m]: none, the first (measuring to the cursor), or both.
    std::vector<sim::Vec2> measure;
    bool dragging = false;      ///< A viewport drag moves the picked thing.
    uint64_t dragKey = 0;       ///< Merge key of the current drag (one undo step).

    // Files.
    std::vector<std::string> recent; ///< Most recent first. [Limit: 10]
    std::string recentFile;     ///< Where they are kept (empty: not kept).
    char pathBuffer[512] = {};
    bool openDialog = false, saveAsDialog = false;
    std::string pendingAfterPrompt; ///< "new", "open:PATH", "quit": waits for the unsaved-changes answer.
    bool promptUnsaved = false;
    bool quitRequested = false; ///< Set when the user chose to quit (after the prompt).
    std::string fileMessage;    ///< Result of the latest file action.
    std::string replaceAsked;   ///< Save As: the existing file the user is asked to replace.
    /// A crashed session's autosave (app/gui/autosave.h), offered at start: its file, the
    /// path its scene was saved at (empty: untitled), and when answered, the file to remove.
    std::string recoveryFile, recoveryScene, recoveryDone;
    bool offerRecovery = false;

    // Windows.
    bool showEnvironment = false, showPeople = false, showRelations = false, showFacts = false, showEvents = false; // the Editor menu opens them

    // People.
    char peopleFilter[64] = {};
    sim::edit::GenerateSpec generate;
    std::string generateMessage;

    // Relations.
    char relationFilter[64] = {};
    int relationView = 0;       ///< 0 matrix, 1 graph.
    std::vector<std::pair<float, float>> graphPos; ///< Graph layout per agent (unit square).
    uint64_t graphRevision = 0;

    // Events.
    int eventIndex = -1;        ///< Selected scheduled event.
    sim::ScheduledEvent draft;  ///< The event being composed for "inject now" / "add".

    ItemRects items;
};

/// Where Save As proposes to save an untitled scene: `untitled.json` (or untitled-2.json,
/// ... whichever does not exist yet) in $XDG_DOCUMENTS_DIR/crowdsim, else ~/crowdsim; never
/// a shipped scene.
std::string proposedScenePath();

/// Loads the recent-files list (from $XDG_CONFIG_HOME/crowdsim/recent.txt, else
/// ~/.config/crowdsim/recent.txt) and starts the document on `scenario`, saved at `path`.
void editorInit(EditorState& ed, const sim::Scenario& scenario, const std::string& path);

/// File and Edit menus (inside the main menu bar) and their dialogs and prompts.
void editorMenus(EditorState& ed, UiState& ui);
/// The dialogs (open, save as, unsaved changes); call once per frame outside the menu bar.
void editorDialogs(EditorState& ed, UiState& ui);

/// Description, bounds, glTF file, locations, walls, obstacles, objects; the viewport tools.
void environmentPanel(EditorState& ed, const sim::Snapshot& snap, UiState& ui, bool* open);
/// The agent list with add, remove, duplicate, bulk generate, and the selected agent's
/// profile: name, role, mobile, MBTI, preferences, goal, known facts, steering defaults.
void peoplePanel(EditorState& ed, const sim::Snapshot& snap, UiState& ui, bool* open);
/// Directed friendships: a filtered matrix and a graph view.
void relationsPanel(EditorState& ed, UiState& ui, bool* open);
/// Facts: text, the place they refer to, who knows them.
void factsPanel(EditorState& ed, UiState& ui, bool* open);
/// The timeline of scheduled events (add, edit, move) and "inject now" into the run.
void eventsPanel(EditorState& ed, const sim::Snapshot& snap, sim::SimRunner& runner, UiState& ui, bool* open);

/// A viewport interaction for the editor tools: `ground` is the floor point under the mouse
/// [m], `hoveredAgent` the agent under it (-1). Returns true when it used the mouse (the
/// camera then ignores it).
bool editorViewport(EditorState& ed, UiState& ui, sim::Vec2 ground, int hoveredAgent, bool pressed, bool down,
                    bool released);

/// Hands a changed document to the run: a new file reloads the world, an edit continues it
/// (when `live`). Call once per frame after the panels.
void editorSync(EditorState& ed, sim::SimRunner& runner);

/// Shows the validation errors at `pointer` (and under it) in red, below the last widget.
void fieldErrors(const EditorState& ed, const std::string& pointer);

} // namespace crowd::ui
