# Processing node (hsi_acquisition/processing_node.py). Bridge and subject come from the
# trial info; these are fall-backs and overrides.
processing:
  ros__parameters:
    preset: monash            # used until a trial info names the bridge
    subject_mass_kg: 0.0      # kg; 0 = take it from the trial info
    inertial_mass_kg: 0.0     # kg; 0 = the preset's M_I (610 kg covered Monash)
    expect_insoles: true
    max_wait_blocks: 25       # blocks (1.25 s at 25-sample blocks) to wait for a late device
