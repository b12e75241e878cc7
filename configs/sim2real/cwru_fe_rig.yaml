# The CWRU rig, calibrated by `bearing calibrate` on a healthy record only:
#   source 97.mat (normal_0_97.mat), sha256 16bf48babcf1c7ac224bc1a81cd9eafdb27e42d5cf559761907e067e8eeadf3c, 1796 rpm, 48000 Hz, channel fan_end.accel
#   priors configs/sim2real/cwru_fe_rig_priors.yaml
#   fit residual (model vs record broadband PSD, 12 modes): 3.65 dB RMS
#   direct term corner: 3057 Hz; ambient PSD 1.11e-06 (m/s^2)^2/Hz; electronic white 9.62e-09 (m/s^2)^2/Hz
#   mode    177.7 Hz  zeta 0.0682  gain 2.553
#   mode    576.7 Hz  zeta 0.0769  gain 7.247
#   mode    858.0 Hz  zeta 0.0351  gain 5.418
#   mode   2017.4 Hz  zeta 0.0478  gain 2.893
#   mode   2519.3 Hz  zeta 0.0193  gain 2.674
#   mode   3223.6 Hz  zeta 0.0728  gain 2.662
#   mode   3927.0 Hz  zeta 0.0218  gain 6.020
#   mode   4291.8 Hz  zeta 0.0061  gain 1.211
#   mode   4376.4 Hz  zeta 0.0030  gain 1.555
#   mode   5714.8 Hz  zeta 0.0042  gain 0.491
#   mode   5794.9 Hz  zeta 0.0065  gain 0.263
#   mode  21850.0 Hz  zeta 0.1500  gain 1.273
#   strongest tones (m/s^2 RMS): 4144 Hz 0.400, 4025 Hz 0.341, 4384 Hz 0.193, 8409 Hz 0.189, 568 Hz 0.141, 360 Hz 0.139
#   RMS: record 0.7712 m/s^2, simulated healthy rig 0.7778 m/s^2; kurtosis 2.760 / 2.996
#   12 kHz residual (simulated healthy rig vs record, broadband PSD 150 Hz - 5 kHz): 2.98 dB RMS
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
    direct_cutoff_hz: 3056.5
    modes:
    - frequency_hz: 177.65
      damping_ratio: 0.068176
      gain: 2.5535
    - frequency_hz: 576.66
      damping_ratio: 0.076922
      gain: 7.2474
    - frequency_hz: 857.98
      damping_ratio: 0.035106
      gain: 5.4182
    - frequency_hz: 2017.4
      damping_ratio: 0.047757
      gain: 2.893
    - frequency_hz: 2519.3
      damping_ratio: 0.019275
      gain: 2.674
    - frequency_hz: 3223.6
      damping_ratio: 0.072799
      gain: 2.6624
    - frequency_hz: 3927.0
      damping_ratio: 0.021753
      gain: 6.0197
    - frequency_hz: 4291.8
      damping_ratio: 0.0061225
      gain: 1.2109
    - frequency_hz: 4376.4
      damping_ratio: 0.003
      gain: 1.5551
    - frequency_hz: 5714.8
      damping_ratio: 0.0041764
      gain: 0.49082
    - frequency_hz: 5794.9
      damping_ratio: 0.0064778
      gain: 0.26251
    - frequency_hz: 21850.0
      damping_ratio: 0.15
      gain: 1.2728
  noise_floor:
    ambient_psd_m2_s4_per_hz: 1.1142e-06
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
seed: 97
