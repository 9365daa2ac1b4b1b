# naostack-monitor (monitor/): the team laptop's monitoring tool (paper §5.1: robots "remain
# connected to a computer that runs a monitoring tool"; §5.2: robot health and the match protocol).

address: 127.0.0.1        # served on localhost only by default; --address 0.0.0.0 to share it
port: 8088                # HTTP port of the web page (--port)
offline_after_s: 2.5      # no team/health sample (1 Hz) for this long: offline, even before the
                          # 3 s liveliness lease of the health QoS profile runs out
overheard_offline_after_s: 35.0  # game mode: no team message for this long: offline (heartbeats come every 15 s)
max_robots: 64            # rows kept; the oldest offline robot is dropped first
max_event_clients: 32     # concurrent pages (server-sent event streams); a new one ends the oldest
push_interval_s: 0.2      # at most 5 page updates a second per page (thumbnails come at 2-10 Hz)
protocol_csv: match_protocol.csv   # match protocol, one line per event, appended (--protocol)
