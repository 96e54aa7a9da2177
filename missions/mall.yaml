# yaml-language-server: $schema=mission.schema.json
# Shopping-mall patrol (the paper's first use): shops along the north and south walls, kiosks and a
# fountain in the atrium, pillars in the walkways. The robot checks eight points and returns.
version: 1
name: mall-patrol
map:
  cell_size_cm: 60.96          # 2 x 2 ft cells, as in the paper
  grid: |
    ####..####..####..####..####..
    ####..####..####..####..####..
    ####..####..####..####..####..
    ..............................
    ..............................
    ..#........#.......#.......#..
    ..............................
    .....####....####....####.....
    .....####....####....####.....
    .............####.............
    .............####.............
    .....####....####....####.....
    .....####....####....####.....
    ..............................
    ..#........#.......#.......#..
    ..............................
    ..............................
    ####..####..####..####..####..
    ####..####..####..####..####..
    ####..####..####..####..####..
keypoints:
  entrance: [9, 0]
  shoes: [3, 4]
  books: [3, 17]
  cafe: [3, 29]
  toys: [16, 10]
  pharmacy: [16, 22]
  atrium: [9, 18]
  info-desk: [13, 11]
start: entrance
start_facing: right
bearings: {forward: 352.0, right: 83.5, backward: 171.0, left: 262.5}   # measured on site; not 90 deg apart
planner: {tsp: auto, seed: 7}
behaviour:
  heading_tolerance_deg: 2
  obstacle_range_cm: 100       # the paper's ultrasonic is trusted below 100 cm
  obstacle_wait_s: 5
  forward_pwm: 0.6
  turn_pwm: 0.3
  blocked_ttl_s: 60
  mission_timeout_s: 1800
robot: {wheel_circumference_cm: 20.4, encoder_counts_per_rev: 20, edges: rising}
drivers:
  compass: {chip: auto, bus: 1, declination_deg: 0.0}
  rangefinder: {trigger: 23, echo: 24}
  encoders: {left: 17, right: 27}
  motors: {left: [5, 6], right: [13, 19]}
