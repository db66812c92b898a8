#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Mutation testing of mobidock's core: does the suite catch a small semantic change?

Enumerates small semantic mutations of the core's guidance, estimation, control and comms
sources (include/mobidock/{guidance,estimation,control,comms}/*.hpp and
src/{guidance,estimation,control}/*.cpp), draws a seeded sample, and for each mutant: writes
it, rebuilds incrementally in a separate build tree, runs tests until one fails, and restores
the source. Each outcome is appended to a TSV file as it happens, so an interrupted run keeps
what it did and --resume continues it.

Which tests run: in a build tree configured with -DMOBIDOCK_MUTATION_TARGETS=ON there is one
executable per test source (mut_core_<name>, mut_sim_<name>). A mutant is tried only against
the executables that the mutated file reaches (the compiler's depfiles say which objects
include it; a file compiled into a library reaches every executable linking that library),
the likeliest killer first: the test named after the mutated file, then those that killed
mutants of the same file earlier in the run, then the core suites before the simulator's, and
it stops at the first failure, so a killed mutant costs one small rebuild instead of two whole
suites. An executable that the file does not reach cannot see the mutant and is skipped. Without
those targets it falls back to the two suite binaries (mobidock_core_tests, then
mobidock_sim_tests).

Mutation operators (one change per mutant, on code only: comments, strings and preprocessor
lines are left alone):
  cmp     flip a comparison:       <  <=  >  >=  ==  !=  (to its neighbour or negation)
  arith   swap an arithmetic op:   + <-> -,  * -> /,  / -> *
  logic   swap && <-> ||; true <-> false; std::min <-> std::max
  const   change a numeric literal (x -> 2x, 0 -> 1, an integer n -> n + 1)
  drop    delete an assignment statement (x = ...;  x += ...;  ++x;)

Outcomes: killed (a test failed), survived (every reached executable passed), build_failed (the
mutant does not compile: not counted in the kill rate), timeout (a test binary ran past its
limit: counted as killed, as a hang is a caught fault, and reported separately), build_timeout
(the build ran past --build-timeout: the machine, not the mutant; not counted, rerun it with
--only), control_failed (a test binary died of a signal, and so did the unmutated source built
the same way: the build's fault, not the mutant's; not counted, rerun it with --only). A kill by
a signal is only counted once that control run passed.

Build flags: every object is compiled with the tree's own flags, which differ per target (the
simulator's carry -DBT_USE_DOUBLE_PRECISION, which Bullet's float64 libraries need), so the
script never overrides them. For faster rebuilds
configure the mutation tree at -O1 (-DCMAKE_CXX_FLAGS_RELEASE="-O1 -DNDEBUG"); the baseline
check then proves the suite passes at that level.

  tools/mutation/run_mutants.py --build build-mut --sample 60 --seed 1 --out mutants.tsv
(it runs every build and test at nice 10 itself: do not nice it again, or it runs at 19)
  tools/mutation/run_mutants.py --list            # print the whole mutant population

Set up the build tree once (Release, its own directory), and build it once unmutated (the
depfiles come from that build; the run refuses to start if an executable fails unmutated):
  cmake -S . -B build-mut -DMOBIDOCK_WITH_ROS=OFF -DCMAKE_BUILD_TYPE=Release \\
        [-DCMAKE_CXX_FLAGS_RELEASE="-O1 -DNDEBUG"] -DMOBIDOCK_MUTATION_TARGETS=ON -DMOBIDOCK_BUILD_BENCH=OFF -DCMAKE_CXX_COMPILER_LAUNCHER=ccache
  nice cmake --build build-mut -j2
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
    group (make and its compilers, or a test binary) is killed, not just the first process.
    A process group, not a session: with the kernel's autogroup scheduling a new session is a
    new scheduling group, whose share of the cores nice does not lower."""
    t0 = time.monotonic()
    p = subprocess.Popen(["nice", "-n", "10"] + cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                         text=True, errors="replace", preexec_fn=os.setpgrp)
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


def split_targets(build):
    """{name: (binary, object dir)} of the build tree's mut_* executables (MOBIDOCK_MUTATION_TARGETS)."""
    out = {}
    for sub, prefix in (("test", "mut_core_"), (os.path.join("test", "sim"), "mut_sim_")):
        cmf = os.path.join(build, sub, "CMakeFiles")
        if not os.path.isdir(cmf):
            continue
        for d in sorted(os.listdir(cmf)):
            if d.startswith(prefix) and d.endswith(".dir"):
                out[d[:-4]] = (os.path.join(build, sub, d[:-4]), os.path.join(cmf, d))
    return out


def object_deps(objdir):
    """Every file the objects of one target were compiled from, read from the compiler's
    depfiles (*.o.d, paths relative to the directory the compiler ran in)."""
    cwd = os.path.dirname(os.path.dirname(objdir))
    deps = set()
    for dp, _, files in os.walk(objdir):
        for f in files:
            if not f.endswith(".o.d"):
                continue
            with open(os.path.join(dp, f), errors="replace") as fh:
                text = fh.read().replace("\\\n", " ")
            for rule in text.split("\n"):
                _, sep, rest = rule.partition(": ")
                if sep:
                    deps.update(os.path.realpath(os.path.join(cwd, tok)) for tok in rest.split())
    return deps


def library_deps(build):
    """(files the core/io libraries depend on, files the simulator library or the trial do)."""
    core, sim = set(), set()
    for rel, into in ((os.path.join("CMakeFiles", "mobidock_core.dir"), core),
                      (os.path.join("CMakeFiles", "mobidock_io.dir"), core),
                      (os.path.join("sim", "CMakeFiles", "mobidock_sim.dir"), sim),
                      (os.path.join("sim", "CMakeFiles", "mobidock_trial.dir"), sim)):
        d = os.path.join(build, rel)
        if os.path.isdir(d):
            into |= object_deps(d)
    return core, sim


def reached_targets(path, targets, deps, core_deps, sim_deps, kills):
    """The executables the mutated file reaches, likeliest killer first: the test named after
    the file, then those that killed mutants of the same file, core before simulator, then
    those that killed most mutants so far."""
    real = os.path.realpath(path)
    stem = os.path.splitext(os.path.basename(path))[0]
    out = []
    for name in targets:
        is_sim = name.startswith("mut_sim_")
        if real in deps[name] or real in core_deps or (is_sim and real in sim_deps):
            t = name.split("_", 2)[2]
            t = t[:-5] if t.endswith("_test") else t
            named = t in stem or stem in t
            same_file = kills.get((path, name), 0)
            total = sum(v for (p, n), v in kills.items() if n == name)
            out.append(((0 if named else 1, -same_file, 1 if is_sim else 0, -total, name), name))
    return [name for _, name in sorted(out)]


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
    ap.add_argument("--skip-baseline", action="store_true",
                    help="do not first check that every test executable passes unmutated")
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
    split = split_targets(args.build)
    if split:
        targets = sorted(split)
        if not args.skip_baseline:
            rc, out, _ = run(["cmake", "--build", args.build, "-j2"], args.build_timeout)
            if rc != 0:
                print(out[-3000:], file=sys.stderr)
                print("run_mutants: the unmutated tree does not build", file=sys.stderr)
                return 1
            for name in targets:
                rc, out, _ = run([split[name][0], "--gtest_brief=1"], args.test_timeout)
                if rc != 0:
                    print(out[-3000:], file=sys.stderr)
                    print(f"run_mutants: {name} fails unmutated: fix that first", file=sys.stderr)
                    return 1
        deps = {name: object_deps(split[name][1]) for name in targets}
        core_deps, sim_deps = library_deps(args.build)
        if not any(deps.values()):
            print("run_mutants: no depfiles in the build tree: build it once unmutated", file=sys.stderr)
            return 1
    else:
        targets = ["mobidock_core_tests", "mobidock_sim_tests"]
        binaries = {"mobidock_core_tests": os.path.join(args.build, "test", "mobidock_core_tests"),
                    "mobidock_sim_tests": os.path.join(args.build, "test", "sim", "mobidock_sim_tests")}
    kills = {}  # (mutated file, executable) -> mutants it killed in this run
    if os.path.exists(args.out):
        with open(args.out) as fh:
            for line in fh:
                f = line.rstrip("\n").split("\t")
                if len(f) >= 3 and f[1] == "killed" and f[2].startswith("mut_"):
                    key = (f[0].split(":")[0], f[2].split(":")[0])
                    kills[key] = kills.get(key, 0) + 1
    counts = {}
    for i, m in enumerate(sample):
        mid = mutant_id(m)
        if mid in done:
            continue
        path = os.path.join(ROOT, m[0])
        if split:
            order = reached_targets(m[0], targets, deps, core_deps, sim_deps, kills)
            plan = [(name, split[name][0]) for name in order]
        else:
            plan = [(name, binaries[name]) for name in targets]
        with open(path) as fh:
            original = fh.read()
        try:
            with open(path, "w") as fh:
                fh.write(apply(m, original))
            # A mutant is killed at the first failing executable; the rest are not rebuilt.
            outcome, by, build_s, test_s = "survived", "" if plan else "no test reaches it", 0.0, 0.0
            crash = None
            for target, binary in plan:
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
                    outcome, by = "timeout", target
                    break
                if rc != 0:
                    outcome, by = "killed", target + ":" + (first_failure(out) or "exit %d" % rc)
                    crash = (target, binary) if rc < 0 else None
                    if crash is None:
                        key = (m[0], target)
                        kills[key] = kills.get(key, 0) + 1
                    break
        finally:
            with open(path, "w") as fh:
                fh.write(original)
        if outcome == "killed" and crash is not None:
            # Killed by a signal: check that the unmutated source, built with the same flags,
            # does not crash the same way; if it does, the crash is the build's, not the mutant's.
            target, binary = crash
            rc, out, dt = run(["cmake", "--build", args.build, "-j2", "--target", target], args.build_timeout)
            build_s += dt
            if rc == 0:
                rc, out, dt = run([binary, "--gtest_fail_fast", "--gtest_brief=1"], args.test_timeout)
                test_s += dt
            if rc != 0:
                outcome, by = "control_failed", by + " (the unmutated build fails too)"
            else:
                key = (m[0], target)
                kills[key] = kills.get(key, 0) + 1
        counts[outcome] = counts.get(outcome, 0) + 1
        with open(args.out, "a") as fh:
            fh.write(f"{mid}\t{outcome}\t{by}\t{build_s:.0f}\t{test_s:.0f}\n")
        print(f"[{i + 1}/{len(sample)}] {outcome:12s} {mid} {by} (build {build_s:.0f} s, tests {test_s:.0f} s)", flush=True)
    # Bring the build tree back to the unmutated sources.
    run(["cmake", "--build", args.build, "-j2"], args.build_timeout)
    print(" ".join(f"{k}={v}" for k, v in sorted(counts.items())))
    return 0


if __name__ == "__main__":
    sys.exit(main())
