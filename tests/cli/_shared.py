"""What the tests of the zrm command line share: running it here or in a child, judging its one-line errors."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
from pathlib import Path

from zrm_pin import TABLE_I, save_params
from zrm_pin.cli import main


def run(*args: str) -> subprocess.CompletedProcess:
    """Run ``python -m zrm_pin`` as a user would."""
    return subprocess.run([sys.executable, "-m", "zrm_pin", *args], capture_output=True, text=True, timeout=300)


def table_i_file(path: Path, tables: str = "", g: float = 9.81) -> Path:
    """Write Table I at gravity g [m/s^2] as a parameter file, with TOML tables appended; return its path."""
    save_params(dataclasses.replace(TABLE_I, g=g), path)
    path.write_text(path.read_text() + tables)
    return path


AB = ["--start", "0.5", "0.5", "--goal", "0.55", "0.9"]


def call(argv: list[str], capsys) -> tuple[int, str, str]:
    try:
        rc = main(argv)
    except SystemExit as exc:  # argparse errors
        rc = exc.code
    out, err = capsys.readouterr()
    return rc, out, err


def assert_one_error_line(rc: int, err: str) -> str:
    assert rc == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("zrm: error:"), err
    assert "Traceback" not in err
    return lines[0]


SIGNALS = ["SIGINT", "SIGTERM", "SIGHUP"]


def run_child(script: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", script, *args], capture_output=True, text=True, timeout=300)


def assert_interrupted(res: subprocess.CompletedProcess, signame: str) -> None:
    """Status 128 + signum, the one line alone on stderr (``gc:`` in front of the name is how it was sent)."""
    import signal

    signame = signame.rpartition(":")[2]
    assert res.returncode == 128 + getattr(signal, signame), res.stderr
    assert res.stderr == f"zrm: interrupted ({signame})\n", res.stderr
