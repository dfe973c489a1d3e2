// Dialog grouping (the paper's §Dialog Grouping, DESIGN §6): agents close enough to talk form
// connected groups, split so that none exceeds g_max.
#pragma once

#include <vector>

#include "sim/scenario/scenario.h"

namespace crowd::sim {

struct SimState;

/// Agents that could take part in one conversation.
struct DialogGroup {
    std::vector<int> members; ///< Agent indices, ascending. [Limit: 2..Parameters::groupMax]
};

/// Finds the dialog groups of the active agents (static staff included; exited agents and
/// agents with a non-finite position excluded) into `out` (replacing its contents).
///
/// Connectivity: two agents are linked when their centres are at most
/// Parameters::dialogRadius apart (distance <= radius joins); groups are the connected
/// components of that relation, so a chain A–B–C is one group even when A and C are far
/// apart. Components of one agent are not groups.
///
/// Split rule, for a component of s > g_max (Parameters::groupMax) agents: it becomes
/// m = ceil(s / g_max) groups with balanced sizes (the first s mod m groups formed get
/// ceil(s / m) members, the rest floor(s / m)). Groups are peeled off one at a time: the seed
/// is the westmost unassigned member (smallest x, then smallest y, then lowest index), and
/// the group is the seed plus the unassigned members of the component nearest to it (ties
/// by lower index). With g_max >= 3 every split group has at least 2 members; with g_max = 2
/// an odd component leaves its last agent without a group.
///
/// Output is sorted by each group's first (lowest) member. The result depends only on
/// positions, flags and parameters (deterministic), not on timing; it does depend on agent
/// indices, which break ties. Expected O(n) time for bounded density (uniform grid with
/// cells of at least the dialog radius, union-find over each close pair once).
/// Thread rule: reads its inputs only; concurrent calls with different `out` are safe.
void findDialogGroups(const Scenario& sc, const SimState& s, std::vector<DialogGroup>& out);

} // namespace crowd::sim
