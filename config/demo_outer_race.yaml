# Demo scenario: 0.1778 mm (0.007 in, as CWRU record 130) outer-race defect at 6 o'clock,
# centred in the load zone; envelope line at BPFO = 104.4 Hz (paper Fig. 14).
/**:
  ros__parameters:
    shaft_speed_rpm: 1750.0
    radial_load: 450.0
    defect.location: outer
    defect.width: 0.0001778
    defect.depth: 0.0001778
    defect.angle_deg: 180.0
