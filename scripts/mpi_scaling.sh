#!/usr/bin/env bash
# Ensemble throughput on MPI ranks against threads alone, on this machine,
# and the size and time of one exchange (docs/cluster.md uses these).
# Writes results/benchmarks/mpi-scaling.md (or $1). Needs an MPI build
# (scripts/build.sh release with libopenmpi-dev installed); about 2 minutes.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-results/benchmarks/mpi-scaling.md}
asmc=build/release/cli/asmc
[ -f build/release/cli/libasmc_mpi.so ] || { echo "mpi_scaling: no MPI module; install libopenmpi-dev and rebuild" >&2; exit 2; }
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1  # Open MPI refuses root without these
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
gains=results/tuning/field-circle.gains.json
members=${ASMC_SCALING_MEMBERS:-6144}
job=(validate --gains "$gains" --ensemble "$members" --seed 5 --long-horizon 0 --quiet --out "$work/v.json")

# Median wall time of three runs of a command.
wall() {
  local times=()
  for _ in 1 2 3; do
    local s e
    s=$(date +%s.%N); "$@" >/dev/null; e=$(date +%s.%N)
    times+=("$(echo "$e - $s" | bc -l)")
  done
  printf '%s\n' "${times[@]}" | sort -g | sed -n 2p
}

ASMC_MPI_STATS="$work/stats.json" mpirun --oversubscribe -np 2 "$asmc" "${job[@]}" --threads 1
steps=$(python3 -c "import json;print(int(json.load(open('$work/stats.json'))['member_steps']))")
t11=$(wall "$asmc" "${job[@]}" --threads 1)
t12=$(wall "$asmc" "${job[@]}" --threads 2)
t21=$(wall mpirun --oversubscribe -np 2 "$asmc" "${job[@]}" --threads 1)
t22=$(wall mpirun --oversubscribe -np 2 "$asmc" "${job[@]}" --threads 2)

# A short tune: the steady exchange, once the ranks hold their members, and
# the search's own throughput (simulated steps per second of its wall time).
tune=(tune --scenario paper-infinity --set simulation.duration=5 --ensemble 256 --budget 40 --seed 1 --quiet)
ASMC_MPI_STATS="$work/tune.json" mpirun --oversubscribe -np 2 "$asmc" "${tune[@]}" --threads 1 --out "$work/g21.json"
"$asmc" "${tune[@]}" --threads 1 --out "$work/g11.json"
"$asmc" "${tune[@]}" --threads 2 --out "$work/g12.json"

python3 - "$work" "$steps" "$t11" "$t12" "$t21" "$t22" "$members" "$out" <<'PY'
import json, platform, sys
work, steps, t11, t12, t21, t22, members, out = sys.argv[1], float(sys.argv[2]), *map(float, sys.argv[3:7]), sys.argv[7], sys.argv[8]
v = json.load(open(f"{work}/stats.json")); t = json.load(open(f"{work}/tune.json"))
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), platform.machine())
rows = [("1 process, 1 thread", t11), ("1 process, 2 threads", t12), ("2 ranks x 1 thread", t21), ("2 ranks x 2 threads (4 on 2 cores)", t22)]
with open(out, "w") as f:
    f.write("# Ensemble throughput on MPI ranks and on threads\n\n")
    f.write(f"Made by `scripts/mpi_scaling.sh` on {cpu}, {len([l for l in open('/proc/cpuinfo') if l.startswith('processor')])} cores, {v['mpi']} over loopback.\n")
    f.write(f"The job: `asmc validate` of results/tuning/field-circle.gains.json on {members} members (seed 5, field conditions, "
            f"control periods 1-5 ms), {steps:.4g} member-steps in all. Wall time of the whole process (start-up, drawing, "
            "scoring and writing included), median of 3 runs.\n\n")
    f.write("| run | wall [s] | member-steps/s | speed-up over 1 thread |\n|---|---|---|---|\n")
    for name, w in rows:
        f.write(f"| {name} | {w:.2f} | {steps / w / 1e6:.1f} M | {t11 / w:.2f}x |\n")
    f.write("\nOne exchange (rank 0 to each other rank and back), measured by timing 200 round trips of the job's own "
            "message sizes with no work (ASMC_MPI_STATS):\n\n")
    f.write("| job | request bytes per rank | reply bytes per rank | exchange, median | exchange, 90th percentile |\n|---|---|---|---|---|\n")
    f.write(f"| validate, {members} members (members sent every time) | {v['request_bytes_per_rank']} | {v['reply_bytes_per_rank']} | "
            f"{v['exchange_seconds_median']*1e6:.0f} us | {v['exchange_seconds_p90']*1e6:.0f} us |\n")
    f.write(f"| tune, 256 members, {t['evaluations']} evaluations (members sent once: {t['first_request_bytes_per_rank']} bytes) | "
            f"{t['request_bytes_per_rank']} | {t['reply_bytes_per_rank']} | {t['exchange_seconds_median']*1e6:.0f} us | "
            f"{t['exchange_seconds_p90']*1e6:.0f} us |\n")
    g = {k: json.load(open(f"{work}/g{k}.json")) for k in ("11", "12", "21")}
    f.write("\nThe search itself: `asmc tune` on paper-infinity, 5 s runs, 256 members, 40 evaluations; simulated "
            "member-steps per second of the search's wall time, as the gain file records it:\n\n")
    f.write("| run | member-steps/s | speed-up over 1 thread |\n|---|---|---|\n")
    base = g["11"]["simulated_steps_per_second"]
    for k, name in (("11", "1 process, 1 thread"), ("12", "1 process, 2 threads"), ("21", "2 ranks x 1 thread")):
        r = g[k]["simulated_steps_per_second"]
        f.write(f"| {name} | {r/1e6:.1f} M | {r/base:.2f}x |\n")
    same = all(json.load(open(f"{work}/g{k}.json"))["objective"] == g["11"]["objective"] for k in ("12", "21"))
    f.write(f"\nThe three gain sets are {'identical' if same else 'NOT identical'} in their objective.\n")
    # Projection (docs/cluster.md): one rank per core at this machine's
    # per-core rate; rank 0 serves the ranks one after another, each
    # exchange costing the round trip measured here plus the bytes at a
    # link rate of 1 GB/s.
    rate = steps / t11
    alpha = t["exchange_seconds_median"]
    member_bytes = v["request_bytes_per_rank"] / (int(members) / 2)
    result_bytes = t["reply_bytes_per_rank"] / 128
    link = 1e9
    def project(m, s, n):
        compute = -(-m // n) * s / rate
        exchange = (n - 1) * alpha + (m * result_bytes) / link
        return compute + exchange, compute, exchange
    f.write(f"\n## Projection to 8-512 ranks\n\nOne rank per core at {rate/1e6:.1f} M member-steps/s (the 1-thread "
            f"validate above); each exchange costs {alpha*1e6:.0f} us per rank, served one after another by rank 0, "
            f"plus {result_bytes:.0f} bytes of results per member (and {member_bytes:.0f} bytes per member sent, for "
            "validation) at 1 GB/s. T1 is one core.\n\n")
    jobs = [("tune: 256 members x 300 s at 1 kHz, per evaluation", 256, 300000, 0),
            ("validate: 10^6 members x 30 s at 1 kHz", 10**6, 30000, 1)]
    for name, m, s_, sends in jobs:
        t1 = m * s_ / rate
        f.write(f"{name} (T1 = {t1:.4g} s):\n\n| ranks | time | compute | exchange | efficiency |\n|---|---|---|---|---|\n")
        for n in (8, 16, 32, 64, 128, 256, 512):
            tt, c, x = project(m, s_, n)
            x += sends * m * member_bytes / link
            tt = c + x
            f.write(f"| {n} | {tt:.4g} s | {c:.4g} s | {x*1e3:.3g} ms | {t1/(n*tt)*100:.0f} % |\n")
        f.write("\n")
print(open(out).read())
PY
