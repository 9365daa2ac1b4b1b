# Flow controllers of the asynchronous writer profiles. Fast DDS 2.9's XML parser has no
# flow_controller_descriptor_list (2.10 added it), so the runtime reads them here and attaches
# them to the participant and to writers of the named profiles.
controllers:
  logging_fc:                  # thumbnails, logger status to the laptop: 2 MB/s
    max_bytes_per_period: 20000
    period_ms: 10
  health_fc:                   # team health over Wi-Fi: 50 kB/s per participant
    max_bytes_per_period: 5000
    period_ms: 100
profiles:                      # writer profile -> controller
  logging: logging_fc
  health: health_fc
