#!/usr/bin/env bash
# Starts a one-node Slurm cluster on localhost (Debian slurm-wlm + munge, daemons run directly, no
# systemd), submits the job-array script `csfa sweep --emit-slurm` writes for SPEC, waits for it, and
# checks that `csfa sweep collect` of its folder gives the same sweep.csv as the in-process sweep.
# Needs root (it installs packages and writes /etc/slurm, /etc/munge). Not part of CI. The daemons keep
# running afterwards (their pids are printed) so that a second run or further sbatch calls reuse them.
# Usage: sudo bash scripts/slurm_local.sh [SPEC] [WORK]   (defaults: a 4-case spec, /tmp/csfa_slurm)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
csfa="$(pwd)/${BUILD_DIR:-build}/bin/csfa"
work="${2:-/tmp/csfa_slurm}"
rm -rf "$work" && mkdir -p "$work"
spec="${1:-$work/spec.json}"
[ -n "${1:-}" ] || echo '{"pieces": ["flat_plate", "saddle"], "step": [7, 8], "online": [true]}' >"$spec"

for p in slurm-wlm munge; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" ||
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends slurm-wlm munge >&2
done

# munge: one key, the daemon in the background.
[ -s /etc/munge/munge.key ] || { mungekey --create --force 2>/dev/null || dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key 2>/dev/null; }
chown munge:munge /etc/munge/munge.key && chmod 400 /etc/munge/munge.key
mkdir -p /run/munge && chown munge:munge /run/munge
pgrep -x munged >/dev/null || runuser -u munge -- /usr/sbin/munged

host="$(hostname -s)"
cpus="$(nproc)"
mkdir -p /etc/slurm /var/spool/slurmctld /var/spool/slurmd /var/log/slurm
cat >/etc/slurm/slurm.conf <<CONF
ClusterName=csfa-local
SlurmctldHost=$host
SlurmUser=root
AuthType=auth/munge
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
pgrep -x slurmctld >/dev/null || /usr/sbin/slurmctld
pgrep -x slurmd >/dev/null || /usr/sbin/slurmd
for _ in $(seq 30); do sinfo -h -o %T 2>/dev/null | grep -qE "idle|mixed" && break; sleep 1; done
sinfo

"$csfa" sweep "$spec" --out "$work/local" --quiet
"$csfa" sweep "$spec" --out "$work/slurm" --emit-slurm "$work/sweep.sbatch"
sbatch --wait "$work/sweep.sbatch"
"$csfa" sweep collect "$work/slurm"
if cmp "$work/local/sweep.csv" "$work/slurm/sweep.csv"; then
  echo "slurm_local: the Slurm job array's sweep.csv equals the in-process one ($(($(wc -l <"$work/slurm/sweep.csv") - 1)) cases)"
else
  echo "slurm_local: sweep.csv differs" >&2
  exit 1
fi
echo "slurm_local: munged, slurmctld and slurmd keep running (pids $(pgrep -x munged) $(pgrep -x slurmctld) $(pgrep -x slurmd)); stop them with kill"
