# Thesis 2.5.3 single-pedestrian example: 50 m simply-supported bridge, 2.0 Hz, 500 kg/m,
# 0.5 % damping; 73.85 kg walker at 1.25 m/s, pacing 2.0 Hz, Young DLFs; SMD 2.2 Hz, ξ 0.3.
bridge:
  formulation: modal        # modal | fe
  span_m: 50.0
  mass_per_length_kg_m: 500.0
  frequency_hz: 2.0
  damping_ratio: 0.005
  n_modes: 10
  n_elements: 10
  rayleigh_modes: [1, 3]
pedestrian:
  model: MSMD               # MF | MM | MSMD | EMF
  mass_kg: 73.85
  frequency_hz: 2.2
  damping_ratio: 0.3
  speed_m_s: 1.25
  pacing_hz: 2.0
  dlf_set: young
simulation:
  fs_hz: 100.0
  method: exact             # exact | newmark
  duration_factor: 1.1      # run for 110 % of the crossing time
