#!/usr/bin/env bash
# make test-slurm: a one-node Slurm cluster on this machine, from Debian's packages, in a
# temporary folder; a class of 12 graded as an array job of 4 shards (grade.sh, the recipe of
# docs/INSTRUCTORS.md), joined with grade-merge and compared byte for byte with one unsharded run.
# The daemons are stopped and the folder removed at the end, also on failure (the trap).
# Needs root (the daemons, and SlurmUser=root); uses $COURSE_KIN_BIN (default .venv/bin).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BIN=${COURSE_KIN_BIN:-$ROOT/.venv/bin}
HERE=$ROOT/tests/slurm

if [ "$(id -u)" -ne 0 ]; then
    echo "test-slurm: needs root (munged, slurmctld and slurmd are started here)" >&2; exit 2
fi
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null \
        || ! command -v sbatch >/dev/null || ! command -v munged >/dev/null; then
    echo "test-slurm: installing Debian's slurm-wlm and munge"
    apt-get update -q
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends slurm-wlm munge
fi

W=$(mktemp -d /tmp/course-kin-slurm.XXXXXX)
PIDS=()
cleanup() {
    local status=$?
    if [ "${#PIDS[@]}" -gt 0 ]; then   # jobs still queued or running (a failure): cancelled
        squeue -h -o %A 2>/dev/null | xargs -r scancel 2>/dev/null || true
    fi
    for pid in "${PIDS[@]}"; do kill "$pid" 2>/dev/null || true; done
    [ -f "$W/munge/munged.pid" ] && kill "$(cat "$W/munge/munged.pid")" 2>/dev/null || true
    for pid in "${PIDS[@]}"; do
        for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    done
    if [ "$status" -ne 0 ]; then
        for log in "$W"/*.log "$W"/munge/*.log "$W"/run/grade-*.log; do
            [ -f "$log" ] && { echo "--- $log"; tail -n 20 "$log"; }
        done
    fi
    rm -rf "$W"
    exit "$status"
}
trap cleanup EXIT
trap 'exit 130' INT TERM
chmod 755 "$W"

# munge: a fresh key, its own socket, run as the munge user (munged refuses to run as root).
# The key's folder is the munge user's alone; the socket's must be open to every client.
mkdir -m 700 "$W/munge"
mkdir -m 755 "$W/socket"
dd if=/dev/urandom of="$W/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$W/munge/munge.key"
chown -R munge: "$W/munge" "$W/socket"
SOCKET=$W/socket/munge.socket
runuser -u munge -- munged --key-file="$W/munge/munge.key" --socket="$SOCKET" \
    --pid-file="$W/munge/munged.pid" --log-file="$W/munge/munged.log" \
    --seed-file="$W/munge/munged.seed"

# Slurm: one node (this machine, all its CPUs), one partition; free ports on the loopback.
HOST=$(hostname)
read -r CTLD_PORT SLURMD_PORT < <("$BIN/python" - <<'PY'
import socket
socks = [socket.socket() for _ in range(2)]
for s in socks:
    s.bind(("127.0.0.1", 0))
print(*(s.getsockname()[1] for s in socks))
PY
)
mkdir "$W/state" "$W/spool" "$W/run"
export SLURM_CONF=$W/slurm.conf
cat > "$SLURM_CONF" <<CONF
ClusterName=coursekin
SlurmctldHost=$HOST(127.0.0.1)
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$SOCKET
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
ReturnToService=2
StateSaveLocation=$W/state
SlurmdSpoolDir=$W/spool
SlurmctldPidFile=$W/slurmctld.pid
SlurmdPidFile=$W/slurmd.pid
SlurmctldLogFile=$W/slurmctld.log
SlurmdLogFile=$W/slurmd.log
NodeName=$HOST NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=grade Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
CONF
slurmctld -D -i -f "$SLURM_CONF" > "$W/slurmctld.out" 2>&1 &
PIDS+=($!)
slurmd -D -f "$SLURM_CONF" > "$W/slurmd.out" 2>&1 &
PIDS+=($!)
for _ in $(seq 60); do
    sinfo -h -N -o '%T' 2>/dev/null | grep -qE '^(idle|mixed|allocated)' && break
    sleep 1
done
sinfo -N -o '%N %T %c' | sed 's/^/test-slurm: /'
sinfo -h -N -o '%T' | grep -qE '^idle' || { echo "test-slurm: the node did not come up" >&2; exit 1; }

# The class and its roster, graded as 4 shards by the array job, then joined.
cd "$W/run"
"$BIN/python" "$HERE/make_class.py" .
"$BIN/course-kin" roster names.txt --secret-file secret --students-dir class -o roster.csv
cp "$HERE/grade.sh" .
COURSE_KIN=$BIN/course-kin sbatch --wait --array=0-3 -o grade-%a.log grade.sh
"$BIN/course-kin" grade-merge grades-*.csv --out merged-grades.csv --gradebook merged-book.csv
# The same class in one run, for the comparison.
"$BIN/course-kin" grade class/* --roster roster.csv --out single-grades.csv \
    --gradebook single-book.csv
"$BIN/python" "$HERE/check.py" .
