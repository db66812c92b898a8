#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Mutation testing of mobidock's core: does the suite catch a small semantic change?

Enumerates small semantic mutations of the core's guidance, estimation, control and comms
sources (include/mobidock/{guidance,estimation,control,comms}/*.hpp and
src/{guidance,estimation,control}/*.cpp), draws a seeded sample, and for each mutant: writes
it, rebuilds the core test binary incrementally in a separate build tree and runs it; if it
passes, rebuilds and runs the simulator's test binary (a mutant is killed at the first
failing test, and the costly sim rebuild is skipped for a mutant the core suite kills);
restores the source. Each outcome is
appended to a TSV file as it happens, so an interrupted run keeps what it did and --resume
continues it.

Mutation operators (one change per mutant, on code only: comments, strings and preprocessor
lines are left alone):
  cmp     flip a comparison:       <  <=  >  >=  ==  !=  (to its neighbour or negation)
  arith   swap an arithmetic op:   + <-> -,  * -> /,  / -> *
  logic   swap && <-> ||; true <-> false; std::min <-> std::max
  const   change a numeric literal (x -> 2x, 0 -> 1, an integer n -> n + 1)
  drop    delete an assignment statement (x = ...;  x += ...;  ++x;)

Outcomes: killed (a test failed), survived (both binaries passed), build_failed (the mutant
does not compile: not counted in the kill rate), timeout (a test binary ran past its limit:
counted as killed, as a hang is a caught fault, and reported separately), build_timeout (the
build ran past --build-timeout: the machine, not the mutant; not counted, rerun it with --only).

  tools/mutation/run_mutants.py --build build-mut --sample 60 --seed 1 --out mutants.tsv
(it runs every build and test at nice 10 itself: do not nice it again, or it runs at 19)
  tools/mutation/run_mutants.py --list            # print the whole mutant population

Set up the build tree once (Release, its own directory):
  cmake -S . -B build-mut -DMOBIDOCK_WITH_ROS=OFF -DCMAKE_BUILD_TYPE=Release \\
        -DCMAKE_CXX_COMPILER_LAUNCHER=ccache
  nice cmake --build build-mut -j2 --target mobidock_core_tests mobidock_sim_tests
It is a tool to run by hand, not part of CI (each mutant costs an incremental build).
"""
import argparse
import os
import random
import re
import signal
import subprocess
import sys
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
SOURCES = [("include/mobidock/" + d, ".hpp") for d in ("guidance", "estimation", "control", "comms")] + \
          [("src/" + d, ".cpp") for d in ("guidance", "estimation", "control")]

CMP = {"<": ["<=", ">="], "<=": ["<", ">"], ">": [">=", "<="], ">=": [">", "<"], "==": ["!="], "!=": ["=="]}
ARITH = {"+": ["-"], "-": ["+"], "*": ["/"], "/": ["*"]}
# Binary operators surrounded by spaces (clang-format writes them so; templates and streams
# do not match: <int N>, a->b, <<).
OP_RE = re.compile(r"(?<=\s)(<=|>=|==|!=|<|>|\+|-|\*|/|&&|\|\|)(?=\s)")
NUM_RE = re.compile(r"(?<![\w.])(\d+\.\d*(?:[eE][-+]?\d+)?|\d+[eE][-+]?\d+|\d+)(?![\w.])")
WORD_RE = re.compile(r"\b(true|false|std::min|std::max)\b")
VALIDATE_RE = re.compile(r"\bStatus\s+(\w+::)?validate\(")
DROP_RE = re.compile(r"^\s*(\+\+|--)?[A-Za-z_]\w*(\.\w+|\[[^\]]*\]|\(\d+\))*(\(\))?\s*(=|\+=|-=|\*=|/=|\+\+|--)[^=]")


def code_part(line):
    """The line with // comments and string literals blanked (same length), or None for
    preprocessor lines."""
    if line.lstrip().startswith("#"):
        return None
    out, i, n = [], 0, len(line)
    while i < n:
        if line.startswith("//", i):
            out.append(" " * (n - i))
            break
        if line[i] == '"':
            j = i + 1
            while j < n and line[j] != '"':
                j += 2 if line[j] == "\\" else 1
            out.append(" " * (min(j, n - 1) - i + 1))
            i = j + 1
            continue
        if line[i] == "'":
            j = line.find("'", i + 1)
            j = n - 1 if j < 0 else j
            out.append(" " * (j - i + 1))
            i = j + 1
            continue
        out.append(line[i])
        i += 1
    return "".join(out)


def mutate_const(tok):
    if re.fullmatch(r"\d+", tok):
        return str(int(tok) + 1)
    v = float(tok)
    return "1.0" if v == 0.0 else repr(2.0 * v)


def enumerate_mutants(include_validation=False):
    muts = []
    for d, ext in SOURCES:
        full = os.path.join(ROOT, d)
        if not os.path.isdir(full):
            continue
        for name in sorted(os.listdir(full)):
            if not name.endswith(ext):
                continue
            rel = os.path.join(d, name)
            with open(os.path.join(ROOT, rel)) as fh:
                lines = fh.read().split("\n")
            in_block = False
            validate_depth = 0  # > 0 inside a validate() body (see --include-validation)
            for ln, line in enumerate(lines):
                s = line.strip()
                if not include_validation:
                    if validate_depth == 0 and VALIDATE_RE.search(line) and "{" in line:
                        validate_depth = line.count("{") - line.count("}")
                        continue
                    if validate_depth > 0:
                        validate_depth += line.count("{") - line.count("}")
                        continue
                if in_block:
                    if "*/" in s:
                        in_block = False
                    continue
                if s.startswith("/*"):
                    in_block = "*/" not in s
                    continue
                code = code_part(line)
                if code is None or not code.strip() or "static_assert" in code or "Status::invalid" in code:
                    continue
                for m in OP_RE.finditer(code):
                    op = m.group(1)
                    table = CMP if op in CMP else ARITH if op in ARITH else {"&&": ["||"], "||": ["&&"]}
                    kind = "cmp" if op in CMP else "arith" if op in ARITH else "logic"
                    for rep in table[op]:
                        muts.append((rel, ln, m.start(), op, rep, kind))
                for m in WORD_RE.finditer(code):
                    rep = {"true": "false", "false": "true", "std::min": "std::max", "std::max": "std::min"}[m.group(1)]
                    muts.append((rel, ln, m.start(), m.group(1), rep, "logic"))
                for m in NUM_RE.finditer(code):
                    # Skip template arguments and array sizes (<12>, [10]): mostly build failures.
                    before = code[:m.start()].rstrip()
                    if before.endswith("<") or before.endswith("[") or before.endswith(","):
                        if re.search(r"<[^<>]*$", code[:m.start()]) or before.endswith("["):
                            continue
                    muts.append((rel, ln, m.start(), m.group(1), mutate_const(m.group(1)), "const"))
                if DROP_RE.match(code) and code.rstrip().endswith(";") and not s.startswith("return"):
                    muts.append((rel, ln, 0, line, "", "drop"))
    return muts


def mutant_id(m):
    return f"{m[0]}:{m[1] + 1}:{m[2]}:{m[5]}:{m[3].strip()}->{m[4].strip()}"


def apply(m, text):
    rel, ln, col, orig, rep, kind = m
    lines = text.split("\n")
    if kind == "drop":
        lines[ln] = "  ;  // mutant: statement dropped"
    else:
        line = lines[ln]
        assert line[col:col + len(orig)] == orig, (mutant_id(m), line)
        lines[ln] = line[:col] + rep + line[col + len(orig):]
    return "\n".join(lines)


def run(cmd, timeout, cwd=ROOT):
    """Runs cmd at nice 10 in its own process group; on a timeout or an interruption the whole
    group (make and its compilers, or a test binary) is killed, not just the first process."""
    t0 = time.monotonic()
    p = subprocess.Popen(["nice", "-n", "10"] + cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                         text=True, errors="replace", start_new_session=True)
    try:
        out, _ = p.communicate(timeout=timeout)
        return p.returncode, out, time.monotonic() - t0
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        out, _ = p.communicate()
        return None, out, time.monotonic() - t0
    except BaseException:
        os.killpg(p.pid, signal.SIGKILL)
        p.wait()
        raise


def first_failure(out):
    for line in out.splitlines():
        if line.startswith("[  FAILED  ]"):
            return line[len("[  FAILED  ]"):].strip().split(" ")[0]
    return ""


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build-mut"))
    ap.add_argument("--sample", type=int, default=60)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", default=os.path.join(ROOT, "build-mut", "mutants.tsv"))
    ap.add_argument("--build-timeout", type=float, default=3600.0)
    ap.add_argument("--test-timeout", type=float, default=300.0, help="per test binary [s]")
    ap.add_argument("--kinds", default="cmp,arith,logic,const,drop")
    ap.add_argument("--only", default="", help="run just these mutant ids (comma-separated)")
    ap.add_argument("--resume", action="store_true", help="skip mutants already in --out")
    ap.add_argument("--list", action="store_true")
    ap.add_argument("--include-validation", action="store_true",
                    help="also mutate the bodies of validate() (parameter range checks)")
    args = ap.parse_args()

    # SIGTERM (e.g. a job's time limit) restores the mutated source like any other exit.
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    kinds = set(args.kinds.split(","))
    population = [m for m in enumerate_mutants(args.include_validation) if m[5] in kinds]
    if args.list:
        for m in population:
            print(mutant_id(m))
        print(f"{len(population)} mutants", file=sys.stderr)
        return 0
    if args.only:
        want = set(args.only.split(","))
        sample = [m for m in population if mutant_id(m) in want]
    else:
        sample = random.Random(args.seed).sample(population, min(args.sample, len(population)))
    done = set()
    if args.resume and os.path.exists(args.out):
        with open(args.out) as fh:
            done = {line.split("\t")[0] for line in fh if line.strip() and not line.startswith("#")}
    else:
        with open(args.out, "w") as fh:
            fh.write(f"# population {len(population)} mutants, sample {len(sample)}, seed {args.seed}\n")
            fh.write("# id\toutcome\tkilled_by\tbuild_s\ttest_s\n")
    core = os.path.join(args.build, "test", "mobidock_core_tests")
    simt = os.path.join(args.build, "test", "sim", "mobidock_sim_tests")
    targets = ["mobidock_core_tests", "mobidock_sim_tests"]
    counts = {}
    for i, m in enumerate(sample):
        mid = mutant_id(m)
        if mid in done:
            continue
        path = os.path.join(ROOT, m[0])
        with open(path) as fh:
            original = fh.read()
        try:
            with open(path, "w") as fh:
                fh.write(apply(m, original))
            # Core binary first; the simulator's (which recompiles the sim sources) only if
            # the core suite passes.
            outcome, by, build_s, test_s = "survived", "", 0.0, 0.0
            for target, binary in (("mobidock_core_tests", core), ("mobidock_sim_tests", simt)):
                rc, out, dt = run(["cmake", "--build", args.build, "-j2", "--target", target], args.build_timeout)
                build_s += dt
                if rc is None:  # a slow machine, not a caught fault: not counted, like build_failed
                    outcome, by = "build_timeout", target
                    break
                if rc != 0:
                    outcome, by = "build_failed", target
                    break
                rc, out, dt = run([binary, "--gtest_fail_fast", "--gtest_brief=1"], args.test_timeout)
                test_s += dt
                if rc is None:
                    outcome, by = "timeout", os.path.basename(binary)
                    break
                if rc != 0:
                    outcome, by = "killed", first_failure(out) or os.path.basename(binary)
                    break
        finally:
            with open(path, "w") as fh:
                fh.write(original)
        counts[outcome] = counts.get(outcome, 0) + 1
        with open(args.out, "a") as fh:
            fh.write(f"{mid}\t{outcome}\t{by}\t{build_s:.0f}\t{test_s:.0f}\n")
        print(f"[{i + 1}/{len(sample)}] {outcome:12s} {mid} {by} (build {build_s:.0f} s, tests {test_s:.0f} s)", flush=True)
    # Bring the build tree back to the unmutated sources.
    run(["cmake", "--build", args.build, "-j2", "--target"] + targets, args.build_timeout)
    print(" ".join(f"{k}={v}" for k, v in sorted(counts.items())))
    return 0


if __name__ == "__main__":
    sys.exit(main())
