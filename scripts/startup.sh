#!/usr/bin/env bash
# Start-up of asmc as a process: wall time from spawn to exit of short
# commands, for an earlier revision and the work tree, interleaved on the
# same machine; the median of many runs of each.
#   scripts/startup.sh REV [RUNS] [OUT.md]
# REV is built in a git worktree under ${TMPDIR:-/tmp} (the asmc binary and
# its modules); RUNS (default 200) spawns of each command on each side; the
# Markdown table goes to OUT.md (default: standard output).
set -euo pipefail
cd "$(dirname "$0")/.."
if [[ $# -lt 1 ]]; then
  echo "usage: scripts/startup.sh REV [RUNS] [OUT.md]" >&2
  exit 2
fi
rev=$1
runs=${2:-200}
out=${3:-}
if ! [[ "$runs" =~ ^[1-9][0-9]*$ ]]; then
  echo "startup.sh: RUNS must be a whole number >= 1 (got '$runs')" >&2
  exit 2
fi
source scripts/old_tree.sh
old_tree_build startup.sh "$rev" asmc cli/asmc
python3 - "$old_tree/build/cli/asmc" build/release/cli/asmc "${sha:0:12}" "$runs" "$out" <<'PY'
import atexit, os, platform, shutil, statistics, subprocess, sys, tempfile, time
old, new, rev, runs, out = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4]), sys.argv[5]
work = tempfile.mkdtemp()
atexit.register(shutil.rmtree, work, True)
commands = [("`asmc --help`", ["--help"]), ("`asmc --version`", ["--version"]),
            ("`asmc scenarios`", ["scenarios"]),
            ("`asmc simulate --quiet` (paper-infinity, 30 s at 1 kHz)", ["simulate", "--quiet"]),
            ("`asmc simulate --quiet --metrics m.json`", ["simulate", "--quiet", "--metrics", f"{work}/m.json"])]
null = os.open(os.devnull, os.O_RDWR)
def once(argv):
    start = time.perf_counter()
    pid = os.posix_spawn(argv[0], argv, os.environ, file_actions=[(os.POSIX_SPAWN_DUP2, null, 1),
                                                                  (os.POSIX_SPAWN_DUP2, null, 2)])
    _, status = os.waitpid(pid, 0)
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit(f"startup.sh: {' '.join(argv)} failed")
    return time.perf_counter() - start
times = {(c, side): [] for c, _ in commands for side in ("old", "new")}
floor = []
# Interleaved in blocks of 10, so that drift on a shared machine falls on both.
for block in range(-(-runs // 10)):
    floor += [once(["/bin/true"]) for _ in range(10)]
    for c, args in commands:
        for side, exe in (("old", old), ("new", new)):
            times[(c, side)] += [once([exe] + args) for _ in range(10)]
def libs(exe):
    return sum(1 for l in subprocess.run(["ldd", exe], capture_output=True, text=True).stdout.splitlines() if "=>" in l)
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), platform.machine())
ms = lambda v: f"{statistics.median(v) * 1e3:.2f} ms"
lines = [f"Start-up of {rev} and of the work tree as processes, interleaved, {runs} spawns of each command on each "
         f"side (`scripts/startup.sh {rev} {runs}`): wall time from posix_spawn to exit, median; {cpu}, "
         f"{os.cpu_count()} cores. `/bin/true` takes {ms(floor)}: what any process costs here.",
         "", f"Shared libraries loaded at start: {libs(old)} for {rev}, {libs(new)} for the work tree.", "",
         f"| command | {rev} | work tree | change |", "|---|---|---|---|"]
for c, _ in commands:
    a, b = statistics.median(times[(c, "old")]), statistics.median(times[(c, "new")])
    lines.append(f"| {c} | {a * 1e3:.2f} ms | {b * 1e3:.2f} ms | {(b / a - 1) * 100:+.0f} % |")
text = "\n".join(lines) + "\n"
if out:
    open(out, "w").write(text)
print(text, end="")
PY
