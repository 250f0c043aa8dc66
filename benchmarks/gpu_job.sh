#!/usr/bin/env bash
# The lab notebook's long device job, run detached by `gpu_session.sh start` so that it outlives
# one device call (each at most 10 minutes): training throughput after the last change, then the
# curriculum stage by stage (1v0, its selection and a GIF through EGL; 1v1; 2v2 with HCT), then the
# payoff benchmark on the 1v0 pool. Everything lands in /tmp/job and /tmp/cur; `gpu_session.sh
# watch` copies the small files to $OUT. Stage sizes: benchmarks/RESULTS.md says why.
set -u
J=/tmp/job
cd "$J/repo" || exit 1
export PYTHONPATH=/tmp/site:$PWD PYTHONUNBUFFERED=1
step() { echo "[$(date +%T)] $*" >> "$J/steps.log"; }
quiet() { grep -v -e warp -e "^$" ; }

step "train_sps 1v0 defaults; 1v1 4096 x 8192 x 32"
python3 benchmarks/train_sps.py --stages 1v0 --num-envs 1024 --batch-size 4096 --updates 64 --iters 10 --repeats 2 2>&1 | quiet >> "$J/train_sps.log"
python3 benchmarks/train_sps.py --stages 1v1 --num-envs 4096 --batch-size 8192 --updates 32 --iters 5 --repeats 2 2>&1 | quiet >> "$J/train_sps.log"

CUR="python3 -m mjx_soccer.curriculum root=/tmp/cur snapshot_every=80000 eval_every=1000000 task_episodes=1000 payoff_episodes=500 max_finalists=4 slots=32768"
step "curriculum 1v0 (defaults: 1,024 matches, 64 x 4,096, 8M steps)"
$CUR stages=1v0 2>&1 | quiet >> "$J/curriculum.log"
step "render the selected 1v0 agent (EGL)"
MUJOCO_GL=egl python3 -m mjx_soccer.render /tmp/cur/1v0 format=1v0 matches=1 seconds=15 mp4=false gif=true \
  width=320 height=240 out="$J/video" 2>&1 | quiet >> "$J/render.log"
step "curriculum 1v1 (4,096 matches, 64 x 8,192, 9M steps)"
$CUR stages=1v1 num_envs=4096 batch_size=8192 updates_per_iter=64 total_steps=9000000 2>&1 | quiet >> "$J/curriculum.log"
step "curriculum 2v2 (HCT 0.1 s, 4,096 matches, 32 x 8,192, 12M steps)"
$CUR stages=2v2 control_timestep=0.1 num_envs=4096 batch_size=8192 updates_per_iter=32 total_steps=12000000 \
  2>&1 | quiet >> "$J/curriculum.log"
step "payoff benchmark: 16 agents of the 1v0 pool, 1,000 episodes per pairing"
python3 benchmarks/payoff_sps.py --pool /tmp/cur/1v0/snapshots --agents 16 --episodes 1000 --slots 32768 2>&1 | quiet >> "$J/payoff_sps.log"
step done
touch "$J/done"
