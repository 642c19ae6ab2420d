# Channel map of the `hsi daq-sim` stream (simulated lab or a replayed bag): the DAQ devices of
# docs/CONTRACTS.md side by side in their order, already in SI units (scale 1, offset 0).
# SI value = scale * raw + offset. Load with drivers.channel_map.load_channel_map(path).
channel_map:
  sample_rate_hz: 500.0
  stream_channels: 13
  devices:
    load_cells:
      channels:
      - name: lc1
        column: 0
        scale: 1.0
        offset: 0.0
        unit: N
      - name: lc2
        column: 1
        scale: 1.0
        offset: 0.0
        unit: N
      - name: lc3
        column: 2
        scale: 1.0
        offset: 0.0
        unit: N
      - name: lc4
        column: 3
        scale: 1.0
        offset: 0.0
        unit: N
    force_plate:
      channels:
      - name: Fx
        column: 4
        scale: 1.0
        offset: 0.0
        unit: N
      - name: Fy
        column: 5
        scale: 1.0
        offset: 0.0
        unit: N
      - name: Fz
        column: 6
        scale: 1.0
        offset: 0.0
        unit: N
      - name: Mx
        column: 7
        scale: 1.0
        offset: 0.0
        unit: N*m
      - name: My
        column: 8
        scale: 1.0
        offset: 0.0
        unit: N*m
      - name: Mz
        column: 9
        scale: 1.0
        offset: 0.0
        unit: N*m
    accelerometers:
      channels:
      - name: acc_mid_left
        column: 10
        scale: 1.0
        offset: 0.0
        unit: m/s^2
      - name: acc_mid_right
        column: 11
        scale: 1.0
        offset: 0.0
        unit: m/s^2
    trigger:
      channels:
      - name: trigger
        column: 12
        scale: 1.0
        offset: 0.0
        unit: V
