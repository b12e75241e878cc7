# The drive-end training design with round pits for the race faults (evaluation 11,
# docs/sim2real.md): domain.yaml with the values below in place of its own
# (`scripts/sim2real.py --domain configs/sim2real/domain_pit.yaml`). A mapping here merges
# into domain.yaml's key by key; a range or any other value replaces domain.yaml's whole;
# `null` removes the key.
#
# Why: CWRU's faults are round EDM pits 0.18-0.71 mm across, narrower than the ball's
# contact ellipse across the track (1.15 mm at 150 N on the 6205's outer race). The race
# beside such a pit keeps carrying the ball, which sinks 2-3 times less than onto the edges
# of a slot across the whole contact, domain.yaml's race faults (`shape: pit`,
# bearing_cli/pit.py, docs/model.md §15). The pit has no edge elements, so its edge radius
# is not drawn. Nothing here was chosen from real fault recordings.
#
# Not shipped: its simulated leave-one-condition-out (89.8 % of 256 runs) missed the rule
# fixed before evaluation 11 (within 3 points of domain.yaml's 93.4 %), and on the real
# records it moved nothing it was meant to (docs/sim2real.md, evaluation 11).
extends: domain.yaml

classes:
  inner:
    faults: [{kind: local_defect, surface: inner_race, position_deg: 0, width_mm: 0.3,
              shape: pit}]
    params:
      faults.0.edge_radius_mm: null
  outer:
    faults: [{kind: local_defect, surface: outer_race, position_deg: 270, width_mm: 0.3,
              shape: pit}]
    params:
      faults.0.edge_radius_mm: null
