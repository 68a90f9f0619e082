#!/usr/bin/env python3
"""Hand-worked cases for behaviour_compare.py (the comparison step of behaviour_check.sh).

usage: test_behaviour_compare.py   (unittest; ctest reliability_behaviour_compare)

Each case writes a base and a head file whose difference is known by construction and checks the
verdict: wall-clock parts and listed intentional changes are accepted, every other difference
(one digit, quoting, number spelling, key order, a missing file) is reported.
"""
import os
import subprocess
import sys
import tempfile
import unittest

COMPARE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "behaviour_compare.py")


def verdicts(files_base, files_head, rules=""):
    """Runs the comparison; returns ({path: verdict}, stdout, stderr)."""
    with tempfile.TemporaryDirectory() as t:
        for side, files in (("base", files_base), ("head", files_head)):
            for rel, data in files.items():
                p = os.path.join(t, side, rel)
                os.makedirs(os.path.dirname(p), exist_ok=True)
                with open(p, "wb") as f:
                    f.write(data.encode() if isinstance(data, str) else data)
        os.makedirs(os.path.join(t, "base"), exist_ok=True)
        os.makedirs(os.path.join(t, "head"), exist_ok=True)
        changes = os.path.join(t, "changes.txt")
        with open(changes, "w") as f:
            f.write(rules)
        r = subprocess.run([sys.executable, COMPARE, changes, os.path.join(t, "base"),
                            os.path.join(t, "head")], capture_output=True, text=True)
        out = {}
        for line in r.stdout.splitlines():
            if line[:4] in ("ok  ", "FAIL", "skip"):
                out[line[5:].split(" ")[0].rstrip(":")] = line[:4].strip()
        return out, r.stdout, r.stderr, r.returncode


STEPS_HEAD = "step,time_s,wall_total_s,ended,reason\n"


class BehaviourCompare(unittest.TestCase):
    def check(self, base, head, expected, rules=""):
        got, out, err, rc = verdicts(base, head, rules)
        self.assertEqual(rc, 0, err)
        self.assertEqual(got, expected, out + err)
        return out, err

    def test_identical_and_binary(self):
        png = bytes(range(256)) * 4
        changed = bytearray(png)
        changed[700] ^= 1
        out, _ = self.check({"r/a.png": png, "r/b.bt": png},
                            {"r/a.png": png, "r/b.bt": bytes(changed)},
                            {"r/a.png": "ok", "r/b.bt": "FAIL"})
        self.assertIn("from byte 700", out)

    def test_missing_file(self):
        self.check({"r/a.csv": "x\n"}, {"r/a.csv": "x\n", "r/extra.pcd": "p"},
                   {"r/a.csv": "ok", "r/extra.pcd": "FAIL"})

    def test_steps_wall_columns(self):
        base = STEPS_HEAD + '1,2.5,0.031,reached,"a, b"\n'
        wall = STEPS_HEAD + '1,2.5,0.047,reached,"a, b"\n'
        self.check({"r/steps.csv": base}, {"r/steps.csv": wall}, {"r/steps.csv": "ok"})
        # One digit of a simulated time is a change; so is the reason's quoting.
        digit = STEPS_HEAD + '1,2.6,0.031,reached,"a, b"\n'
        self.check({"r/steps.csv": base}, {"r/steps.csv": digit}, {"r/steps.csv": "FAIL"})
        requoted = STEPS_HEAD + '"1",2.5,0.031,reached,"a, b"\n'
        self.check({"r/steps.csv": base}, {"r/steps.csv": requoted}, {"r/steps.csv": "FAIL"})
        self.check({"r/steps.csv": base}, {"r/steps.csv": requoted}, {"r/steps.csv": "ok"},
                   "*/steps.csv normalise-csv-quoting\n")
        # Normalised quoting still sees a changed value.
        reason = STEPS_HEAD + '1,2.5,0.031,reached,"a; b"\n'
        self.check({"r/steps.csv": base}, {"r/steps.csv": reason}, {"r/steps.csv": "FAIL"},
                   "*/steps.csv normalise-csv-quoting\n")

    def test_comparison_tables(self):
        csv_b = "policy,t90_mean_s,planning_mean_s\ncsqmi,120,0.25\n"
        csv_h = "policy,t90_mean_s,planning_mean_s\ncsqmi,120,0.31\n"
        md_b = ("| policy | t90 s | planning s/step |\n|---|---|---|\n| csqmi | 120.0 | 0.250 |\n"
                "\nratio 1.10\n")
        md_h = md_b.replace("0.250", "0.310")
        self.check({"c/comparison.csv": csv_b, "c/comparison.md": md_b},
                   {"c/comparison.csv": csv_h, "c/comparison.md": md_h},
                   {"c/comparison.csv": "ok", "c/comparison.md": "ok"})
        self.check({"c/comparison.md": md_b},
                   {"c/comparison.md": md_h.replace("ratio 1.10", "ratio 1.11")},
                   {"c/comparison.md": "FAIL"})
        self.check({"c/comparison.md": md_b}, {"c/comparison.md": md_h.replace("120.0", "121.0")},
                   {"c/comparison.md": "FAIL"})

    def test_json_timing_and_fields(self):
        base = ('{\n  "status": "finished",\n  "stop_detail": "reached --max-time 60.000000 s",\n'
                '  "wall_s": 9.2,\n  "realtime_factor": 6.5,\n  "end_time_s": 60,\n'
                '  "planning_wall_s": {"total": 2.8, "per_step_mean": 0.2}\n}\n')
        timing = base.replace("9.2", "9.9").replace("6.5", "6.1").replace("2.8", "3.0")
        self.check({"e/summary.json": base}, {"e/summary.json": timing}, {"e/summary.json": "ok"})
        detail = timing.replace("--max-time 60.000000 s", "the time limit of 60 s")
        self.check({"e/summary.json": base}, {"e/summary.json": detail}, {"e/summary.json": "FAIL"})
        self.check({"e/summary.json": base}, {"e/summary.json": detail}, {"e/summary.json": "ok"},
                   "*/summary.json ignore-field $.stop_detail\n")
        # The field rule removes only that field.
        self.check({"e/summary.json": base},
                   {"e/summary.json": detail.replace('"end_time_s": 60', '"end_time_s": 61')},
                   {"e/summary.json": "FAIL"}, "*/summary.json ignore-field $.stop_detail\n")
        # Key order and number spelling count, also where timing fields are removed and the rest
        # re-written.
        first = '"status": "finished",\n'
        swapped = base.replace(first, "").replace('"wall_s"', first + '  "wall_s"')
        self.assertNotEqual(swapped, base)
        self.check({"e/summary.json": base}, {"e/summary.json": swapped},
                   {"e/summary.json": "FAIL"})
        spelled = base.replace('"end_time_s": 60', '"end_time_s": 60.0')
        self.check({"e/summary.json": base}, {"e/summary.json": spelled},
                   {"e/summary.json": "FAIL"})

    def test_json_paths(self):
        runs_b = '[{"seed": 1, "stop_detail": "a", "wall_s": 1}, {"seed": 2, "stop_detail": "b"}]\n'
        runs_h = '[{"seed": 1, "stop_detail": "x", "wall_s": 2}, {"seed": 2, "stop_detail": "y"}]\n'
        self.check({"c/runs.json": runs_b}, {"c/runs.json": runs_h}, {"c/runs.json": "FAIL"})
        self.check({"c/runs.json": runs_b}, {"c/runs.json": runs_h}, {"c/runs.json": "ok"},
                   "*/runs.json ignore-field $[*].stop_detail\n")
        self.check({"c/runs.json": runs_b}, {"c/runs.json": runs_h}, {"c/runs.json": "ok"},
                   "*/runs.json ignore-field $..stop_detail\n")
        # Only element 0: element 1's change is still seen.
        self.check({"c/runs.json": runs_b}, {"c/runs.json": runs_h}, {"c/runs.json": "FAIL"},
                   "*/runs.json ignore-field $[0].stop_detail\n")
        nested_b = '{"a": {"x": {"t": 1, "k": 2}, "y": {"t": 3, "k": 4}}}'
        nested_h = '{"a": {"x": {"t": 9, "k": 2}, "y": {"t": 8, "k": 4}}}'
        self.check({"n.json": nested_b}, {"n.json": nested_h}, {"n.json": "ok"},
                   "n.json ignore-field $.a.*.t\n")
        self.check({"n.json": nested_b}, {"n.json": nested_h.replace('"k": 4', '"k": 5')},
                   {"n.json": "FAIL"}, "n.json ignore-field $.a.*.t\n")

    def test_numbers_equal(self):
        b = "angle 44.977 deg/s, time 120.000000 s, eps 1e-05\n"
        h = "angle 44.9770 deg/s, time 120 s, eps 1e-5\n"
        self.check({"r/log.txt": b}, {"r/log.txt": h}, {"r/log.txt": "FAIL"})
        self.check({"r/log.txt": b}, {"r/log.txt": h}, {"r/log.txt": "ok"},
                   "*/log.txt numbers-equal\n")
        # 1e-9 relative: a change in the 7th digit, and a change of the words, are still seen.
        self.check({"r/log.txt": b}, {"r/log.txt": h.replace("44.9770", "44.9771")},
                   {"r/log.txt": "FAIL"}, "*/log.txt numbers-equal\n")
        self.check({"r/log.txt": b}, {"r/log.txt": h.replace("deg/s", "deg / s")},
                   {"r/log.txt": "FAIL"}, "*/log.txt numbers-equal\n")
        self.check({"r/a.csv": "x\n1.5\n"}, {"r/a.csv": "x\n1.5000000000001\n"}, {"r/a.csv": "ok"},
                   "r/a.csv numbers-equal\n")

    def test_ignore_and_columns(self):
        _, err = self.check({"p/plan.png": "a", "p/c.csv": "id,reason,score\n1,x,2\n"},
                            {"p/c.csv": "id,reason,score\n1,y,2\n"},
                            {"p/plan.png": "skip", "p/c.csv": "ok"},
                            "p/plan.png ignore\np/c.csv ignore-column reason\nnone/* ignore\n")
        self.assertIn("matched no file", err)
        self.check({"p/c.csv": "id,reason,score\n1,x,2\n"}, {"p/c.csv": "id,reason,score\n1,y,3\n"},
                   {"p/c.csv": "FAIL"}, "p/c.csv ignore-column reason\n")

    def test_bad_rules(self):
        for rules in ("*.csv fuzzy\n", "*.json ignore-field\n", "*.csv ignore extra\n",
                      "*.json ignore-field a..[\n"):
            _, _, err, rc = verdicts({}, {}, "# fine\n" + rules)
            self.assertNotEqual(rc, 0, rules)
            self.assertIn("changes.txt:2", err, rules)


if __name__ == "__main__":
    unittest.main()
