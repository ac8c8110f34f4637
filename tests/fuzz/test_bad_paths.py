"""Special files and unusable output folders: a one-line exit 2, at once, never a hang.

The hang cases run `hipexo` in a subprocess with a time limit: before the path check they
spun or blocked forever (a directory named .c3d, a FIFO, a symlink to /dev/zero).
"""

import os
import subprocess
import sys

import pytest
from fuzz_files import assert_contract, cli, write_grf_mot, write_moments_sto

from hipexo.errors import InputError


def _hipexo(*argv, timeout=40):
    try:
        p = subprocess.run([sys.executable, "-m", "hipexo", *map(str, argv)], capture_output=True,
                           text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        pytest.fail(f"hipexo {' '.join(map(str, argv))} hung (no answer within {timeout} s)")
    return p.returncode, p.stdout, p.stderr


def test_directory_named_c3d_is_refused(tmp_path):
    (tmp_path / "trial.c3d").mkdir()
    code, out, err = _hipexo("biomech", "--grf", tmp_path / "trial.c3d", "--right", "1",
                             "--left", "2", "--out", tmp_path / "o")
    assert_contract(code, out, err)
    assert code == 2 and "is a directory" in err


def test_symlink_to_dev_zero_is_refused(tmp_path):
    link = tmp_path / "grf.mot"
    link.symlink_to("/dev/zero")
    code, out, err = _hipexo("biomech", "--grf", link, "--right", "R_v", "--left", "L_v",
                             "--out", tmp_path / "o")
    assert code == 2 and "not a regular file" in err


@pytest.mark.parametrize("which", ["grf", "exo"])
def test_fifo_is_refused(tmp_path, which):
    grf = write_grf_mot(tmp_path / "g.mot")
    fifo = tmp_path / ("fifo.mot" if which == "grf" else "exo.csv")
    os.mkfifo(fifo)
    args = ["biomech", "--grf", fifo if which == "grf" else grf, "--right", "R_v", "--left", "L_v",
            "--out", tmp_path / "o"]
    if which == "exo":
        args += ["--moments", write_moments_sto(tmp_path / "m.sto"), "--exo-force", fifo]
    code, out, err = _hipexo(*args)
    assert code == 2 and "not a regular file" in err and str(fifo) in err


def test_input_file_size_bound(tmp_path):
    from hipexo.io.paths import input_file

    big = tmp_path / "big.mot"
    with big.open("wb") as f:  # sparse: no disk used
        f.truncate(2_000_000)
    assert input_file(big, "GRF file", max_bytes=3_000_000) == big
    with pytest.raises(InputError, match=r"big.mot: .* larger than .*GRF file"):
        input_file(big, "GRF file", max_bytes=1_000_000)


@pytest.mark.parametrize("command", [
    ["biomech", "--grf", "GRF", "--right", "R_v", "--left", "L_v"],
    ["metabolic", "BREATH", "--mass", "70"],
    ["simulate", "--duration", "1"],
    ["study", "--plan", "--participants", "1"],
    ["tune", "--duration", "30", "--seeds", "1"],
    ["run", "--duration", "0.2", "--in-thread", "--no-live"],
    ["emulate", "--duration", "0.1", "--port", "0"],
])
@pytest.mark.parametrize("bad", ["file", "under-file"])
def test_unusable_out_is_exit_2_before_any_work(tmp_path, command, bad):
    from fuzz_files import breath_csv_text

    grf = write_grf_mot(tmp_path / "g.mot")
    breath = tmp_path / "b.csv"
    breath.write_text(breath_csv_text())
    existing = tmp_path / "existing.txt"
    existing.write_text("keep me")
    out = existing if bad == "file" else existing / "sub"
    argv = [{"GRF": grf, "BREATH": breath}.get(a, a) for a in command] + ["--out", out]
    code, o, err = cli(argv, timeout_s=20)
    assert_contract(code, o, err)
    assert code == 2 and "--out" in err
    assert existing.read_text() == "keep me"


def test_output_dir_checks(tmp_path):
    from hipexo.io.paths import output_dir

    assert output_dir(tmp_path / "a" / "b").is_dir()
    (tmp_path / "f").write_text("x")
    with pytest.raises(InputError, match="exists and is not a folder"):
        output_dir(tmp_path / "f")
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        if os.access(ro, os.W_OK):  # running as root: permissions do not bind
            pytest.skip("permissions are not enforced for this user")
        with pytest.raises(InputError, match="cannot write"):
            output_dir(ro / "x")
    finally:
        ro.chmod(0o700)
