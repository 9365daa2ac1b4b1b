# The simulated robot's identity in the sim stack (config/stacks/sim.yaml): player 1, the
# goalkeeper, of the team in config/robots.yaml.
team_number: 5
player_number: 1
goalkeeper: true
