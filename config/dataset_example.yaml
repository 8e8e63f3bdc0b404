# Example grid for `bearing-sim dataset` (docs/DATASETS.md): CWRU-like operating points,
# healthy and the three defect locations at two sizes, two seeds each.
#   bearing-sim dataset dataset_example.yaml --out cwru_like
# 3 speeds x 2 loads x 4 locations x 2 widths x 2 seeds = 96 scenarios of 10 s (16 min of
# 12 kHz signal). Healthy scenarios repeat for each width (the width of no defect changes
# nothing but the recorded parameter): keep them or filter the manifest on `healthy`.

base:                           # fixed for every scenario: bearing_sim parameter names
  defect.depth: 0.1778e-3       # m
  defect.angle_deg: 180.0       # outer race defect at 6 o'clock, in the load zone
  defect.shape: pit

grid:                           # axes: every combination is a scenario (last varies fastest)
  shaft_speed_rpm: [1797, 1772, 1750]           # CWRU's 0-2 hp speeds (1730 rpm at 450 N
                                                # finds no static equilibrium: docs/DATASETS.md)
  radial_load: [450.0, 800.0]                   # N
  defect.location: [none, outer, inner, ball]
  defect.width: [0.1778e-3, 0.3556e-3]          # m: 0.007 in and 0.014 in

duration: 10.0                  # simulated seconds per scenario
seeds: [0, 1]                   # the model's random sources (roughness, noise, ball turns)
