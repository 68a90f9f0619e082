#!/usr/bin/env python3
"""Compares the outputs of two csqmi builds, file by file (used by behaviour_check.sh).

usage: behaviour_compare.py CHANGES_FILE BASE_DIR HEAD_DIR

Every file under BASE_DIR or HEAD_DIR (by its path relative to them, e.g.
"explore_fr078_ground_t1/steps.csv") is compared with its namesake in the other tree. Before the
comparison the wall-clock parts are removed (they differ from run to run, see TIMING_* below);
everything else must be byte-identical, unless CHANGES_FILE lists an intentional change for the
file (the format is described in tests/reliability/behaviour_changes.txt). Prints one line per
file: "ok   PATH (how)", "FAIL PATH: [(how)] what differs" or "skip PATH (why)"; exits 0
whatever the outcome (the caller counts the lines).
"""
import csv
import fnmatch
import io
import json
import math
import os
import re
import sys

# --- Wall-clock parts of csqmi's outputs (measured, so never the same twice) -------------------
# JSON keys, at any depth: csqmi map's summary.json "ms_per_frame_median"; csqmi plan's
# summary.json "wall_time_s" {load, frontiers, ...}; csqmi explore's summary.json "planning_wall_s"
# {total, per_step_mean}, "wall_s", "realtime_factor" (simulated / wall time) and
# "t90_with_planning_s" (t90 plus the planning wall time before it); csqmi compare's runs.json
# "wall_s" and "planning_per_step_s" (mean planning wall time per step).
TIMING_JSON_KEYS = {"ms_per_frame_median", "realtime_factor", "t90_with_planning_s",
                    "planning_per_step_s"}
TIMING_JSON_KEY_RE = re.compile(r"wall")
# CSV columns: steps.csv wall_frontiers_s ... wall_total_s; comparison.csv planning_mean_s.
TIMING_CSV_COLUMN_RE = re.compile(r"^wall_")
TIMING_CSV_COLUMNS = {"planning_mean_s"}
# Markdown table columns: comparison.md "planning s/step".
TIMING_MD_COLUMNS = {"planning s/step"}

RULES = ("ignore", "normalise-csv-quoting", "ignore-field", "ignore-column", "numbers-equal")
RULES_WITH_ARG = ("ignore-field", "ignore-column")


class Rule:
    def __init__(self, glob, name, arg, where):
        self.glob, self.name, self.arg, self.where = glob, name, arg, where
        self.used = False


def read_changes(path):
    rules = []
    with open(path, encoding="utf-8") as f:
        for n, line in enumerate(f, 1):
            line = line.strip()
            if not line or line.startswith("#"):
                continue
            parts = line.split(None, 2)
            where = "%s:%d" % (os.path.basename(path), n)
            if len(parts) < 2 or parts[1] not in RULES:
                sys.exit("%s: expected 'GLOB RULE [ARGUMENT]' with RULE one of %s, got '%s'"
                         % (where, ", ".join(RULES), line))
            arg = parts[2] if len(parts) > 2 else ""
            if (parts[1] in RULES_WITH_ARG) != bool(arg):
                need = "needs an argument" if parts[1] in RULES_WITH_ARG else "takes no argument"
                sys.exit("%s: rule %s %s" % (where, parts[1], need))
            if parts[1] == "ignore-field":
                parse_path(arg, where)  # fail early on a bad path
            rules.append(Rule(parts[0], parts[1], arg, where))
    return rules


# --- CSV --------------------------------------------------------------------------------------
def raw_csv_records(text):
    """Records as lists of fields in their raw spelling (quotes kept), RFC 4180 quoting aware."""
    records, fields, cur, quoted = [], [], [], False
    i = 0
    while i < len(text):
        c = text[i]
        if quoted:
            cur.append(c)
            if c == '"':
                if text[i + 1:i + 2] == '"':
                    cur.append('"')
                    i += 1
                else:
                    quoted = False
        elif c == '"':
            quoted = True
            cur.append(c)
        elif c == ",":
            fields.append("".join(cur))
            cur = []
        elif c == "\n":
            fields.append("".join(cur))
            records.append(fields)
            fields, cur = [], []
        else:
            cur.append(c)
        i += 1
    if cur or fields:
        fields.append("".join(cur))
        records.append(fields)
    return records


def unquote(field):
    f = field.rstrip("\r")
    return f[1:-1].replace('""', '"') if len(f) >= 2 and f[0] == f[-1] == '"' else f


def normalise_csv(text, drop, requote):
    """The CSV without the columns whose (unquoted) header name `drop` accepts; re-written by
    Python's csv module if `requote`, else in its own spelling. Returns (text, dropped names)."""
    if requote:
        records = list(csv.reader(io.StringIO(text, newline="")))
        header = records[0] if records else []
    else:
        records = raw_csv_records(text)
        header = [unquote(h) for h in records[0]] if records else []
    keep = [i for i, h in enumerate(header) if not drop(h)]
    dropped = [h for h in header if drop(h)]
    if not dropped and not requote:
        return text, dropped
    out = io.StringIO()
    if requote:
        w = csv.writer(out, lineterminator="\n")
        for r in records:
            w.writerow([r[i] for i in keep if i < len(r)] + r[len(header):])
    else:
        for r in records:
            out.write(",".join([r[i] for i in keep if i < len(r)] + r[len(header):]) + "\n")
    return out.getvalue(), dropped


# --- Markdown tables ------------------------------------------------------------------------------
def normalise_md(text, drop_names):
    out, drop, dropped = [], None, []
    for line in text.split("\n"):
        if not line.startswith("|"):
            drop = None
            out.append(line)
            continue
        cells = line.split("|")
        if drop is None:  # a table's header row
            drop = {i for i, c in enumerate(cells) if c.strip() in drop_names}
            dropped += [cells[i].strip() for i in sorted(drop)]
        out.append("|".join(c for i, c in enumerate(cells) if i not in drop))
    return "\n".join(out), dropped


# --- JSON with numbers kept as spelled ------------------------------------------------------------
class Raw(str):
    """A JSON number, null, true or false in its original spelling."""


class Obj(list):
    """A JSON object as its (key, value) pairs, in order, duplicates kept."""


def load_json(text):
    return json.loads(text, parse_float=Raw, parse_int=Raw, parse_constant=Raw,
                      object_pairs_hook=Obj)


def dump_json(v, indent=0):
    pad = "  " * (indent + 1)
    if isinstance(v, Raw):
        return str(v)
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, Obj):
        if not v:
            return "{}"
        items = [pad + json.dumps(k, ensure_ascii=False) + ": " + dump_json(x, indent + 1)
                 for k, x in v]
        return "{\n" + ",\n".join(items) + "\n" + "  " * indent + "}"
    if isinstance(v, list):
        if not v:
            return "[]"
        return "[\n" + ",\n".join(pad + dump_json(x, indent + 1) for x in v) + "\n" + \
            "  " * indent + "]"
    return json.dumps(v)  # true / false / null


PATH_TOKEN = re.compile(r"\.\.([^.\[\]]+)|\.([^.\[\]]+)|\[(\*|\d+)\]")


def parse_path(path, where=""):
    """'$.a.b[*].c', '$..key', 'a.*.c' -> [(kind, name)] with kind 'key', 'index' or 'deep'."""
    p = path[1:] if path.startswith("$") else path
    if p and p[0] not in ".[":
        p = "." + p
    tokens, pos = [], 0
    for m in PATH_TOKEN.finditer(p):
        if m.start() != pos:
            break
        pos = m.end()
        if m.group(1):
            tokens.append(("deep", m.group(1)))
        elif m.group(2):
            tokens.append(("key", m.group(2)))
        else:
            tokens.append(("index", m.group(3)))
    if pos != len(p) or not tokens:
        sys.exit("%s: '%s' is not a JSON path of the form $.a.b[*].c or $..key" % (where, path))
    return tokens


def remove_path(node, tokens):
    """Removes what the path names; returns the number of values removed."""
    kind, name = tokens[0]
    last = len(tokens) == 1
    n = 0
    if kind == "deep":
        if isinstance(node, Obj):
            n += remove_path(node, [("key", name)] + tokens[1:])
            for _, v in node:
                n += remove_path(v, tokens)
        elif isinstance(node, list):
            for v in node:
                n += remove_path(v, tokens)
        return n
    if kind == "key" and isinstance(node, Obj):
        hits = [i for i, (k, _) in enumerate(node) if name == "*" or k == name]
        if last:
            for i in reversed(hits):
                del node[i]
            return len(hits)
        return sum(remove_path(node[i][1], tokens[1:]) for i in hits)
    if isinstance(node, list) and not isinstance(node, Obj) and (kind == "index" or name == "*"):
        hits = range(len(node)) if name == "*" else [int(name)] if int(name) < len(node) else []
        if last:
            for i in reversed(list(hits)):
                del node[i]
            return len(hits)
        return sum(remove_path(node[i], tokens[1:]) for i in hits)
    return 0


def remove_timing(node):
    n = 0
    if isinstance(node, Obj):
        before = len(node)
        node[:] = [(k, v) for k, v in node
                   if not (k in TIMING_JSON_KEYS or TIMING_JSON_KEY_RE.search(k))]
        n += before - len(node)
        for _, v in node:
            n += remove_timing(v)
    elif isinstance(node, list):
        for v in node:
            n += remove_timing(v)
    return n


# --- Numbers compared as numbers ------------------------------------------------------------------
NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def split_numbers(text):
    parts, pos = [], 0
    for m in NUMBER.finditer(text):
        parts.append(text[pos:m.start()])
        parts.append(float(m.group(0)))
        pos = m.end()
    parts.append(text[pos:])
    return parts


def numbers_equal(a, b):
    pa, pb = split_numbers(a), split_numbers(b)
    if len(pa) != len(pb):
        return False
    for x, y in zip(pa, pb):
        if isinstance(x, float):
            if not (x == y or math.isclose(x, y, rel_tol=1e-9, abs_tol=0.0)):
                return False
        elif x != y:
            return False
    return True


# --- One file ---------------------------------------------------------------------------------
def first_difference(a, b):
    if isinstance(a, bytes):
        n = next((i for i in range(min(len(a), len(b))) if a[i] != b[i]), min(len(a), len(b)))
        return "differ from byte %d (sizes %d and %d)" % (n, len(a), len(b))
    la, lb = a.split("\n"), b.split("\n")
    for i in range(max(len(la), len(lb))):
        x = la[i] if i < len(la) else "<end of file>"
        y = lb[i] if i < len(lb) else "<end of file>"
        if x != y:
            return "line %d differs:\n       base: %s\n       head: %s" % (i + 1, x[:240], y[:240])
    return "differ"


def compare_file(rel, base, head, rules):
    mine = [r for r in rules if fnmatch.fnmatchcase(rel, r.glob)]
    for r in mine:
        r.used = True
    names = {r.name for r in mine}
    if "ignore" in names:
        return "skip", "ignored: %s" % next(r.where for r in mine if r.name == "ignore")
    if base is None or head is None:
        return "FAIL", "only in %s" % ("head" if base is None else "base")
    a, b = open(base, "rb").read(), open(head, "rb").read()
    how = []
    ext = os.path.splitext(rel)[1].lower()
    if ext in (".csv", ".json", ".md", ".txt") or names & {"numbers-equal", "ignore-column"}:
        try:
            a, b = a.decode("utf-8"), b.decode("utf-8")
        except UnicodeDecodeError:
            return "FAIL", "not UTF-8 text, cannot apply the text rules"
        if ext == ".csv":
            extra = {r.arg for r in mine if r.name == "ignore-column"}
            drop = lambda h: bool(TIMING_CSV_COLUMN_RE.search(h)) or h in TIMING_CSV_COLUMNS \
                or h in extra
            requote = "normalise-csv-quoting" in names
            a, da = normalise_csv(a, drop, requote)
            b, db = normalise_csv(b, drop, requote)
            if da or db:
                how.append("without columns %s" % ", ".join(sorted(set(da) | set(db))))
            if requote:
                how.append("quoting normalised")
        elif ext == ".md":
            a, da = normalise_md(a, TIMING_MD_COLUMNS)
            b, db = normalise_md(b, TIMING_MD_COLUMNS)
            if da or db:
                how.append("without table columns %s" % ", ".join(sorted(set(da) | set(db))))
        elif ext == ".json":
            try:
                ja, jb = load_json(a), load_json(b)
            except ValueError as e:
                return "FAIL", "not valid JSON: %s" % e
            n = remove_timing(ja) + remove_timing(jb)
            fields = [r.arg for r in mine if r.name == "ignore-field"]
            m = 0
            for f in fields:
                m += remove_path(ja, parse_path(f)) + remove_path(jb, parse_path(f))
            if n or fields:  # compared as re-written JSON (key order and number spelling kept)
                a, b = dump_json(ja), dump_json(jb)
                if n:
                    how.append("without timing fields")
                if fields:
                    how.append("without %s (%d removed)" % (", ".join(fields), m))
    if a == b:
        return "ok", ", ".join(how) or "identical"
    if "numbers-equal" in names and isinstance(a, str) and numbers_equal(a, b):
        return "ok", ", ".join(how + ["numbers equal to 1e-9"])
    return "FAIL", ("(%s) " % ", ".join(how) if how else "") + first_difference(a, b)


def files_under(root):
    out = {}
    for d, _, files in os.walk(root):
        for f in files:
            p = os.path.join(d, f)
            out[os.path.relpath(p, root)] = p
    return out


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    rules = read_changes(sys.argv[1])
    base, head = files_under(sys.argv[2]), files_under(sys.argv[3])
    for rel in sorted(set(base) | set(head)):
        verdict, how = compare_file(rel, base.get(rel), head.get(rel), rules)
        print("%-4s %s%s" % (verdict, rel, (" (%s)" if verdict != "FAIL" else ": %s") % how))
    for r in rules:
        if not r.used:
            print("note: %s: '%s %s' matched no file" % (r.where, r.glob, r.name),
                  file=sys.stderr)


if __name__ == "__main__":
    main()
