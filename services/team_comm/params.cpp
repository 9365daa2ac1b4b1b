#include "services/team_comm/params.hpp"

namespace naostack::team_comm {

const runtime::ParamTable<Params>& params_table()
{
  static const auto t = runtime::ParamTable<Params>()
                            .nested("budget.", &Params::budget, budget_table())
                            .number("rx.reorder_window", &Params::reorder_window, runtime::in(0, 32767), "messages",
                                    "a sequence number this far behind a teammate's newest is late, farther a restart");
  return t;
}

}  // namespace naostack::team_comm
