# The paper's second case (Strackeljan, Goreczka, Doguer, sec. 4, Figs. 10-11): the pump's
# 6003 at 576 Hz with a 1 mm local defect on the outer race. Same mounting as
# paper_6003_healthy.yaml (100 N unbalance, a small radial preload, vertical rotor so gravity
# is axial and off in the bearing plane). The defect sits in the load zone (the preload
# points to 270 deg); its bottom is never touched (no depth_um: the ball centre drops
# 44.9 um into a 1 mm gap), and its edges are rounded with 0.05 mm.
# Expect bursts every 1/BPFO = 0.43 ms that have not died out when the next one arrives,
# and an envelope line at Z x the simulated cage speed (2352 Hz kinematic at zero contact
# angle; the paper reports 2384 Hz, see docs/faults.md).
name: 6003 at 576 Hz, 1 mm outer-race defect, 100 N unbalance
bearing: "6003"
operating:
  shaft_speed_hz: 576
  radial_load_n: 20
  unbalance_n: 100
  gravity: {enabled: false}
faults:
  - kind: local_defect
    surface: outer_race
    position_deg: 270
    width_mm: 1.0
    edge_radius_mm: 0.05
    n_edge_elements: 1
sensor:
  sample_rate_hz: 100000
  channels: [outer_ring.accel_x, outer_ring.accel_y]
simulation:
  duration_s: 0.1
  warmup_s: 0.01
seed: 1
