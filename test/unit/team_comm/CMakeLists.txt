# The team message's wire format and tracker, and the budget planner with whole games at a
# virtual clock (test/support/team_game.hpp).
naostack_test(test_team_comm SOURCES test_team_message.cpp test_team_budget.cpp
  LIBS naostack_team_comm LABELS unit TIMEOUT 120)
