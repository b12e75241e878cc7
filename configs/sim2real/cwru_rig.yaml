# The CWRU rig, calibrated by `bearing calibrate` on a healthy record only:
#   source 97.mat (normal_0_97.mat), sha256 16bf48babcf1c7ac224bc1a81cd9eafdb27e42d5cf559761907e067e8eeadf3c, 1796 rpm, 48000 Hz
#   priors configs/sim2real/cwru_rig_priors.yaml
#   fit residual (model vs record broadband PSD, 14 modes): 2.78 dB RMS
#   direct term corner: 3028 Hz; ambient PSD 6.56e-06 (m/s^2)^2/Hz; electronic white 9.62e-09 (m/s^2)^2/Hz
#   mode    561.4 Hz  zeta 0.0487  gain 2.390
#   mode    950.6 Hz  zeta 0.0031  gain 0.222
#   mode   1557.6 Hz  zeta 0.0030  gain 0.058
#   mode   1940.4 Hz  zeta 0.0092  gain 0.348
#   mode   2636.1 Hz  zeta 0.0691  gain 1.687
#   mode   3194.7 Hz  zeta 0.0286  gain 1.353
#   mode   3775.3 Hz  zeta 0.0315  gain 0.843
#   mode   5036.1 Hz  zeta 0.0067  gain 0.329
#   mode   6896.4 Hz  zeta 0.0031  gain 0.104
#   mode   7656.0 Hz  zeta 0.0034  gain 0.160
#   mode   9102.2 Hz  zeta 0.0031  gain 0.090
#   mode  12451.4 Hz  zeta 0.1104  gain 0.094
#   mode  13495.2 Hz  zeta 0.0032  gain 0.116
#   mode  20359.7 Hz  zeta 0.1499  gain 0.240
#   strongest tones (m/s^2 RMS): 4144 Hz 0.418, 4264 Hz 0.294, 8409 Hz 0.151, 4384 Hz 0.139, 360 Hz 0.119, 1437 Hz 0.111
#   RMS: record 0.7128 m/s^2, simulated healthy rig 0.6800 m/s^2; kurtosis 2.764 / 2.837
#   12 kHz residual (simulated healthy rig vs record, broadband PSD 150 Hz - 5 kHz): 2.84 dB RMS
# Fault records were never used. See docs/sim2real.md.
name: cwru rig (calibrated)
bearing: 6205-2RS
operating:
  shaft_speed_hz: 29.9333
  radial_load_n: 300
structure:
  inner_ring:
    rotor_mass_kg: 3.0
  outer_ring:
    support:
      stiffness_x_n_per_m: 200000000.0
      stiffness_y_n_per_m: 200000000.0
      stiffness_rot_n_m_per_rad: 100.0
      damping_x_n_s_per_m: 350.0
      damping_y_n_s_per_m: 350.0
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
    direct_cutoff_hz: 3027.9
    modes:
    - frequency_hz: 561.37
      damping_ratio: 0.048667
      gain: 2.3901
    - frequency_hz: 950.6
      damping_ratio: 0.0031138
      gain: 0.22238
    - frequency_hz: 1557.6
      damping_ratio: 0.0030241
      gain: 0.057818
    - frequency_hz: 1940.4
      damping_ratio: 0.0091571
      gain: 0.3475
    - frequency_hz: 2636.1
      damping_ratio: 0.069148
      gain: 1.6869
    - frequency_hz: 3194.7
      damping_ratio: 0.028592
      gain: 1.3525
    - frequency_hz: 3775.3
      damping_ratio: 0.031481
      gain: 0.84329
    - frequency_hz: 5036.1
      damping_ratio: 0.0066879
      gain: 0.32902
    - frequency_hz: 6896.4
      damping_ratio: 0.0030932
      gain: 0.10382
    - frequency_hz: 7656.0
      damping_ratio: 0.0033766
      gain: 0.16021
    - frequency_hz: 9102.2
      damping_ratio: 0.0031232
      gain: 0.089653
    - frequency_hz: 12451.0
      damping_ratio: 0.11041
      gain: 0.093738
    - frequency_hz: 13495.0
      damping_ratio: 0.0031525
      gain: 0.11615
    - frequency_hz: 20360.0
      damping_ratio: 0.14989
      gain: 0.23981
  noise_floor:
    ambient_psd_m2_s4_per_hz: 6.5603e-06
    white_psd_m2_s4_per_hz: 9.617e-09
    pink_psd_at_1khz_m2_s4_per_hz: 0.0
    pink_low_hz: 1.0
    tones:
    - frequency_hz: 4144.4
      rms_m_s2: 0.4182
    - frequency_hz: 4264.1
      rms_m_s2: 0.2942
    - frequency_hz: 8408.6
      rms_m_s2: 0.15058
    - frequency_hz: 4383.8
      rms_m_s2: 0.13876
    - frequency_hz: 359.92
      rms_m_s2: 0.11914
    - frequency_hz: 1436.7
      rms_m_s2: 0.1106
    - frequency_hz: 688.31
      rms_m_s2: 0.095408
    - frequency_hz: 657.92
      rms_m_s2: 0.090908
    - frequency_hz: 540.15
      rms_m_s2: 0.085884
    - frequency_hz: 4024.7
      rms_m_s2: 0.083676
    - frequency_hz: 645.61
      rms_m_s2: 0.076938
    - frequency_hz: 161.67
      rms_m_s2: 0.074736
    - frequency_hz: 4190.1
      rms_m_s2: 0.074527
    - frequency_hz: 972.63
      rms_m_s2: 0.068041
    - frequency_hz: 598.48
      rms_m_s2: 0.066976
    - frequency_hz: 419.6
      rms_m_s2: 0.060108
    - frequency_hz: 449.02
      rms_m_s2: 0.059264
    - frequency_hz: 479.32
      rms_m_s2: 0.054009
    - frequency_hz: 2689.9
      rms_m_s2: 0.043764
    - frequency_hz: 191.55
      rms_m_s2: 0.040854
    - frequency_hz: 2556.8
      rms_m_s2: 0.039417
    - frequency_hz: 1078.4
      rms_m_s2: 0.038018
    - frequency_hz: 147.72
      rms_m_s2: 0.037125
    - frequency_hz: 718.69
      rms_m_s2: 0.036784
simulation:
  duration_s: 1.0
  warmup_s: 0.05
  method: ark436l2sa
  acceleration: averaged
  rtol: 1.0e-05
seed: 97
