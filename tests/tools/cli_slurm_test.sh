#!/usr/bin/env bash
# A real Slurm cluster on this machine: munged, slurmctld and slurmd started as root without systemd (keys,
# sockets, configuration, state and logs under a temporary folder), a procedural town planned as 3 shards and
# submitted by `sio-mapper plan --submit` (a job array and a merge job depending on it). One array task fails once
# midway (SIO_TEST_STOP_AFTER_BATCHES with SIO_TEST_STOP_ONCE: the first task to write a batch stops after it),
# requeues itself (shard.sh: scontrol requeue, SLURM_RESTART_COUNT) and resumes its batches; the merge's map
# equals a single run's byte for byte. A second plan without retries: the shard that fails is named by the merge. Daemons that do not start are a failure, with their logs printed; only a
# run without root exits 77 (a skip). The daemons are stopped on exit.
bin=$1
source "$(dirname "$0")/cli_lib.sh"
if [[ $(id -u) -ne 0 ]]; then echo "skip: the one-node cluster runs slurmd as root"; exit 77; fi
for t in munged slurmctld slurmd sbatch scontrol squeue sinfo; do
  command -v "$t" > /dev/null || { echo "FAIL $t is not installed (tools/setup-debian.sh installs munge and slurm-wlm)"; exit 1; }
done
c=$tmp/cluster
mkdir -p "$c/key" "$c/munge" "$c/state" "$c/spool" "$c/log"
chmod 755 "$tmp" "$c" "$c/munge"  # munged wants its socket's folders open to all, its key file private
chmod 700 "$c/key"
dd if=/dev/urandom of="$c/key/munge.key" bs=1024 count=1 status=none && chmod 400 "$c/key/munge.key"
stop_cluster() {
  local f pid
  for f in slurmd slurmctld munged; do
    pid=$(cat "$c/$f.pid" 2>/dev/null) || continue
    kill "$pid" 2>/dev/null
    for _ in $(seq 1 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null
  done
  cleanup
}
trap stop_cluster EXIT
show_logs() {
  local f
  for f in "$c"/log/* "$tmp"/plan*/logs/*; do [[ -f $f ]] && { echo "----- $f"; tail -n 40 "$f"; }; done
}
die() { echo "FAIL $*"; show_logs; exit 1; }

munged --key-file="$c/key/munge.key" --socket="$c/munge/socket" --pid-file="$c/munged.pid" \
  --log-file="$c/log/munged.log" --seed-file="$c/munge/seed" || die "munged did not start"
port=$((20000 + ($$ % 4000) * 2))  # two ports of our own, so a cluster left by another run is not reached
mem=$(slurmd -C | sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p')
cat > "$c/slurm.conf" <<CONF
ClusterName=siotest
SlurmctldHost=localhost
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$c/munge/socket
CredType=cred/munge
StateSaveLocation=$c/state
SlurmdSpoolDir=$c/spool
SlurmctldPidFile=$c/slurmctld.pid
SlurmdPidFile=$c/slurmd.pid
SlurmctldLogFile=$c/log/slurmctld.log
SlurmdLogFile=$c/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MinJobAge=600
KillWait=5
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$(nproc) RealMemory=${mem:-1000} State=UNKNOWN
PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$c/slurm.conf
slurmctld -i || die "slurmctld did not start"
slurmd -N localhost || die "slurmd did not start"
for _ in $(seq 1 60); do
  [[ $(sinfo -h -o %T 2>/dev/null) == idle ]] && break
  sleep 0.5
done
[[ $(sinfo -h -o %T 2>/dev/null) == idle ]] || die "the node did not come up: sinfo says '$(sinfo -h 2>&1)'"
echo "ok   cluster up: $(sinfo -h)"

"$bin" demo --oracle --out "$tmp/demo" > /dev/null 2>&1 || die "demo --oracle"
w=$tmp/demo/world
args=(--oracle --osm "$w/roads.osm" --imagery "$w/imagery.tif" --ground-truth "$w/map.geojson")
"$bin" run "${args[@]}" --out "$tmp/full" > /dev/null 2>&1; check "whole run" test $? -eq 0

p=$tmp/plan
out=$(SIO_TEST_STOP_AFTER_BATCHES=1 SIO_TEST_STOP_ONCE=$tmp/stopped-once "$bin" plan "${args[@]}" --shards 3 \
  --partition test --time 20 --cpus-per-task 1 --throttle 3 --out "$p" --submit 2>&1); rc=$?
echo "$out"
check "plan --submit exit 0" test $rc -eq 0 || die "plan --submit"
array=$(sed -n 's/^submitted: array job \([0-9]*\) .*/\1/p' <<<"$out")
merge=$(sed -n 's/.*merge job \([0-9]*\) .*/\1/p' <<<"$out")
check "job ids printed (array $array, merge $merge)" test -n "$array" -a -n "$merge" || die "no job ids"

# wait_job <job id>: until it has ended; prints its final state. A requeued task waits out Slurm's requeue delay
# (about 2 minutes, not configurable); the test starts it at once, as an operator would with scontrol update.
wait_job() {
  local state=
  for _ in $(seq 1 600); do
    state=$(scontrol -o show job "$1" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p')
    [[ $state == COMPLETED || $state == FAILED || $state == CANCELLED || $state == TIMEOUT ]] && break
    scontrol -o show job "$array" 2>/dev/null | grep 'JobState=PENDING' | grep 'Restarts=[1-9]' |
      sed -n 's/^JobId=\([0-9]*\) .*/\1/p' | while read -r id; do scontrol update JobId="$id" StartTime=now; done
    sleep 0.5
  done
  echo "$state"
}
state=$(wait_job "$merge")
check "merge job completed (state $state)" test "$state" == COMPLETED || die "merge job"
check "one task failed once" test -e "$tmp/stopped-once"
restarts=$(scontrol -o show job "$array" | grep -o 'Restarts=[0-9]*' | sort | uniq -c | tr -s ' ' | paste -sd,)
check "exactly one task requeued ($restarts)" test "$(scontrol -o show job "$array" | grep -c 'Restarts=1 ')" -eq 1
requeued=$(grep -l "requeued (retry 1 of 2)" "$p"/logs/shard-*.log)
check "the requeued task says so ($requeued)" test "$(echo "$requeued" | grep -c .)" -eq 1
check "the requeued task ran again" grep -q "attempt 2 on" $requeued
check "the requeued shard resumed its batches" grep -q "resuming: 1 of" $requeued
check "every shard finished" test "$(ls "$p/done" | wc -l)" -eq 3
check "merged GeoJSON equals the whole run's" cmp "$tmp/full/map.geojson" "$p/merged/map.geojson"
check "merged Lanelet2 equals the whole run's" cmp "$tmp/full/map.osm" "$p/merged/map.osm"

# A shard that fails for good (no retries left) is named by the merge, which runs anyway (afterany).
p=$tmp/plan-fail
out=$(SIO_TEST_STOP_AFTER_BATCHES=1 SIO_TEST_STOP_ONCE=$tmp/stopped-again "$bin" plan "${args[@]}" --shards 3 \
  --retries 0 --out "$p" --submit 2>&1); rc=$?
check "second plan --submit exit 0" test $rc -eq 0 || die "plan --submit ($out)"
array=$(sed -n 's/^submitted: array job \([0-9]*\) .*/\1/p' <<<"$out")
merge=$(sed -n 's/.*merge job \([0-9]*\) .*/\1/p' <<<"$out")
state=$(wait_job "$merge")
check "merge after a failed shard: job failed (state $state)" test "$state" == FAILED
failed=$(grep -l "sio-mapper run exited 130" "$p"/logs/shard-*.log | sed -n 's/.*shard-\([0-9]*\)\.log/\1/p')
check "one shard failed for good (shard $failed)" test "$(echo "$failed" | grep -c .)" -eq 1
check "no task requeued without retries" test "$(scontrol -o show job "$array" | grep -c 'Restarts=0 ')" -eq 3
check "the merge names shard $failed/3" grep -q "shard $failed/3 has not finished" "$p/logs/merge.log"
if ((fail == 0)); then echo "all slurm cases ok"; else show_logs; fi
exit $fail
