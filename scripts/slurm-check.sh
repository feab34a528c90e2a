#!/usr/bin/env bash
# The cluster recipe of docs/database.md ("Batches and clusters") run for real: a single-node
# Slurm (Debian's slurm-wlm and munge: slurmctld and slurmd on this machine) runs the documented
# job array over a synthetic survey, the shards are merged, and the merged database is checked
# against the same recordings measured by one process. Run by hand as root (not in CI):
#
#   scripts/slurm-check.sh [OUT_DIR] [SHARDS]
#
# Default OUT_DIR: build/slurm-check; SHARDS: 3. Takes about 2 minutes on 2 cores. The Slurm
# daemons it starts are stopped when it ends.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [ "$(id -u)" -ne 0 ]; then
  echo "slurm-check: error: run as root (it starts slurmctld, slurmd and munged)" >&2
  exit 1
fi
"$root/scripts/setup.sh" --slurm
FORSENSE3D_TARGETS=forsense3d_cli "$root/scripts/build.sh" >/dev/null
build="${FORSENSE3D_BUILD_DIR:-$root/build}"
cli="$build/tools/forsense3d"
out="$(mkdir -p "${1:-$build/slurm-check}" && cd "${1:-$build/slurm-check}" && pwd)"
shards="${2:-3}"
rm -rf "$out/survey" "$out"/shard-*.db "$out"/merged.db "$out"/one.db "$out/slurm"
mkdir -p "$out/slurm/state" "$out/slurm/spool" "$out/slurm/log"

echo "slurm-check: a survey of 9 synthetic recordings"
"$cli" synth --suite --count 9 --frames 2 --seed 31 --out "$out/survey" --overwrite >/dev/null

# One node, this machine: its name and cores, root as the Slurm user, no cgroups.
host="$(hostname -s)"
cpus="$(nproc)"
conf="$out/slurm/slurm.conf"
cat >"$conf" <<CONF
ClusterName=forsense3d-check
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$out/slurm/state
SlurmdSpoolDir=$out/slurm/spool
SlurmctldPidFile=$out/slurm/slurmctld.pid
SlurmdPidFile=$out/slurm/slurmd.pid
SlurmctldLogFile=$out/slurm/log/slurmctld.log
SlurmdLogFile=$out/slurm/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=check Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$conf"

stop() {
  [ -f "$out/slurm/slurmd.pid" ] && kill "$(cat "$out/slurm/slurmd.pid")" 2>/dev/null || true
  [ -f "$out/slurm/slurmctld.pid" ] && kill "$(cat "$out/slurm/slurmctld.pid")" 2>/dev/null || true
  [ -n "${munged_started:-}" ] && pkill -x munged 2>/dev/null || true
}
trap stop EXIT

if ! pgrep -x munged >/dev/null; then
  [ -s /etc/munge/munge.key ] || mungekey --create --force >/dev/null 2>&1 ||
    /usr/sbin/create-munge-key -f >/dev/null
  chown -R munge:munge /etc/munge /var/lib/munge /var/log/munge 2>/dev/null || true
  mkdir -p /run/munge && chown munge:munge /run/munge
  runuser -u munge -- /usr/sbin/munged
  munged_started=1
fi
slurmctld -f "$conf"
slurmd -f "$conf"
for _ in $(seq 60); do
  if sinfo -h -o '%T' 2>/dev/null | grep -q '^idle'; then break; fi
  sleep 1
done
sinfo -h -o '%T' | grep -q '^idle' || {
  echo "slurm-check: error: the node did not come up (see $out/slurm/log)" >&2
  exit 1
}
echo "slurm-check: Slurm $(sinfo -V | awk '{print $2}') up: node $host, $cpus CPUs"

# The documented job array, on this survey.
job="$out/slurm/job.sh"
cat >"$job" <<JOB
#!/bin/bash
#SBATCH --array=0-$((shards - 1))
#SBATCH --cpus-per-task=1
#SBATCH --output=$out/slurm/log/task-%a.out
"$cli" measure "$out"/survey/suite-* --jobs 1 --quiet \\
  --shard \$SLURM_ARRAY_TASK_ID/\$SLURM_ARRAY_TASK_COUNT --db "$out/shard-\$SLURM_ARRAY_TASK_ID.db"
JOB
start=$(date +%s)
sbatch --wait --parsable "$job" >"$out/slurm/job.id"
echo "slurm-check: job array $(cat "$out/slurm/job.id") of $shards tasks done in $(( $(date +%s) - start )) s"
sacct_state=$(for i in $(seq 0 $((shards - 1))); do [ -s "$out/shard-$i.db" ] && echo ok; done | wc -l)
echo "slurm-check: $sacct_state of $shards shard databases written"

"$cli" db merge "$out/merged.db" "$out"/shard-*.db
"$cli" db info "$out/merged.db" | head -3
"$cli" measure "$out"/survey/suite-* --jobs 1 --quiet --db "$out/one.db" >/dev/null

# Every table's rows, but timings and row ids, the same in both.
/usr/bin/python3 - "$out/merged.db" "$out/one.db" <<'PY'
import sqlite3, sys

def tables(path):
    db = sqlite3.connect(path)
    names = [r[0] for r in db.execute("select name from sqlite_master where type='table'")]
    out = {}
    for name in sorted(names):
        if name == "meta":
            continue
        cols = [r[1] for r in db.execute(f'pragma table_info("{name}")')]
        keep = [c for c in cols if c not in ("id", "recording_id", "time_ms", "measured_at",
                                              "seconds", "frames_per_second")]
        rows = db.execute(f'select {", ".join(chr(34) + c + chr(34) for c in keep)} from "{name}"')
        out[name] = sorted(tuple("" if v is None else str(v) for v in r) for r in rows)
    return out

a, b = tables(sys.argv[1]), tables(sys.argv[2])
bad = [t for t in sorted(set(a) | set(b)) if a.get(t) != b.get(t)]
for t in sorted(a):
    print(f"slurm-check: {t}: {len(a[t])} rows merged, {len(b.get(t, []))} in one process",
          "(the same)" if t not in bad else "(DIFFER)")
if bad:
    sys.exit("slurm-check: FAILED: the merged database differs from the one-process run in " +
             ", ".join(bad))
print("slurm-check: the merged shards equal the one-process database")
PY
