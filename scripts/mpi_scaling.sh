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

small=(validate --gains "$gains" --ensemble 16 --seed 5 --long-horizon 0 --quiet --out "$work/v16.json")

# One run of a job in one of five set-ups: 1 process with 1 or 2 threads
# (11, 12), the same 1 process started by mpirun (m1: one rank runs as one
# process), 2 ranks of 1 or 2 threads (21, 22).
run_as() {
  local how=$1
  shift
  case $how in
    11) "$asmc" "$@" --threads 1 ;;
    12) "$asmc" "$@" --threads 2 ;;
    m1) mpirun --oversubscribe -np 1 "$asmc" "$@" --threads 1 ;;
    21) mpirun --oversubscribe -np 2 "$asmc" "$@" --threads 1 ;;
    22) mpirun --oversubscribe -np 2 "$asmc" "$@" --threads 2 ;;
  esac >/dev/null
}
# Wall times, three rounds with the set-ups interleaved (the machine's speed
# drifts), and the median of each. The job with 16 members measures what
# start-up, the launcher and the writing cost.
declare -A times
for _ in 1 2 3; do
  for how in 11 12 m1 21 22; do
    for size in full small; do
      if [ $size = full ]; then args=("${job[@]}"); else args=("${small[@]}"); fi
      s=$(date +%s.%N); run_as $how "${args[@]}"; e=$(date +%s.%N)
      times[$how$size]+="$(echo "$e - $s" | bc -l) "
    done
  done
done
median() { printf '%s\n' $1 | sort -g | sed -n 2p; }
ASMC_MPI_STATS="$work/stats.json" mpirun --oversubscribe -np 2 "$asmc" "${job[@]}" --threads 1
steps=$(python3 -c "import json;print(int(json.load(open('$work/stats.json'))['member_steps']))")
ASMC_MPI_STATS="$work/stats16.json" mpirun --oversubscribe -np 2 "$asmc" "${small[@]}" --threads 1
steps16=$(python3 -c "import json;print(int(json.load(open('$work/stats16.json'))['member_steps']))")
t11=$(median "${times[11full]}"); s11=$(median "${times[11small]}")
t12=$(median "${times[12full]}"); s12=$(median "${times[12small]}")
tm1=$(median "${times[m1full]}"); sm1=$(median "${times[m1small]}")
t21=$(median "${times[21full]}"); s21=$(median "${times[21small]}")
t22=$(median "${times[22full]}"); s22=$(median "${times[22small]}")

# A short tune: the steady exchange, once the ranks hold their members, and
# the search's own throughput (simulated steps per second of its wall time).
tune=(tune --scenario paper-infinity --set simulation.duration=5 --ensemble 256 --budget 40 --seed 1 --quiet)
ASMC_MPI_STATS="$work/tune.json" mpirun --oversubscribe -np 2 "$asmc" "${tune[@]}" --threads 1 --out "$work/g21.json"
for round in 1 2 3; do
  for how in 11 12 21; do run_as $how "${tune[@]}" --out "$work/g$how-$round.json"; done
done

python3 - "$work" "$steps" "$t11" "$t12" "$t21" "$t22" "$members" "$out" "$steps16" "$s11" "$s12" "$s21" "$s22" "$tm1" "$sm1" <<'PY'
import json, platform, sys
work, steps, t11, t12, t21, t22, members, out = sys.argv[1], float(sys.argv[2]), *map(float, sys.argv[3:7]), sys.argv[7], sys.argv[8]
steps16, s11, s12, s21, s22, tm1, sm1 = float(sys.argv[9]), *map(float, sys.argv[10:16])
v = json.load(open(f"{work}/stats.json")); t = json.load(open(f"{work}/tune.json"))
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), platform.machine())
rows = [("1 process, 1 thread", t11, s11), ("1 process, 2 threads", t12, s12),
        ("1 process started by mpirun -np 1, 1 thread", tm1, sm1), ("2 ranks x 1 thread", t21, s21),
        ("2 ranks x 2 threads (4 on 2 cores)", t22, s22)]
with open(out, "w") as f:
    f.write("# Ensemble throughput on MPI ranks and on threads\n\n")
    f.write(f"Made by `scripts/mpi_scaling.sh` on {cpu}, {len([l for l in open('/proc/cpuinfo') if l.startswith('processor')])} cores, {v['mpi']} over loopback.\n")
    f.write(f"The job: `asmc validate` of results/tuning/field-circle.gains.json on {members} members (seed 5, field conditions, "
            f"control periods 1-5 ms), {steps:.4g} member-steps in all. Wall time of the whole process (start-up, drawing, "
            "scoring and writing included), median of 3 runs. The same job with 16 members measures what start-up, "
            "mpirun's launch (about 0.4 s here) and the writing cost; the difference of the two is the time of the "
            f"other {int(members) - 16} members alone.\n\n")
    f.write("| run | wall [s] | member-steps/s | speed-up over 1 thread | wall, 16 members [s] | "
            "member-steps/s of the difference | its speed-up over 1 thread | over mpirun -np 1 |\n"
            "|---|---|---|---|---|---|---|---|\n")
    base = (steps - steps16) / (t11 - s11)
    base_m = (steps - steps16) / (tm1 - sm1)
    for name, w, w16 in rows:
        m = (steps - steps16) / (w - w16)
        f.write(f"| {name} | {w:.2f} | {steps / w / 1e6:.1f} M | {t11 / w:.2f}x | {w16:.3f} | {m / 1e6:.1f} M | "
                f"{m / base:.2f}x | {m / base_m:.2f}x |\n")
    f.write(f"\nRank 0 dealt the members in {v['pieces_sent']} pieces to the other rank; the two ranks spent "
            f"{v['rank_seconds'][0]:.2f} s and {v['rank_seconds'][1]:.2f} s on their pieces of a "
            f"{v['evaluation_seconds']:.2f} s evaluation.\n")
    f.write("\nBytes rank 0 sent to the other rank and got back, per evaluation and per piece (medians), and the time "
            "of one exchange: 200 round trips of a piece's median sizes with no work (ASMC_MPI_STATS):\n\n")
    f.write("| job | pieces | bytes out, per evaluation | bytes back, per evaluation | bytes out, per piece | "
            "bytes back, per piece | exchange, median | exchange, 90th percentile |\n|---|---|---|---|---|---|---|---|\n")
    for name, d in ((f"validate, {members} members (each piece carries its members)", v),
                    (f"tune, 256 members, {t['evaluations']} evaluations (the members go whole to the rank once, "
                     f"at the second evaluation: {t['ensemble_bytes']} bytes)", t)):
        f.write(f"| {name} | {d['pieces_sent']} | {d['request_bytes_per_rank']} | {d['reply_bytes_per_rank']} | "
                f"{d['request_bytes_per_piece']} | {d['reply_bytes_per_piece']} | "
                f"{d['exchange_seconds_median']*1e6:.0f} us | {d['exchange_seconds_p90']*1e6:.0f} us |\n")
    g = {k: sorted((json.load(open(f"{work}/g{k}-{r}.json")) for r in (1, 2, 3)),
                   key=lambda d: d["simulated_steps_per_second"])[1] for k in ("11", "12", "21")}
    f.write("\nThe search itself: `asmc tune` on paper-infinity, 5 s runs, 256 members, 40 evaluations; simulated "
            "member-steps per second of the search's wall time, as the gain file records it (median of 3 "
            "interleaved runs):\n\n")
    f.write("| run | member-steps/s | speed-up over 1 thread |\n|---|---|---|\n")
    base = g["11"]["simulated_steps_per_second"]
    for k, name in (("11", "1 process, 1 thread"), ("12", "1 process, 2 threads"), ("21", "2 ranks x 1 thread")):
        r = g[k]["simulated_steps_per_second"]
        f.write(f"| {name} | {r/1e6:.1f} M | {r/base:.2f}x |\n")
    same = all(json.load(open(f"{work}/g{k}-{r}.json"))["objective"] == g["11"]["objective"]
               for k in ("11", "12", "21") for r in (1, 2, 3))
    f.write(f"\nThe nine gain sets are {'identical' if same else 'NOT identical'} in their objective.\n")
    # Projection (docs/cluster.md): one rank per core at this machine's
    # per-core rate, dealt as cluster/cluster.cc deals (pieces of a half of the
    # rest's share per rank, at least a lane group of 8, handed to a rank as
    # it frees up). Rank 0 sends the first pieces one after another; every
    # piece a rank other than 0 runs then costs the round trip measured here
    # plus its bytes at a link rate of 1 GB/s.
    import heapq
    rate = steps / t11
    alpha = t["exchange_seconds_median"]
    member_bytes = t["ensemble_bytes"] / 256
    result_bytes = t["reply_bytes_per_member"]
    link = 1e9
    def project_by_speed(m, s_, n):
        # Every rank timed and alike: one piece each of its share, in whole
        # lane groups; rank 0 runs the rest.
        minp = max(1, min(8, -(-m // n)))
        left, end_all, pieces = m, 0.0, 0
        for r in range(1, n):
            if left <= 0:
                break
            p = min(left, max(minp, -(-left // (n - r + 1))))
            if p > 8:
                p = min(left, max(minp, (p + 4) // 8 * 8))
            left -= p
            pieces += 1
            end_all = max(end_all, r * alpha + p * s_ / rate + alpha + p * result_bytes / link)
        return max(end_all, left * s_ / rate), pieces
    def project(m, s_, n, sent_once):
        minp = max(1, min(8, -(-m // n)))
        heap = [(0.0, 0)] + [(r * alpha, r) for r in range(1, n)]
        heapq.heapify(heap)
        left, end_all, pieces = m, 0.0, 0
        while left > 0:
            free, r = heapq.heappop(heap)
            p = max(minp, -(-left // (2 * n)))
            if p > 8:
                p = -(-p // 8) * 8
            p = min(p, left)
            left -= p
            end = free + p * s_ / rate
            if r:
                end += alpha + p * (result_bytes + (0 if sent_once else member_bytes)) / link
                pieces += 1
            end_all = max(end_all, end)
            heapq.heappush(heap, (end, r))
        return end_all, pieces
    f.write(f"\n## Projection to 8-512 ranks\n\nOne rank per core at {rate/1e6:.1f} M member-steps/s (the 1-thread "
            "validate above), the members dealt as asmc deals them: once every rank is timed, one piece per rank "
            "by speed (here all alike); before, pieces of half the rest's share per rank, at "
            "least one lane group of 8, each handed to a rank as it frees up. Rank 0 sends the first pieces one "
            f"after another; every piece another rank runs costs one exchange ({alpha*1e6:.0f} us, the tuning round "
            f"trip above) plus {result_bytes:.0f} bytes of results per member (and {member_bytes:.0f} bytes per member "
            "sent, when the members are over 4 MB or met for the first time, and travel with their pieces) at 1 GB/s. T1 is one core; "
            "'ideal' is T1 / ranks.\n\n")
    jobs = [("tune: 256 members x 300 s at 1 kHz, per evaluation once every rank is timed and holds the members "
             "(one piece per rank, by speed)", 256, 300000, None),
            ("tune, its first evaluation (guided pieces, the members sent with them)", 256, 300000, False),
            ("validate: 10^6 members x 30 s at 1 kHz (guided pieces)", 10**6, 30000, False)]
    for name, m, s_, sent_once in jobs:
        t1 = m * s_ / rate
        f.write(f"{name} (T1 = {t1:.4g} s):\n\n| ranks | time | ideal | pieces to other ranks | efficiency |\n"
                "|---|---|---|---|---|\n")
        for n in (8, 16, 32, 64, 128, 256, 512):
            tt, pieces = project_by_speed(m, s_, n) if sent_once is None else project(m, s_, n, sent_once)
            f.write(f"| {n} | {tt:.4g} s | {t1/n:.4g} s | {pieces} | {t1/(n*tt)*100:.0f} % |\n")
        f.write("\n")
print(open(out).read())
PY
