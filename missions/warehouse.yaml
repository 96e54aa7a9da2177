# yaml-language-server: $schema=mission.schema.json
# Warehouse picking round: 64 x 64 cells of racks in long aisles with cross-aisles, twenty bins to
# visit from the loading dock. The map lives in its own file.
version: 1
name: warehouse-round
map:
  file: maps/warehouse.txt
keypoints:
  dock: [61, 2]
  bin-01: [4, 3]
  bin-02: [10, 6]
  bin-03: [18, 8]
  bin-04: [25, 11]
  bin-05: [33, 13]
  bin-06: [40, 16]
  bin-07: [47, 18]
  bin-08: [55, 21]
  bin-09: [12, 26]
  bin-10: [28, 28]
  bin-11: [36, 31]
  bin-12: [45, 33]
  bin-13: [52, 36]
  bin-14: [8, 38]
  bin-15: [20, 41]
  bin-16: [31, 43]
  bin-17: [44, 46]
  bin-18: [57, 48]
  bin-19: [15, 51]
  bin-20: [38, 58]
start: dock
bearings: {forward: 0.0, right: 90.0, backward: 180.0, left: 270.0}
planner: {tsp: auto, seed: 1}
behaviour:
  mission_timeout_s: 7200
