"""`hsi simulate` inputs and runs: strict scenarios (one line, key path, exit 2), warnings,
the numpy modal MF path against the streaming model, sweeps against single runs, user
modes against the built-in simply supported beam, output points and the envelope."""
from __future__ import annotations

import csv
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from hsi_model.cli_simulate import main

BRIDGE = "bridge: {span_m: 30, mass_per_length_kg_m: 600, frequency_hz: 1.9}\n"

# (scenario text, extra flags, text the one error line must contain: the key path or flag)
MALFORMED = [
    ("bridge: {span_m: \"30 m\", mass_per_length_kg_m: 600, frequency_hz: 1.9}\n", [], "bridge.span_m"),
    (BRIDGE + "pedestrian: {mass_kg: 0.8kN}\n", [], "pedestrian.mass_kg"),
    (BRIDGE + "pedestrian: {speed_m_s: 0}\n", [], "pedestrian.speed_m_s"),
    (BRIDGE, ["--plot", "/missing/dir/a.png"], "--plot"),
    (BRIDGE + "pedestrian: {pacing_frequency: 1.8}\n", [], "pedestrian.pacing_frequency"),
    (BRIDGE + "crowd: {size: 0}\n", [], "crowd.size"),
    (BRIDGE + "pedestrian: {model: MSMD, damping_ratio: 1.5}\n", [], "pedestrian.damping_ratio"),
    ("bridge: {span_m: 30, mass_per_length_kg_m: 600, frequency_hz: 1.9, damping_ratio: 2}\n", [],
     "bridge.damping_ratio"),
    (BRIDGE, ["--mass", "0.8kN"], "pedestrian.mass_kg (from --mass)"),
    (BRIDGE, ["--fs", "-5"], "simulation.fs_hz (from --fs)"),
    (BRIDGE, ["--model", "MFF"], "pedestrian.model (from --model)"),
    (BRIDGE, ["--preset", "nowhere"], "bridge.preset (from --preset)"),
    (BRIDGE + "pedestrian: {dlf_set: yong}\n", [], "pedestrian.dlf_set"),
    (BRIDGE + "simulation: {method: rk4}\n", [], "simulation.method"),
    (BRIDGE + "simulation: {point_m: 45}\n", [], "simulation.point_m"),
    (BRIDGE + "simulaton: {fs_hz: 100}\n", [], "simulaton"),
    ("bridge: {span_m: 30, frequency_hz: 1.9}\n", [], "bridge.mass_per_length_kg_m"),
    ("bridge: {span_m: 30, mass_per_length_kg_m: 600, frequency_hz: 1.9, n_modes: 2.5}\n", [], "bridge.n_modes"),
    ("bridge: {family: pedersen_frier, frequency_hz: 2.0, span_m: 40}\n", [], "bridge.span_m"),
    ("bridge: [1, 2]\n", [], "bridge"),
    (BRIDGE + "pedestrian: {mass_kg: [80, 90]}\n", [], "pedestrian.mass_kg"),
    (BRIDGE + "pedestrian: {mass_kg: .nan}\n", [], "pedestrian.mass_kg"),
    (BRIDGE + "crowd: {kind: stampede}\n", [], "crowd.kind"),
    (BRIDGE + "crowd: {size: ten}\n", [], "crowd.size"),
    (BRIDGE + "pedestrian: {model: EMF, emf_damping: increment}\n", [], "pedestrian.delta_star"),
    (BRIDGE, ["--sweep", "pedestrian.pacing=1.6:2.2:0.1"], "pedestrian.pacing"),
    (BRIDGE, ["--sweep", "pedestrian.pacing_hz=2.2:1.6:0.1"], "--sweep"),
    (BRIDGE, ["--seeds", "3"], "--seeds"),
    (BRIDGE, ["--set", "bridge.dampng_ratio=0.01"], "bridge.dampng_ratio"),
    (BRIDGE + "simulation: {duration_s: 0.3}\n", [], "simulation"),
    (BRIDGE + "  n_modes: 3\n", [], "line 2"),
    ("bridge: {span_m: 30, modes: {frequencies_hz: [1.9], modal_masses_kg: [9000], damping_ratios: 0.005}}\n",
     [], "bridge.modes"),
    (BRIDGE, ["--out", "a.txt"], "--out"),
]


def _one_line(err: str) -> str:
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


@pytest.mark.parametrize("text,flags,path", MALFORMED, ids=[m[2] for m in MALFORMED])
def test_malformed_scenario_is_one_line_with_its_key_path(tmp_path, capsys, text, flags, path):
    sc = tmp_path / "s.yaml"
    sc.write_text(text)
    assert main([str(sc), *flags]) == 2
    line = _one_line(capsys.readouterr().err)
    assert line.startswith("hsi simulate: error:")
    assert path in line
    assert "PedestrianParams" not in line and "ModalBridge" not in line


def test_misspelt_key_suggests_the_right_one(tmp_path, capsys):
    sc = tmp_path / "s.yaml"
    sc.write_text(BRIDGE + "pedestrian: {pacing_frequency: 1.8}\n")
    assert main([str(sc)]) == 2
    assert "did you mean pedestrian.pacing_hz?" in capsys.readouterr().err


@pytest.mark.parametrize("text,flags,path", [MALFORMED[i] for i in (0, 1, 2, 3, 5)], ids=lambda v: str(v)[:12])
def test_real_process_gives_one_line_and_exit_2(tmp_path, text, flags, path):
    sc = tmp_path / "s.yaml"
    sc.write_text(text)
    from tests.ros_helpers import hsi_exe
    p = subprocess.run([hsi_exe(), "simulate", str(sc), *flags],
                       capture_output=True, text=True, timeout=60, env=dict(os.environ))
    assert p.returncode == 2
    line = _one_line(p.stderr)
    assert path in line


def _warnings(tmp_path, capsys, text, *flags) -> str:
    sc = tmp_path / "w.yaml"
    sc.write_text(text)
    assert main([str(sc), "--json", *flags]) == 0
    out = capsys.readouterr()
    doc = json.loads(out.out)
    assert doc["warnings"] and all(w in out.err for w in doc["warnings"])
    return " | ".join(doc["warnings"])


def test_warnings_for_settings_that_run_but_look_wrong(tmp_path, capsys):
    w = _warnings(tmp_path, capsys, BRIDGE + "simulation: {method: newmark, fs_hz: 25}\n")
    assert "newmark" in w and "simulation.fs_hz" in w
    w = _warnings(tmp_path, capsys, BRIDGE + "simulation: {fs_hz: 2}\n")
    assert "not resolved" in w and "aliases" in w
    w = _warnings(tmp_path, capsys, "bridge: {span_m: 30, mass_per_length_kg_m: 600, frequency_hz: 1.9, "
                  "damping_ratio: 0.5}\n")
    assert "bridge.damping_ratio" in w and "percentage" in w
    w = _warnings(tmp_path, capsys, BRIDGE + "pedestrian: {pacing_hz: 5}\nsimulation: {fs_hz: 200}\n")
    assert "young DLF range 1–2.8 Hz" in w
    w = _warnings(tmp_path, capsys, "bridge: {preset: monash, span_m: 30}\n")
    assert "bridge.span_m = 30 replaces the monash preset's 8.7" in w


def test_newmark_warning_is_right_about_the_response(tmp_path, capsys):
    """The warned case really is far off the exact integration, and 200 samples/s is not."""
    sc = tmp_path / "n.yaml"
    sc.write_text(BRIDGE + "pedestrian: {pacing_hz: 1.9}\n")
    res = {}
    for method, fs in (("exact", "100"), ("newmark", "25"), ("newmark", "200")):
        assert main([str(sc), "--json", "--method", method, "--fs", fs]) == 0
        out = capsys.readouterr()
        res[method, fs] = json.loads(out.out)["max_1s_rms_m_s2"], "newmark shifts mode 1 " in out.err
    exact = res["exact", "100"][0]
    assert res["newmark", "25"][1] and abs(res["newmark", "25"][0] / exact - 1) > 0.2
    assert not res["newmark", "200"][1] and abs(res["newmark", "200"][0] / exact - 1) < 0.1


def test_preset_with_an_explicit_span_uses_the_span(tmp_path, capsys):
    sc = tmp_path / "p.yaml"
    sc.write_text("bridge: {preset: warwick, span_m: 30}\n")
    assert main([str(sc), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    b = doc["inputs"]["bridge"]
    assert b["span_m"] == 30 and doc["point_m"] == 15
    assert b["modal_masses_kg"][0] == pytest.approx(829.0 * 30 / 2)     # mL/2 of the given deck


def test_resolved_inputs_are_echoed(tmp_path, capsys):
    sc = tmp_path / "r.yaml"
    sc.write_text(BRIDGE + "pedestrian: {mass_kg: 80, pacing_hz: 1.9}\n")
    assert main([str(sc), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    inp = doc["inputs"]
    assert inp["bridge"]["frequencies_hz"][:2] == pytest.approx([1.9, 7.6])
    assert inp["bridge"]["modal_masses_kg"][0] == pytest.approx(600 * 30 / 2)
    assert inp["walkers"]["mass_kg"] == 80
    assert inp["dlf"]["values"][0] == pytest.approx(0.41 * (1.9 - 0.95))
    assert main([str(sc)]) == 0
    assert "inputs: uniform simply supported beam, L = 30 m, f1 = 1.9 Hz" in capsys.readouterr().out


def test_numpy_modal_mf_path_equals_the_streaming_model():
    """Independent formulations: per-mode numpy FOH maps vs the system expm + compiled recursion."""
    from hsi_model.interface import WalkerBlock
    from hsi_model.modal_bridge import ModalBridge
    from hsi_model.modal_moving_force import moving_force_response
    from hsi_model.models import make_model
    bridge = ModalBridge.simply_supported(30.0, 600.0, 1.9, 6, np.array([0.005, 0.01, 0.02, 0.02, 0.03, 0.03]))
    fs = 100.0
    t = np.arange(0, 30, 1 / fs)
    rng = np.random.default_rng(1)
    g = 700 * (1 + 0.4 * np.cos(2 * np.pi * np.outer(t, [1.9, 2.05, 1.8]) + rng.uniform(0, 6, 3)))
    x = np.outer(t, [1.2, 1.3, 1.1]) - [0.0, 3.0, 6.0]
    x = np.where((x >= 0) & (x <= 30), x, np.nan)
    pts = [7.5, 15.0, 22.0]
    ref = make_model("MF", bridge, pts, fs, n_walkers=3).step(WalkerBlock(0, fs, g, x))
    mine = moving_force_response(bridge, pts, fs, g, x)
    scale = np.max(np.abs(ref.acceleration_m_s2))
    assert np.max(np.abs(mine["acceleration_m_s2"] - ref.acceleration_m_s2)) < 1e-9 * scale
    assert np.max(np.abs(mine["displacement_m"] - ref.displacement_m)) < 1e-9 * np.max(np.abs(ref.displacement_m))


def test_sweep_equals_the_same_points_run_one_by_one(tmp_path, capsys):
    sc = tmp_path / "s.yaml"
    sc.write_text(BRIDGE + "pedestrian: {mass_kg: 80}\nsimulation: {fs_hz: 50}\n")
    table = tmp_path / "t.csv"
    png = tmp_path / "p.png"
    assert main([str(sc), "--sweep", "pedestrian.pacing_hz=1.7:2.1:0.2", "--sweep", "pedestrian.mass_kg=60,90",
                 "--table", str(table), "--plot", str(png), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert len(doc["points"]) == 6 and png.stat().st_size > 5000
    rows = list(csv.DictReader(table.open()))
    assert len(rows) == 6
    for row, pt in zip(rows, doc["points"]):
        assert main([str(sc), "--pacing", row["pedestrian.pacing_hz"], "--mass", row["pedestrian.mass_kg"],
                     "--json"]) == 0
        single = json.loads(capsys.readouterr().out)
        assert float(row["max_1s_rms_m_s2"]) == pytest.approx(single["max_1s_rms_m_s2"], rel=1e-12)
        assert pt["max_abs_acceleration_m_s2"] == single["max_abs_acceleration_m_s2"]
    # the physics: resonance (1.9 Hz) is the largest, a heavier walker gives more under MF
    by = {(p["pedestrian.pacing_hz"], p["pedestrian.mass_kg"]): p["max_1s_rms_m_s2"] for p in doc["points"]}
    assert by[1.9, 90.0] > by[1.7, 90.0] and by[1.9, 90.0] > by[2.1, 90.0]
    assert by[1.9, 90.0] == pytest.approx(by[1.9, 60.0] * 1.5, rel=1e-9)      # MF is linear in the weight


def test_seeds_give_percentiles_of_the_same_runs(tmp_path, capsys):
    sc = tmp_path / "c.yaml"
    sc.write_text(BRIDGE + "crowd: {kind: random, size: 8, seed: 3}\nsimulation: {fs_hz: 40}\n")
    assert main([str(sc), "--seeds", "4", "--sweep", "bridge.damping_ratio=0.005,0.02", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    first = doc["points"][0]
    runs = []
    for seed in (3, 4, 5, 6):
        assert main([str(sc), "--seed", str(seed), "--set", "bridge.damping_ratio=0.005", "--json"]) == 0
        runs.append(json.loads(capsys.readouterr().out)["max_1s_rms_m_s2"])
    assert first["n_seeds"] == 4
    assert first["max_1s_rms_m_s2_p50"] == pytest.approx(np.percentile(runs, 50), rel=1e-12)
    assert first["max_1s_rms_m_s2_p95"] == pytest.approx(np.percentile(runs, 95), rel=1e-12)
    assert doc["points"][1]["max_1s_rms_m_s2_p50"] < first["max_1s_rms_m_s2_p50"]   # more damping, less response


def _sine_modes_scenario(tmp_path, n_modes: int, via_csv: bool) -> str:
    span, n_x = 30.0, 301
    x = np.linspace(0, span, n_x)
    shapes = np.sin(np.outer(x, np.arange(1, n_modes + 1)) * np.pi / span)
    freqs = [1.9 * j**2 for j in range(1, n_modes + 1)]
    if via_csv:
        f = tmp_path / "modes.csv"
        np.savetxt(f, np.column_stack([x, shapes]), delimiter=",",
                   header="x_m," + ",".join(f"mode_{j}" for j in range(1, n_modes + 1)), comments="")
        shapes_yaml = "shapes_file: modes.csv"
    else:
        shapes_yaml = f"x_m: {x.tolist()}, shapes: {shapes.T.tolist()}"
    return (f"bridge:\n  span_m: {span}\n  modes: {{frequencies_hz: {freqs}, mass_per_length_kg_m: 600, "
            f"damping_ratios: 0.005, {shapes_yaml}}}\n")


@pytest.mark.parametrize("model", ["MF", "MM", "MSMD", "EMF"])
def test_user_modes_as_sampled_sines_equal_the_built_in_beam(tmp_path, capsys, model):
    user = tmp_path / "u.yaml"
    user.write_text(_sine_modes_scenario(tmp_path, 3, via_csv=(model in ("MF", "MM"))))
    builtin = tmp_path / "b.yaml"
    builtin.write_text("bridge: {span_m: 30, mass_per_length_kg_m: 600, frequency_hz: 1.9, n_modes: 3}\n")
    got = {}
    for name, sc in (("user", user), ("builtin", builtin)):
        assert main([str(sc), "--model", model, "--pacing", "1.9", "--point", "10", "--point", "15", "--json"]) == 0
        got[name] = json.loads(capsys.readouterr().out)
    u, b = got["user"], got["builtin"]
    assert u["inputs"]["bridge"]["source"] == "user modes"
    # M_j = m ∫ sin² = mL/2 from the samples
    assert u["inputs"]["bridge"]["modal_masses_kg"] == pytest.approx(b["inputs"]["bridge"]["modal_masses_kg"], rel=1e-6)
    for pu, pb in zip(u["points"], b["points"]):
        # spline-interpolated sines (301 samples) against exact sines: 1e-11 here
        assert pu["max_1s_rms_m_s2"] == pytest.approx(pb["max_1s_rms_m_s2"], rel=1e-8)
        assert pu["max_abs_acceleration_m_s2"] == pytest.approx(pb["max_abs_acceleration_m_s2"], rel=1e-8)


def test_envelope_along_the_span_peaks_at_mid_span_for_mode_1(tmp_path, capsys):
    sc = tmp_path / "e.yaml"
    sc.write_text(BRIDGE + "pedestrian: {pacing_hz: 1.9}\nsimulation: {envelope_points: 11}\n")
    assert main([str(sc), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    env = doc["envelope"]
    assert env["x_m"][0] == 0 and env["x_m"][-1] == 30 and len(env["x_m"]) == 11
    rms = np.array(env["max_1s_rms_m_s2"])
    assert rms[0] == pytest.approx(0, abs=1e-12) and rms[-1] == pytest.approx(0, abs=1e-12)   # supports
    assert int(np.argmax(rms)) == 5
    assert rms[5] == pytest.approx(doc["max_1s_rms_m_s2"], rel=1e-12)                        # = mid-span point


def test_workers_run_the_points_on_a_real_local_cluster_as_the_serial_run(tmp_path, capsys):
    """--workers 2 fans the points out over a real local Dask cluster (hsi_model.fan_out: two
    worker processes on 127.0.0.1): a grid and a stochastic --seeds study (thesis Fig 3.7
    style) give exactly the serial tables; a point that is bad data fails in its worker
    and comes back as one line naming its setting."""
    walker = tmp_path / "s.yaml"
    walker.write_text(BRIDGE + "simulation: {fs_hz: 40}\n")
    crowd = tmp_path / "c.yaml"
    crowd.write_text(BRIDGE + "crowd: {kind: random, size: 6, seed: 3}\nsimulation: {fs_hz: 40}\n")
    for args in ([str(walker), "--sweep", "pedestrian.pacing_hz=1.8,1.9,2.0", "--json"],
                 [str(crowd), "--seeds", "3", "--sweep", "bridge.damping_ratio=0.005,0.02",
                  "--json"]):
        assert main(args) == 0
        serial = json.loads(capsys.readouterr().out)["points"]
        assert main(args + ["--workers", "2"]) == 0
        parallel = json.loads(capsys.readouterr().out)["points"]
        assert parallel == serial and len(serial) in (3, 2)
    assert main([str(walker), "--sweep", "bridge.damping_ratio=0.01,-0.5", "--json",
                 "--workers", "2"]) == 2
    line = _one_line(capsys.readouterr().err)
    assert "bridge.damping_ratio" in line and "-0.5" in line


BAD_VALUES = ["abc", [1, 2], {"a": 1}, -1, 0, 1e9, True, "", 0.5]


def test_no_input_gives_a_traceback(tmp_path, capsys):
    """Every key of every schema table set to each of a list of bad values: the run either
    works (exit 0) or is refused with exactly one error line naming a key or flag (exit 2)."""
    import copy

    import yaml

    from hsi_model.scenario import SECTION_SCHEMAS
    base = {"bridge": {"span_m": 6, "mass_per_length_kg_m": 500, "frequency_hz": 2.0, "n_modes": 3},
            "pedestrian": {"model": "MSMD"}, "simulation": {"fs_hz": 50}}
    f = tmp_path / "f.yaml"
    n_refused = 0
    for section, table in SECTION_SCHEMAS.items():
        for key in table:
            for bad in BAD_VALUES:
                raw = copy.deepcopy(base)
                node = raw
                parts = section.split(".") + [key]
                for part in parts[:-1]:
                    node = node.setdefault(part, {})
                node[parts[-1]] = bad
                f.write_text(yaml.safe_dump(raw))
                rc = main([str(f), "--json"])
                err = capsys.readouterr().err
                assert rc in (0, 2), (section, key, bad, err)
                assert "Traceback" not in err and "unexpected" not in err, (section, key, bad, err)
                if rc == 2:
                    n_refused += 1
                    errors = [ln for ln in err.splitlines() if ln.startswith("hsi simulate: error:")]
                    assert len(errors) == 1 and "." in errors[0].split("error:", 1)[1], (section, key, bad, err)
    assert n_refused > 200       # most of these values are refused


@pytest.mark.parametrize("flag", ["--mass", "--pacing", "--speed", "--fs", "--duration", "--point", "--n-modes",
                                  "--crowd-size", "--seed", "--envelope", "--seeds", "--workers"])
def test_bad_flag_values_are_one_line(tmp_path, capsys, flag):
    sc = tmp_path / "s.yaml"
    sc.write_text(BRIDGE)
    for bad in ("x", "-1", "0", "1e400", "nan"):
        rc = main([str(sc), flag, bad])
        err = capsys.readouterr().err
        if rc == 0:
            continue
        assert rc == 2
        line = _one_line("\n".join(ln for ln in err.splitlines() if "warning" not in ln))
        assert line.startswith("hsi simulate: error:"), line


def test_emf_damping_is_echoed(capsys):
    """Fig 7.7 (113 kg on the Monash deck, eq 7.9): the EMF's ξ_eq ≈ 0.0205 (thesis: 0.02) is in the inputs."""
    from pathlib import Path
    sc = Path(__file__).resolve().parents[2] / "ros_ws/src/hsi_model/scenarios/fig_7_7_monash_emf.yaml"
    assert main([str(sc), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["inputs"]["model_settings"]["emf_damping_ratios"][0] == pytest.approx(0.0205, abs=5e-4)
    assert doc["inputs"]["bridge"]["damping_ratios"][0] == pytest.approx(0.006)


def test_numpy_matrix_exponential_equals_scipy():
    import scipy.linalg

    from hsi_model.modal_moving_force import expm_batched
    rng = np.random.default_rng(0)
    for scale in (1e-3, 1.0, 30.0):
        a = rng.normal(size=(5, 4, 4)) * scale
        ref = np.array([scipy.linalg.expm(m) for m in a])
        assert np.allclose(expm_batched(a), ref, rtol=1e-10, atol=1e-12 * np.abs(ref).max())
    # a stiff mode's augmented FOH matrix (190 Hz mode, 100 samples/s): entries ~1e4
    w, h = 2 * np.pi * 190.0, 0.01
    aug = np.zeros((4, 4))
    aug[0, 1], aug[1, 0], aug[1, 1], aug[1, 2], aug[2, 3] = h, -w**2 * h, -2 * 0.005 * w * h, h / 9000.0, 1.0
    ref = scipy.linalg.expm(aug)
    assert np.allclose(expm_batched(aug[None])[0], ref, rtol=1e-8, atol=1e-10 * np.abs(ref).max())


def test_crowd_section_takes_its_keys_from_crowd_inputs(tmp_path, capsys):
    """The crowd table is hsi_model.crowd_inputs.CROWD_SECTION_KEYS: a misspelt key gets a
    'did you mean', a bad nested value is named by its full key path by crowd_from_section."""
    sc = tmp_path / "c.yaml"
    sc.write_text(BRIDGE + "crowd: {kind: random, size: 5, arival: {process: poisson}}\n")
    assert main([str(sc)]) == 2
    assert "did you mean crowd.arrival?" in _one_line(capsys.readouterr().err)
    sc.write_text(BRIDGE + "crowd: {kind: random, size: 5, mass: {distribution: normal, mean_kg: heavy}}\n")
    assert main([str(sc)]) == 2
    assert "crowd.mass.mean_kg" in _one_line(capsys.readouterr().err)


def test_deterministic_crowd_takes_the_pedestrian_inputs(tmp_path, capsys):
    """Issue 18: a crowd's results must follow its inputs. Identical MF walkers: the response
    is linear in the walkers' mass (exactly 2x for twice the mass) and pacing at the bridge
    frequency excites it far more than pacing off it."""
    sc = tmp_path / "c.yaml"
    sc.write_text("bridge: {span_m: 30, mass_per_length_kg_m: 600, frequency_hz: 1.9}\n"
                  "crowd: {size: 20}\n")

    def peak(*flags):
        assert main([str(sc), "--json", *flags]) == 0
        return json.loads(capsys.readouterr().out)["max_abs_acceleration_m_s2"]
    light, heavy = peak("--mass", "40", "--pacing", "1.9"), peak("--mass", "80", "--pacing", "1.9")
    assert heavy == pytest.approx(2 * light, rel=1e-9)
    assert peak("--mass", "80", "--pacing", "1.6") < 0.2 * heavy
    slow, fast = peak("--speed", "1.0", "--pacing", "1.9"), peak("--speed", "1.5", "--pacing", "1.9")
    assert slow != fast


def test_guidance_case_and_comfort_verdicts_in_the_json(tmp_path, capsys):
    """A guidance: section runs its load case; every run carries a verdict per document."""
    sc = tmp_path / "g.yaml"
    sc.write_text("bridge: {span_m: 50, mass_per_length_kg_m: 2000, frequency_hz: 2.0, damping_ratio: 0.005}\n"
                  "guidance: {document: hivoss, traffic_class: TC3, deck_width_m: 2.5}\n")
    assert main([str(sc), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert set(doc["comfort"]) == {"setra", "hivoss", "uk_na", "iso10137"}
    g = doc["guidance"]
    # closed form of the HiVoSS TC3 case F/(2 ξ M) against the time history
    assert g["peak_m_s2"] == pytest.approx(g["closed_form_peak_m_s2"], rel=0.01)
    assert g["verdict"]["class"] == "CL3"
    sc.write_text("bridge: {span_m: 50, mass_per_length_kg_m: 2000, frequency_hz: 2.0}\n"
                  "guidance: {document: hivos, traffic_class: TC3}\n")
    assert main([str(sc)]) == 2
    assert "guidance.document" in _one_line(capsys.readouterr().err)


@pytest.mark.parametrize("pacing", [1.6, 1.75, 1.85, 1.9, 2.0, 2.2])
def test_emf_runs_across_resonance_and_is_not_far_below_msmd(tmp_path, capsys, pacing):
    """Issue 18: EMF below and above resonance (it stopped below f_1 before). With the
    default eigenvalue rule the EMF's max 1-s RMS is not more than 6 % below MSMD's and ξ_eq
    is echoed; with the thesis' eq 3.16 rule a pacing where it has no root falls back with
    a stated warning instead of stopping."""
    sc = tmp_path / "s.yaml"
    sc.write_text(BRIDGE + "pedestrian: {mass_kg: 80}\n")

    def run(*flags):
        assert main([str(sc), "--json", "--pacing", str(pacing), *flags]) == 0
        return json.loads(capsys.readouterr().out)
    emf, msmd = run("--model", "EMF"), run("--model", "MSMD")
    assert emf["max_1s_rms_m_s2"] >= 0.94 * msmd["max_1s_rms_m_s2"]
    props = emf["inputs"]["model_settings"]["emf"]
    assert props["rule"] == "eigenvalue" and props["damping_ratio"] > 0.005
    thesis = run("--model", "EMF", "--set", "pedestrian.emf_rule=pacing")
    assert thesis["max_1s_rms_m_s2"] > 0
    if pacing < 1.9:
        assert any("EMF" in w for w in thesis["warnings"])


def test_emf_on_a_40_element_fe_mesh_equals_the_modal_emf(tmp_path, capsys):
    sc = tmp_path / "s.yaml"
    sc.write_text(BRIDGE + "pedestrian: {mass_kg: 80, model: EMF, pacing_hz: 1.9}\n")
    out = {}
    for form in (["--formulation", "modal"], ["--formulation", "fe", "--n-elements", "40"]):
        assert main([str(sc), "--json", *form]) == 0
        out[form[1]] = json.loads(capsys.readouterr().out)["max_1s_rms_m_s2"]
    assert out["fe"] == pytest.approx(out["modal"], rel=0.01)
