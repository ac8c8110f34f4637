import subprocess
import sys

from hipexo.cli import main


def test_help_exits_zero(capsys):
    assert main(["--help"]) == 0
    assert "hipexo" in capsys.readouterr().out


def test_unknown_command_is_one_line_exit_2(capsys):
    assert main(["no-such-command"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("hipexo: error:") and "\n" not in err


def test_console_entry_point_runs():
    proc = subprocess.run(
        [sys.executable, "-m", "hipexo", "--help"], capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 0, proc.stderr


def test_help_loads_no_heavy_library():
    # every command registered, as for `hipexo --help`; the science stack loads on use only
    heavy = ("numpy", "scipy", "matplotlib", "h5py", "pandas", "numba", "dask", "opensim")
    code = ("import sys, hipexo.cli; hipexo.cli._register(); "
            f"print([m for m in {heavy!r} if m in sys.modules])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
