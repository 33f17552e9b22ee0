"""Tests of zrm_pin.cli._common: number, count and path options, the outputs, the real arm's options, printing."""

from __future__ import annotations

import argparse
import json
import os
import socket
import subprocess
import sys
from pathlib import Path

import pytest

from ..hostile import listing
from ._shared import AB, assert_one_error_line, call, run, table_i_file


def test_a_massless_payload_with_inertia_is_the_apis(tmp_path, capsys):
    """`--payload 0 --payload-inertia I` plans on Payload(0, I), as the API does; `--payload 0` alone drops a file's."""
    from zrm_pin import Arm, Payload, plan

    rc, out, err = call(["plan", *AB, "--payload", "0", "--payload-inertia", "0.1", "--json"], capsys)
    assert rc == 0, err
    api = plan(Arm.exact().with_payload(Payload(0.0, 0.1)), (0.5, 0.5), (0.55, 0.9)).summary()
    bare = plan(Arm.exact(), (0.5, 0.5), (0.55, 0.9)).summary()
    s = json.loads(out)
    assert [s[k] for k in ("b", "q_start", "peak_torque")] == [api[k] for k in ("b", "q_start", "peak_torque")]
    assert s["peak_torque"] != bare["peak_torque"] and s["q_start"] != bare["q_start"]  # the inertia is there
    loaded = tmp_path / "loaded.toml"
    table_i_file(loaded, "[payload]\nmass = 0.3\ninertia = 0.01\n")
    rc, out, err = call(["plan", *AB, "--params", str(loaded), "--payload", "0", "--json"], capsys)
    assert rc == 0, err
    unloaded = plan(Arm.from_file(loaded).with_payload(None), (0.5, 0.5), (0.55, 0.9)).summary()
    assert json.loads(out)["peak_torque"] == unloaded["peak_torque"]


def test_margin_option_reaches_the_limits():
    """`--margin` sets the parallelogram margin the command reports and works with (reach, workspace)."""
    out = run("reach", "--start", "0.5", "0.5", "--goal", "0.55", "0.9", "--margin", "0.2", "--json")
    assert out.returncode == 0, out.stderr
    assert "margin 0.2 rad" in json.loads(out.stdout)["limits"]
    wide, narrow = (json.loads(run("workspace", "--b", "2.4", "--margin", m, "--json").stdout)["area"]
                    for m in ("0.05", "0.3"))
    assert wide > narrow


def test_console_output_has_units_and_no_python_reprs():
    """`zrm plan` and `zrm simulate` print labelled values with units, never numpy reprs or 17-digit floats."""
    import re

    for args in (["plan", *AB], ["simulate", "--case", "cartesian", "--tau-max", "0.3", "0.1", "0.2"]):
        out = run(*args)
        assert out.returncode == 0, out.stderr
        assert "N m" in out.stdout and " rad" in out.stdout
        assert not re.search(r"np\.|array\(|\d\.\d{9,}|\{'", out.stdout + out.stderr), out.stdout


# --------------------------------------------------------------------------- hardening: numbers, counts, paths

def _subparsers():
    """Each command's parser, by name."""
    from zrm_pin.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return parser, sub.choices


#: The least each command needs besides the option under test.
_REQUIRED = {"reach": AB, "plan": AB, "workspace": ["--b", "1"], "urdf": ["--out", "x.urdf"],
             "sweep": ["--space", "space.toml", "--out", "sweep-out", "--n", "1"],
             "reaction": ["--urdf", "arm.urdf", "--from", "0", "--to", "0"]}


def _options(match):
    """(command, action) of every option whose value type ``match`` accepts."""
    _, commands = _subparsers()
    return [(name, a) for name, p in commands.items() for a in p._actions if a.option_strings and match(a.type)]


@pytest.mark.parametrize("text", ["-1e-3", "-1E+2", "-.5e-1", "-2.5", "-7"])
def test_every_numeric_option_reads_negative_scientific_numbers(text):
    """Every float option takes a negative number in any notation as its value, not as an option."""
    from zrm_pin.cli._common import _finite

    parser, _ = _subparsers()
    options = _options(lambda t: t is _finite)
    assert len(options) >= 20  # every --b, --start, --tau-max, --alpha1, ... of every command
    for command, action in options:
        n = action.nargs if isinstance(action.nargs, int) else 1
        args = parser.parse_args([command, *_REQUIRED.get(command, []), action.option_strings[0], *[text] * n])
        expected = float(text) if action.nargs is None else [float(text)] * n
        if isinstance(action, argparse._AppendAction):
            expected = [expected]
        assert getattr(args, action.dest) == expected, (command, action.option_strings)


def test_negative_scientific_numbers_reach_the_command(capsys):
    """`--b -1e-3` and `--start -1e-1 0.5` are read as numbers: the error is about the plane, not the option."""
    rc, _, err = call(["plan", "--start", "0.5", "0.5", "--goal", "0.55", "0.9", "--b", "-1e-3"], capsys)
    assert "b = -0.001 rad" in assert_one_error_line(rc, err)
    rc, _, err = call(["plan", "--start", "-1e-1", "0.5", "--goal", "0.55", "0.9"], capsys)
    assert "(-0.1, 0.5) m" in assert_one_error_line(rc, err)


def test_every_count_states_its_upper_bound(capsys):
    """Every integer option refuses one more than its bound, and 1e14, with one line that states the bound."""
    from zrm_pin.cli._common import _Count

    parser, _ = _subparsers()
    options = _options(lambda t: isinstance(t, _Count))
    assert {a.option_strings[0] for _, a in options} >= {"--configurations", "--port"}
    for command, action in options:
        option, hi = action.option_strings[0], action.type.hi
        for text in (str(hi), f"{hi:.{len(str(hi)) - 1}e}"):
            value = getattr(parser.parse_args([command, *_REQUIRED.get(command, []), option, text]), action.dest)
            assert (value if action.nargs is None else value[0]) == hi  # a list option takes one value here
        for text in (str(hi + 1), "1e14", "9" * 5000):
            rc, _, err = call([command, *_REQUIRED.get(command, []), option, text], capsys)
            line = assert_one_error_line(rc, err)
            assert option in line and f"at most {hi}" in line, line
    rc, _, err = call(["workspace", "--b", "2.4", *["--point", "0.5", "0.5"] * 10_001], capsys)
    assert "at most 10000 points" in assert_one_error_line(rc, err)


def test_empty_paths_are_errors(capsys, dirs):
    """An empty path for any file option (`--params ""`, `--csv ""`, ...) is one error line, not Table I or nothing."""
    from zrm_pin.cli._common import _path

    options = _options(lambda t: t is _path)
    assert {a.option_strings[0] for _, a in options} >= {"--params", "--csv", "--png", "--out", "--html",
                                                         "--write-params"}
    for command, action in options:
        option = action.option_strings[0]
        rc, _, err = call([command, *_REQUIRED.get(command, []), option, ""], capsys)
        line = assert_one_error_line(rc, err)
        assert option in line and "empty path" in line


def test_json_is_valid_even_when_a_value_overflows(capsys):
    """A denormal --tau-max overflows torque_excess; --json then still prints strict JSON, with null for it."""

    def refuse(constant):
        raise AssertionError(f"{constant} in --json output")

    rc, out, _ = call(["simulate", "--case", "joint", "--tau-max", "5e-324", "1", "1", "--json"], capsys)
    assert rc == 0
    s = json.loads(out, parse_constant=refuse)
    assert s["torque_excess"] is None and s["torque_saturated"] is True


@pytest.mark.parametrize("args", [["design", "--configurations", "5"], ["design", "--configurations", "5", "--json"]])
def test_stdout_on_a_full_device_is_one_error_line(args):
    """`zrm design > /dev/full` exits 2 with one line saying no space is left (no 'Exception ignored')."""
    with open("/dev/full", "w") as full:
        res = subprocess.run([sys.executable, "-m", "zrm_pin", *args], stdout=full, stderr=subprocess.PIPE,
                             text=True, timeout=120)
    line = assert_one_error_line(res.returncode, res.stderr)
    assert "standard output" in line and "no space left" in line


# --------------------------------------------------------------------------- hardening: several outputs

def _bad_second_output(out: Path, kind: str) -> str:
    target = out / "x.png"
    if kind == "fifo":
        os.mkfifo(target)
    elif kind == "folder":
        target.mkdir()
    elif kind == "socket":
        s = socket.socket(socket.AF_UNIX)
        s.bind(str(target))
        s.close()
    elif kind == "missing-folder":
        target = out / "missing" / "x.png"
    elif kind == "long-name":
        target = out / ("x" * 256)
    return str(target)


@pytest.mark.parametrize("kind", ["fifo", "folder", "socket", "missing-folder", "long-name"])
def test_a_bad_later_output_leaves_no_earlier_one(kind, dirs, capsys):
    """`--csv ok.csv --png <bad>` writes neither: every output is checked before any is written."""
    _, out, _ = dirs
    bad = _bad_second_output(out, kind)
    before = listing(out)
    for command in (["plan", *AB], ["simulate", "--case", "reactionless"]):
        rc, _, err = call([*command, "--csv", str(out / "ok.csv"), "--png", bad], capsys)
        assert_one_error_line(rc, err)
        assert listing(out) == before


def test_a_failure_while_writing_the_second_output_leaves_none(dirs, capsys, monkeypatch):
    """When the PNG fails after the CSV was made (a full disk, say), neither file is left, nor a temporary one."""
    import zrm_pin.show.figures as figures
    from zrm_pin.errors import InputFileError

    _, out, _ = dirs

    def full(fig, path, *a, **k):
        raise InputFileError(str(path), f"cannot write {path}: no space left on device; free some space")
    monkeypatch.setattr(figures, "save_png", full)
    rc, _, err = call(["plan", *AB, "--csv", str(out / "m.csv"), "--png", str(out / "m.png")], capsys)
    assert "no space left" in assert_one_error_line(rc, err)
    assert listing(out) == []


@pytest.mark.parametrize("second", ["{o}/m", "{o}/./m", "{o}/sub/../m", "{o}/link"])
def test_the_same_path_twice_is_refused(second, dirs, capsys):
    """`--csv out --png out` (also through '.', '..' or a link) is refused before any work; nothing is written."""
    _, out, _ = dirs
    (out / "sub").mkdir()
    (out / "link").symlink_to(out / "m")
    before = listing(out)
    rc, _, err = call(["plan", *AB, "--csv", str(out / "m"), "--png", second.replace("{o}", str(out))], capsys)
    line = assert_one_error_line(rc, err)
    assert "--csv and --png" in line and "same file" in line
    assert listing(out) == before


def _char_device(folder: Path, minor: int) -> Path:
    """A private /dev/null (3) or /dev/full (7) node when root (a bug then replaces only it), else the real one."""
    import stat

    if os.geteuid() != 0:
        return Path("/dev/null" if minor == 3 else "/dev/full")
    node = folder / f"dev{minor}"
    os.mknod(node, stat.S_IFCHR | 0o666, os.makedev(1, minor))
    return node


def test_outputs_to_character_devices(tmp_path, capsys):
    """`--csv /dev/null` writes into the device and leaves it a device; `/dev/full` is one 'no space left' line."""
    import stat

    null, full = _char_device(tmp_path, 3), _char_device(tmp_path, 7)
    rc, _, err = call(["plan", *AB, "--csv", str(null), "--png", str(null)], capsys)
    assert rc == 0, err
    assert stat.S_ISCHR(os.stat(null).st_mode)
    rc, _, err = call(["urdf", "--out", str(full)], capsys)
    assert "no space left on device" in assert_one_error_line(rc, err)
    assert sorted(p.name for p in tmp_path.iterdir()) == (["dev3", "dev7"] if null.parent == tmp_path else [])


def test_long_file_names(tmp_path, capsys):
    """A 250-byte (and a 255-byte) output name works; 256 bytes is one error line naming the limit."""
    for size in (250, 255):
        rc, _, err = call(["urdf", "--out", str(tmp_path / ("u" * size))], capsys)
        assert rc == 0, err
    rc, _, err = call(["plan", *AB, "--csv", str(tmp_path / ("c" * 256))], capsys)
    assert "at most 255" in assert_one_error_line(rc, err)
    assert sorted(len(p.name) for p in tmp_path.iterdir()) == [250, 255]


# --------------------------------------------------------------------------- the real arm

def test_payload_rebalanced_by_design_write_params_is_reactionless_again(tmp_path):
    """A 0.5 kg payload breaks the reactionless motion; the file `zrm design --payload 0.5 --write-params` writes
    restores it (at most 1e-9 N m simulated), and the same file with `--payload 0` is again not reactionless."""
    loaded = json.loads(run("plan", *AB, "--payload", "0.5", "--json").stdout)
    assert loaded["reactionless"] is False and loaded["peak_base_moment"] > 1e-3
    rb = tmp_path / "rb.toml"
    out = run("design", "--payload", "0.5", "--write-params", str(rb), "--configurations", "20", "--json")
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["penalty"]["added_mass"] > 0
    assert "[payload]" in rb.read_text()
    sim = ["simulate", "--params", str(rb), *AB, "--case", "reactionless", "--json"]
    s = json.loads(run(*sim).stdout)
    assert s["peak_base_moment"] <= 1e-9 and s["reactionless"] is True
    bare = run(*sim, "--payload", "0")
    assert bare.returncode == 0, bare.stderr
    assert json.loads(bare.stdout)["reactionless"] is False and "not reactionless" in bare.stderr


def test_motors_options_give_a_reactionless_plane_from_the_momentum():
    """With rotor inertia 1e-4 kg m^2 and gear ratio 50 on every motor, the motor-aware plane's run stays at
    most 1e-9 N m."""
    out = run("simulate", "--rotor-inertia", "1e-4", "1e-4", "1e-4", "--gear-ratio", "50", "50", "50", "--json")
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["peak_base_moment"] <= 1e-9


def test_friction_options_reach_the_plant_and_the_compensation():
    """Joint friction puts a moment on the base through the tracking error; exact compensation cuts it."""
    fr = ["simulate", "--coulomb", "0.005", "--viscous", "0.01", "--json"]
    raw = json.loads(run(*fr).stdout)["peak_base_moment"]
    fixed = json.loads(run(*fr, "--compensation", "exact").stdout)["peak_base_moment"]
    assert raw > 1e-4 and fixed < raw / 10


@pytest.mark.parametrize(("args", "needle"), [
    (["--payload", "-1"], "payload.mass"), (["--payload", "nan"], "not finite"),
    (["--gear-ratio", "0", "1", "1"], "gear_ratio"), (["--rotor-inertia", "-1e-4", "0", "0"], "rotor_inertia"),
    (["--coulomb", "1", "2"], "9 values"), (["--viscous=-0.1"], "viscous"),
    (["--payload-offset", "0", "1"], "--payload M"),
])
def test_bad_real_arm_options_are_one_line_errors(args, needle):
    """Negative or non-finite payloads, rotor inertias, gear ratios and friction coefficients: one line, status 2."""
    out = run("plan", *AB, *args)
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("zrm: error:") and needle in lines[0], out.stderr
