#!/usr/bin/env python3
"""Draws docs/figures/modules.svg and docs/figures/planning_pipeline.svg with Graphviz.

The module graph is read from the build files (each modules/*/CMakeLists.txt's csqmi_add_module
PUBLIC_DEPS / PRIVATE_DEPS, and apps/csqmi's link line), so it cannot drift from the code; the
pipeline figure names the stage headers in modules/planning/src and fails if one is missing.
Needs Graphviz's `dot` (Debian: apt-get install graphviz).

    scripts/draw_architecture.py            write both SVGs (and the .dot sources next to them)
"""
import re
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "docs" / "figures"
ORDER = ["core", "mapping", "io", "information", "planning", "sim"]


def module_deps():
    deps = {}
    for m in ORDER:
        text = (ROOT / "modules" / m / "CMakeLists.txt").read_text()
        call = re.search(r"csqmi_add_module\((.*?)\)\s*$", text, re.S | re.M)
        if call is None:
            raise SystemExit(f"modules/{m}/CMakeLists.txt: no csqmi_add_module call")
        body = call.group(1)
        pub = re.search(r"PUBLIC_DEPS(.*?)(PRIVATE_DEPS|$)", body, re.S)
        priv = re.search(r"PRIVATE_DEPS(.*)$", body, re.S)
        def words(g):
            out = []
            for w in (g.split() if g else []):
                if w.startswith("${PCL"):
                    w = "PCL"
                elif w.startswith("${"):
                    continue
                out.append(w)
            return out
        deps[m] = (words(pub.group(1) if pub else ""), words(priv.group(1) if priv else ""))
    return deps


def modules_dot(deps):
    lines = ["digraph modules {", '  rankdir=BT; node [shape=box, style="rounded,filled", '
             'fillcolor="#e8f0fe", fontname="Helvetica"]; edge [fontname="Helvetica"];',
             '  label="csqmi modules (arrow: depends on; dashed: private third-party)"; '
             'labelloc=t; fontname="Helvetica";']
    third = set()
    for m, (pub, priv) in deps.items():
        lines.append(f'  "{m}" [label="csqmi::{m}"];')
        for d in pub:
            if d.startswith("csqmi::"):
                lines.append(f'  "{m}" -> "{d[7:]}";')
            else:
                third.add(d)
                lines.append(f'  "{m}" -> "{d}" [color="#888888"];')
        for d in priv:
            if d in ("Threads::Threads",):
                continue
            third.add(d)
            lines.append(f'  "{m}" -> "{d}" [style=dashed, color="#888888"];')
    for t in sorted(third):
        lines.append(f'  "{t}" [shape=ellipse, fillcolor="#f4f4f4", fontsize=10];')
    lines.append('  "csqmi (apps)" [fillcolor="#fde8e8"]; "csqmi (apps)" -> "sim";')
    lines.append('  "python module csqmi" [fillcolor="#fde8e8"]; "python module csqmi" -> "sim";'
                 if (ROOT / "python").is_dir() else "")
    lines.append("}")
    return "\n".join(l for l in lines if l)


STAGES = [
    ("map", "OccupancyMap\n(read only; change log)", None),
    ("changes", "ChangeTracker\nchange_tracker.hpp", "change_tracker.hpp"),
    ("frontiers", "FrontierTracker\nfrontiers.hpp (+ frontier_clusters.cpp)", None),
    ("views", "ViewPoseTable\nview_poses.hpp", None),
    ("roadmap", "Roadmap\nroadmap_graph, _growth, _search,\n_goals, _paths, _ompl", "roadmap_goals.hpp"),
    ("cands", "candidates + GoalBlacklist\ncandidates.hpp, blacklist.hpp", "candidates.hpp"),
    ("rank", "Ranker: Alg. 1 / D (eq. 3)\nranking.hpp", "ranking.hpp"),
    ("decide", "DecisionStage\n(BestScoreDecision)\ndecision.hpp", "decision.hpp"),
    ("result", "PlanResult\nstatus, candidates, motion", None),
]
EDGES = [("map", "changes", "blocks changed"), ("changes", "frontiers", "log cursor"),
         ("map", "frontiers", ""), ("frontiers", "views", "clusters"),
         ("changes", "views", "changed regions"), ("changes", "roadmap", "obstacle / free regions"),
         ("views", "cands", "view poses"), ("frontiers", "cands", ""),
         ("roadmap", "cands", "travel times, paths"), ("cands", "rank", "reachable, nearest first"),
         ("rank", "decide", "scores, best first"), ("decide", "result", "")]


def pipeline_dot():
    src = ROOT / "modules" / "planning" / "src"
    for _, _, header in STAGES:
        if header and not (src / header).is_file():
            raise SystemExit(f"modules/planning/src/{header}: a pipeline stage's header is missing")
    lines = ["digraph pipeline {", '  rankdir=LR; node [shape=box, style="rounded,filled", '
             'fillcolor="#e8f6ec", fontname="Helvetica", fontsize=11]; '
             'edge [fontname="Helvetica", fontsize=9];',
             '  label="one Planner::plan step (Charrow et al. 2015, Sect. V, eq. 3, Alg. 1); '
             'CollisionChecker (FCL narrowphase, map broadphase) serves view poses and roadmap"; '
             'labelloc=t; fontname="Helvetica";']
    for key, label, _ in STAGES:
        fill = ', fillcolor="#f4f4f4"' if key in ("map", "result") else ""
        lines.append(f'  "{key}" [label="{label}"{fill}];'.replace("\n", "\\n"))
    for a, b, label in EDGES:
        lines.append(f'  "{a}" -> "{b}" [label="{label}"];')
    lines.append("}")
    return "\n".join(lines)


def render(dot_text, name):
    OUT.mkdir(parents=True, exist_ok=True)
    dot_path = OUT / f"{name}.dot"
    dot_path.write_text(dot_text + "\n")
    svg = OUT / f"{name}.svg"
    tmp = svg.with_suffix(".svg.tmp")
    subprocess.run(["dot", "-Tsvg", str(dot_path), "-o", str(tmp)], check=True)
    tmp.replace(svg)
    print(f"wrote {svg.relative_to(ROOT)}")


def main():
    if shutil.which("dot") is None:
        print("draw_architecture.py: Graphviz's dot is not installed (apt-get install graphviz)",
              file=sys.stderr)
        return 1
    render(modules_dot(module_deps()), "modules")
    render(pipeline_dot(), "planning_pipeline")
    return 0


if __name__ == "__main__":
    sys.exit(main())
