// Every parameter of the team-message library, as config/team_comm.yaml holds them: the node
// declares this table (nested in its own, if it has keys of its own) and hands the parts to the
// planner and the tracker.
#pragma once

#include "services/runtime/param_table.hpp"
#include "services/team_comm/budget.hpp"

namespace naostack::team_comm {

struct Params {
  BudgetParams budget;     // keys "budget.*"
  int reorder_window = 0;  // "rx.reorder_window": TeammateTracker's window
};

// Keys, limits, units and meaning (naostack-node --describe, the README, the unit tests).
const runtime::ParamTable<Params>& params_table();

}  // namespace naostack::team_comm
