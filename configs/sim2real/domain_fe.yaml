# Domain randomisation for the CWRU fan-end bearing (6203-2RS): domain.yaml with the
# values below in place of its own (`scripts/sim2real.py --end fan`). A mapping here merges
# into domain.yaml's key by key; a range (a mapping with `dist`) or any other value
# replaces domain.yaml's whole. Nothing here was chosen from real fault recordings (they
# are test data only); every range of domain.yaml not named here holds for the fan end as
# argued there, and docs/sim2real.md ("The fan-end bearing") says why for each.
extends: domain.yaml

# Scenario used when no calibrated rig file exists.
base:
  name: cwru fan-end sim2real
  bearing: 6203-2RS

common:
  # The fan-end bearing carries the rotor's other weight share (the same ~100 N that
  # domain.yaml's range starts from: the rotor core sits between the bearings) and the fan's
  # weight and unbalance (a few N), but no coupling: the drive end's misalignment and
  # coupling forces, which take its range to ~15 % of the 6205's rating, are absent. The
  # upper end is ~10 % of the 6203's dynamic rating (9.95 kN, SKF), for the rotor's
  # unbalance response and the magnetic pull of an eccentric air gap. Log-uniform over
  # 100-1000 N (the priors' 300 N near its geometric centre).
  operating.radial_load_n: {dist: loguniform, low: 100, high: 1000}
  # The shaft and rotor's share moving with the inner ring: as a rigid body the rotor's
  # other half plus the fan, 2-5 kg as at the drive end (domain.yaml); at kHz the shaft
  # bends and less follows the ring, down to the seat's own shaft segment, which is thinner
  # here (17 mm bore, about 80 mm: 0.14 kg against the drive end's 0.3 kg). Log-uniform
  # over 0.15-6 kg (cwru_fe_rig_priors.yaml: 3 kg).
  structure.inner_ring.rotor_mass_kg: {dist: loguniform, low: 0.15, high: 6.0}
  # Preload or clearance, as domain.yaml argues for the drive end, with the 6203's numbers:
  # SKF's spring 85-170 N for the 17 mm bore is 0 to -9.8 um of equivalent clearance
  # (bearing_cli/preload.py), ISO 5753-1 group N for a 10-18 mm bore 3-18 um.
  bearing.clearance_um: {dist: uniform, low: -9.8, high: 18.0}

classes:
  rolling_element:
    params:
      faults.0.ball_index: {dist: integer, low: 0, high: 7}       # which of the 8 balls
