#!/usr/bin/env bash
# One device call of the lab notebook: `[T=seconds] bash benchmarks/gpu_session.sh MODE [args]`,
# MODE env|train|stage|payoffbench|trainbench|start|watch. Installs the carried wheels (once per
# machine), then writes (appends) every log under $OUT as it goes; T bounds each mode so that
# several fit in one device call.
#
# start [PLAN]: runs benchmarks/gpu_job.sh PLAN detached (setsid: it outlives this call and runs until the
# machine goes back), then watches it. watch: waits up to T seconds for that job, copying its
# small files to $OUT/job.tgz every 30 s. Chain `watch` calls within the machine's idle limit (30 s) to
# keep it, and with it the job. Keep them short (T=240): a machine taken back for other work during
# a call returns nothing of that call (ninth session: a 9-minute watch and the 1v1 selection lost).
#
# .gl/ (carry it for gpu_job.sh's render probe): glvnd's libEGL.so.1, libOpenGL.so.0 and
# libGLdispatch.so.0 from this machine (cp -L /lib/x86_64-linux-gnu/{libEGL.so.1,libOpenGL.so.0,libGLdispatch.so.0} .gl/);
# the device image has the NVIDIA driver's libEGL_nvidia but no loader.
# .whl/ (carry it) holds ../shared/device/fetch-wheels.sh's wheels plus tensorboardX, which the
# device image lacks: python3 -m pip download --no-deps -d .whl tensorboardX==2.6.5
# Then `python3 benchmarks/slim_mujoco_wheel.py .whl/mujoco-*.whl` (once): the tracked tree (33 MiB
# on 2026-12-24) and the carried wheels must stay under 64 MiB a call, and the mujoco wheel's
# mujoco/experimental/ (its studio viewer, 15 of 25 MiB) is never imported here. With the slim
# .whl (21.5 MiB) and .gl (0.9 MiB) about 8.5 MiB is left: keep large files (policies) that no
# command reads out of benchmarks/results/.
set -uo pipefail
[ -d /tmp/site/mujoco ] || python3 -m pip install -q --no-index --no-deps --no-compile --no-cache-dir --target /tmp/site .whl/*.whl || exit 1
export PYTHONPATH=/tmp/site:$PWD PYTHONUNBUFFERED=1
nvidia-smi --query-gpu=name,memory.total --format=csv,noheader | tee "$OUT/gpu.txt"
B="python3 benchmarks/env_sps.py --steps 40 --repeats 2 --dm-control-steps 0 --json $OUT/env.jsonl"
collect() {  # the job's logs and every stage's small files, as one $OUT/job.tgz (the device
  # tool returns at most 8 files): logs, the GIF, curriculum.json, each stage's config, metrics,
  # TensorBoard events, selection, selected agent, final policy and payoffs run in a stage's
  # folder (vs_v1/, vs_shipped/; no checkpoints or snapshots)
  tar czf "$OUT/.job.tgz" --ignore-failed-read -C /tmp $(cd /tmp && ls job/*.log job/*.jsonl 2>/dev/null) job/video \
    $(cd /tmp && ls -d {cur,authors,v1,bf16}/curriculum.json {cur,authors,v1,bf16}/*/{config.json,layout.json,metrics.jsonl,sessions.jsonl,selection.json,selected.msgpack,final_policy.msgpack,tensorboard,vs_v1,vs_shipped} 2>/dev/null) \
    2>/dev/null
  mv "$OUT/.job.tgz" "$OUT/job.tgz"
  return 0
}
watch() {
  local t0=$SECONDS
  while [ ! -f /tmp/job/done ] && [ $((SECONDS - t0)) -lt "${T:-560}" ]; do
    sleep 10; [ $(((SECONDS - t0) % 30)) -lt 10 ] && collect
  done
  collect; tail -3 /tmp/job/steps.log; tail -2 /tmp/job/curriculum.log 2>/dev/null
}
case "$1" in
  start)
    # a finished job's done marker would end the watch at once (forty-second session)
    mkdir -p /tmp/job && rm -rf /tmp/job/repo /tmp/job/done && cp -r "$PWD" /tmp/job/repo
    shift
    setsid nohup bash "/tmp/job/repo/${JOB:-benchmarks/gpu_job.sh}" "$@" > /tmp/job/job.log 2>&1 < /dev/null &
    watch
    ;;
  watch)
    watch
    ;;
  env)
    $B --scenarios 2v2,1v1,1v0 --batch-sizes 4096,16384,65536 2>&1 | grep -v warp | tee "$OUT/env_default.log"
    python3 benchmarks/env_profile.py --scenario 2v2 --batch 16384 2>&1 | grep -v warp | tee "$OUT/profile.log"
    $B --scenarios 2v2,1v1 --batch-sizes 65536 --physics-timestep 0.00625 2>&1 | grep -v warp | tee "$OUT/env_dt00625.log"
    $B --scenarios 2v2 --batch-sizes 65536 --cone pyramidal 2>&1 | grep -v warp | tee "$OUT/env_pyramidal.log"
    $B --scenarios 2v2 --batch-sizes 65536 --set implicit_damping=true 2>&1 | grep -v warp | tee "$OUT/env_implicit.log"
    ;;
  train)
    shift
    timeout "${T:-540}" python3 -m mjx_soccer.train stage=1v0 run_dir=/tmp/run "$@" 2>&1 | grep -v warp | tee -a "$OUT/train.log"
    cp /tmp/run/metrics.jsonl /tmp/run/config.json "$OUT/" 2>/dev/null
    cp /tmp/run/final_policy.msgpack "$OUT/" 2>/dev/null
    ;;
  stage)
    # T=... bash benchmarks/gpu_session.sh stage 1v1 [key=value ...]: one curriculum stage and its
    # selection under /tmp/cur (earlier stages' results carried in runs/gpu/), results to $OUT.
    shift; st=$1; shift
    mkdir -p /tmp/cur && cp -r runs/gpu/. /tmp/cur/ 2>/dev/null
    timeout "${T:-540}" python3 -m mjx_soccer.curriculum root=/tmp/cur stages=$st "$@" 2>&1 | grep -v warp | tee -a "$OUT/curriculum.log"
    mkdir -p "$OUT/$st"
    for f in config.json metrics.jsonl selection.json selected.msgpack final_policy.msgpack; do
      cp /tmp/cur/$st/$f "$OUT/$st/" 2>/dev/null
    done
    cp /tmp/cur/curriculum.json "$OUT/" 2>/dev/null
    last=$(ls /tmp/cur/$st/snapshots/*.msgpack 2>/dev/null | tail -1)
    [ -n "$last" ] && cp "$last" "$OUT/$st/last_snapshot.msgpack"
    ;;
  payoffbench)
    # T=... bash benchmarks/gpu_session.sh payoffbench STAGE [args]: 16 of that stage's snapshots.
    shift; st=$1; shift
    timeout "${T:-300}" python3 benchmarks/payoff_sps.py --pool /tmp/cur/$st/snapshots "$@" 2>&1 | grep -v warp | tee -a "$OUT/payoff_sps.log"
    ;;
  trainbench)
    shift
    timeout "${T:-540}" python3 benchmarks/train_sps.py "$@" 2>&1 | grep -v warp | tee -a "$OUT/train_sps.log"
    ;;
esac
