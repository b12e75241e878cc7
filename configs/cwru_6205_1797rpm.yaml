# The CWRU Bearing Data Center rig, simulated: the drive-end 6205-2RS JEM SKF at 1797 rpm
# (29.95 Hz, 0 hp motor load), healthy and with the 0.007 in (0.1778 mm) EDM faults of the
# real set on the inner race, the outer race (centred at 6 o'clock, in the load zone) and
# one ball, recorded by a 12 kHz and a 48 kHz drive-end accelerometer (two runs per
# condition, one per sensor rate). The real faults are 0.011 in deep; a ball resting on
# the edges of a 0.18 mm gap sinks about 1 um, so the bottom is never touched and the
# depth is left out (bearing_cli.faults). The rig does not document the radial load on
# the drive-end bearing: 300 N stands for the rotor weight share and belt-free coupling;
# gravity acts in the bearing plane (horizontal shaft). Labels are those of bearing-datasets
# (fault_type normal / inner / outer / rolling_element, fault_size_mm 0.1778), so the
# signals table concatenates with the real CWRU metadata.
#   bearing sweep configs/cwru_6205_1797rpm.yaml -o cwru_sim.h5
name: cwru-sim 6205-2RS 1797 rpm
bearing: 6205-2RS
operating:
  shaft_speed_hz: 29.95
  radial_load_n: 300
sensor:
  sample_rate_hz: 12000
  channels: [outer_ring.accel_x, outer_ring.accel_y]
  noise: {accel_rms_m_s2: 0.05}
simulation:
  duration_s: 1.0
  warmup_s: 0.05
  # The tolerance follows the band the sensor records: the sweep below runs 12 kHz at rtol
  # 1e-4 and 48 kHz at 1e-5 (this base value). ark436l2sa at 1e-4 agrees with dopri5 at 1e-6
  # at 12 kHz on every statistic of the healthy, inner, outer and ball runs and the
  # calibrated rig (2 x 12 independent starts) with 35 % fewer evaluations than at 1e-5.
  # 3e-4 (45 % fewer) passes the same criterion but reads every ball line 0.14-0.45 dB high
  # in both families, a bias; at 48 kHz it reads the defects' in-band RMS and 5-20 kHz
  # envelope lines 0.3-0.65 dB high, and 1e-3 fails at 12 kHz (docs/integrators.md, "The
  # tolerance by the recorded band")
  rtol: 1.0e-5
  # ark436l2sa (IMEX, the balls' damping implicit) agrees with dopri5 at rtol 1e-6 on every
  # run below over 2 x 12 independent starts (in band, 10-500 Hz, every envelope line of the
  # defects) and takes 2.2-2.6x fewer steps, 1.9-2.5x fewer evaluations. Its one
  # disagreement, extra shaft-rate content at 48 kHz, showed only in sampled accelerations
  # (force over mass reads its long steps' state error there; the displacement agrees) and
  # is gone with `acceleration: averaged` (docs/integrators.md, "The 48 kHz artefact was the
  # recording")
  method: ark436l2sa
  # averaged: the accelerations are second differences of the recorded displacement, not
  # force over mass sampled at 4 x the rate. Sampled, a 12 kHz record folds the balls'
  # contact modes and the edge impacts (48 kHz before the FIR) into its low band: on the
  # same trajectory 5-1000 Hz read +4 to +61 dB above the converged record and a defect's
  # kurtosis up to 55 % high; averaged, oversampling 4 agrees with 32 within 0.02 dB in every
  # band (scripts/aliasing.py; docs/model.md, "How accelerations are recorded")
  acceleration: averaged
seed: 1797
sweep:
  zip:
    - sensor.sample_rate_hz: [12000, 48000]
      simulation.rtol: [1.0e-4, 1.0e-5]
    - name: [healthy, inner race 0.007 in, outer race 0.007 in @ 6:00, ball 0.007 in]
      faults:
        - []
        - [{kind: local_defect, surface: inner_race, position_deg: 270, width_mm: 0.1778}]
        - [{kind: local_defect, surface: outer_race, position_deg: 270, width_mm: 0.1778}]
        - [{kind: local_defect, surface: ball, ball_index: 0, position_deg: 0,
            width_mm: 0.1778}]
