#!/usr/bin/env bash
# A real, single-node SLURM cluster on localhost, for the tests (tests/test_slurm.py) and for anyone
# who wants to try the workflow's SLURM profile (profiles/slurm) without a cluster.
#
#   scripts/local-slurm.sh start    # install slurm-wlm + munge if missing, configure, start, wait
#   scripts/local-slurm.sh status   # sinfo + squeue
#   scripts/local-slurm.sh stop     # stop exactly the daemons `start` started (by recorded PID)
#   scripts/local-slurm.sh env      # print the `export SLURM_CONF=...` line
#
# Needs root (it installs Debian packages and runs the daemons as root) and Debian's SLURM (tested
# with 22.05 on Debian 12). Works without systemd: munged, slurmctld and slurmd are started as plain
# daemons whose PIDs are recorded in the state directory.
#
# Everything lives in the state directory: the cluster's slurm.conf, its own munge key and munge
# socket (a system munged is left alone), spool, logs and PID files. Clients (sinfo, sbatch,
# snakemake) find the cluster through SLURM_CONF, which `start` prints:
#
#   export SLURM_CONF=/tmp/cpgmlp-slurm/slurm.conf
#
# One thing outside it: /etc/slurm/slurm.conf is made a symlink to that file (only if there is no
# /etc/slurm/slurm.conf yet; `stop` removes the symlink again). Snakemake's slurm-jobstep plugin
# runs each job's command through `srun` with every SLURM_* variable but the job's identity removed,
# SLURM_CONF included, so inside a job only the default path finds the config. An existing
# /etc/slurm/slurm.conf that is not ours makes `start` fail with a message (LOCAL_SLURM_ETC=0
# skips the symlink; then only jobs that do not call srun work).
#
# Environment:
#   LOCAL_SLURM_DIR       state directory (config, key, spool, logs, PID files) [/tmp/cpgmlp-slurm]
#   LOCAL_SLURM_PORT      slurmctld port; slurmd uses PORT+1 [6817]
#   LOCAL_SLURM_TIMEOUT   seconds to wait for each daemon and for the node to become idle [60]
#   LOCAL_SLURM_NO_INSTALL=1  never call apt-get (fail if SLURM is missing)
#   LOCAL_SLURM_ETC=0     do not symlink /etc/slurm/slurm.conf (see above)
set -euo pipefail

STATE=${LOCAL_SLURM_DIR:-/tmp/cpgmlp-slurm}
PORT=${LOCAL_SLURM_PORT:-6817}
TIMEOUT=${LOCAL_SLURM_TIMEOUT:-60}
CONF=$STATE/slurm.conf
ETC_CONF=/etc/slurm/slurm.conf
MUNGE_DIR=$STATE/munge
MUNGE_SOCKET=$MUNGE_DIR/munge.socket.2
PARTITION=debug
DAEMONS=(slurmd slurmctld munged) # stop order; start order is the reverse

log() { printf 'local-slurm: %s\n' "$*" >&2; }
die() { log "error: $*"; exit 1; }

pidfile() { echo "$STATE/$1.pid"; }

# The PID recorded for daemon $1 if that process is alive and still is daemon $1 (a recycled PID
# belonging to something else does not count); empty otherwise.
live_pid() {
    local name=$1 file pid comm
    file=$(pidfile "$name")
    [[ -s $file ]] || return 0
    pid=$(tr -dc '0-9' <"$file")
    [[ -n $pid && -r /proc/$pid/comm ]] || return 0
    comm=$(cat "/proc/$pid/comm" 2>/dev/null || true)
    [[ $comm == "$name" ]] && echo "$pid"
    return 0
}

alive() { [[ -n $(live_pid "$1") ]]; }

# Wait up to $TIMEOUT seconds for the command "$@" to succeed.
wait_for() {
    local what=$1 deadline=$((SECONDS + TIMEOUT))
    shift
    until "$@" >/dev/null 2>&1; do
        if ((SECONDS >= deadline)); then
            log "timed out after ${TIMEOUT}s waiting for $what"
            return 1
        fi
        sleep 0.5
    done
}

show_log() {
    local file=$STATE/log/$1.log
    if [[ -s $file ]]; then
        log "last lines of $file:"
        tail -n 20 "$file" >&2
    fi
}

install_packages() {
    local missing=()
    command -v munged >/dev/null || missing+=(munge)
    command -v slurmctld >/dev/null || missing+=(slurmctld)
    command -v slurmd >/dev/null || missing+=(slurmd)
    command -v sbatch >/dev/null || missing+=(slurm-client)
    ((${#missing[@]})) || return 0
    [[ ${LOCAL_SLURM_NO_INSTALL:-0} != 1 ]] || die "missing ${missing[*]} and LOCAL_SLURM_NO_INSTALL=1"
    command -v apt-get >/dev/null || die "missing ${missing[*]}; install Debian's slurm-wlm and munge"
    log "installing slurm-wlm and munge (missing: ${missing[*]})"
    # On a machine without systemd and without a policy-rc.d, the packages' init scripts would start
    # a system munged/slurmd; we run our own, so forbid service starts during the install only.
    local policy=/usr/sbin/policy-rc.d created_policy=0
    if [[ ! -e $policy ]]; then
        printf '#!/bin/sh\nexit 101\n' >"$policy" && chmod +x "$policy" && created_policy=1
    fi
    local rc=0
    {
        # `apt-get update` only if the package lists are absent (fresh containers).
        if ! apt-cache show slurm-wlm >/dev/null 2>&1; then apt-get update -q; fi
        DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends slurm-wlm munge
    } >&2 || rc=$?
    ((created_policy)) && rm -f "$policy"
    ((rc == 0)) || die "apt-get install slurm-wlm munge failed (rc=$rc)"
}

write_config() {
    mkdir -p "$STATE"/{ctld,spool,log} "$MUNGE_DIR"
    chmod 0755 "$MUNGE_DIR" # munge clients need x on the socket's folder
    # The node as slurmd sees it (CPUs, sockets, cores, threads, RealMemory); dropping UpTime.
    local node
    node=$(slurmd -C | grep '^NodeName=' | sed 's/ UpTime=.*//') || die "slurmd -C failed"
    [[ -n $node ]] || die "slurmd -C printed no NodeName line"
    local host
    host=$(hostname -s)
    node="NodeName=$host ${node#* }"
    local tmp=$CONF.tmp
    cat >"$tmp" <<EOF
# Written by scripts/local-slurm.sh: a single-node SLURM on $host (state: $STATE).
ClusterName=cpgmlp-local
SlurmctldHost=$host
SlurmctldPort=$PORT
SlurmdPort=$((PORT + 1))
# Everything runs as root; no slurm user needed.
SlurmUser=root
SlurmdUser=root
# Our own munged, socket and key (see below), not the system's.
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$MUNGE_SOCKET
StateSaveLocation=$STATE/ctld
SlurmdSpoolDir=$STATE/spool
SlurmctldPidFile=$(pidfile slurmctld)
SlurmdPidFile=$(pidfile slurmd)
SlurmctldLogFile=$STATE/log/slurmctld.log
SlurmdLogFile=$STATE/log/slurmd.log
MailProg=/bin/true
SlurmctldDebug=info
SlurmdDebug=info
# No cgroups (containers, gVisor, no systemd): track processes by parent PID, no task binding.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SwitchType=switch/none
# Cores and memory are consumable: jobs ask for cpus_per_task and mem_mb like on a real cluster.
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
# No slurmdbd: no accounting database (sacct cannot answer; Snakemake's slurm executor is told
# to poll with squeue, which needs finished jobs kept in slurmctld for a while: MinJobAge).
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/filetxt
JobCompLoc=$STATE/log/jobcomp.log
MinJobAge=600
# A node that was down comes back by itself when its slurmd registers again.
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=60
InactiveLimit=0
KillWait=5
Waittime=0
$node State=UNKNOWN
PartitionName=$PARTITION Nodes=$host Default=YES MaxTime=INFINITE State=UP OverSubscribe=NO
EOF
    mv "$tmp" "$CONF"
}

munge_key() {
    local key=$MUNGE_DIR/munge.key
    if [[ ! -s $key ]]; then
        log "creating munge key $key"
        if command -v mungekey >/dev/null; then
            mungekey --create --keyfile="$key"
        else
            dd if=/dev/urandom of="$key" bs=1 count=1024 status=none
        fi
    fi
    chmod 0600 "$key"
}

# /etc/slurm/slurm.conf -> $CONF, for srun inside jobs (see the top of this file).
link_etc_conf() {
    [[ ${LOCAL_SLURM_ETC:-1} != 0 ]] || return 0
    if [[ -L $ETC_CONF && $(readlink "$ETC_CONF") == "$CONF" ]]; then return 0; fi
    if [[ -e $ETC_CONF || -L $ETC_CONF ]]; then
        die "$ETC_CONF exists and is not ours; jobs started by Snakemake's slurm executor would read \
it (its jobstep plugin drops SLURM_CONF). Move it away, or set LOCAL_SLURM_ETC=0 to go on without"
    fi
    mkdir -p "$(dirname "$ETC_CONF")"
    ln -s "$CONF" "$ETC_CONF"
    log "linked $ETC_CONF -> $CONF"
}

unlink_etc_conf() {
    if [[ -L $ETC_CONF && $(readlink "$ETC_CONF") == "$CONF" ]]; then
        rm -f "$ETC_CONF"
        log "removed the symlink $ETC_CONF"
    fi
}

start_munged() {
    if [[ -n $(live_pid munged) ]]; then log "munged already running (pid $(live_pid munged))"; return; fi
    munge_key
    rm -f "$MUNGE_SOCKET" "$MUNGE_SOCKET.lock"
    # --force: munged refuses to run if a folder above its socket or key is writable by others;
    # the state dir may well sit in such a place.
    munged --force --socket="$MUNGE_SOCKET" --key-file="$MUNGE_DIR/munge.key" \
        --pid-file="$(pidfile munged)" --log-file="$STATE/log/munged.log" \
        --seed-file="$MUNGE_DIR/munged.seed" || { show_log munged; die "munged did not start"; }
    wait_for "munged" bash -c "munge -S '$MUNGE_SOCKET' -n | unmunge -S '$MUNGE_SOCKET'" \
        || { show_log munged; die "munged does not answer on $MUNGE_SOCKET"; }
    log "munged started (pid $(live_pid munged))"
}

start_slurmctld() {
    if [[ -n $(live_pid slurmctld) ]]; then log "slurmctld already running (pid $(live_pid slurmctld))"; return; fi
    slurmctld -f "$CONF" || { show_log slurmctld; die "slurmctld did not start"; }
    wait_for "slurmctld" scontrol ping || { show_log slurmctld; die "slurmctld does not answer"; }
    log "slurmctld started (pid $(live_pid slurmctld))"
}

start_slurmd() {
    if [[ -n $(live_pid slurmd) ]]; then log "slurmd already running (pid $(live_pid slurmd))"; return; fi
    slurmd -f "$CONF" || { show_log slurmd; die "slurmd did not start"; }
    wait_for "slurmd" alive slurmd || { show_log slurmd; die "slurmd did not stay up"; }
    log "slurmd started (pid $(live_pid slurmd))"
}

node_state() { sinfo -h -N -p "$PARTITION" -o '%t' 2>/dev/null | head -n 1; }
# Idle (or busy with jobs). A node left drained or down by an earlier run (slurmd killed, "Kill
# task failed") is put back in service once its slurmd responds (no '*' after the state).
node_idle() {
    local state
    state=$(node_state)
    if [[ $state =~ ^(drain|drng|down|fail)$ ]]; then
        scontrol update NodeName="$(hostname -s)" State=RESUME >/dev/null 2>&1 || true
        state=$(node_state)
    fi
    [[ $state =~ ^(idle|mix|alloc) ]]
}

cmd_start() {
    [[ $(id -u) == 0 ]] || die "run as root (installs packages, runs the SLURM daemons as root)"
    install_packages
    export SLURM_CONF=$CONF
    # Rewrite the config only while no slurmctld of ours runs (start twice = no change).
    [[ -n $(live_pid slurmctld) && -s $CONF ]] || write_config
    link_etc_conf
    start_munged
    start_slurmctld
    start_slurmd
    if ! wait_for "node $(hostname -s) to be idle in partition $PARTITION" node_idle; then
        show_log slurmd
        show_log slurmctld
        sinfo -N -l >&2 || true
        die "node state is '$(node_state)', not idle (see $STATE/log/)"
    fi
    log "up: $(sinfo -h -N -o '%N %t %c CPUs %m MB' | head -n 1)"
    echo "export SLURM_CONF=$CONF"
}

# Stop daemon $1 by its recorded PID: SIGTERM, then SIGKILL after 15 s.
stop_daemon() {
    local name=$1 pid
    pid=$(live_pid "$name")
    if [[ -z $pid ]]; then
        rm -f "$(pidfile "$name")"
        return 0
    fi
    kill -TERM "$pid" 2>/dev/null || true
    local deadline=$((SECONDS + 15))
    while kill -0 "$pid" 2>/dev/null && [[ $(cat "/proc/$pid/comm" 2>/dev/null) == "$name" ]]; do
        if ((SECONDS >= deadline)); then
            log "$name (pid $pid) ignored SIGTERM; sending SIGKILL"
            kill -KILL "$pid" 2>/dev/null || true
            sleep 0.5
            break
        fi
        sleep 0.2
    done
    rm -f "$(pidfile "$name")"
    log "stopped $name (pid $pid)"
}

# Job steps still running on the node: slurmstepd keeps a socket <node>_<job>.<step> in the spool.
job_steps() { find "$STATE/spool" -maxdepth 1 -type s -name '*_*.*' -printf '%f\n' 2>/dev/null; }

cmd_stop() {
    if [[ -s $CONF && -n $(live_pid slurmctld) ]]; then
        # Cancel what is still queued or running and wait for the job steps to end: with
        # proctrack/linuxproc a step whose slurmd is gone can leave its processes behind.
        SLURM_CONF=$CONF scancel --quiet --full --user="$(id -un)" 2>/dev/null || true
        local deadline=$((SECONDS + 30))
        while [[ -n $(SLURM_CONF=$CONF squeue -h -o %i 2>/dev/null)$(job_steps) ]]; do
            if ((SECONDS >= deadline)); then
                log "warning: after 30 s, jobs or steps are still there: $(job_steps | tr '\n' ' ')"
                break
            fi
            sleep 0.5
        done
    fi
    local name
    for name in "${DAEMONS[@]}"; do stop_daemon "$name"; done
    unlink_etc_conf
}

cmd_status() {
    local name pid running=0
    for name in munged slurmctld slurmd; do
        pid=$(live_pid "$name")
        if [[ -n $pid ]]; then echo "$name: running (pid $pid)"; running=1; else echo "$name: not running"; fi
    done
    ((running)) || return 3
    export SLURM_CONF=$CONF
    echo "SLURM_CONF=$CONF"
    sinfo -N -l || true
    squeue || true
}

case ${1:-} in
start) cmd_start ;;
stop) cmd_stop ;;
status) cmd_status ;;
env) echo "export SLURM_CONF=$CONF" ;;
*)
    echo "usage: $0 start|stop|status|env   (state: \$LOCAL_SLURM_DIR, default /tmp/cpgmlp-slurm)" >&2
    exit 2
    ;;
esac
