# Node "camera": the NAO V6's two cameras through V4L2 (DESIGN §6). Every key is read.
driver: v4l2                 # v4l2 | fake (a paced test-pattern camera, for machines without one)
width: 640                   # YUYV 640x480, the nao::CameraImage size
height: 480
fps: 30.0                    # NAO V6 cameras: 30 Hz each
buffers: 4                   # mmap buffers per camera; the service holds at most one at a time
timestamp_offset_ms: 0.0     # added to the kernel capture stamp (e.g. to the exposure midpoint)
sensor_max_gap_ms: 50.0      # camera matrix from a nao/sensors frame at most this far from the image
retry_s: 1.0                 # reopen a failed camera this often
status_period_s: 1.0         # nao/camera_status period (frames, driver drops, restarts per camera); 0.1..1.5 s
stall_s: 1.0                 # a camera open but without a frame for this long is not streaming (health: camera)
fake_drop_every: 0           # driver "fake" only: lose every Nth frame in the driver (fault injection); 0: none
fake_stall_after: 0          # driver "fake" only: freeze after this many frames, open but silent (fault injection); 0: never
upper:
  enabled: true
  device: /dev/video0        # upper camera on the NAO V6
lower:
  enabled: true
  device: /dev/video1
# Extrinsic calibration of this robot (issue 17; docs/camera_calibration.md): corrections to the
# nominal camera mounting and to the IMU's torso angles, used for every camera matrix the node
# publishes. Zero here; a robot's own values come from config/robots/<robot>/camera.yaml, which
# `naostack-calibrate --write` writes. Degrees, each within +-10.
calibration:
  upper:
    roll_deg: 0.0            # about the optical axis
    pitch_deg: 0.0           # positive looks further down
    yaw_deg: 0.0             # positive turns left
  lower:
    roll_deg: 0.0
    pitch_deg: 0.0
    yaw_deg: 0.0
  body_roll_deg: 0.0         # added to the torso angle X (roll) from the IMU
  body_pitch_deg: 0.0        # added to the torso angle Y (pitch) from the IMU
controls:                    # V4L2 controls, applied in this order after the format
  auto_exposure: 1           # V4L2_EXPOSURE_MANUAL: fixed exposure, so field colours stay stable for the green classifier
  exposure: 100              # in 100 us units (10 ms: short enough against motion blur)
  gain: 32
  auto_white_balance: 0      # off: white balance from the temperature below
  white_balance_temperature: 4500  # K, hall lighting
