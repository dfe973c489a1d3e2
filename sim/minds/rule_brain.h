// The rule brain (DESIGN §6): the embedded default mind. Deterministic per seed, offline,
// personality- and friendship-aware, cheap enough for thousands of agents per tick.
//
// Every random choice is a hash of (seed, request frame, agent indices, purpose tag), never
// of call order, so the same request always gets the same answer (replay, threads). Two
// choices are keyed by what they are about instead of the frame, so they are not re-rolled
// every tick: an agent's reaction to one event, and its patience at one goal.
//
// Rules in brief (personality: E/I talk, J/P commitment, F/T warmth, N/S novelty):
// - Dialog: talk is likely for friends, for staff with visitors and after an event; two
//   introverted strangers mostly keep silent; people who talked moments ago skip greetings.
//   Staff (AgentDef::staff) welcome visitors at their post, describe it and tell the facts
//   they know; visitors pass facts on (the talkative more often) and bring up events they saw
//   or heard, tagging the line so listeners know what they were told. A friend (E/F more
//   likely) may propose going somewhere together (its goal, a fact's place, an event's place);
//   each friend accepts or declines (J/I with another goal tend to decline). Someone heading
//   elsewhere may ask to join members going to one place.
// - Movement, first rule that applies: the group plan (agreed: same goal, each other in κⁿ,
//   κ 0.8–1.0, α 0.5–0.8, one pace; declined: own goal, no cohesion); a new event, by its
//   typed kind (an object no longer in the state the scenario gave it: N/F approach it and
//   hurry, SJ types report it at the nearest help point or staff post; an announcement or a
//   place that opened: the curious go there; changed surroundings nothing else explains: the
//   careful leave by the nearest exit; others keep their plans); a known fact with a place
//   draws the agent there (N/P and arrived agents more likely); idle at a goal long enough
//   (P/E sooner), without one, or bound for a place that closed: a place not visited yet,
//   preferring the agent's taste. Cohesion to companions heading elsewhere, or left behind,
//   is dropped. It reads the typed request (memory, perception, facts), never a text.
// - Words: every line, summary, reasoning and mood is a template of its phrase table
//   (rule_phrases.h, prompts/rule_phrases.json), picked after every decision is made.
// A dialog is first planned (planGroup: who talks, which facts are told, who proposes what
// and who accepts), then written out as lines from many templates. The movement answer of a
// group member applies the same plan: submitDialog keeps it in a small cache keyed by
// (agent, dialog lines) that the member's movement request of that tick finds again; the
// cache only remembers what the dialog answer already implied, so it never changes answers.
#pragma once

#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "sim/minds/mind.h"
#include "sim/minds/rule_phrases.h"

namespace crowd::sim {

/// Personality from the four MBTI letters, each trait in [0, 1].
struct Traits {
    bool e = false, n = false, f = false, j = false; ///< Extravert, iNtuitive, Feeling, Judging.
    float talk = 0.5f;       ///< E/I: how much it talks, how long, whether it starts.
    float commitment = 0.5f; ///< J/P: how firmly it keeps its current plan.
    float warmth = 0.5f;     ///< F/T: agreeableness to friends' proposals, warmth of lines.
    float novelty = 0.5f;    ///< N/S: pull of events and new facts.
};

/// Traits of a kMbtiTypes index (out-of-range indices give balanced traits).
Traits traitsOf(int mbti);

/// How an agent answers an event it saw or heard of.
enum class EventReaction : uint8_t {
    Ignore,   ///< Keeps its plans.
    Approach, ///< Walks to the event's place.
    Report,   ///< Walks to a help point or staff post (data, not names) to report it.
    Leave,    ///< Walks to the nearest exit.
};

/// What a dialog group decides before any line is written. planGroup is a pure function of
/// (seed, scenario, request), so the dialog answer and its members' movement answers agree.
struct GroupPlan {
    bool talk = false;        ///< False: the group stays silent.
    bool acquainted = false;  ///< They talked moments ago: no greetings, shorter.
    int initiator = -1;       ///< Agent index of who speaks first.
    std::vector<std::pair<int, int>> tells; ///< (teller agent, fact index), in telling order.
    int eventTeller = -1;     ///< Member who brings up an event it saw or heard, or -1.
    int eventObject = -1;     ///< Scenario::objects index of that event, or -1.
    int eventLocation = -1;   ///< Location of that event, or -1.
    int proposer = -1;        ///< Member proposing to go somewhere together, or -1.
    int target = -1;          ///< Location proposed.
    bool join = false;        ///< The proposer asks to join members already heading to target.
    std::vector<int> accepted; ///< Members who agreed to go with the proposer.
    std::vector<int> declined; ///< Members who declined (soft grouping).
};

/// The plan of one dialog group; pure and deterministic.
GroupPlan planGroup(uint64_t seed, const Scenario& sc, const DialogRequest& r);

/// The embedded rule brain. Answers synchronously: submit*() computes and queues the
/// answer, poll() hands the queued answers out in submission order.
class RuleBrain final : public Brain {
public:
    /// `words`: the phrase table its lines, summaries, reasoning and moods are written from
    /// (null: the built-in prompts/rule_phrases.json). Words never change a decision.
    explicit RuleBrain(uint64_t seed, std::shared_ptr<const RulePhrases> words = nullptr);
    ~RuleBrain() override;
    RuleBrain(const RuleBrain&) = delete;
    RuleBrain& operator=(const RuleBrain&) = delete;

    const char* name() const override { return "rule"; }
    void submitDialog(uint64_t request, const Scenario& sc, const DialogRequest& r) override;
    void submitMovement(uint64_t request, const Scenario& sc, const MovementRequest& r) override;
    void poll(std::vector<Answer>& out) override;

    /// The dialog answer of a request (pure; does not touch the plan cache).
    DialogResult dialog(const Scenario& sc, const DialogRequest& r) const;
    /// The movement answer of a request. Applies the group plan of this tick's dialog when
    /// submitDialog saw the dialog in r.dialog; otherwise plans alone.
    MovementResult movement(const Scenario& sc, const MovementRequest& r) const;

    uint64_t seed() const { return mSeed; }

private:
    struct Impl;
    uint64_t mSeed;
    std::shared_ptr<const RulePhrases> mWords;
    std::unique_ptr<Impl> mImpl;
};

} // namespace crowd::sim
