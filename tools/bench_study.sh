#!/usr/bin/env bash
# The study runner's scaling benchmark: scenarios/studies/scaling.yaml (8 twins of the
# default campaign, 10 poses each) on 1 and 2 MPI ranks (one twin at a time per rank), and
# on 1 and 2 threads without MPI; prints twins per minute, the parallel efficiency of the
# second rank and the coordinator's time per twin (study.json "run"), and checks that every
# run gave the same records.
#   tools/bench_study.sh [BUILD_DIR] [OUT_DIR]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
out="${2:-$root/out/bench_study}"
tb="$build/tools/twinbench"
study="$root/scenarios/studies/scaling.yaml"
mpi_flags=(--oversubscribe)
[ "$(id -u)" -eq 0 ] && mpi_flags+=(--allow-run-as-root)
rm -rf "$out"
mkdir -p "$out"
# The model first, so that no run times its building.
"$tb" study "$study" --out "$out/warm" --threads 2 > /dev/null
run() {  # name, command...
  local name=$1
  shift
  "$@" --out "$out/$name" > "$out/$name.log" 2>&1
}
run threads1 "$tb" study "$study" --threads 1
run threads2 "$tb" study "$study" --threads 2
if command -v mpirun > /dev/null; then
  run mpi1 mpirun "${mpi_flags[@]}" -np 1 "$tb" study "$study"
  run mpi2 mpirun "${mpi_flags[@]}" -np 2 "$tb" study "$study"
fi
python3 - "$out" <<'PY'
import json, os, sys
out = sys.argv[1]
def run(name):
    p = os.path.join(out, name, "study.json")
    return json.load(open(p))["run"] if os.path.exists(p) else None
def records(name):
    rs = {}
    for line in open(os.path.join(out, name, "twins.jsonl")):
        j = json.loads(line); j.pop("timing"); rs[j["twin"]] = j
    return rs
names = [n for n in ("threads1", "threads2", "mpi1", "mpi2") if run(n)]
print("%-9s %6s %7s %9s %11s %16s" % ("run", "ranks", "threads", "wall s", "twins/min", "coordinator ms"))
for n in names:
    r = run(n)
    print("%-9s %6d %7d %9.1f %11.2f %16.3f" % (n, r["ranks"], r["threads_per_rank"], r["wall_s"],
                                              r["twins_per_minute"], r["coordinator_ms_per_twin"]))
for one, two in (("threads1", "threads2"), ("mpi1", "mpi2")):
    if one in names and two in names:
        e = run(two)["twins_per_minute"] / run(one)["twins_per_minute"] / 2
        print("%s -> %s: speed-up %.2f, parallel efficiency %.2f" % (one, two, 2 * e, e))
ref = records(names[0])
same = all(records(n) == ref for n in names[1:])
print("records identical across runs (timing aside):", "yes" if same else "NO")
sys.exit(0 if same else 1)
PY
