#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Row coverage of a spin search of the protocol model (docs/protocol_model.md).

    row_coverage.py MODEL.pml PAN_OUTPUT [PAN_OUTPUT...]

MODEL.pml is the model mobidock_promela wrote for the search (the line numbers must match),
PAN_OUTPUT the text pan printed for it (run_spin.cmake keeps it as WORK_DIR/clean/NAME.out).
Each table row is written into the model as a `/* row: ... */` comment followed by its body,
and every body assigns the party's state (`st[i] = S_...;`, a line of its own). A row fired in
a search when that assignment is not among the statements pan lists as "unreached in proctype"
for at least one place the row is written (a row can be written under several options). With
several outputs a row counts as fired if it fired in any of them.

Prints "rows fired: F / T" (T: the number of rows the model's header says the table has, which
must equal the distinct rows written) and then the rows that never fired, one a line.
Exit status 0, or 1 when the inputs do not fit together. Standard library only.
"""

import re
import sys

ROW = re.compile(r"/\* row: (.*?) \*/")
STATE_ASSIGN = re.compile(r"^\s*st\[\d\] = S_\w+;\s*$")
UNREACHED_HEADER = re.compile(r"^unreached in (proctype (\S+)|.*)")
UNREACHED_ITEM = re.compile(r"^\s+\S+?:(\d+), state \d+, \"(.*)\"")
TABLE_SIZE = re.compile(r"transition_table\.hpp \((\d+) rows\)")


def indent(line):
    return len(line) - len(line.lstrip(" "))


def row_sites(model_lines):
    """{row description: [line number of its state assignment, ...]} in model order."""
    sites = {}
    for i, line in enumerate(model_lines):
        m = ROW.search(line)
        if not m:
            continue
        level = indent(line)
        where = None
        for j in range(i + 1, len(model_lines)):
            body = model_lines[j]
            if not body.strip():
                continue
            if indent(body) != level or ROW.search(body):
                break  # the row's body (lines at its comment's indent) ended
            if STATE_ASSIGN.match(body):
                where = j + 1  # pan counts lines from 1
                break
        if where is None:
            raise ValueError(f"model line {i + 1}: row '{m.group(1)}' has no state assignment in its body")
        sites.setdefault(m.group(1), []).append(where)
    return sites


def unreached_lines(pan_text):
    """Line numbers of the statements pan reports unreached in a proctype."""
    lines = set()
    in_proctype = False
    seen_report = False
    for line in pan_text.splitlines():
        h = UNREACHED_HEADER.match(line)
        if h:
            in_proctype = h.group(2) is not None
            seen_report = True
            continue
        m = UNREACHED_ITEM.match(line)
        if m and in_proctype:
            lines.add(int(m.group(1)))
        elif not line.startswith((" ", "\t")):
            in_proctype = False
    if not seen_report:
        raise ValueError("no 'unreached in' report in the pan output (an incomplete or failed search?)")
    return lines


def main(argv):
    if len(argv) < 3:
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 1
    with open(argv[1], encoding="utf-8") as f:
        model = f.read()
    size = TABLE_SIZE.search(model)
    try:
        sites = row_sites(model.splitlines())
        outputs = []
        for path in argv[2:]:
            with open(path, encoding="utf-8") as f:
                outputs.append(unreached_lines(f.read()))
    except ValueError as e:
        print(f"row_coverage: {e}", file=sys.stderr)
        return 1
    total = int(size.group(1)) if size else None
    if total != len(sites):
        print(f"row_coverage: the model's header says {total} table rows, {len(sites)} distinct rows are written",
              file=sys.stderr)
        return 1
    never = [d for d, where in sites.items() if all(all(w in u for w in where) for u in outputs)]
    print(f"rows fired: {total - len(never)} / {total} (never fired: {len(never)})")
    for d in never:
        print(f"  {d}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
