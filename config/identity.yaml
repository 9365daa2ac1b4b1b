# The robot's identity (services/identity, issue 18): the one place every node takes its team and
# player number from (nao/identity). `naostack deploy` writes identity/identity.yaml per robot
# from config/robots.yaml; `naostack replace` changes it at run time.
team_number: 0          # SPL team number; 0: not assigned
player_number: 0        # 1..20; 0: not assigned (preflight calls such a robot no-go)
goalkeeper: false
kept_file: ""           # where a run-time number is kept across restarts ("": not kept)
