"""Real lab inputs: DAQ stream driver, Tekscan F-Scan player, legacy trial import.

Pure cores (no rclpy): ``framing`` (DAQ framing codec, docs/daq_framing.md),
``channel_map`` (YAML stream columns → devices), ``daq_stream`` (reassembly, gap detection,
blocking, trigger events), ``tekscan`` (F-Scan .asf / CSV reader), ``legacy_import``
(CSV / .mat folders → trial bags). Thin nodes: ``daq_node``, ``tekscan_node``.
"""
