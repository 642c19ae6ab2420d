# Channel map of the Monash lab DAQ (thesis 5.2): 16 analogue inputs in volts.
# SI value = scale * raw + offset; scale in SI unit per volt from the amplifier calibration
# sheets (HBM C10 load cells via their amplifiers, Bertec FP4060-07 amplifier, ICP
# accelerometers). Columns 13-15 are spare inputs and are not published.
# Replace the scale/offset values with the current calibration before a campaign.
channel_map:
  sample_rate_hz: 500.0
  stream_channels: 16
  devices:
    load_cells:
      channels:
        - {name: lc1, column: 0, scale: 2000.0, offset: 0.0, unit: N}
        - {name: lc2, column: 1, scale: 2000.0, offset: 0.0, unit: N}
        - {name: lc3, column: 2, scale: 2000.0, offset: 0.0, unit: N}
        - {name: lc4, column: 3, scale: 2000.0, offset: 0.0, unit: N}
    force_plate:
      channels:
        - {name: Fx, column: 4, scale: 500.0, offset: 0.0, unit: N}
        - {name: Fy, column: 5, scale: 500.0, offset: 0.0, unit: N}
        - {name: Fz, column: 6, scale: 1000.0, offset: 0.0, unit: N}
        - {name: Mx, column: 7, scale: 250.0, offset: 0.0, unit: N*m}
        - {name: My, column: 8, scale: 250.0, offset: 0.0, unit: N*m}
        - {name: Mz, column: 9, scale: 100.0, offset: 0.0, unit: N*m}
    accelerometers:
      channels:
        # 1 V/g sensors, positive up (accelerometer sign, docs/CONTRACTS.md): 9.80665 m/s^2 per V
        - {name: acc_mid_left, column: 10, scale: 9.80665, offset: 0.0, unit: m/s^2}
        - {name: acc_mid_right, column: 11, scale: 9.80665, offset: 0.0, unit: m/s^2}
    trigger:
      channels:
        - {name: trigger, column: 12, scale: 1.0, offset: 0.0, unit: V}
