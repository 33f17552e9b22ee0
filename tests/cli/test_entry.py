"""Tests of zrm_pin.cli.entry: the parser's one-line errors, exit codes, warnings and the signals."""

from __future__ import annotations

from pathlib import Path

import pytest

from zrm_pin import Arm
from zrm_pin.model.urdf import urdf_string

from ..hostile import listing
from ._shared import AB, SIGNALS, assert_interrupted, assert_one_error_line, call, run, run_child


@pytest.mark.parametrize(
    "args",
    [["design", "--params", "/nonexistent/p.toml"], ["design", "--bogus"], ["urdf", "--out", "/nonexistent/dir/x.urdf"],
     ["nosuchcommand"], ["design", "--configurations", "many"]],
)
def test_errors_are_one_line_and_exit_2(args):
    """Bad input exits with status 2 and one line on stderr, no traceback."""
    out = run(*args)
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("zrm: error:"), out.stderr
    assert "Traceback" not in out.stderr


def test_version_prints_the_installed_version():
    """`zrm --version` prints the version pip installed."""
    from zrm_pin import __version__

    out = run("--version")
    assert out.returncode == 0 and out.stdout.strip() == f"zrm {__version__}"


# --------------------------------------------------------------------------- hardening: bad command lines

def _fill(args: list[str], data: Path, out: Path) -> list[str]:
    return [a.replace("{d}", str(data)).replace("{o}", str(out)) for a in args]


TOPPRA = ["--timing", "toppra"]


#: Bad command lines: (id, argv, a word the error line must contain). {d} is the data folder, {o} the output one.
CLI_CASES = [
    # non-finite numbers, in every numeric option
    ("start-nan", ["plan", "--start", "nan", "0.5", "--goal", "0.55", "0.9", "--csv", "{o}/m.csv"], "not finite"),
    ("goal-inf", ["plan", "--start", "0.5", "0.5", "--goal", "0.55", "inf", "--png", "{o}/m.png"], "not finite"),
    ("b=-inf", ["plan", *AB, "--b=-inf", "--csv", "{o}/m.csv"], "not finite"),
    ("b -inf token", ["plan", *AB, "--b", "-inf"], "--b"),
    ("b-nan", ["plan", *AB, "--b", "nan"], "not finite"),
    ("duration-nan", ["plan", *AB, "--duration", "nan"], "not finite"),
    ("duration-inf", ["plan", *AB, "--duration", "inf"], "not finite"),
    ("tau-max-inf", ["plan", *AB, *TOPPRA, "--tau-max", "1", "inf", "1"], "not finite"),
    ("tau-max-nan", ["plan", *AB, *TOPPRA, "--tau-max", "nan", "1", "1"], "not finite"),
    ("vel-max-nan", ["plan", *AB, *TOPPRA, "--vel-max", "1", "1", "nan"], "not finite"),
    ("alpha1-nan", ["plan", *AB, "--alpha1", "nan", "2"], "not finite"),
    ("alpha2-inf", ["reach", *AB, "--alpha2", "0.2", "inf"], "not finite"),
    ("reach-start-inf", ["reach", "--start", "inf", "0", "--goal", "0.55", "0.9"], "not finite"),
    ("workspace-b-nan", ["workspace", "--b", "nan", "--png", "{o}/w.png"], "not finite"),
    ("workspace-b-inf", ["workspace", "--b", "inf"], "not finite"),
    ("point-nan", ["workspace", "--b", "2.4", "--point", "nan", "0.5"], "not finite"),
    ("point-minus-inf", ["workspace", "--b", "2.4", "--point=0.5", "-inf"], "--point"),
    ("dt-inf", ["simulate", "--dt", "inf", "--csv", "{o}/s.csv"], "not finite"),
    ("dt-nan", ["simulate", "--dt", "nan"], "not finite"),
    ("port-nan", ["view", "--port", "nan", "--no-block"], "--port"),
    ("configurations-nan", ["design", "--configurations", "nan"], "--configurations"),
    # numbers out of range
    ("duration-zero", ["plan", *AB, "--duration", "0", "--csv", "{o}/m.csv"], "duration"),
    ("duration-negative", ["plan", *AB, "--duration", "-1"], "duration"),
    ("duration-huge", ["plan", *AB, "--duration", "1e300", "--csv", "{o}/m.csv"], "duration"),
    ("duration-tiny-overflow", ["plan", *AB, "--duration", "1e-300", "--csv", "{o}/m.csv"], "overflow"),
    ("tau-max-zero", ["plan", *AB, *TOPPRA, "--tau-max", "0", "1", "1"], "tau_max"),
    ("tau-max-negative", ["plan", *AB, *TOPPRA, "--tau-max", "-1", "1", "1"], "tau_max"),
    ("vel-max-zero", ["plan", *AB, *TOPPRA, "--vel-max", "0", "1", "1"], "vel_max"),
    ("vel-max-tiny", ["plan", *AB, *TOPPRA, "--vel-max", "1e-300", "1", "1", "--csv", "{o}/m.csv"], "velocity"),
    ("tau-max-without-toppra", ["plan", *AB, "--tau-max", "1", "1", "1"], "toppra"),
    ("dt-zero", ["simulate", "--dt", "0", "--png", "{o}/s.png"], "dt"),
    ("dt-too-large", ["simulate", "--dt", "1"], "dt"),
    ("dt-tiny", ["simulate", "--dt", "1e-300", "--csv", "{o}/s.csv"], "dt"),
    ("configurations-zero", ["design", "--configurations", "0"], "at least 1"),
    ("configurations-negative", ["design", "--configurations", "-5"], "--configurations"),
    ("configurations-word", ["design", "--configurations", "many"], "--configurations"),
    ("port-out-of-range", ["view", "--port", "70000", "--no-block", "--html", "{o}/v.html"], "port"),
    ("port-negative", ["view", "--port", "-1", "--no-block"], "port"),
    # points out of reach
    ("unreachable-point", ["reach", "--start", "5", "5", "--goal", "0.55", "0.9", "--png", "{o}/r.png"],
     "unreachable"),
    ("point-on-axis", ["plan", "--start", "0", "0", "--goal", "0.55", "0.9"], "base axis"),
    ("point-far-far-away", ["plan", "--start", "1e308", "1e308", "--goal", "0.55", "0.9"], "beyond"),
    ("point-1e200", ["reach", "--start", "1e200", "1e200", "--goal", "0.55", "0.9"], "beyond"),
    ("goal-unreachable-plan", ["plan", "--start", "0.5", "0.5", "--goal", "3", "0", "--csv", "{o}/m.csv"],
     "unreachable"),
    # planes no point is on
    ("plane-off-range", ["plan", *AB, "--b", "9", "--csv", "{o}/m.csv", "--png", "{o}/m.png"], "would work"),
    ("plane-huge", ["plan", *AB, "--b", "1e300"], "beyond"),
    ("workspace-huge-b", ["workspace", "--b", "1e7", "--png", "{o}/w.png"], "beyond"),
    ("workspace-huge-plane", ["workspace", "--b", "1e300"], "beyond"),
    # limits that leave nothing, or are malformed
    ("limits-leave-nothing", ["reach", *AB, "--alpha1", "3.1", "3.14", "--png", "{o}/r.png"], "no admissible"),
    ("limits-leave-nothing-plan", ["plan", *AB, "--alpha2", "3.1", "3.14"], "no admissible"),
    ("limits-reversed", ["plan", *AB, "--alpha1", "2", "1"], "lo >= hi"),
    ("limits-outside-2pi", ["reach", *AB, "--alpha2", "0", "7"], "outside"),
    ("limits-negative", ["workspace", "--b", "2.4", "--alpha1", "-1", "1"], "outside"),
    # timing that cannot be met
    ("toppra-infeasible", ["plan", *AB, "--design", "table-i", *TOPPRA, "--tau-max", "1e-5", "1", "1",
                           "--csv", "{o}/m.csv", "--png", "{o}/m.png"], "motor 1"),
    ("toppra-no-motion", ["plan", "--start", "0.5", "0.5", "--goal", "0.5", "0.5", *TOPPRA], "does not move"),
    ("toppra-friction-takes-the-limit", ["plan", *AB, *TOPPRA, "--tau-max", "1", "1", "1", "--coulomb", "0.9",
                                         "--csv", "{o}/m.csv"], "Coulomb friction"),
    ("simulate-cap-zero", ["simulate", "--tau-max", "1", "0", "1", "--csv", "{o}/s.csv"], "tau_max"),
    # parameter files
    ("negative-mass", ["design", "--params", "{d}/neg_mass.toml"], "m3"),
    ("broken-shared-length", ["plan", *AB, "--params", "{d}/shared.toml", "--csv", "{o}/m.csv"], "l4"),
    ("not-toml", ["design", "--params", "{d}/not_toml.toml"], "not valid TOML"),
    ("unknown-key", ["design", "--params", "{d}/unknown.toml"], "unknown key"),
    ("empty-file", ["design", "--params", "{d}/empty.toml"], "empty"),
    ("blank-file", ["urdf", "--params", "{d}/blank.toml", "--out", "{o}/x.urdf"], "empty"),
    ("binary-file", ["design", "--params", "{d}/binary.toml"], "not valid TOML"),
    ("string-value", ["design", "--params", "{d}/string.toml"], "not a number"),
    ("short-list", ["design", "--params", "{d}/short.toml"], "nine"),
    ("nan-in-file", ["design", "--params", "{d}/nan_g.toml"], "not finite"),
    ("inf-in-file", ["simulate", "--params", "{d}/inf_g.toml", "--csv", "{o}/s.csv"], "not finite"),
    ("negative-gravity", ["design", "--params", "{d}/neg_g.toml"], "negative"),
    ("zero-inertia", ["design", "--params", "{d}/zero_inertia.toml"], "I1"),
    ("bool-value", ["design", "--params", "{d}/bool.toml"], "not a number"),
    ("huge-value", ["design", "--params", "{d}/huge.toml"], "lc1"),
    ("tiny-length", ["design", "--params", "{d}/tiny.toml"], "l1"),
    ("huge-mass", ["design", "--params", "{d}/big_mass.toml"], "m1"),
    ("too-large-file", ["design", "--params", "{d}/too_large.toml"], "larger than"),
    ("missing-file", ["design", "--params", "{d}/nowhere.toml"], "does not exist"),
    ("dangling-link", ["reach", *AB, "--params", "{d}/dangling.toml"], "does not exist"),
    ("unreadable-path-through-a-file", ["design", "--params", "{d}/good.toml/x"], "cannot read"),
    ("fifo-as-file", ["design", "--params", "{d}/fifo.toml"], "not a regular file"),
    ("directory-as-file", ["workspace", "--b", "2.4", "--params", "{d}/folder.toml"], "directory"),
    # outputs in a missing folder, for every command with an output option, and outputs that are folders
    ("urdf-out-missing-dir", ["urdf", "--out", "{o}/missing/x.urdf"], "does not exist"),
    ("urdf-out-is-dir", ["urdf", "--out", "{o}"], "directory"),
    ("reach-png-missing-dir", ["reach", *AB, "--png", "{o}/missing/r.png"], "does not exist"),
    ("workspace-png-missing-dir", ["workspace", "--b", "2.4", "--png", "{o}/missing/w.png"], "does not exist"),
    ("plan-csv-missing-dir", ["plan", *AB, "--csv", "{o}/missing/m.csv", "--png", "{o}/m.png"], "does not exist"),
    ("plan-png-missing-dir", ["plan", *AB, "--csv", "{o}/m.csv", "--png", "{o}/missing/m.png"], "does not exist"),
    ("simulate-csv-missing-dir", ["simulate", "--csv", "{o}/missing/s.csv"], "does not exist"),
    ("simulate-png-missing-dir", ["simulate", "--csv", "{o}/s.csv", "--png", "{o}/missing/s.png"],
     "does not exist"),
    ("view-html-missing-dir", ["view", "--no-block", "--html", "{o}/missing/v.html"], "does not exist"),
    ("reproduce-out-missing-dir", ["reproduce", "--no-progress", "--out", "{o}/missing/report"], "does not exist"),
    ("reproduce-out-is-a-file", ["reproduce", "--no-progress", "--out", "{d}/good.toml"], "not a folder"),
    ("output-through-a-file", ["urdf", "--out", "{d}/good.toml/x.urdf"], "does not exist"),
    # the command line itself
    ("unknown-command", ["nosuchcommand"], "invalid choice"),
    ("unknown-option", ["design", "--bogus"], "unrecognized"),
    ("invalid-case", ["simulate", "--case", "nope"], "invalid choice"),
    ("invalid-design", ["plan", *AB, "--design", "nope"], "invalid choice"),
    ("invalid-timing", ["plan", *AB, "--timing", "fast"], "invalid choice"),
    ("missing-goal", ["plan", "--start", "0.5", "0.5"], "--goal"),
    ("one-coordinate", ["reach", "--start", "0.5", "--goal", "0.55", "0.9"], "--start"),
    ("word-for-number", ["workspace", "--b", "two"], "not a number"),
    ("no-command", [], "required"),
    ("view-html-and-port", ["view", "--html", "{o}/v.html", "--port", "8123"], "--port"),
]


@pytest.mark.parametrize(("argv", "needle"), [c[1:] for c in CLI_CASES], ids=[c[0] for c in CLI_CASES])
def test_bad_command_line_is_one_error_line_and_no_file(argv, needle, dirs, capsys):
    """Each bad command line exits 2 with one `zrm: error:` line naming the problem and writes no file anywhere."""
    data, out, cwd = dirs
    before = listing(data)
    rc, _, err = call(_fill(argv, data, out), capsys)
    line = assert_one_error_line(rc, err)
    assert needle in line, line
    assert listing(out, cwd) == [], "partial output left behind"
    assert listing(data) == before, "temporary files left behind"


#: End-to-end cases (a fresh interpreter each): the one-line, no-traceback promise as a user sees it.
E2E_CASES = [
    ("nan", ["plan", "--start", "0.5", "nan", "--goal", "0.55", "0.9", "--csv", "{o}/m.csv"], "not finite"),
    ("negative-mass", ["design", "--params", "{d}/neg_mass.toml"], "m3"),
    ("fifo", ["plan", *AB, "--params", "{d}/fifo.toml", "--png", "{o}/m.png"], "not a regular file"),
    ("toppra-infeasible", ["plan", *AB, "--design", "table-i", *TOPPRA, "--tau-max", "1e-5", "1", "1", "--csv",
                           "{o}/m.csv"], "motor 1"),
    ("plane-huge-overflow", ["plan", *AB, "--b", "1e300"], "beyond"),
    ("missing-dir", ["simulate", "--csv", "{o}/missing/s.csv"], "does not exist"),
]


@pytest.mark.parametrize(("argv", "needle"), [c[1:] for c in E2E_CASES], ids=[c[0] for c in E2E_CASES])
def test_bad_input_end_to_end_has_no_traceback(argv, needle, dirs):
    """Through `python -m zrm_pin`, bad input gives status 2, one error line, no traceback, no file."""
    data, out, cwd = dirs
    res = run(*_fill(argv, data, out))
    line = assert_one_error_line(res.returncode, res.stderr)
    assert needle in line and res.stdout == ""
    assert listing(out, cwd) == []


def test_warnings_do_not_break_the_one_line_error(capsys):
    """A numpy overflow inside the work (b = 1e300) leaves only the error line on stderr."""
    rc, _, err = call(["plan", *AB, "--b", "1e300"], capsys)
    assert_one_error_line(rc, err)
    assert "RuntimeWarning" not in err


# --------------------------------------------------------------------------- hardening: signals

#: Runs the CLI in a child that sends itself a signal when the named function (``module.function`` or
#: ``module.Class.method``) is first called; a signal named ``gc:SIGTERM`` is sent from inside a garbage-collector
#: callback, where Python prints the handler's exception as "Exception ignored" and goes on.
_SIGNAL_AT = r"""
import gc, importlib, os, signal, sys
where, how, *argv = sys.argv[1:]
path = where.split(".")
for k in range(len(path) - 1, 0, -1):
    try:
        owner = importlib.import_module(".".join(path[:k]))
        break
    except ImportError:
        continue
for part in path[k:-1]:
    owner = getattr(owner, part)
name = path[-1]
real = getattr(owner, name)
in_gc, _, signame = how.rpartition(":")

def send():
    os.kill(os.getpid(), getattr(signal, signame))

def from_gc(phase, info):
    gc.callbacks.remove(from_gc)
    send()

def hooked(*args, **kwargs):
    setattr(owner, name, real)
    if in_gc:
        gc.callbacks.append(from_gc)
        gc.collect()
    else:
        send()
    return real(*args, **kwargs)

setattr(owner, name, hooked)
from zrm_pin.cli import main
sys.exit(main(argv))
"""


@pytest.mark.parametrize("signame", SIGNALS)
@pytest.mark.parametrize("where", ["tempfile.mkstemp", "os.fsync", "os.replace"])
def test_a_signal_at_any_step_of_a_write_leaves_a_whole_file_or_none(tmp_path, where, signame):
    """A signal while a file is written: one line, 128 + signum, no temporary file; a rename under way is finished."""
    out = tmp_path / "x.urdf"
    res = run_child(_SIGNAL_AT, where, signame, "urdf", "--out", str(out))
    assert_interrupted(res, signame)
    assert [p.name for p in tmp_path.iterdir()] == (["x.urdf"] if where == "os.replace" else [])
    if out.exists():
        assert out.read_text() == urdf_string(Arm.exact().params)  # as zrm export --format urdf: the exact design


@pytest.mark.parametrize("signame", [*SIGNALS, "gc:SIGTERM"])
def test_a_signal_between_two_outputs_leaves_neither(tmp_path, signame):
    """A signal while the PNG is drawn, after the CSV was made, leaves neither output and no temporary file; so
    does one whose exception is lost in a garbage-collector callback (the command still stops before writing)."""
    res = run_child(_SIGNAL_AT, "zrm_pin.show.figures.plot_trajectory", signame, "plan", *AB,
                     "--csv", str(tmp_path / "m.csv"), "--png", str(tmp_path / "m.png"))
    assert_interrupted(res, signame)
    assert list(tmp_path.iterdir()) == [] and res.stdout == ""


@pytest.mark.parametrize(("argv", "where"), [
    (["reproduce", "--out", "{out}"], "zrm_pin.report.design.design_summary"),
    (["sweep", "--space", "{space}", "--n", "6", "--workers", "1", "--out", "{out}"],
     "zrm_pin.sweep.run.evaluate_item"),
], ids=["reproduce", "sweep"])
def test_a_signal_lost_in_a_gc_callback_still_stops_the_work_and_writes_nothing(tmp_path, argv, where):
    """SIGTERM from a garbage-collector callback (where the handler's exception is printed as ignored and lost)
    during the first section of `zrm reproduce` or the first design of a sweep stops the command at its next
    step (a section, a batch): the one line, 143, nothing printed on stdout, no folder and no temporary one."""
    space = tmp_path / "in" / "space.toml"
    space.parent.mkdir()
    space.write_text("[vary]\nm9 = [0.2, 0.3]\n[workspace]\nmesh = 0.08\n")
    out = tmp_path / "out"
    res = run_child(_SIGNAL_AT, where, "gc:SIGTERM", *(a.format(out=out, space=space) for a in argv))
    assert_interrupted(res, "SIGTERM")
    assert res.stdout == "" and sorted(p.name for p in tmp_path.iterdir()) == ["in"]


_SWALLOWED = r"""
import os, signal, sys, time
import zrm_pin.model.urdf as urdf
real = urdf.urdf_string

def swallowing(*args, **kwargs):
    try:  # a library that catches Ctrl-C and carries on
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(5)
    except KeyboardInterrupt:
        pass
    return real(*args, **kwargs)

urdf.urdf_string = swallowing
from zrm_pin.cli import main
sys.exit(main(sys.argv[1:]))
"""


def test_a_swallowed_ctrl_c_still_ends_non_zero(tmp_path):
    """A Ctrl-C that some library catches still makes the command end with status 130 and the one line, and
    nothing is written after it."""
    res = run_child(_SWALLOWED, "urdf", "--out", str(tmp_path / "x.urdf"))
    assert_interrupted(res, "SIGINT")
    assert list(tmp_path.iterdir()) == [] and res.stdout == ""


#: Runs the CLI in a child that sends itself a signal when Pinocchio's part of zrm_pin starts to be imported.
_DURING_IMPORT = r"""
import os, signal, sys
signame, *argv = sys.argv[1:]

class Trip:
    def find_spec(self, name, path=None, target=None):
        if name == "zrm_pin.arm":
            sys.meta_path.remove(self)
            os.kill(os.getpid(), getattr(signal, signame))
        return None

sys.meta_path.insert(0, Trip())
from zrm_pin.cli import main
sys.exit(main(argv))
"""


def _lazy_package() -> bool:
    res = run_child("import sys, zrm_pin.cli; print('zrm_pin.arm' in sys.modules)")
    return res.stdout.strip() == "False"


@pytest.mark.parametrize("signame", SIGNALS)
def test_a_signal_during_start_up_is_one_line(signame):
    """A signal while the command's modules are imported ends it with the one line and 128 + signum, no traceback."""
    if not _lazy_package():
        pytest.skip("zrm_pin/__init__.py imports the whole package before the CLI runs (needs a lazy __init__)")
    res = run_child(_DURING_IMPORT, signame, "design", "--configurations", "5")
    assert_interrupted(res, signame)
