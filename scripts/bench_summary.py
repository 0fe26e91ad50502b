#!/usr/bin/env python3
"""Summarises a gazecast_bench JSON report (--benchmark_out) as issue 14's table: per world,
the grid and the brute force side by side, their ratio, heap per character and per object,
allocations per tick (walking crowds, whose awareness lists keep growing, and the
steady-state plaza), and the 2-thread speed-up, each beside its goal.

    python3 scripts/bench_summary.py bench.json
"""

import json
import re
import sys
from collections import defaultdict

# (characters, objects, side_m, moving) -> what issue 14 calls the world, and its goal in
# microseconds per character-tick (None: no goal of its own).
WORLDS = {
    (10000, 10000, 500, 0): ("10,000 characters, 10,000 objects on 500 m, all still", None),
    (10000, 10000, 500, 1): ("10,000 characters, 10,000 objects on 500 m, one in five moving", 1.6),
    (1000, 10000, 500, 0): ("1,000 characters, 10,000 objects on 500 m, all still", None),
    (1000, 10000, 500, 1): ("1,000 characters, 10,000 objects on 500 m, one in five moving", None),
    (1000, 1000, 100, 1): ("1,000 characters, 1,000 objects on 100 m (dense)", 2.0),
}
GRID_OVER_BRUTE_GOAL = 20.0  # at 10,000 x 10,000
SPEED_UP_GOAL = 1.7
HEAP_PER_CHARACTER_GOAL = 2048


def args_of(name):
    return {k: int(v) for k, v in re.findall(r"(\w+):(\d+)", name)}


def median_runs(report):
    """Name without the aggregate suffix -> the benchmark's counters (medians when the report
    has aggregates, else the single run)."""
    runs = {}
    for b in report["benchmarks"]:
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        name = re.sub(r"_median$", "", b["name"])
        if b.get("run_type") == "iteration" and name in runs:
            continue  # repetitions without aggregates: keep the first
        runs[name] = b
    return runs


def main(path):
    with open(path) as f:
        report = json.load(f)
    runs = median_runs(report)
    crowd = defaultdict(dict)  # world -> index -> run
    threads = {}  # (characters, objects, side) -> threads -> ms per tick
    for name, run in runs.items():
        a = args_of(name)
        if name.startswith("BM_Crowd/"):
            world = (a["characters"], a["objects"], a["side_m"], a["moving"])
            crowd[world]["brute" if a["brute_force"] else "grid"] = run
        elif name.startswith("BM_Threads/"):
            threads.setdefault((a["characters"], a["objects"], a["side_m"]), {})[a["threads"]] = (
                run["real_time"]
            )

    print("| world | grid us/char-tick | goal | brute force | grid speed-up | heap/character "
          "| heap/object | allocations/tick |")
    print("|---|---|---|---|---|---|---|---|")
    for world, (title, goal) in WORLDS.items():
        if world not in crowd or "grid" not in crowd[world]:
            continue
        grid = crowd[world]["grid"]
        brute = crowd[world].get("brute")
        grid_us = grid["s_per_char_tick"] * 1e6
        brute_us = brute["s_per_char_tick"] * 1e6 if brute else None
        ratio = brute_us / grid_us if brute_us else None
        ratio_text = f"{ratio:.1f}x" if ratio else "-"
        if ratio and world[:2] == (10000, 10000):
            ratio_text += f" (goal >= {GRID_OVER_BRUTE_GOAL:.0f}x)"
        print(f"| {title} | {grid_us:.2f} | {'<= %.1f' % goal if goal else '-'} | "
              f"{'%.1f' % brute_us if brute_us else '-'} | {ratio_text} | "
              f"{grid['bytes_per_character']:.0f} B (goal <= {HEAP_PER_CHARACTER_GOAL}) | "
              f"{grid['bytes_per_object']:.0f} B | {grid['allocs_per_tick']:.0f} (goal 0) |")
    if "BM_Plaza/iterations:600" in runs:
        plaza = runs["BM_Plaza/iterations:600"]
        print(f"| steady state: 96 characters round a plaza of 120 objects, 24 moved every tick "
              f"| {plaza['s_per_char_tick'] * 1e6:.2f} | - | - | - | "
              f"{plaza['bytes_per_character']:.0f} B, with the objects' | - | "
              f"{plaza['allocs_per_tick']:.0f} (goal 0) |")
    print()
    print("| world | 1 thread ms/tick | 2 threads | speed-up |")
    print("|---|---|---|---|")
    for (characters, objects, side), by_threads in sorted(threads.items()):
        if 1 in by_threads and 2 in by_threads:
            print(f"| {characters:,} characters, {objects:,} objects on {side} m | "
                  f"{by_threads[1]:.1f} | {by_threads[2]:.1f} | "
                  f"{by_threads[1] / by_threads[2]:.2f}x (goal >= {SPEED_UP_GOAL}x) |")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: bench_summary.py REPORT.json")
    main(sys.argv[1])
