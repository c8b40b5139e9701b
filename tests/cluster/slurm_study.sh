#!/usr/bin/env bash
# Usage: slurm_study.sh TUBEWALK STUDY.yaml WORKDIR
# Starts a one-node Slurm cluster as root on loopback (own munge key and socket, own ports,
# state/spool/pid/log files under WORKDIR), runs `tubewalk study STUDY --quick --slurm 4
# --slurm-wait` (a 4-task sbatch --array=0-3 plus a dependent merge job), compares the merged
# outputs byte for byte with an unsharded run and stops every daemon by its pid file, also on
# failure. Exit 77 (ctest: skipped) when not root or Slurm/munge are not installed.
set -u
tw="$1"; study="$2"; work="$3"
if [ "$(id -u)" != 0 ]; then echo "skipped: the Slurm test starts daemons and needs root"; exit 77; fi
for b in munged slurmctld slurmd sbatch sinfo; do
  if ! command -v "$b" >/dev/null 2>&1 && [ ! -x "/usr/sbin/$b" ]; then echo "skipped: $b not installed"; exit 77; fi
done
export PATH="$PATH:/usr/sbin"
rm -rf "$work"; mkdir -p "$work"
work="$(cd "$work" && pwd)"
chmod 755 "$work"
host="$(hostname -s)"
mkdir -p "$work/munge" "$work/munge-run" "$work/state" "$work/spool" "$work/log" "$work/run"
chmod 700 "$work/munge"
chmod 755 "$work/munge-run"

cleanup() {
  # Jobs of this cluster first (their processes would outlive slurmd), then the daemons.
  if [ -s "$work/run/slurmctld.pid" ]; then scancel --full --quiet -u root 2>/dev/null || true; sleep 1; fi
  for p in "$work/run/slurmd.pid" "$work/run/slurmctld.pid" "$work/munge-run/munged.pid"; do
    if [ -s "$p" ]; then
      pid="$(cat "$p")"
      kill "$pid" 2>/dev/null || true
      for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
      kill -9 "$pid" 2>/dev/null || true
    fi
  done
}
trap cleanup EXIT

fail() { echo "FAILED: $*"; for f in "$work"/log/*.log "$work"/out/slurm/*.log; do [ -f "$f" ] && { echo "---- $f"; tail -30 "$f"; }; done; exit 1; }

# munge: own key and socket (the system's munged, if any, is left alone).
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$work/munge/munge.key"
munged -f --force --key-file="$work/munge/munge.key" --socket="$work/munge-run/munge.socket" \
  --pid-file="$work/munge-run/munged.pid" --log-file="$work/log/munged.log" --seed-file="$work/munge/munge.seed" \
  || fail "munged did not start"
for _ in $(seq 50); do [ -S "$work/munge-run/munge.socket" ] && break; sleep 0.1; done

# Ports from the pid so that two runs on one machine do not collide.
base=$((20000 + ($$ % 2000) * 2))
cat >"$work/slurm.conf" <<CONF
ClusterName=tubewalktest
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$base
SlurmdPort=$((base + 1))
AuthType=auth/munge
AuthInfo=socket=$work/munge-run/munge.socket
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/run/slurmctld.pid
SlurmdPidFile=$work/run/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
SlurmctldTimeout=30
SlurmdTimeout=30
MinJobAge=300
NodeName=$host NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$work/slurm.conf"
slurmctld -f "$SLURM_CONF" || fail "slurmctld did not start"
for _ in $(seq 100); do [ -s "$work/run/slurmctld.pid" ] && break; sleep 0.1; done
slurmd -f "$SLURM_CONF" || fail "slurmd did not start"
state=""
for _ in $(seq 120); do
  state="$(sinfo -h -o %T 2>/dev/null | head -1)"
  [ "$state" = idle ] && break
  sleep 0.5
done
[ "$state" = idle ] || fail "the node did not become idle (state '$state')"

# The study through Slurm (4 array tasks + the merge job), then the same study in one run.
timeout 600 "$tw" study "$study" --quick --out "$work/out" --slurm 4 --slurm-wait >"$work/submit.txt" 2>&1 \
  || { cat "$work/submit.txt"; fail "tubewalk study --slurm 4 --slurm-wait"; }
cat "$work/submit.txt"
grep -q "^#SBATCH --array=0-3$" "$work/out/slurm/shards.sbatch" || fail "the array script has no --array=0-3"
for i in 0 1 2 3; do
  [ -s "$work/out/shards/shard-$i/study_shard.json" ] || fail "array task $i wrote no shard"
done
"$tw" study "$study" --quick --quiet --out "$work/whole" >/dev/null || fail "unsharded study"
for f in study.csv study.md study.png study.gp study_plot.dat; do
  cmp "$work/whole/$f" "$work/out/$f" || fail "$f of the Slurm run differs from the unsharded run"
done
echo "slurm: 4-task array + merge job on a one-node cluster; outputs identical to one run"
exit 0
