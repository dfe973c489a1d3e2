// sim/mind: the agent's 50-event memory.
#include <doctest/doctest.h>

#include "sim/minds/mind.h"

using namespace crowd::sim;

TEST_SUITE("mind") {

TEST_CASE("history keeps the last capacity events, oldest dropped first") {
    History h(50);
    for (int f = 0; f < 120; ++f) h.push(textEntry(f, EventKind::Position, "event " + std::to_string(f)));
    REQUIRE(h.size() == 50);
    CHECK(h.at(0).frame == 70);
    CHECK(h.at(49).frame == 119);
    const auto all = h.ordered();
    REQUIRE(all.size() == 50);
    for (int i = 0; i < 50; ++i) CHECK(all[i].text == "event " + std::to_string(70 + i));
}

TEST_CASE("history below capacity keeps everything in order") {
    History h(5);
    h.push(textEntry(1, EventKind::Dialog, "a"));
    h.push(textEntry(2, EventKind::Vision, "b"));
    CHECK(h.size() == 2);
    CHECK(h.at(0).text == "a");
    CHECK(h.at(1).kind == EventKind::Vision);
    CHECK(std::string(eventKindName(EventKind::Movement)) == "movement");
}

} // TEST_SUITE
