# The mall on a busy afternoon: shoppers walk across the walkways, one stops to look at a window
# display for a long while, a kiosk cart is parked in the atrium. Mildly noisy sensors.
robot: {turn_rate_deg_s: 180, speed_cm_s: 100, compass_noise_deg: 0.5, compass_bias_deg: 0.5,
        range_noise_cm: 1.0, range_dropout: 0.02, encoder_slip: 0.0, drift_cm_per_m: 0}
obstacles:
  - {walk: [[3, 2], [4, 2], [4, 3], [4, 4], [4, 5], [4, 6], [4, 7], [4, 8]], from_s: 4, step_s: 1.5}
  - {walk: [[13, 20], [13, 19], [13, 18], [13, 17], [13, 16], [13, 15], [14, 15], [15, 15]], from_s: 20, step_s: 2}
  - {cell: [4, 12], from_s: 0, to_s: 90}          # window shopper who stands still
  - {cell: [9, 20], from_s: 0}                     # a kiosk cart parked for the day
  - {walk: [[10, 3], [10, 2], [10, 1], [10, 0]], from_s: 30, step_s: 1}
