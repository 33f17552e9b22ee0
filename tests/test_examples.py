"""Tests of examples/: each script runs as a script and prints what it computes, and the README says the same.

Each example runs in a fresh ``python`` process from an empty folder (as a user runs it after copying it), and
its printed results are read back and held to the properties they show (a constant mass matrix, a reactionless
motion's zero moment, ...). The README's code blocks that name an example file are that file, byte for byte.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
README = ROOT / "README.md"

#: A number as the examples print it.
_NUM = r"([-+]?\d+(?:\.\d*)?(?:e[-+]?\d+)?)"

#: The README line that introduces a block holding an example file verbatim ends with this link and a colon.
_TIED = re.compile(r"\[`(examples/[\w.]+)`\]\(\1\):$")


def readme_section(title: str) -> str:
    """Return the README's text under the heading ``title`` (any level), up to the next heading of that level
    or a higher one (a ``#`` line inside a code block is no heading)."""
    lines = README.read_text(encoding="utf-8").splitlines()
    fenced = [False] * len(lines)
    inside = False
    for i, line in enumerate(lines):
        if line.startswith("```"):
            inside = not inside
        fenced[i] = inside or line.startswith("```")
    for i, line in enumerate(lines):
        m = None if fenced[i] else re.match(r"(#+) (.*)$", line)
        if m and m.group(2) == title:
            level = len(m.group(1))
            body = []
            for k in range(i + 1, len(lines)):
                h = None if fenced[k] else re.match(r"(#+) ", lines[k])
                if h and len(h.group(1)) <= level:
                    break
                body.append(lines[k])
            return "\n".join(body)
    raise AssertionError(f"README has no heading {title!r}")


def readme_blocks(text: str) -> list[tuple[str, str, str]]:
    """Return the fenced blocks of a README text: ``(language, the non-blank line before it, content)``."""
    out, lines, i = [], text.splitlines(), 0
    while i < len(lines):
        m = re.match(r"```(\w*)$", lines[i])
        if m:
            before = next((x for x in reversed(lines[:i]) if x.strip()), "")
            j = lines.index("```", i + 1)
            out.append((m.group(1), before, "\n".join(lines[i + 1:j]) + "\n"))
            i = j
        i += 1
    return out


def _floats(pattern: str, text: str) -> list[float]:
    m = re.search(pattern, text)
    assert m is not None, f"no line matching {pattern!r} in:\n{text}"
    return [float(g) for g in m.groups()]


# -- what each example's output must show ------------------------------------------------------------------
def _quickstart(out: str) -> None:
    (change,) = _floats(rf"largest change of H over 100 random configurations: {_NUM} kg m\^2", out)
    assert change < 1e-12
    duration, moment = _floats(rf"plan A -> B on b = 2.4 rad: {_NUM} s, peak base moment {_NUM} N m, "
                               r"reactionless: True", out)
    assert 0 < duration < 1.5 and moment < 1e-9  # TOPPRA beats the paper's 1.5 s quintic
    (cartesian,) = _floats(rf"cartesian line, simulated: peak base moment {_NUM} N m; reached the goal", out)
    assert cartesian > 0.1


def _design_and_dynamics(out: str) -> None:
    (agree,) = _floats(rf"Pinocchio against the paper's Appendix A: H agrees to {_NUM} kg m\^2", out)
    assert agree < 1e-12
    off, rate = _floats(rf"base moment nz of this acceleration \[N m\]: {_NUM} \(off the plane: lambda . qdd = "
                        rf"{_NUM} rad/s\^2\)", out)
    h11 = _floats(rf"H from Pinocchio \[kg m\^2\]: \[{_NUM}", out)[0]
    assert off == pytest.approx(-h11 * rate, rel=2e-3)  # n_z = -k . qdd, k = h11 lambda on a balanced arm
    (on,) = _floats(rf"base moment nz of an acceleration on the plane \[N m\]: {_NUM}", out)
    assert abs(on) < 1e-12
    added, ours, uniform, ratio = _floats(rf"least-mass counter-masses: {_NUM} kg added, sum h_ii {_NUM} kg m\^2 "
                                          rf"against {_NUM} kg m\^2 for uniform links \(x {_NUM}\)", out)
    assert added > 0 and ratio == pytest.approx(ours / uniform, abs=1e-3)


def _planning(out: str) -> None:
    assert "A to B: reachable True" in out
    assert re.search(r"at A on b = 2.4 rad \(elbow[+-]/\d\): q = \[", out)
    area, error = _floats(rf"reactionless workspace of b = 2.4 rad: {_NUM} m\^2 \(estimated error {_NUM} m\^2\)", out)
    assert 0 < error < 0.01 * area
    assert re.search(r"A and B lie in pieces \[(\d+), \1\]", out)  # one piece: a motion joins them
    (moment,) = _floats(rf"plan: {_NUM} s, peak torques \[[^]]*\] N m, peak base moment {_NUM} N m, "
                        r"reactionless True", out)[1:]
    assert moment < 1e-9
    plane, rns = _floats(rf"the plane path's peak base moment {_NUM} N m, the reaction null-space path's {_NUM} "
                         "N m", out)
    assert plane > 1e-6 > 1e-9 > rns  # Table I's rounding shows on the plane, not in the reaction null space
    assert "the plane path: not reactionless" in out


def _simulation(out: str) -> None:
    moments = {}
    for name in ("cartesian", "joint", "reactionless"):
        moment, force, gap = _floats(rf"{name}: peak base moment {_NUM} N m, peak dynamic base force {_NUM} N, "
                                     rf"closure gap {_NUM} m", out)
        assert force < 1e-9 and gap < 1e-9  # the CM never moves; the loops stay closed
        moments[name] = moment
    assert moments["reactionless"] < 1e-9 < 0.1 < min(moments["cartesian"], moments["joint"])
    assert out.count("reached the goal") == 3


def _real_arm(out: str) -> None:
    (offset,) = _floats(rf"0.5 kg payload: the CM leaves O by up to {_NUM} m", out)
    assert offset > 1e-3
    added, before, after, ratio = _floats(rf"re-balanced by counter-masses: {_NUM} kg added, sum h_ii {_NUM} -> "
                                          rf"{_NUM} kg m\^2 \(x {_NUM}\), the paper's motion reactionless again: True",
                                          out)
    assert added > 0 and after > before and ratio == pytest.approx(after / before, abs=1e-3)
    assert "geared rotors: the plane from the angular momentum k =" in out
    p50, p95, peak = _floats(rf"16 arms with 1 mm CM errors: peak base moment p50 {_NUM}, p95 {_NUM}, max {_NUM} N m",
                             out)
    assert 0 < p50 <= p95 <= peak


def _floating_base(out: str) -> None:
    cart, cart_final, _ = _floats(rf"cartesian on the floating base: attitude peak {_NUM} rad, final {_NUM} rad; "
                                  rf"momentum drift {_NUM}", out)
    still, _, drift = _floats(rf"reactionless on the floating base: attitude peak {_NUM} rad, final {_NUM} rad; "
                              rf"momentum drift {_NUM}", out)
    assert still < 1e-12 < 1e-3 < cart and cart_final > 0.5 * cart and drift < 1e-9
    plane, rns = _floats(rf"planned attitude peak on the plane {_NUM} rad, on the reaction null-space path {_NUM} "
                         r"rad \(row: attitude\)", out)
    assert rns < 1e-3 * plane


def _design_sweep(out: str) -> None:
    (n, feasible) = _floats(rf"sweep of {_NUM} designs of \S*space.toml \(l1, l5, l9, m9\), seed 0, on a local Dask "
                            rf"cluster of 2 worker processes: {_NUM} feasible", out)
    assert n == 8 and 1 <= feasible <= 8
    ours, uniform, added = _floats(rf"design 0: sum h_ii {_NUM} kg m\^2 against {_NUM} kg m\^2 for the same links "
                                   rf"as uniform bars: added inertia {_NUM} kg m\^2", out)
    assert added == pytest.approx(ours - uniform, abs=2e-4)
    assert ("less" if added < 0 else "more") + " inertia to drive" in out
    assert "on the front: design" in out


def _export(out: str) -> None:
    assert "loop closures ['R', 'U', 'W'], motors on ['j1', 'j2', 'j3']" in out
    assert "MuJoCo agrees with zrm_pin: True" in out


#: Every example and what its output must show.
CHECKS: dict[str, Callable[[str], None]] = {
    "quickstart.py": _quickstart,
    "design_and_dynamics.py": _design_and_dynamics,
    "planning.py": _planning,
    "simulation.py": _simulation,
    "real_arm.py": _real_arm,
    "floating_base.py": _floating_base,
    "design_sweep.py": _design_sweep,
    "export.py": _export,
}


def test_every_example_is_checked():
    """Every script in examples/ has its output checked below, and every check has its script."""
    assert sorted(p.name for p in EXAMPLES.glob("*.py")) == sorted(CHECKS)


@pytest.mark.parametrize("name", sorted(CHECKS))
def test_example_runs_as_a_script_and_prints_its_results(name, tmp_path):
    """`python examples/NAME.py`, run from an empty folder, exits 0 with nothing on stderr, and prints results
    that hold what they show."""
    env = dict(os.environ, PYTHONWARNINGS="default")
    proc = subprocess.run([sys.executable, str(EXAMPLES / name)], cwd=tmp_path, capture_output=True, text=True,
                          env=env, timeout=600)
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr and "Error" not in proc.stderr, proc.stderr
    CHECKS[name](proc.stdout)
    assert list(tmp_path.iterdir()) == []  # an example writes no file


@pytest.mark.parametrize("name", sorted(CHECKS))
def test_example_keeps_its_work_under_the_main_guard(name):
    """Each example's module level only imports and defines (Dask's workers import the script again): its last
    statement is the `if __name__ == "__main__":` guard calling main()."""
    import ast

    tree = ast.parse((EXAMPLES / name).read_text(encoding="utf-8"))
    *body, last = tree.body
    for node in body:
        is_doc = isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant)
        assert is_doc or isinstance(node, (ast.Import, ast.ImportFrom, ast.FunctionDef, ast.Assign)), ast.dump(node)
    assert isinstance(last, ast.If) and ast.unparse(last.test) == "__name__ == '__main__'"
    assert ast.unparse(last.body[0]) == "main()"


def test_readme_blocks_that_name_an_example_are_the_file():
    """A README code block introduced by a link to an example file is that file, byte for byte; the quickstart
    and the space file are shown so."""
    tied = {}
    for _, before, content in readme_blocks(README.read_text(encoding="utf-8")):
        m = _TIED.search(before.strip())
        if m:
            tied[m.group(1)] = content
            assert content == (ROOT / m.group(1)).read_text(encoding="utf-8"), m.group(1)
    assert {"examples/quickstart.py", "examples/space.toml"} <= set(tied)


def test_the_python_api_section_shows_only_example_files_and_names_every_example():
    """The README's Python API section has no code block that is not an example file, and names every
    example with a link."""
    section = readme_section("Python API")
    for lang, before, _ in readme_blocks(section):
        assert _TIED.search(before.strip()), f"a {lang} block not tied to an example file after: {before}"
    for name in CHECKS:
        assert f"[`examples/{name}`](examples/{name})" in section, name
    assert 'if __name__ == "__main__":' in section
