import json

import pytest

from hipexo.cli import main


def _run(capsys, *args):
    code = main(["simulate", *args])
    out, err = capsys.readouterr()
    return code, out, err


def test_defaults_60_s_meet_the_issue_numbers(capsys, tmp_path):
    code, out, err = _run(capsys, "--json", "--duration", "60", "--out", str(tmp_path))
    assert code == 0, err
    d = json.loads(out)
    assert min(d["strides"].values()) >= 45
    # docs/control.md (this command, seed 0): 0.74 Nm, 0.053 Nm, 0.015 Nm^2 s, 43.0 %, 0.106
    assert d["within_stride_rmse_nm"] == pytest.approx(0.74, rel=0.15)
    assert d["between_stride_rmse_nm"] == pytest.approx(0.053, rel=0.3)
    assert d["oscillation_level"] == pytest.approx(0.015, rel=0.3)
    assert abs(d["actual_end_timing_pct"] - 44.6) <= 3.0
    assert abs(d["actual_peak_magnitude_nm_per_kg"] - 0.11) <= 0.022
    assert d["fuse_trips"] == 0 and d["simulated"] is True and d["simulated_s"] == 60.0
    # programmed peak 0.11 Nm/kg x 65.3 kg; the delivered peak is the magnitude x mass
    assert d["peak_desired_torque_nm"] == pytest.approx(0.11 * 65.3, rel=2e-3)
    assert d["peak_actual_torque_nm"] == pytest.approx(d["actual_peak_magnitude_nm_per_kg"] * 65.3,
                                                       rel=1e-6)
    assert 0.0 < d["wall_s"] < 600.0
    assert (tmp_path / "trial.h5").is_file() and (tmp_path / "torque.png").is_file()
    assert "faults" not in d


def test_zero_magnitude_and_flags_reach_the_configs(capsys, tmp_path):
    code, out, err = _run(capsys, "--json", "--magnitude", "0", "--duration", "12", "--mass", "80",
                          "--kp", "90", "--stiffness", "5000", "--out", str(tmp_path))
    assert code == 0, err
    d = json.loads(out)
    assert d["peak_desired_torque_nm"] == 0.0 and d["within_stride_rmse_nm"] < 0.5
    from hipexo.io.logfile import read_log

    _, attrs = read_log(tmp_path / "trial.h5")
    cfg = json.loads(attrs["config_json"])
    assert cfg["controller"]["body_mass_kg"] == 80 and cfg["controller"]["kp"] == 90
    assert cfg["twin"]["spring_stiffness_n_per_m"] == 5000


def test_inject_adds_faults(capsys, tmp_path):
    code, out, err = _run(capsys, "--json", "--duration", "8", "--inject", "remote-stop",
                          "--inject-at", "6", "--out", str(tmp_path))
    assert code == 0, err
    (f,) = json.loads(out)["faults"]
    assert f["kind"] == "remote-stop" and f["t_s"] == 6.0 and f["ticks_to_zero_command"] == 0
    assert set(f) >= {"kind", "t_s", "ticks_to_zero_command", "max_force_after_n"}


@pytest.mark.parametrize(
    "args, words",
    [
        (["--end-timing", "150"], "--end-timing"),
        (["--onset", "17"], "rise"),
        (["--magnitude", "-1"], "magnitude"),
        (["--inject", "meteor"], "unknown fault"),
        (["--duration", "0.5"], "duration"),
        (["--kp", "abc"], "kp"),
        (["--no-such-flag"], "no-such-flag"),
        (["--inject-at", "3"], "--inject"),
    ],
)
def test_bad_flags_exit_2_with_one_line(capsys, tmp_path, args, words):
    code, out, err = _run(capsys, *args, "--out", str(tmp_path))
    assert code == 2
    line = err.strip()
    assert line.startswith("hipexo: error:") and "\n" not in line and words in line
    assert "Traceback" not in err


@pytest.mark.parametrize(
    "name, text, words",
    [
        ("bad.toml", "[controller\nkp = 1", "not valid TOML"),
        ("bad.json", "{not json", "not valid JSON"),
        ("keys.toml", "[motor]\nkp = 1\n", "unknown key"),
        ("value.toml", "[controller]\nkp = -5\n", "kp"),
        ("field.toml", "[twin]\nspring = 5\n", "spring"),
        ("prof.toml", "[controller.profile]\nend_pct = 17\n", "fall"),
    ],
)
def test_bad_config_file_exit_2_with_one_line(capsys, tmp_path, name, text, words):
    path = tmp_path / name
    path.write_text(text)
    code, _, err = _run(capsys, "--config", str(path), "--out", str(tmp_path))
    line = err.strip()
    assert code == 2 and "\n" not in line and words in line and str(path) in line


def test_config_file_is_used_and_flags_override_it(capsys, tmp_path):
    path = tmp_path / "c.json"
    path.write_text(json.dumps({"controller": {"profile": {"magnitude_nm_per_kg": 0.06}, "kp": 80},
                                "duration_s": 10, "seed": 3}))
    code, out, err = _run(capsys, "--json", "--config", str(path), "--kp", "100", "--out", str(tmp_path))
    assert code == 0, err
    d = json.loads(out)
    assert d["simulated_s"] == 10.0
    assert d["peak_desired_torque_nm"] == pytest.approx(0.06 * 65.3, rel=0.01)


def test_missing_config_file(capsys, tmp_path):
    code, _, err = _run(capsys, "--config", str(tmp_path / "nope.toml"))
    assert code == 2 and "no such config file" in err
