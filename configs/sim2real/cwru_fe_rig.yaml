# The CWRU rig, calibrated by `bearing calibrate` on a healthy record only:
#   source 97.mat (normal_0_97.mat), sha256 16bf48babcf1c7ac224bc1a81cd9eafdb27e42d5cf559761907e067e8eeadf3c, 1796 rpm, 48000 Hz, channel fan_end.accel
#   priors configs/sim2real/cwru_fe_rig_priors.yaml
#   fit residual (model vs record broadband PSD, 12 modes): 3.69 dB RMS
#   direct term corner: 1567 Hz; ambient PSD 4.35e-06 (m/s^2)^2/Hz; electronic white 9.62e-09 (m/s^2)^2/Hz
#   mode    579.7 Hz  zeta 0.0562  gain 3.506
#   mode    837.7 Hz  zeta 0.0294  gain 3.154
#   mode   2016.9 Hz  zeta 0.1095  gain 1.475
#   mode   2521.0 Hz  zeta 0.0198  gain 1.490
#   mode   3199.9 Hz  zeta 0.0825  gain 1.459
#   mode   3935.3 Hz  zeta 0.0219  gain 3.197
#   mode   4310.9 Hz  zeta 0.0094  gain 0.781
#   mode   5133.8 Hz  zeta 0.0044  gain 0.002
#   mode   5718.7 Hz  zeta 0.0039  gain 0.269
#   mode   5811.7 Hz  zeta 0.0030  gain 0.111
#   mode   5851.4 Hz  zeta 0.0030  gain 0.230
#   mode  21850.0 Hz  zeta 0.1500  gain 0.644
#   strongest tones (m/s^2 RMS): 4144 Hz 0.400, 4025 Hz 0.341, 4384 Hz 0.193, 8409 Hz 0.189, 568 Hz 0.141, 360 Hz 0.139
#   RMS: record 0.7712 m/s^2, simulated healthy rig 0.7614 m/s^2; kurtosis 2.760 / 2.765
#   12 kHz residual (simulated healthy rig vs record, broadband PSD 150 Hz - 5 kHz): 3.04 dB RMS
# Fault records were never used. See docs/sim2real.md.
name: cwru rig (calibrated)
bearing: 6203-2RS
operating:
  shaft_speed_hz: 29.9333
  radial_load_n: 300
structure:
  inner_ring:
    rotor_mass_kg: 3.0
  outer_ring:
    support:
      stiffness_x_n_per_m: 160000000.0
      stiffness_y_n_per_m: 160000000.0
      stiffness_rot_n_m_per_rad: 100.0
      damping_x_n_s_per_m: 230.0
      damping_y_n_s_per_m: 230.0
      damping_rot_n_m_s_per_rad: 0.005
  housing:
    mass_kg: 4.0
    inertia_kg_m2: 0.02
    support:
      stiffness_x_n_per_m: 6300000.0
      stiffness_y_n_per_m: 6300000.0
      stiffness_rot_n_m_per_rad: 3200.0
      damping_x_n_s_per_m: 500.0
      damping_y_n_s_per_m: 500.0
      damping_rot_n_m_s_per_rad: 2.5
sensor:
  sample_rate_hz: 12000
  channels:
  - sensor.accel_y
  path:
    gain: 1.0
    direct_gain: 1.0
    direct_cutoff_hz: 1566.8
    modes:
    - frequency_hz: 579.74
      damping_ratio: 0.05618
      gain: 3.5063
    - frequency_hz: 837.7
      damping_ratio: 0.029435
      gain: 3.154
    - frequency_hz: 2016.9
      damping_ratio: 0.10947
      gain: 1.4746
    - frequency_hz: 2521.0
      damping_ratio: 0.019778
      gain: 1.4901
    - frequency_hz: 3199.9
      damping_ratio: 0.082462
      gain: 1.4595
    - frequency_hz: 3935.3
      damping_ratio: 0.021863
      gain: 3.1965
    - frequency_hz: 4310.9
      damping_ratio: 0.0093543
      gain: 0.78145
    - frequency_hz: 5133.8
      damping_ratio: 0.0043862
      gain: 0.0019126
    - frequency_hz: 5718.7
      damping_ratio: 0.0039479
      gain: 0.26899
    - frequency_hz: 5811.7
      damping_ratio: 0.0030001
      gain: 0.11144
    - frequency_hz: 5851.4
      damping_ratio: 0.003
      gain: 0.22975
    - frequency_hz: 21850.0
      damping_ratio: 0.15
      gain: 0.64353
  noise_floor:
    ambient_psd_m2_s4_per_hz: 4.3534e-06
    white_psd_m2_s4_per_hz: 9.617e-09
    pink_psd_at_1khz_m2_s4_per_hz: 0.0
    pink_low_hz: 1.0
    tones:
    - frequency_hz: 4144.4
      rms_m_s2: 0.40047
    - frequency_hz: 4024.7
      rms_m_s2: 0.34068
    - frequency_hz: 4383.8
      rms_m_s2: 0.19333
    - frequency_hz: 8408.6
      rms_m_s2: 0.18895
    - frequency_hz: 568.4
      rms_m_s2: 0.14125
    - frequency_hz: 359.97
      rms_m_s2: 0.13907
    - frequency_hz: 808.03
      rms_m_s2: 0.12714
    - frequency_hz: 837.82
      rms_m_s2: 0.10005
    - frequency_hz: 1077.2
      rms_m_s2: 0.08485
    - frequency_hz: 540.14
      rms_m_s2: 0.07858
    - frequency_hz: 4190.1
      rms_m_s2: 0.075066
    - frequency_hz: 4264.1
      rms_m_s2: 0.074569
    - frequency_hz: 3978.5
      rms_m_s2: 0.071448
    - frequency_hz: 866.48
      rms_m_s2: 0.071224
    - frequency_hz: 1106.9
      rms_m_s2: 0.068433
    - frequency_hz: 8288.9
      rms_m_s2: 0.064028
    - frequency_hz: 657.93
      rms_m_s2: 0.062952
    - frequency_hz: 598.82
      rms_m_s2: 0.059175
    - frequency_hz: 191.65
      rms_m_s2: 0.05688
    - frequency_hz: 645.64
      rms_m_s2: 0.056721
    - frequency_hz: 161.54
      rms_m_s2: 0.056176
    - frequency_hz: 449.01
      rms_m_s2: 0.054995
    - frequency_hz: 419.34
      rms_m_s2: 0.053122
    - frequency_hz: 897.13
      rms_m_s2: 0.052302
simulation:
  duration_s: 1.0
  warmup_s: 0.05
  method: ark436l2sa
  acceleration: averaged
  rtol: 1.0e-05
seed: 97
