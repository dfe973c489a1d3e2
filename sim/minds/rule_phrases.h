// The rule brain's words (DESIGN §6): every sentence it says, writes in a summary or
// reasoning, or uses as a mood, is a template in a data file beside the prompts
// (prompts/rule_phrases.json), so a user can translate or adapt it. The file is compiled in
// as the default; `--rule-phrases FILE` loads another. Words never decide anything: the
// brain's choices are made before any template is picked, so a reworded table gives the
// same goals, steering and facts told.
//
// A template's {name} fields are filled from the moment (see Vars in rule_brain_internal.h);
// {Name} capitalises the value's first letter; an unknown field stays as written.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace crowd::sim {

// Every key of the table, in the file's order. A key names a list of templates (variants);
// the brain picks one by a hash of the moment, so one-variant lists always read the same.
#define CROWD_RULE_PHRASES(X)                                                                                       \
    /* dialog: greetings and small talk */                                                                          \
    X(greet_friend) X(greet_stranger) X(reply_friend) X(reply_stranger) X(greet_group) X(going) X(same_goal)        \
    X(at_goal) X(no_goal) X(preference) X(look)                                                                     \
    /* dialog: staff and visitors */                                                                                \
    X(welcome) X(ask_staff) X(describe) X(react_describe_ask) X(react_describe) X(tell_fact_staff) X(tell_fact)     \
    X(react_fact_keen) X(react_fact_cool) X(staff_farewell) X(staff_chat)                                           \
    /* dialog: proposals */                                                                                         \
    X(propose) X(propose_fact) X(propose_event) X(propose_join) X(welcome_join) X(after_join) X(accept) X(decline)  \
    X(decline_no_goal) X(after_decline) X(farewell) X(farewell_declined)                                            \
    /* dialog: events */                                                                                            \
    X(tell_object) X(tell_announcement) X(tell_surroundings) X(tell_opened) X(tell_closed) X(event_approach)        \
    X(event_ignore) X(event_report) X(event_leave)                                                                  \
    /* dialog: spoken-language variety */                                                                           \
    X(opener_warm) X(opener_cool) X(no_opener_words) X(address_suffix)                                              \
    /* dialog: fill-ins */                                                                                          \
    X(goal_none) X(description_none) X(fact_place_none) X(their_plan_none) X(their_walk_none)                       \
    /* dialog: the reasoning shown in the inspector */                                                              \
    X(silent_acquainted) X(silent_no_starter) X(silent_introverts) X(reason_member) X(reason_member_role)           \
    X(reason_members) X(reason_no_greetings) X(reason_starts) X(reason_shares) X(reason_event) X(reason_join)       \
    X(reason_proposes) X(reason_agrees) X(reason_agrees_warm) X(reason_agrees_open) X(sentence_end) X(reason_declines)              \
    X(reason_declines_committed) X(reason_declines_committed_to) X(reason_declines_prefers)                         \
    X(reason_declines_mood) X(reason_declines_end) X(reason_final)                                                                  \
    /* names */                                                                                                     \
    X(the_place) X(somewhere) X(someone) X(agent_unnamed) X(agent_named) X(list_separator) X(list_last)             \
    /* what happened, as summaries name it */                                                                       \
    X(happened_object) X(happened_announcement) X(happened_surroundings) X(happened_opened) X(happened_closed)      \
    /* movement: the reasoning's opening */                                                                         \
    X(as_type)                                                                                                      \
    /* movement: static agents */                                                                                   \
    X(post_summary) X(post_summary_none) X(post_why) X(post_role_none) X(post_alert_state) X(post_alert_summary)    \
    X(post_state)                                                                                                   \
    /* movement: walking together or not */                                                                         \
    X(walk_join_summary) X(walk_propose_summary) X(walk_agree_summary) X(walk_event_suffix) X(walk_state)           \
    X(walk_why_lead) X(walk_why_lead_rarely) X(walk_why_warm) X(walk_why_sensible) X(walk_why_committed)           \
    X(walk_why_open) X(walk_why_end) X(alone_proposer_summary) X(alone_decliner_summary) X(alone_goal_suffix)      \
    X(alone_proposer_state) X(alone_decliner_state) X(alone_why_committed) X(alone_why_mood) X(alone_why_pace)     \
    X(alone_why_end)                                                                                                \
    /* movement: events */                                                                                          \
    X(report_state) X(report_summary) X(report_why) X(report_why_friend) X(leave_state) X(leave_summary)            \
    X(leave_why_judging) X(leave_why_perceiving) X(leave_why_end) X(approach_state_object) X(approach_state)       \
    X(approach_summary_hurry) X(approach_summary) X(approach_why_novelty) X(approach_why_see) X(approach_why_care)  \
    X(approach_why_end) X(approach_why_hurry) X(ignore_state_shaken) X(ignore_state_alert) X(ignore_state_calm)     \
    X(ignore_summary) X(ignore_summary_goal) X(ignore_why_plans) X(ignore_why_commotion) X(ignore_why_safe)        \
    X(ignore_why_friend) X(ignore_why_end)                                                                          \
    /* movement: facts, next places, lingering, keeping on */                                                       \
    X(fact_state) X(fact_summary) X(fact_why_novelty) X(fact_why_rumour) X(fact_why_open) X(fact_why_arrived)      \
    X(next_state) X(next_closed) X(next_arrived) X(next_none) X(next_why_finish) X(next_why_explore)               \
    X(next_why_taste) X(next_why_new) X(linger_summary) X(linger_why_judging) X(linger_why_perceiving)             \
    X(linger_state) X(keep_summary_none) X(keep_summary) X(keep_summary_group) X(keep_why_plan) X(keep_why_nothing) \
    X(keep_why_goal) X(keep_why_friend) X(knows_fact) X(state_extravert) X(state_introvert)                         \
    /* vision */                                                                                                    \
    X(vision_event) X(vision_nothing) X(vision_see) X(vision_one) X(vision_many) X(vision_including)               \
    X(vision_friend_first) X(vision_friend_next) X(vision_things) X(vision_thing_separator) X(the_thing)           \
    /* words: preferences */                                                                                        \
    X(preference_stop_words)

enum class Phrase : uint16_t {
#define CROWD_PHRASE_ENUM(name) name,
    CROWD_RULE_PHRASES(CROWD_PHRASE_ENUM)
#undef CROWD_PHRASE_ENUM
    Count
};

/// The file's name of a key ("greet_friend").
const char* phraseKey(Phrase p);

/// A complete table: every key with at least one template.
struct RulePhrases {
    std::array<std::vector<std::string>, size_t(Phrase::Count)> lists;
    const std::vector<std::string>& operator[](Phrase p) const { return lists[size_t(p)]; }
    /// The variant a hash picks.
    const std::string& pick(Phrase p, uint64_t h) const {
        const auto& l = lists[size_t(p)];
        return l[h % l.size()];
    }
};

/// A table, or an error naming the file, the key and the fix (phrases is then null).
struct RulePhrasesLoad {
    std::shared_ptr<const RulePhrases> phrases;
    std::string error;
};

/// Parses a table: {"version": 1, "phrases": {"key": ["template", ...] or "template", ...}}.
/// Every key must be present, no unknown key is accepted, no list may be empty.
RulePhrasesLoad parseRulePhrases(std::string_view json, const std::string& file);
RulePhrasesLoad loadRulePhrases(const std::string& path);
/// prompts/rule_phrases.json as compiled in (parsed once, shared).
std::shared_ptr<const RulePhrases> builtinRulePhrases();

} // namespace crowd::sim
