# Demo scenario: healthy SKF 6205 at 1750 rpm, 450 N (the paper's reference point).
# Combine with the full default set:  --params-file config/skf6205.yaml --params-file <this>
/**:
  ros__parameters:
    shaft_speed_rpm: 1750.0
    radial_load: 450.0
    defect.location: none
