#!/usr/bin/env bash
# Install and start a single-node SLURM (slurmctld + slurmd on localhost, munge auth) for the
# workflow's SLURM test. Idempotent: re-running it leaves a running cluster alone. Needs root.
# Without systemd: the daemons are started directly (no init system is assumed).
#
#   bash .ci/slurm-setup.sh          # install if needed, write config, start, print sinfo
#   bash .ci/slurm-setup.sh stop     # stop the daemons this script started
#
# No accounting database: AccountingStorageType=accounting_storage/none. Then `sacct` cannot
# answer, so the Snakemake SLURM executor must use `squeue` for job status
# (--slurm-status-command squeue), which is reliable only while finished jobs stay in
# slurmctld's memory: MinJobAge (600 s here) must exceed 3 x the plugin's
# --slurm-init-seconds-before-status-checks, or the plugin falls back to sacct.
set -euo pipefail

conf_dir=/etc/slurm
conf="$conf_dir/slurm.conf"
log_dir=/var/log/slurm
run_dir=/run/slurm
cpus="${VPPDIC_SLURM_CPUS:-$(nproc)}"
# Leave some memory for the controller and the OS: 80% of the machine, in MB.
mem_mb="${VPPDIC_SLURM_MEM_MB:-$(awk '/MemTotal/ {printf "%d", $2 / 1024 * 0.8}' /proc/meminfo)}"

log() { echo "slurm-setup: $*" >&2; }

if [ "$(id -u)" -ne 0 ]; then
  log "must run as root (SlurmUser=root, slurmd as root)"
  exit 2
fi

stop_all() {
  for name in slurmd slurmctld; do
    pidfile="$run_dir/$name.pid"
    if [ -s "$pidfile" ] && kill -0 "$(cat "$pidfile")" 2>/dev/null; then
      kill "$(cat "$pidfile")" && log "stopped $name"
    fi
  done
}

if [ "${1:-start}" = "stop" ]; then
  stop_all
  exit 0
fi

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  if ! command -v apt-get >/dev/null; then
    log "slurmctld/munged missing and no apt-get to install them"
    exit 3
  fi
  log "installing slurm-wlm and munge (apt-get)"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q >/dev/null
  apt-get install -y -q slurm-wlm munge >/dev/null
fi

# --- munge: a key, then the daemon as the munge user --------------------------------------
if [ ! -s /etc/munge/munge.key ]; then
  if command -v mungekey >/dev/null; then
    mungekey --create --keyfile=/etc/munge/munge.key
  else
    dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key 2>/dev/null
  fi
  chown munge:munge /etc/munge/munge.key
  chmod 400 /etc/munge/munge.key
fi
mkdir -p /run/munge /var/log/munge /var/lib/munge
chown munge:munge /run/munge /var/log/munge /var/lib/munge
chmod 755 /run/munge
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
  log "starting munged"
  runuser -u munge -- /usr/sbin/munged
  for _ in $(seq 50); do munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break; sleep 0.1; done
fi
munge -n | unmunge >/dev/null || { log "munge does not work"; exit 4; }

# --- slurm.conf ------------------------------------------------------------------------------
mkdir -p "$conf_dir" "$log_dir" "$run_dir" /var/spool/slurmctld /var/spool/slurmd
new_conf=$(mktemp)
cat >"$new_conf" <<EOF
# Written by .ci/slurm-setup.sh: single-node test cluster on localhost, no accounting.
ClusterName=vppdic-local
SlurmctldHost=localhost
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
SchedulerType=sched/backfill
ReturnToService=2
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldPidFile=$run_dir/slurmctld.pid
SlurmdPidFile=$run_dir/slurmd.pid
SlurmctldLogFile=$log_dir/slurmctld.log
SlurmdLogFile=$log_dir/slurmd.log
SlurmctldPort=6817
SlurmdPort=6818
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
# Finished jobs stay visible to squeue for 10 min (the executor's status source here).
MinJobAge=600
KillWait=5
InactiveLimit=0
SlurmctldTimeout=30
SlurmdTimeout=60
MaxArraySize=10001
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
changed=0
if ! cmp -s "$new_conf" "$conf"; then
  install -m 644 "$new_conf" "$conf"
  changed=1
fi
rm -f "$new_conf"
# No cgroup.conf: slurmd autodetects the cgroup version (proctrack/task plugins do not use it).

running() { [ -s "$run_dir/$1.pid" ] && kill -0 "$(cat "$run_dir/$1.pid")" 2>/dev/null; }

if [ "$changed" = 1 ]; then
  stop_all
  sleep 1
fi
if ! running slurmctld; then
  log "starting slurmctld"
  slurmctld -i   # -i: ignore state files from an earlier configuration
fi
if ! running slurmd; then
  log "starting slurmd"
  slurmd -N localhost
fi

for _ in $(seq 60); do
  state=$(sinfo -h -N -o '%t' 2>/dev/null | head -n1 || true)
  case "$state" in idle|mix|alloc) break ;; esac
  sleep 0.5
done
if ! sinfo -h -N -o '%t' 2>/dev/null | grep -qE 'idle|mix|alloc'; then
  # A node left DOWN by an earlier run (e.g. unexpected reboot) is resumed once.
  scontrol update nodename=localhost state=resume 2>/dev/null || true
  sleep 1
fi
sinfo
sinfo -h -N -o '%t' | grep -qE 'idle|mix|alloc' || { log "node not usable; see $log_dir"; exit 5; }
