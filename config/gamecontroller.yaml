# gamecontroller: bridge between the RoboCup GameController (UDP) and game/state.
# Team and player number are the robot's identity (nao/identity, config/identity.yaml), not here.

# RoboCupGameControlData version to accept: 18 (SPL 2024/2025) or 20 (the 2026 format).
# Packets of any other version are rejected and counted (DESIGN.md §6).
version: 18
# Address to receive on: 0.0.0.0 receives the GameController's broadcast on every interface.
listen_address: "0.0.0.0"
# GameController data port (GAMECONTROLLER_DATA_PORT).
port: 3838
# Port of the GameController that return packets are sent to (GAMECONTROLLER_RETURN_PORT).
return_port: 3939
# Return packet period; the GameController expects 0.5-2 Hz, 1 Hz by default.
return_period_s: 1.0
# Send return packets at all (off for tools that only listen).
send_returns: true
