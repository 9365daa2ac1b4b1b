# gamecontroller: bridge between the RoboCup GameController (UDP) and game/state.
# Robot-specific values (team_number, player_number) are set per robot by `naostack deploy`
# through an overlay (config/robots/<robot>/gamecontroller.yaml) from config/robots.yaml.

# RoboCupGameControlData version to accept: 18 (SPL 2024/2025) or 20 (the 2026 format).
# Packets of any other version are rejected and counted (DESIGN.md §6).
version: 18
# Our team number: packets in which neither team is ours are rejected (another field's game).
# 5 is B-Human's SPL team number (the paper's team); every robot gets its own via the overlay.
team_number: 5
# Our player number (1-based), sent in the return packet.
player_number: 1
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
