#!/usr/bin/env python3
"""Reading a 150,000-record file into a pandas DataFrame: explica.to_dataframe against the way
without the module, `explica records cat FILE | pandas.read_json(lines=True)`.

    PYTHONPATH=build/python python3 tests/bench/python_records_bench.py [--records N] [--build build]

The file holds Plan records written by explica.RecordWriter: each a plan of 8-30 rover actions
with its problem's ids and goals (no PDDL text, so the JSON stays near 0.4 KB a record, as a
study's plans without their tasks).  Both ways read the same file; the figure is wall time of the
whole read (cat's time included in the second), best of --repeat runs, and the ratio.
read_json leaves nested records as dict columns; to_dataframe flattens them ("problem.problem_id").
"""
import argparse
import io
import pathlib
import random
import subprocess
import sys
import tempfile
import time

import pandas as pd

import explica


def make_plans(count, seed=1):
    rng = random.Random(seed)
    kinds = ["(navigate l{} l{})", "(sample_rock l{} s{})", "(take_image l{} o{})", "(drop l{} s{})"]
    for i in range(count):
        actions = [rng.choice(kinds).format(rng.randrange(25), rng.randrange(25)) for _ in range(rng.randrange(8, 31))]
        yield {
            "plan_id": f"rover-{i:06d}/ff",
            "problem": {"problem_id": f"rover-{i:06d}", "group_id": f"rover-{i // 20:05d}", "domain_name": "rover",
                        "public_goal": ["(stored l3)"], "hidden_goal": [f"(imaged o{i % 7})"], "seed": i},
            "planner": "ff", "status": "solved", "actions": actions, "cost": float(len(actions)),
            "statistics": {"expansions": rng.randrange(100, 2000), "evaluations": rng.randrange(100, 5000),
                           "generated": rng.randrange(100, 9000)},
        }


def best_of(repeat, f):
    times, result = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        result = f()
        times.append(time.perf_counter() - start)
    return min(times), result


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--records", type=int, default=150_000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--build", default=str(pathlib.Path(__file__).resolve().parents[2] / "build"))
    a = ap.parse_args()
    binary = pathlib.Path(a.build) / "explica"
    with tempfile.TemporaryDirectory() as folder:
        path = pathlib.Path(folder) / "plans.rec"
        start = time.perf_counter()
        explica.write(path, "Plan", make_plans(a.records))
        write_s = time.perf_counter() - start
        size = path.stat().st_size

        ours, frame = best_of(a.repeat, lambda: explica.to_dataframe(path))

        def cat_read_json():
            out = subprocess.run([str(binary), "records", "cat", str(path)], capture_output=True, check=True).stdout
            return pd.read_json(io.BytesIO(out), lines=True), len(out)

        theirs, (reference, json_bytes) = best_of(a.repeat, cat_read_json)
        assert len(frame) == len(reference) == a.records
        assert list(frame["plan_id"]) == list(reference["plan_id"])
        print(f"file: {a.records} Plan records, {size / 1e6:.1f} MB on disk, {json_bytes / 1e6:.1f} MB as JSON lines; "
              f"written by explica.write in {write_s:.2f} s")
        print(f"explica.to_dataframe                          {ours:7.2f} s  {a.records / ours:9.0f} records/s  "
              f"({frame.shape[1]} columns)")
        print(f"explica records cat | pandas.read_json(lines) {theirs:7.2f} s  {a.records / theirs:9.0f} records/s  "
              f"({reference.shape[1]} columns)")
        print(f"ratio (cat + read_json) / to_dataframe: {theirs / ours:.2f}x")


if __name__ == "__main__":
    sys.exit(main())
