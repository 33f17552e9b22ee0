"""Tests of zrm_pin.sweep.run and `zrm sweep`: identical tables on 1 worker, 2 workers and a separate cluster,
the fronts, the summary, the files, and the refusals.

The tables are compared on 10 designs, and once on 400 (one worker against two), with a coarse
workspace mesh (0.08 rad) to keep each design near 0.2 s.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import re
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from zrm_pin.cli import build_parser, main
from zrm_pin.model.design import balance_residual
from zrm_pin.model.parameter_file import load_design
from zrm_pin.sweep import load_space, pareto_front, sweep

from ..cli._shared import assert_one_error_line, call

BIN = Path(sys.executable).parent

#: The example space around Table I, with a coarse mesh (faster designs); l1's low end reaches designs whose
#: goal B is out of reach (infeasible rows).
SPACE = """
[vary]
l1 = [0.40, 0.60]
l5 = [0.36, 0.56]
l9 = [0.25, 0.40]
m9 = [0.15, 0.40]

[workspace]
mesh = 0.08
"""

N = 10


@pytest.fixture(scope="module")
def space_file(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("space") / "space.toml"
    path.write_text(SPACE)
    return path


@pytest.fixture(scope="module")
def one_worker(space_file, tmp_path_factory):
    """`zrm sweep --workers 1 --json --write-best 2`: its folder and printed summary."""
    out = tmp_path_factory.mktemp("one") / "sweep"
    assert main(["sweep", "--space", str(space_file), "--n", str(N), "--out", str(out), "--workers", "1",
                 "--write-best", "2", "--json"]) == 0
    return out


def _table_bytes(folder: Path) -> tuple[bytes, bytes]:
    return (folder / "designs.csv").read_bytes(), (folder / "designs.parquet").read_bytes()


def test_two_workers_give_the_table_of_one(space_file, one_worker, tmp_path, capsys):
    """`--workers 2` (a local Dask cluster) writes the same CSV and Parquet files as `--workers 1`, byte for
    byte, and says it ran on two workers."""
    capsys.readouterr()
    out = tmp_path / "two"
    rc, printed, err = call(["sweep", "--space", str(space_file), "--n", str(N), "--out", str(out), "--workers",
                              "2", "--json"], capsys)
    assert rc == 0 and err == "", err
    assert _table_bytes(out) == _table_bytes(one_worker)
    assert json.loads(printed)["workers"] == 2


def test_400_designs_give_one_table_on_one_worker_and_on_two(space_file, tmp_path, capsys):
    """A sweep of 400 designs: `zrm sweep --n 400` on `--workers 1` and on `--workers 2` writes the same CSV and Parquet
    files, byte for byte, with the designs spread over both workers' batches."""
    tables = []
    for workers in ("1", "2"):
        out = tmp_path / f"w{workers}"
        rc, printed, err = call(["sweep", "--space", str(space_file), "--n", "400", "--out", str(out), "--workers",
                                  workers, "--json"], capsys)
        assert rc == 0 and err == "", err
        assert json.loads(printed)["n"] == 400
        tables.append(_table_bytes(out))
    assert tables[0] == tables[1]
    assert len(tables[0][0].decode().splitlines()) == 401  # a header and one row per design


def test_a_separate_cluster_started_with_dask_s_commands_gives_the_same_table(space_file, one_worker, tmp_path,
                                                                              capsys):
    """A scheduler and a worker started with `dask scheduler` and `dask worker` on loopback: `--scheduler`
    writes the same table as one worker, byte for byte."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"
    procs = [subprocess.Popen([str(BIN / "dask"), "scheduler", "--host", "127.0.0.1", "--port", str(port),
                               "--no-dashboard"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        procs.append(subprocess.Popen([str(BIN / "dask"), "worker", address, "--nworkers", "1", "--nthreads", "1",
                                       "--no-dashboard"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        out = tmp_path / "cluster"
        deadline = time.monotonic() + 60
        while True:  # the scheduler takes a moment to listen, the worker to join
            rc, printed, err = call(["sweep", "--space", str(space_file), "--n", str(N), "--out", str(out),
                                      "--scheduler", address, "--json"], capsys)
            if rc == 0 or time.monotonic() > deadline:
                break
            time.sleep(0.5)
        assert rc == 0, err
        assert _table_bytes(out) == _table_bytes(one_worker)
        summary = json.loads(printed)
        assert summary["workers"] == 1 and address in summary["engine"]
    finally:
        for proc in reversed(procs):
            proc.terminate()
            proc.wait(timeout=20)


def _rows(folder: Path) -> list[dict[str, str]]:
    """Return designs.csv's rows by column name (each header ``name [unit]`` read as its name)."""
    return [{k.split(" [")[0]: v for k, v in row.items()}
            for row in csv.DictReader(io.StringIO((folder / "designs.csv").read_text()))]


def test_every_csv_header_states_the_parquet_files_unit(one_worker):
    """Each header of designs.csv is ``name [unit]``, its name the Parquet column's and its unit the Parquet field's
    unit (``-`` where that is a count, a ratio, a flag or text)."""
    heads = (one_worker / "designs.csv").read_text().splitlines()[0].split(",")
    schema = pq.read_table(one_worker / "designs.parquet").schema
    assert len(heads) == len(schema.names)
    for head, name in zip(heads, schema.names, strict=True):
        unit = schema.field(name).metadata[b"unit"].decode() or "-"
        assert head == f"{name} [{unit}]"
    assert "area [m^2]" in heads and "duration [s]" in heads and "feasible [-]" in heads


def test_every_design_is_a_row_and_the_infeasible_ones_say_why(one_worker):
    """The table has one row per design, indices 0..n-1 in order, in the CSV and the Parquet file alike; the
    infeasible rows are kept with their reason, the feasible ones have none."""
    rows = _rows(one_worker)
    table = pq.read_table(one_worker / "designs.parquet")
    assert [int(r["index"]) for r in rows] == list(range(N)) == table.column("index").to_pylist()
    assert [r["reason"] for r in rows] == table.column("reason").to_pylist()
    for r in rows:
        assert (r["feasible"] == "true") == (r["reason"] == "")
    assert any(r["feasible"] == "false" for r in rows) and any(r["feasible"] == "true" for r in rows)
    assert table.schema.field("area").metadata[b"unit"] == b"m^2"


#: A space whose base design (Table I) cannot make its motion: the motion crosses the band where a parallelogram
#: goes flat, on every design of the space.
_ACROSS_THE_BAND = """
[motion]
start = [0.3101, 0.0339]
goal = [-0.0075, -0.606]
tau_max = [1, 1, 1]

[vary]
m9 = [0.2, 0.3]

[workspace]
mesh = 0.08
"""


def test_an_infeasible_base_design_is_a_row_with_its_reason_like_any_other(tmp_path, capsys):
    """A sweep whose base design is infeasible runs, writes its folder and exits 0: design 0 is a row with its
    reason, the summary's base says infeasible with that reason and the figures it has (None for the others),
    and the printed summary says design 0 is infeasible and why, on one line."""
    space = tmp_path / "space.toml"
    space.write_text(_ACROSS_THE_BAND)
    out = tmp_path / "out"
    rc, printed, err = call(["sweep", "--space", str(space), "--workers", "1", "--n", "3", "--out", str(out)], capsys)
    assert rc == 0 and err == "", err
    rows = _rows(out)
    assert rows[0]["feasible"] == "false" and rows[0]["reason"].startswith("motion: ")
    base = json.loads((out / "summary.json").read_text())["base"]
    assert base["feasible"] is False and base["reason"] == rows[0]["reason"] and base["duration"] is None
    assert math.isclose(base["area"], float(rows[0]["area"]), rel_tol=0, abs_tol=0)
    assert not base["area_vs_duration"]["on_front"]
    line = next(x for x in printed.splitlines() if x.strip().startswith("design 0 (the base design)"))
    assert "infeasible" in line and rows[0]["reason"] in line and "duration none" in line
    assert f"area {float(rows[0]['area']):.4g} m^2" in line


def test_the_summary_s_fronts_are_the_brute_force_fronts_of_the_table(one_worker):
    """summary.json has n, feasible, pareto, wall_s and workers; each front is the set of feasible designs no
    other feasible design dominates, checked pair by pair on the CSV's figures."""
    s = json.loads((one_worker / "summary.json").read_text())
    assert {"n", "feasible", "pareto", "wall_s", "workers"} <= set(s)
    rows = _rows(one_worker)
    assert s["n"] == N and s["feasible"] == sum(r["feasible"] == "true" for r in rows) and s["workers"] == 1
    ok = [int(r["index"]) for r in rows if r["feasible"] == "true"]
    for name, other in (("area_vs_added_inertia", "added_inertia"), ("area_vs_duration", "duration")):
        fig = {i: (-float(rows[i]["area"]), float(rows[i][other])) for i in ok}
        brute = [i for i in ok if not any(fig[j][0] <= fig[i][0] and fig[j][1] <= fig[i][1] and fig[j] != fig[i]
                                          for j in ok)]
        assert s["pareto"][name] == brute


def test_the_best_designs_are_parameter_files_the_other_commands_take(one_worker, capsys):
    """--write-best 2 writes the two best designs' balanced parameter files: they satisfy Eq. (10), carry the
    design's lengths and masses, and `zrm design` and `zrm workspace` take them."""
    s = json.loads((one_worker / "summary.json").read_text())
    files = sorted(one_worker.glob("design-*.toml"))
    assert [f.name for f in files] == sorted(f"design-{i}.toml" for i in s["best"][:2]) and len(files) == 2
    rows = _rows(one_worker)
    for f in files:
        p = load_design(f).params
        row = rows[int(f.stem.split("-")[1])]
        assert max(abs(balance_residual(p))) < 1e-12
        assert (p.l[0], p.l[4], p.l[8], p.m[8]) == tuple(float(row[v]) for v in ("l1", "l5", "l9", "m9"))
        assert call(["design", "--params", str(f), "--configurations", "5", "--json"], capsys)[0] == 0
        rc, out, _ = call(["workspace", "--params", str(f), "--b", row["b"], "--json"], capsys)
        assert rc == 0 and json.loads(out)["area"] == pytest.approx(float(row["area"]), rel=0.01)


def test_the_python_sweep_gives_the_command_s_table(space_file, one_worker):
    """zrm_pin.sweep.sweep on one worker gives the rows the command wrote, and its best designs are on no front
    beaten in the three figures together."""
    result = sweep(load_space(space_file), N, workers=1)
    assert result.csv() == (one_worker / "designs.csv").read_text()
    best = result.best()
    assert best == sorted(best, key=lambda i: -result.rows[i]["area"])
    three = result.costs(("area", "added_inertia", "duration"))
    assert sorted(best) == pareto_front(three).tolist()


def test_an_older_sweep_is_replaced_and_a_foreign_folder_refused_before_any_work(space_file, tmp_path, capsys):
    """--out may hold an older sweep (replaced whole) but not other files: that is one error line before any
    design runs, and the folder is left as it was."""
    out = tmp_path / "old"
    out.mkdir()
    (out / "designs.csv").write_text("old")
    (out / "design-99.toml").write_text("old")
    rc, _, err = call(["sweep", "--space", str(space_file), "--n", "1", "--out", str(out), "--workers", "1"], capsys)
    assert rc == 0, err
    assert (out / "designs.csv").read_text() != "old" and not (out / "design-99.toml").exists()
    (out / "notes.txt").write_text("mine")
    before = sorted(p.name for p in out.iterdir())
    start = time.monotonic()
    rc, _, err = call(["sweep", "--space", str(space_file), "--n", "400", "--out", str(out), "--workers", "1"],
                       capsys)
    assert "notes.txt" in assert_one_error_line(rc, err) and time.monotonic() - start < 5
    assert sorted(p.name for p in out.iterdir()) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["old"]  # no partial folder left beside it


BAD = [
    ("empty range", "[vary]\nl1 = [0.5, 0.5]\n", [], "empty range"),
    ("inverted range", "[vary]\nl1 = [0.6, 0.4]\n", [], "inverted"),
    ("unknown variable", "[vary]\nlength = [0.4, 0.6]\n", [], "not a design variable"),
    ("n 0", SPACE, ["--n", "0"], "--n"),
    ("n too large", SPACE, ["--n", "100001"], "--n"),
    ("workers 0", SPACE, ["--workers", "0"], "--workers"),
    ("workers and scheduler", SPACE, ["--workers", "2", "--scheduler", "tcp://127.0.0.1:9"], "both given"),
    ("not an address", SPACE, ["--scheduler", "127.0.0.1"], "tcp://HOST:PORT"),
    ("write-best too many", SPACE, ["--write-best", "101"], "--write-best"),
]


@pytest.mark.parametrize(("text", "extra", "needle"), [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_input_is_one_error_line_and_writes_nothing(tmp_path, capsys, text, extra, needle):
    """Empty or inverted ranges, unknown variables, bad counts, workers or addresses: one error line, status 2,
    and no output folder."""
    space = tmp_path / "s.toml"
    space.write_text(text)
    argv = ["sweep", "--space", str(space), "--out", str(tmp_path / "out")]
    argv += extra if "--n" in extra else ["--n", "3", *extra]
    assert needle in assert_one_error_line(*call(argv, capsys)[::2])
    assert not (tmp_path / "out").exists()


def test_an_unreachable_scheduler_is_one_error_line_within_seconds(space_file, tmp_path, capsys):
    """--scheduler at an address nobody listens on: one error line within a few seconds, not a hang, and no
    output folder."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    start = time.monotonic()
    rc, _, err = call(["sweep", "--space", str(space_file), "--n", "3", "--out", str(tmp_path / "out"),
                        "--scheduler", f"tcp://127.0.0.1:{port}"], capsys)
    assert "cannot reach the Dask scheduler" in assert_one_error_line(rc, err)
    assert time.monotonic() - start < 10
    assert not (tmp_path / "out").exists()


def test_the_command_takes_400_designs_and_its_documented_options():
    """`zrm sweep --n 400` parses (400 designs), with every documented option."""
    args = build_parser().parse_args(["sweep", "--space", "s.toml", "--n", "400", "--out", "d", "--workers", "2",
                                      "--seed", "3", "--write-best", "5", "--json", "--areas", "all"])
    assert (args.n, args.workers, args.seed, args.write_best, args.json, args.areas) == (400, 2, 3, 5, True, "all")
    args = build_parser().parse_args(["sweep", "--space", "s.toml", "--n", "400", "--out", "d", "--scheduler",
                                      "tcp://10.0.0.1:8786"])
    assert args.scheduler == "tcp://10.0.0.1:8786" and args.workers is None


def test_a_design_whose_worker_fails_is_a_row_not_the_end(space_file, monkeypatch):
    """An evaluation that raises something other than a ZrmError (a bug, a worker lost) is recorded as the
    design's row with the error as its reason; the others are computed."""
    from zrm_pin.sweep import evaluate as ev

    real = ev.evaluate

    def flaky(job, index, values, area="converged"):
        if index == 2:
            raise RuntimeError("lost")
        return real(job, index, values, area)

    monkeypatch.setattr(ev, "evaluate", flaky)
    result = sweep(load_space(space_file), 4, workers=1)
    assert result.rows[2]["reason"] == "error: RuntimeError: lost" and not result.rows[2]["feasible"]
    assert math.isnan(result.rows[2]["area"]) and result.rows[2]["l1"] == result.values[2][0]
    assert result.rows[0]["feasible"] and np.isfinite(result.rows[3]["area"])
    assert os.path.basename(str(space_file)) in result.summary()["space"]


def test_the_pareto_figure_draws_each_front_and_marks_design_0(space_file):
    """plot_pareto has one panel per front: every feasible design as a dot, the front's designs joined in area
    order of their cost and numbered with their index, design 0 as the star at its own figures labelled base,
    the legend naming each kind of point, both axes with their units and the title which way is better."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from zrm_pin.show.figures import plot_pareto
    from zrm_pin.sweep import FRONTS

    result = sweep(load_space(space_file), 6, workers=1)
    fig = plot_pareto(result)
    FigureCanvasAgg(fig)
    fig.canvas.draw()
    fronts = result.fronts()
    area = result.column("area").astype(float)
    for ax, (name, (_, other)) in zip(fig.axes[:len(FRONTS)], FRONTS.items(), strict=True):
        x = result.column(other).astype(float)
        line, star = ax.get_lines()[:2]
        idx = sorted(fronts[name], key=lambda i: x[i])
        np.testing.assert_array_equal(line.get_xdata(), x[idx])
        np.testing.assert_array_equal(line.get_ydata(), area[idx])
        assert star.get_xdata()[0] == x[0] and star.get_ydata()[0] == area[0]
        assert len(ax.collections[0].get_offsets()) == int(result.feasible.sum())
        numbers = {t.get_text(): t.xy for t in ax.texts if t.get_text().isdigit()}  # each front design numbered
        assert {int(k) for k in numbers} == set(idx)
        for i in idx:
            assert numbers[str(i)] == (x[i], area[i])
        assert any(t.get_text() == "base" and t.xy == (x[0], area[0]) for t in ax.texts)
        labels = [t.get_text() for t in ax.get_legend().get_texts()]
        assert any("feasible design" in text and "one point each" in text for text in labels)
        assert any("Pareto front" in text for text in labels)
        assert any("design 0, the base design" in text for text in labels)
        assert re.search(r"\[.+\]$", ax.get_xlabel()) and re.search(r"\[.+\]$", ax.get_ylabel())
        assert "better is up" in ax.get_title(loc="left")


def test_the_batched_dynamics_give_the_table_of_the_per_state_dynamics(space_file, monkeypatch):
    """The sweep whose motions evaluate the robot's dynamics a grid at a time writes the very table (CSV, bit for
    bit) of the same sweep with the dynamics called one state at a time, as the sweep did before."""
    from zrm_pin import motion
    from zrm_pin.model.robot import Robot

    space = load_space(space_file)
    fast = sweep(space, N, workers=1)
    monkeypatch.setattr(motion, "_batched", lambda robot: robot.inverse_dynamics)
    monkeypatch.setattr(Robot, "inverse_dynamics_rows", lambda self, q, qd, qdd: np.array(
        [self.inverse_dynamics(*s) for s in zip(q, qd, qdd, strict=True)]))
    slow = sweep(space, N, workers=1)
    assert fast.csv() == slow.csv() and fast.levels == slow.levels


def test_each_stage_says_where_its_time_went(space_file):
    """A sweep's stages are the evaluation, its rounds of refinements and the engine's times: in this process
    each design and each area refined is a task, with CPU and busy time that are not negative and a worker never
    idle longer than the sweep lasted, and no area computed ahead of its round (one worker has no idle time)."""
    result = sweep(load_space(space_file), 6, workers=1)
    assert list(result.stages)[0] == "evaluate" and list(result.stages)[-1] == "engine"
    rounds = [k for k in result.stages if k.startswith("refine-")]
    assert rounds == [f"refine-{k}" for k in range(1, len(rounds) + 1)]
    engine = result.stages["engine"]
    assert engine["tasks"] == 6 + sum(result.stages[k]["designs"] for k in rounds)
    assert engine["cpu_s"] >= 0 and engine["busy_s"] >= 0 and 0 <= engine["idle_s"] <= engine["wall_s"]
    assert engine["ahead"] == engine["unused"] == 0
    assert all(result.stages[k]["wall_s"] >= 0 for k in result.stages)


def test_areas_sent_ahead_from_the_first_rows_on_leave_the_table_as_it_is(space_file, one_worker, monkeypatch):
    """On two workers, with areas sent ahead of their round from the first rows on (many of them for designs
    that a later row beats, which no round asks for), the sweep writes the one-worker table bit for bit, and
    every area sent ahead is either used by its round or counted unused."""
    from zrm_pin.sweep import run as sweep_run

    monkeypatch.setattr(sweep_run, "AHEAD", 1000)
    result = sweep(load_space(space_file), N, workers=2)
    assert result.csv() == (one_worker / "designs.csv").read_text()
    engine = result.stages["engine"]
    rounds = [v for k, v in result.stages.items() if k.startswith(("refine-", "converge-all"))]
    assert engine["ahead"] == sum(v["ahead"] for v in rounds) <= sum(v["designs"] for v in rounds)
    assert engine["ahead"] + engine["unused"] >= 1  # something was sent ahead
    assert engine["tasks"] == N + sum(v["designs"] for v in rounds) + engine["unused"]  # one design or area a task
