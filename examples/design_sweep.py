"""A design sweep on Dask: designs of examples/space.toml balanced, mapped and timed, their Pareto fronts, and
where Table I made exact (design 0) lies against them.

Run: python examples/design_sweep.py
"""

from pathlib import Path

from zrm_pin.sweep import load_space, sweep

SPACE = Path(__file__).with_name("space.toml")


def main() -> None:
    space = load_space(SPACE)
    result = sweep(space, n=8, workers=2)  # a local Dask cluster of 2 worker processes
    print(result.text())
    row = result.rows[0]  # design 0, the base design
    added = row["added_inertia"]  # sum h_ii of the balanced design minus that of the same links as uniform bars
    print(f"design 0: sum h_ii {row['inertia_sum']:.4f} kg m^2 against {row['baseline_inertia_sum']:.4f} kg m^2 "
          f"for the same links as uniform bars: added inertia {added:+.4f} kg m^2, the balance gives the motors "
          f"{'less' if added < 0 else 'more'} inertia to drive than uniform bars")
    for index in result.fronts()["area_vs_added_inertia"]:
        r = result.rows[index]
        print(f"  on the front: design {index}, area {r['area']:.4f} m^2, added inertia {r['added_inertia']:+.4f} "
              f"kg m^2, duration {r['duration']:.4f} s")


if __name__ == "__main__":  # the workers import this file again: without the guard each would start a sweep
    main()
