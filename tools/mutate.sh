#!/usr/bin/env bash
# Mutation testing: does the test suite notice a wrong line? Each entry of tools/mutations.tsv is
# one semantic mutation (a flipped sign, a transposed matrix, an off-by-one). For each, in a scratch
# copy of this tree, the script applies the replacement, rebuilds only the entry's test
# executables, runs their tests under ctest with a per-mutation timeout, records the outcome and
# reverts the file. It is a tool, not part of CI: a full run rebuilds and retests ~35 times.
#
# Usage: tools/mutate.sh [--only ID[,ID...]] [--list] [--keep-going] [--no-baseline]
#                        [--timeout SECONDS] [--jobs N] [--scratch DIR]
#   --list         print the entries (id, module, file, targets, description) and exit
#   --only         run these entries only; their lines in tools/mutation-results.txt are replaced,
#                  the others kept, and the score recomputed over the whole file
#   --keep-going   go on after a stale entry (original text not found exactly once) or a baseline
#                  failure; without it either stops the run with exit status 2
#   --no-baseline  skip the unmutated run of the selected entries' tests (a mutation counts as
#                  killed only if those tests pass on the unmutated tree, so skip it only when
#                  the tree is known green)
#   --timeout      seconds per ctest run of one mutation (default 300); a timeout counts as killed
#   --scratch      scratch directory (default build/mutate-scratch, ignored by git); the copy of
#                  the tree is synchronised file by file, so a rerun rebuilds only what changed
#
# Outcomes: killed (a test failed), timeout (counts as killed), survived, killed (compile) (the
# mutated tree did not build: not a kill, the entry is a bad mutation), stale (the original text
# is not in the file exactly once: the code moved on, the entry needs updating; not a kill).
# The score is K of N over every entry with an outcome; compile and stale entries count in N.
#
# Table format (tools/mutations.tsv): tab-separated, '#' starts a comment line, one entry a line:
#   id  module  file  original  replacement  targets  tests  description
# original/replacement: the exact text (\n newline, \t tab, \\ backslash); targets: comma-separated
# test executables to rebuild (their tests are the ones run); tests: a ctest -R regex that narrows
# those tests ('.' = all of them). An entry whose mutation is equivalent (no test can tell) keeps
# the reason in its description, starting "EQUIVALENT:".
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
export MUTATE_REPO="$repo"
exec python3 - "$@" <<'PY'
import argparse, json, os, re, shutil, subprocess, sys, time

repo = os.environ["MUTATE_REPO"]
table_path = os.path.join(repo, "tools", "mutations.tsv")
results_path = os.path.join(repo, "tools", "mutation-results.txt")

parser = argparse.ArgumentParser(prog="tools/mutate.sh")
parser.add_argument("--only", default="")
parser.add_argument("--list", action="store_true")
parser.add_argument("--keep-going", action="store_true")
parser.add_argument("--no-baseline", action="store_true")
parser.add_argument("--timeout", type=int, default=300)
parser.add_argument("--jobs", type=int, default=2)
parser.add_argument("--scratch", default=os.path.join(repo, "build", "mutate-scratch"))
args = parser.parse_args()


def unescape(text):
    out, i = [], 0
    while i < len(text):
        if text[i] == "\\" and i + 1 < len(text):
            out.append({"n": "\n", "t": "\t", "\\": "\\"}.get(text[i + 1], "\\" + text[i + 1]))
            i += 2
        else:
            out.append(text[i])
            i += 1
    return "".join(out)


def load_table():
    entries, seen = [], set()
    with open(table_path, encoding="utf-8") as f:
        for number, line in enumerate(f, 1):
            line = line.rstrip("\n")
            if not line.strip() or line.startswith("#"):
                continue
            fields = line.split("\t")
            if len(fields) != 8:
                sys.exit(f"{table_path}:{number}: {len(fields)} tab-separated fields, expected 8")
            e = dict(zip(["id", "module", "file", "original", "replacement", "targets", "tests", "description"], fields))
            if e["id"] in seen:
                sys.exit(f"{table_path}:{number}: duplicate id {e['id']}")
            seen.add(e["id"])
            e["original"], e["replacement"] = unescape(e["original"]), unescape(e["replacement"])
            e["targets"] = [t for t in e["targets"].split(",") if t]
            entries.append(e)
    return entries


entries = load_table()
if args.list:
    for e in entries:
        print(f"{e['id']:<8} {e['module']:<12} {e['file']:<44} {','.join(e['targets'])}\n         {e['description']}")
    print(f"{len(entries)} mutations")
    sys.exit(0)
if args.only:
    wanted = args.only.split(",")
    unknown = [w for w in wanted if w not in {e["id"] for e in entries}]
    if unknown:
        sys.exit("unknown mutation id(s): " + ", ".join(unknown))
    entries = [e for e in entries if e["id"] in wanted]

scratch = os.path.abspath(args.scratch)
tree = os.path.join(scratch, "tree")
build = os.path.join(tree, "build", "release")
logs = os.path.join(scratch, "logs")
os.makedirs(logs, exist_ok=True)


def log(message):
    print(message, flush=True)


def sync_tree():
    """Mirror the working tree (without build/ and .git) into the scratch tree, writing only files
    whose bytes differ, so unchanged sources keep their timestamps and are not rebuilt."""
    skip = {"build", ".git"}
    wanted = set()
    for root, dirs, files in os.walk(repo):
        rel_root = os.path.relpath(root, repo)
        if rel_root == ".":
            dirs[:] = [d for d in dirs if d not in skip and not d.startswith("build")]
        for name in files:
            rel = os.path.normpath(os.path.join(rel_root, name))
            wanted.add(rel)
            src, dst = os.path.join(repo, rel), os.path.join(tree, rel)
            with open(src, "rb") as f:
                data = f.read()
            try:
                with open(dst, "rb") as f:
                    same = f.read() == data
            except FileNotFoundError:
                same = False
            if not same:
                os.makedirs(os.path.dirname(dst), exist_ok=True)
                with open(dst, "wb") as f:
                    f.write(data)
                shutil.copymode(src, dst)
    for root, dirs, files in os.walk(tree):
        rel_root = os.path.relpath(root, tree)
        if rel_root == ".":
            dirs[:] = [d for d in dirs if d != "build"]
        for name in files:
            rel = os.path.normpath(os.path.join(rel_root, name))
            if rel not in wanted:
                os.remove(os.path.join(tree, rel))


def run(command, log_name, timeout=None, cwd=None):
    with open(os.path.join(logs, log_name), "w") as out:
        try:
            return subprocess.run(command, cwd=cwd or tree, stdout=out, stderr=subprocess.STDOUT,
                                  stdin=subprocess.DEVNULL, timeout=timeout).returncode
        except subprocess.TimeoutExpired:
            return None


def configure():
    env = dict(os.environ, CMAKE_CXX_COMPILER_LAUNCHER="ccache", CMAKE_C_COMPILER_LAUNCHER="ccache")
    with open(os.path.join(logs, "configure.log"), "w") as out:
        if subprocess.run(["cmake", "--preset", "release"], cwd=tree, env=env, stdout=out,
                          stderr=subprocess.STDOUT).returncode != 0:
            sys.exit(f"configure failed: see {logs}/configure.log")


def build_targets(targets, log_name):
    return run(["cmake", "--build", build, "-j", str(args.jobs), "--target", *targets], log_name) == 0


def test_numbers(targets, regex):
    """ctest's numbers of the tests that run one of `targets` and whose name matches `regex`."""
    listing = subprocess.run(["ctest", "--test-dir", build, "--show-only=json-v1"], capture_output=True,
                             text=True, check=True).stdout
    numbers = []
    for number, test in enumerate(json.loads(listing)["tests"], 1):
        command = test.get("command") or []
        if not command:
            continue
        launcher = os.path.basename(command[0])
        candidates = command if launcher in ("mpiexec", "mpirun", "cmake", "orterun") else command[:1]
        runs_target = any(os.path.basename(part.split(";")[0]) in targets for c in candidates for part in c.split(";"))
        if runs_target and re.search(regex, test["name"]):
            numbers.append(number)
    return numbers


def run_tests(numbers, log_name):
    """'pass', 'fail' or 'timeout' for the ctest run of these test numbers."""
    if not numbers:
        return "none"
    command = ["ctest", "--test-dir", build, "-j", str(args.jobs), "--timeout", str(args.timeout),
               "--output-on-failure", "-I", "0,0,0," + ",".join(map(str, numbers))]
    # ctest's --timeout bounds each test; this bounds the whole run (a hung ctest itself).
    rc = run(command, log_name, timeout=args.timeout * len(numbers) + 60)
    if rc is None:
        return "timeout"
    if rc == 0:
        return "pass"
    with open(os.path.join(logs, log_name)) as f:
        return "timeout" if "***Timeout" in f.read() else "fail"


def write_results(outcomes):
    previous = {}
    if os.path.exists(results_path):
        with open(results_path) as f:
            for line in f:
                fields = line.rstrip("\n").split("\t")
                if len(fields) >= 4 and not line.startswith("#"):
                    previous[fields[0]] = fields
    all_entries = load_table()
    rows = []
    for e in all_entries:
        if e["id"] in outcomes:
            rows.append([e["id"], e["module"], outcomes[e["id"]][0], outcomes[e["id"]][1]])
        elif e["id"] in previous:
            rows.append(previous[e["id"]])
    killed = sum(1 for r in rows if r[2] in ("killed", "timeout"))
    compile_failures = sum(1 for r in rows if r[2] == "killed (compile)")
    stale = sum(1 for r in rows if r[2] == "stale")
    with open(results_path, "w") as f:
        f.write("# tools/mutate.sh results (id, module, outcome, detail); rows of --only runs replace older ones\n")
        f.write(f"# last update {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, "
                f"{len(rows)} of {len(all_entries)} entries have an outcome\n")
        for r in rows:
            f.write("\t".join(r) + "\n")
        f.write(f"# compile failures: {compile_failures}, stale: {stale}\n")
        f.write(f"mutation score: {killed} of {len(rows)} killed\n")
    return killed, len(rows)


log(f"scratch tree {tree}")
os.makedirs(tree, exist_ok=True)
sync_tree()
if not os.path.exists(os.path.join(build, "CMakeCache.txt")):
    log("configuring the scratch build (release preset, ccache)")
    configure()
all_targets = sorted({t for e in entries for t in e["targets"]})
log(f"building {len(all_targets)} targets")
if not build_targets(all_targets, "build-baseline.log"):
    sys.exit(f"the unmutated scratch tree does not build: see {logs}/build-baseline.log")
for e in entries:
    e["numbers"] = test_numbers(e["targets"], e["tests"])
if not args.no_baseline:
    union = sorted({n for e in entries for n in e["numbers"]})
    log(f"baseline: {len(union)} tests on the unmutated tree")
    state = run_tests(union, "baseline.log")
    if state != "pass":
        log(f"baseline: {state}; see {logs}/baseline.log")
        if not args.keep_going:
            sys.exit(2)

outcomes = {}
log(f"{'id':<8} {'module':<12} {'outcome':<17} detail")
for e in entries:
    path = os.path.join(tree, e["file"])
    start = time.time()
    try:
        with open(path, encoding="utf-8") as f:
            original_text = f.read()
    except FileNotFoundError:
        original_text = ""
    count = original_text.count(e["original"])
    if count != 1:
        outcome, detail = "stale", f"original text found {count} times in {e['file']}"
    elif not e["numbers"]:
        outcome, detail = "stale", f"no test of {','.join(e['targets'])} matches '{e['tests']}'"
    else:
        with open(path, "w", encoding="utf-8") as f:
            f.write(original_text.replace(e["original"], e["replacement"]))
        try:
            if not build_targets(e["targets"], f"{e['id']}-build.log"):
                outcome, detail = "killed (compile)", f"see {e['id']}-build.log"
            else:
                state = run_tests(e["numbers"], f"{e['id']}-test.log")
                outcome = {"fail": "killed", "timeout": "timeout", "pass": "survived"}[state]
                failed = ""
                if state == "fail":
                    with open(os.path.join(logs, f"{e['id']}-test.log")) as f:
                        summary = f.read().partition("The following tests FAILED:")[2]
                    names = re.findall(r"^\s*\d+ - (\S+)", summary, re.M)
                    failed = f"{len(names)} failed, first {names[0]}" if names else "ctest failed"
                detail = f"{len(e['numbers'])} tests" + (f", {failed}" if failed else "")
        finally:
            with open(path, "w", encoding="utf-8") as f:
                f.write(original_text)
    detail += f", {time.time() - start:.0f} s"
    outcomes[e["id"]] = (outcome, detail)
    log(f"{e['id']:<8} {e['module']:<12} {outcome:<17} {detail}")
    killed, total = write_results(outcomes)
    if outcome == "stale" and not args.keep_going:
        log("stale entry: update tools/mutations.tsv (or pass --keep-going)")
        sys.exit(2)

killed_now = sum(1 for o, _ in outcomes.values() if o in ("killed", "timeout"))
log(f"this run: {killed_now} of {len(outcomes)} killed")
print(f"mutation score: {killed} of {total} killed")
PY
