# Legacy import mapping for CSV trial files (hsi import FOLDER --mapping THIS.yaml).
# One CSV = one trial: `# key: value` lines, a header row `name [unit],...`, numeric rows.
# `variable` names a column or a `# key` line. Insoles: F-Scan exports beside the CSV.
legacy_import:
  block_size: 25                 # samples per block (50 ms at 500 Hz, as the simulator)
  sample_rate_hz: {variable: fs_hz}
  trial_id: {variable: trial_id}
  info:
    subject_id: {variable: subject_id}
    subject_mass_kg: {variable: subject_mass_kg}
    target_pacing_hz: {variable: target_pacing_hz}
    bridge_preset: monash
  devices:
    load_cells:
      channels:
        - {name: lc1, variable: lc1, unit: N}
        - {name: lc2, variable: lc2, unit: N}
        - {name: lc3, variable: lc3, unit: N}
        - {name: lc4, variable: lc4, unit: N}
    force_plate:
      channels:
        - {name: Fx, variable: Fx, unit: N}
        - {name: Fy, variable: Fy, unit: N}
        - {name: Fz, variable: Fz, unit: N}
        - {name: Mx, variable: Mx, unit: N*m}
        - {name: My, variable: My, unit: N*m}
        - {name: Mz, variable: Mz, unit: N*m}
    accelerometers:
      channels:
        - {name: acc_mid_left, variable: acc_mid_left, unit: m/s^2}
        - {name: acc_mid_right, variable: acc_mid_right, unit: m/s^2}
    trigger:
      channels:
        - {name: trigger, variable: trigger, unit: V}
  insoles:
    left: {file: "{stem}_insole_left.asf"}
    right: {file: "{stem}_insole_right.csv"}
  events:
    rs_start: {variable: rs_start_index}
    rs_end: {variable: rs_end_index}
