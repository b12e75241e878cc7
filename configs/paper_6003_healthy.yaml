# The paper's pump bearing (6003) at 530 Hz, healthy, with the 100 N unbalance of the
# paper's validation case and a small radial preload (20 N). The rotor is vertical, so gravity
# acts along the axis and is off in the bearing plane.
name: 6003 at 530 Hz, 100 N unbalance, healthy
bearing: "6003"
operating:
  shaft_speed_hz: 530
  radial_load_n: 20
  unbalance_n: 100
  gravity: {enabled: false}
sensor:
  sample_rate_hz: 100000
  channels: [outer_ring.accel_x, outer_ring.accel_y]
simulation:
  duration_s: 0.1
  warmup_s: 0.01
seed: 1
