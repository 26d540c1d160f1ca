#!/usr/bin/env python3
"""Puts a bench-all report into docs/PERFORMANCE.md: the page between the markers
<!-- report:begin --> and <!-- report:end --> is replaced by OUTDIR/PERFORMANCE-report.md (its
headings one level down, its figures copied into the folder performance/ beside the target).

    python3 bench/splice_report.py OUTDIR docs/PERFORMANCE.md
"""
import os
import re
import shutil
import sys

BEGIN, END = "<!-- report:begin -->", "<!-- report:end -->"


def fail(message):
    print("splice_report: " + message, file=sys.stderr)
    sys.exit(2)


def main():
    if len(sys.argv) != 3:
        fail("usage: splice_report.py OUTDIR TARGET.md")
    outdir, target = sys.argv[1], sys.argv[2]
    try:
        report = open(os.path.join(outdir, "PERFORMANCE-report.md"), encoding="utf-8").read()
        page = open(target, encoding="utf-8").read()
    except OSError as e:
        fail("%s: %s" % (e.filename, e.strerror))
    if page.count(BEGIN) != 1 or page.count(END) != 1 or page.index(BEGIN) > page.index(END):
        fail("%s: needs one %s ... %s pair" % (target, BEGIN, END))
    figures = os.path.join(os.path.dirname(os.path.abspath(target)), "performance")
    os.makedirs(figures, exist_ok=True)
    for name in sorted(os.listdir(outdir)):
        if name.startswith("fig-") and name.endswith(".svg"):
            shutil.copyfile(os.path.join(outdir, name), os.path.join(figures, name))
    report = re.sub(r"^(#+) ", lambda m: "#" + m.group(1) + " ", report, flags=re.M)
    report = report.replace("](fig-", "](performance/fig-")
    head, rest = page.split(BEGIN)
    _, tail = rest.split(END)
    with open(target, "w", encoding="utf-8") as f:
        f.write(head + BEGIN + "\n" + report.strip() + "\n" + END + tail)


if __name__ == "__main__":
    main()
