# Overlay of the robot stack's logger (config/stacks/robot.yaml): the logger is team-facing (its
# thumbnails go to the monitor), so it runs on the network profile and does not read the actuator
# topics nao/joint_command and nao/leds; every other topic of config/logger.yaml is logged.
topics: [nao/sensors, nao/odometry, nao/field_boundary, nao/visual_obstacles, nao/us_obstacles, nao/obstacle_model,
         nao/hal_status, nao/camera_status, nao/service_status, team/health, game/state, sim/ground_truth]
