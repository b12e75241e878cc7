# The paper's first case (Strackeljan, Goreczka, Doguer, sec. 4.1, Figs. 7-9): the pump's
# 6003 at 530 Hz with a 100 N unbalance and generalised roughness of the outer race, 1.3 um
# largest deviation as a sum of 50 random sinusoids (paper eqs. 3-5; the paper's Fig. 3
# used 50 components). Same mounting as paper_6003_healthy.yaml (vertical rotor: gravity
# axial, off in the plane; a small radial preload). Orders 2-60 put the ball-pass
# excitation k x f_cage up to 13 kHz, over the 8-10 kHz band the paper measured, where the
# outer ring rings on its support (8.5 kHz).
# Expect the 530 Hz line, energy in 8-10 kHz and peaks of the order of 10^3 m/s^2.
name: 6003 at 530 Hz, 100 N unbalance, 1.3 um outer-race roughness
bearing: "6003"
operating:
  shaft_speed_hz: 530
  radial_load_n: 20
  unbalance_n: 100
  gravity: {enabled: false}
faults:
  - kind: roughness
    surface: outer_race
    max_deviation_um: 1.3
    n_components: 50
    order_min: 2
    order_max: 60
sensor:
  sample_rate_hz: 100000
  channels: [outer_ring.accel_x, outer_ring.accel_y]
simulation:
  duration_s: 0.1
  warmup_s: 0.01
seed: 1
