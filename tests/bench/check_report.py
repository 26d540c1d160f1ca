#!/usr/bin/env python3
"""Checks what scripts/bench-all.sh wrote (ctest bench_all_quick): every part measured without
error, the report with every section and a table with rows under each, every figure referenced,
present, well-formed SVG with data points and its thesis, reference or model series; the report
regenerated from results.jsonl is the same page; bad input to report.py is one line and status 2.

  check_report.py OUTDIR"""

import json
import os
import re
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET

PARTS = ["ceilings", "7.1", "7.2", "target", "7.3", "7.4", "pic", "latency", "insitu", "weak"]
SECTIONS = ["## The machine's ceilings", "## Table 7.1", "## Table 7.2", "## The 1080p target", "## Table 7.3",
            "## Table 7.4", "## Interactivity", "## In situ overhead", "## Weak scaling", "## The simulation"]
SVG = "{http://www.w3.org/2000/svg}"
problems = []


def check(condition, message):
    if not condition:
        problems.append(message)
    return condition


def main():
    out = sys.argv[1]
    here = os.path.dirname(os.path.abspath(__file__))
    report_py = os.path.join(here, "..", "..", "bench", "report.py")
    records = [json.loads(line) for line in open(os.path.join(out, "results.jsonl")) if line.strip()]
    meta = {r["of"] for r in records if r["part"] == "meta"}
    finished = {r["of"] for r in records if r["part"] == "finish"}
    for r in records:
        check(r["part"] != "error", "part %s failed: %s" % (r.get("of"), r.get("reason")))
    for part in PARTS:
        check(part in meta and part in finished, "part %s has no meta or finish record" % part)
    kinds = {"render": 0, "strong": 0, "composite": 0, "pic": 0, "latency": 0, "insitu": 0, "weak": 0, "ceilings": 0}
    for r in records:
        if r["part"] in kinds:
            kinds[r["part"]] += 1
    for kind, n in kinds.items():
        check(n > 0, "no %s records" % kind)
    tables = {r.get("table") for r in records if r["part"] == "render"}
    check({"7.1", "7.2", "target"} <= tables, "render tables %s, expected 7.1, 7.2 and target" % sorted(tables))
    check({r["period"] for r in records if r["part"] == "insitu"} == {0, 1}, "insitu needs periods 0 and 1")
    for r in records:
        for key in ("ms", "raycast_ms", "step_ms", "ns_per_particle_step"):
            if key in r:
                s = r[key]
                check(s["min"] <= s["median"] <= s["max"], "%s %s: min <= median <= max fails" % (r["part"], key))

    md_path = os.path.join(out, "PERFORMANCE-report.md")
    md = open(md_path).read()
    positions = []
    for heading in SECTIONS:
        at = md.find("\n" + heading)
        check(at >= 0, "the report has no section '%s'" % heading)
        positions.append(at)
    bounds = sorted(p for p in positions if p >= 0) + [len(md)]
    for start, end in zip(bounds, bounds[1:]):
        body = md[start:end]
        title = body.strip().splitlines()[0]
        rows = [line for line in body.splitlines() if line.startswith("| ") and not line.startswith("| ---")]
        check(len(rows) >= 2, "%s: no table with rows" % title)  # a header and at least one row
        check("*Not measured in this run*" not in body and "*The part failed:*" not in body and
              "*Part of this measurement failed:*" not in body, "%s: a part is missing or failed" % title)
    figures = re.findall(r"!\[[^]]*\]\(([^)]+)\)", md)
    check(len(figures) >= 9, "only %d figures in the report" % len(figures))
    on_disk = sorted(f for f in os.listdir(out) if f.endswith(".svg"))
    check(sorted(figures) == on_disk, "figures referenced %s, on disk %s" % (sorted(figures), on_disk))
    for name in on_disk:
        try:
            root = ET.parse(os.path.join(out, name)).getroot()
        except ET.ParseError as e:
            check(False, "%s: not well-formed XML: %s" % (name, e))
            continue
        check(root.tag == SVG + "svg", "%s: the root is %s, not svg" % (name, root.tag))
        texts = " ".join(t.text or "" for t in root.iter(SVG + "text"))
        check(len(list(root.iter(SVG + "circle"))) >= 3, "%s: no data points" % name)
        check(re.search(r"thesis|reference|model|goal", texts) is not None, "%s: no thesis, reference or model series" % name)
        check("commit" in texts and re.search(r"\d{4}-\d\d-\d\d", texts), "%s: no commit or date in the caption" % name)
        check(re.search(r"\d+ (repetitions|steps|commands)", texts) is not None, "%s: no repetitions in the caption" % name)

    with tempfile.TemporaryDirectory() as again:
        subprocess.run([sys.executable, report_py, os.path.join(out, "results.jsonl"), again], check=True)
        check(open(os.path.join(again, "PERFORMANCE-report.md")).read() == md,
              "report.py on results.jsonl does not give the same report")
        bad = os.path.join(again, "bad.jsonl")
        with open(bad, "w") as f:
            f.write('{"part": "meta", "of": "7.1"}\nnot json\n')
        run = subprocess.run([sys.executable, report_py, bad, again], capture_output=True, text=True)
        check(run.returncode == 2 and run.stderr.count("\n") == 1 and "bad.jsonl:2" in run.stderr,
              "a malformed results file: status %d, stderr %r" % (run.returncode, run.stderr))

    if problems:
        for p in problems:
            print("FAIL: " + p)
        sys.exit(1)
    print("report ok: %d records, %d sections, %d figures" % (len(records), len(SECTIONS), len(on_disk)))


if __name__ == "__main__":
    main()
