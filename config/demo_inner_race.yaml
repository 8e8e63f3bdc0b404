# Demo scenario: 0.1778 mm (0.007 in, as CWRU record 105) inner-race defect turning with the
# shaft; envelope line at BPFI = 158.1 Hz with +-29.2 Hz sidebands (paper Fig. 12).
/**:
  ros__parameters:
    shaft_speed_rpm: 1750.0
    radial_load: 450.0
    defect.location: inner
    defect.width: 0.0001778
    defect.depth: 0.0001778
