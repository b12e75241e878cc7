# Demo sweep (about a minute on two cores): a 6205-2RS at five shaft speeds, healthy and
# with a 0.5 mm local defect on each race and on one ball, three repeats each (the sensor
# noise differs between repeats: every run has its own seed). 60 runs of 0.8 s at 20 kHz.
#   bearing sweep configs/demo_sweep.yaml -o demo.h5 --dry-run   # the grid and its cost
#   bearing sweep configs/demo_sweep.yaml -o demo.h5             # run it (all cores)
#   bearing info demo.h5
name: demo sweep
bearing: 6205-2RS
operating:
  shaft_speed_hz: 30
  radial_load_n: 300
sensor:
  sample_rate_hz: 20000
  channels: [outer_ring.accel_x, outer_ring.accel_y]
  noise: {accel_rms_m_s2: 0.2}
simulation:
  duration_s: 0.8
  warmup_s: 0.02
  # The CWRU config's integrator at its 48 kHz tolerance, which covers a 20 kHz record's
  # band: the defaults before `auto` (dopri5, sampled accelerations, rtol 1e-4) are not
  # converged on a 6205 at 300 N (docs/integrators.md), and take several times the time.
  # Since session 13 `auto` takes the same at 20 kHz; named here, the runs keep their ids
  method: ark436l2sa
  acceleration: averaged
  rtol: 1.0e-5
seed: 42
sweep:
  grid:
    operating.shaft_speed_hz: {start: 20, stop: 40, num: 5}
  zip:
    - name: [healthy, inner race defect, outer race defect, ball defect]
      faults:
        - []
        - [{kind: local_defect, surface: inner_race, width_mm: 0.5}]
        - [{kind: local_defect, surface: outer_race, width_mm: 0.5}]
        - [{kind: local_defect, surface: ball, ball_index: 0, width_mm: 0.5}]
  repeats: 3
