# Legacy import mapping for MATLAB trial files (hsi import FOLDER --mapping THIS.yaml).
# One .mat file = one trial. `variable` names a MATLAB variable; `column` a column of a matrix.
# SI value = scale * stored + offset. Constants may replace {variable: ...} anywhere.
legacy_import:
  block_size: 25                 # samples per block (50 ms at 500 Hz, as the simulator)
  sample_rate_hz: {variable: fs}
  trial_id: {variable: trial_id}
  info:
    subject_id: {variable: subject_id}
    subject_mass_kg: {variable: subject_mass_kg}
    target_pacing_hz: {variable: target_pacing_hz}
    bridge_preset: monash
  devices:
    load_cells:
      channels:
        - {name: lc1, variable: LC, column: 0, unit: N}
        - {name: lc2, variable: LC, column: 1, unit: N}
        - {name: lc3, variable: LC, column: 2, unit: N}
        - {name: lc4, variable: LC, column: 3, unit: N}
    force_plate:
      channels:
        - {name: Fx, variable: FP, column: 0, unit: N}
        - {name: Fy, variable: FP, column: 1, unit: N}
        - {name: Fz, variable: FP, column: 2, unit: N}
        - {name: Mx, variable: FP, column: 3, unit: N*m}
        - {name: My, variable: FP, column: 4, unit: N*m}
        - {name: Mz, variable: FP, column: 5, unit: N*m}
    accelerometers:
      channels:
        - {name: acc_mid_left, variable: ACC, column: 0, unit: m/s^2}
        - {name: acc_mid_right, variable: ACC, column: 1, unit: m/s^2}
    trigger:
      channels:
        - {name: trigger, variable: TRIG, unit: V}
  insoles:
    left: {variable: insole_left, sensel_area_m2: {variable: sensel_area_m2}}
    right: {variable: insole_right, sensel_area_m2: {variable: sensel_area_m2}}
  events:        # on/off bridge come from the trigger pulses; RS walk marks from variables
    rs_start: {variable: rs_start_index}
    rs_end: {variable: rs_end_index}
