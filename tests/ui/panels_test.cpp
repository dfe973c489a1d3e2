// ui/panels: the agent indices the UI holds follow an edit of the running world by id, so the
// inspector, the conversations and the viewport keep showing the agent the user picked.
#include <doctest/doctest.h>

#include "sim/edit/edit.h"
#include "tests/support.h"
#include "ui/panels.h"

using namespace crowd;

TEST_SUITE("gui") {

TEST_CASE("an edit that removes and adds agents keeps the UI's selection, hover and filter on the same agents") {
    sim::ScenarioDocument d;
    std::vector<sim::ScenarioError> errors;
    REQUIRE(d.open(std::string(CROWD_SOURCE_DIR) + "/scenarios/club_fair.json", &errors));
    sim::Snapshot before;
    before.scenario = d.valid();
    before.status.generation = 4;
    ui::UiState ui;
    ui::followEdits(before, ui);
    const sim::Scenario& old = *before.scenario;
    ui.selected = 20, ui.hovered = 2, ui.conversationFilter = 30, ui.focusGroupAgent = 49;
    REQUIRE(d.apply("edits", [](sim::Scenario& s) {
        sim::edit::removeAgents(s, {2, 10});
        sim::edit::addAgent(s, {14, 14});
    }));
    sim::Snapshot after = before;
    after.scenario = d.valid();
    ui::followEdits(after, ui);
    const sim::Scenario& now = *after.scenario;
    REQUIRE(ui.selected >= 0);
    CHECK(now.agents[size_t(ui.selected)].id == old.agents[20].id);
    CHECK(ui.hovered == -1); // that agent is gone
    CHECK(now.agents[size_t(ui.conversationFilter)].id == old.agents[30].id);
    CHECK(now.agents[size_t(ui.focusGroupAgent)].id == old.agents[49].id);
    // Another world (a reset or a new scene): the generation check deselects, not this.
    sim::Snapshot other = after;
    other.scenario = before.scenario;
    other.status.generation = 5;
    const int kept = ui.selected;
    ui::followEdits(other, ui);
    CHECK(ui.selected == kept);
}

} // TEST_SUITE

TEST_SUITE("gui") {

TEST_CASE("pickers find agents by any words of their name, id, role or MBTI; dialogs by their words") {
    auto sc = crowd::test::scene("club_fair.json");
    int staff = 0, intp = 0, staffIntp = 0;
    for (int i = 0; i < int(sc->agents.size()); ++i) {
        CHECK(crowd::ui::agentMatches(*sc, i, ""));
        CHECK(crowd::ui::agentMatches(*sc, i, "#" + std::to_string(sc->agents[size_t(i)].id)));
        staff += crowd::ui::agentMatches(*sc, i, "STAFF");
        intp += crowd::ui::agentMatches(*sc, i, "intp");
        // Every word must match: a role word and a type together narrow further.
        if (crowd::ui::agentMatches(*sc, i, "staff intp")) {
            ++staffIntp;
            CHECK(sc->agents[size_t(i)].role.find("staff") != std::string::npos);
            CHECK(std::string(crowd::sim::kMbtiTypes[size_t(sc->agents[size_t(i)].mbti)]) == "INTP");
        }
    }
    CHECK(staff == 20);
    CHECK(intp > 0);
    CHECK(staffIntp > 0); // the narrowing above checked someone
    CHECK(staffIntp < intp);
    CHECK_FALSE(crowd::ui::agentMatches(*sc, 0, "no such word"));
    CHECK_FALSE(crowd::ui::agentMatches(*sc, -1, ""));

    crowd::ui::DialogEntry d;
    d.agents = {0, 1};
    d.lines = {{0, "Have you heard about the free T-shirts?"}, {1, "No, where?"}};
    d.factsTold = {"free_tshirts: #1 -> #2"};
    CHECK(crowd::ui::dialogMatches(*sc, d, ""));
    CHECK(crowd::ui::dialogMatches(*sc, d, "t-shirts WHERE"));
    CHECK(crowd::ui::dialogMatches(*sc, d, crowd::ui::agentLabel(*sc, 1)));
    CHECK(crowd::ui::dialogMatches(*sc, d, "free_tshirts"));
    CHECK_FALSE(crowd::ui::dialogMatches(*sc, d, "t-shirts painting"));
}

} // TEST_SUITE
