#!/usr/bin/env bash
# The lab notebook's long device jobs, run detached by `gpu_session.sh start PLAN` so that they
# outlive one device call (each at most 10 minutes). Everything lands in /tmp/job and /tmp/cur;
# `gpu_session.sh watch` returns the small files as $OUT/job.tgz. benchmarks/RESULTS.md says why
# each plan has the sizes it has. `gpu_job.sh PLAN [PLAN ...]` runs the plans in turn. Plans train
# with the default features (`authors` since 2026-12-22; every run before then used `v1`) unless
# they name one.
#   curriculum  training throughput, then the curriculum stage by stage (1v0 and its selection;
#               1v1; 2v2 with HCT), then the payoff benchmark on the 1v0 pool (run 2026-12-13
#               on an H200, with a render step since dropped: the device image has no libEGL)
#   tune        a render through NVIDIA's EGL (carry .gl/); 1v0 (3M steps) at batch 4,096 with lr
#               1e-4 (the defaults), 3e-4 and 1e-3, two seeds each in one program (lr_per_seed);
#               the payoff benchmark with random agents (every match runs to the time limit); the
#               sweep at batch 16,384; the throughput rows. Its first call (2026-12-13, H100) ran
#               the GL probe, CG against Newton (now the `solvers` plan) and the payoff's start;
#               its second (2026-12-13, H200) all but the batch-16,384 sweep's end and the throughput.
#   learn       the training profile of the 1v0 defaults with a kernel trace; 1v0 at the 3e-4
#               default, 3 seeds at reuse 256 (5M steps); the payoff benchmark on that run's pool
#               (trained agents: matches end at the first goal); 1v0 with 2 seeds at 4,096 matches,
#               reuse 64 (16M steps); the profile of 4 seeds, bf16 matmuls and 1v1. Its one call
#               (2026-12-13, H100) ran the first profile and 3M steps of the second before the
#               machine was taken back.
#   speed       the 1v0 defaults' profile (updates grouped, and with a cond per update); the chunk
#               time with XLA's CUDA-graph command buffers extended to while loops and
#               conditionals; then one 1v0 seed at the defaults (8M steps, evaluated every 1M),
#               with the flags if they were faster. speed_profile: the profiles alone.
#   next        speed_profile; then 1v0 at the defaults with n_step=1 and n_step=3, one seed each,
#               4M steps evaluated every 1M (what 3-step targets buy per second; stagger_starts is
#               on in both; the command-buffer flags where they were faster); the payoff benchmark
#               on the n_step=3 run's pool. Its three calls (2026-12-13, H100) ran it all.
#   repro       the curriculum at the three-step default, sized for one session's device time
#               (about 25 minutes): 1v0, two seeds, for 3M steps (one seed: 65.8-99.8 %) with
#               snapshots every 40k steps; its selection; 1v1 at 4,096 matches, 64 x 8,192, 9M
#               steps; its selection; 2v2 with HCT at 4,096 matches, 32 x 8,192, 10M steps; its
#               selection. Every stage's selected agent comes back in job.tgz (selected.msgpack), to ship.
#               Its first call (2026-12-14, H100, OPPONENT_1V0=the shipped agent) ran 1v1; the
#               machine was taken back during 1v1's selection.
#               (2026-12-23's run also ran `unroll` after 2v2; it is its own plan now.) Last the
#               ES ablation: the same 1v1 with es=false
#               (issue 6; paper: ES about +20 %), which the device time may cut.
#   repro1v1    issue 6 over two sessions (several seeds past 1v0, and the ablations beside them): the
#               curriculum's 1v1 with 2 seeds against the shipped 1v0 agent and its selection, then
#               es=false and reward=sparse in the same shape. About 23 minutes.
#   ablate1v1   1v1's es=false and reward=sparse, one seed each, against shipped:1v0, in the shape of
#               the 2026-12-23 curriculum's 1v1 (the baseline). About 11 minutes.
#   ablate2v2   2v2's HCT ablation against OLD1V1 in the shape of the 2026-12-23 curriculum's
#               2v2 (HCT, seed 0: the baseline): control_timestep=0.05 seed 0, then seed 1 at 0.05
#               and at 0.1 s. About 21 minutes; the order lets a cut lose the second seed only.
#   reuse1v1    issue 4: 1v1 at the authors' sample reuse (2,048 matches, 64 x 8,192: 256 per env step)
#               against shipped:1v0, 9M steps, no selection. About 8 minutes.
#   ship1v1     issue 4 and 6: the curriculum's 1v1 stage at the authors' reuse of 256 (2,048 matches),
#               2 seeds, against the shipped 1v0 agent, and its selection. Ran 2026-12-23 (forty-third
#               session, H200, 14.1 minutes, at 0.05 s): its selected team is shipped:1v1 since. Without
#               CT1V1 the stage's default control step (HCT, 0.1 s, since 2026-12-24; ran then with
#               STEPS_1V1=5000000 CT1V1=0.1, H200, 7.7 minutes: 77.4 / 76.5 %, its selection 79.9 %);
#               CT1V1=0.05 repeats the 2026-12-23 run. Then the selection's payoffs against
#               shipped:1v1 (2v2 as a team, 1v1 against each agent; 1,000 matches): whether it ships.
#               The selection's hold-out (selection.json, selected.holdout) is its success against the
#               1v0 agent on fresh kick-offs (issue 4's figure without the top-5 % filter's bias).
#               At 9M with HCT 14.7 minutes to the selection on an H200, 17.2 with the payoffs (2026-12-24,
#               forty-ninth session: its selection, seed0@7837696, is shipped:1v1 since).
#   anneal      issue 4: anneal_lr=true (the learning rates decay linearly to the last iteration)
#               in 2v2 with HCT against OLD1V1 (46.1 / 45.8 % at 8M) and in 1v1 at the curriculum's
#               reuse 128 against shipped:1v0 (68.6 %). About 9 minutes on an H200. (Its 1v1 run
#               at reuse 256, 67.5 % at 9M, ran in the forty-third session, as did 2v2 to 6.55M.)
#   steps1v1    issue 4: 1v1 at reuse 256 in twice the gradient steps (2,048 matches, 128 x 4,096 against
#               reuse1v1's 64 x 8,192; the authors: one 256-sample step per env step, 32 times ours),
#               against shipped:1v0, 9M steps, no selection. About 10 minutes on an H200.
#   share1v1    issue 4: 1v1 with es_share=0.75 (three quarters of each batch from the opponent's buffer)
#               against shipped:1v0, 9M steps, no selection. About 5.5 minutes.
#   lr1v1       issue 4: 1v1 at reuse 256 with learning rates 6e-4 and 1e-3 (two seeds in one program;
#               LR1V1 sets the rates, one seed each) against shipped:1v0, 9M steps, no selection. About 9 minutes.
#               (Ran 2026-12-24, H200: 72.4 and 73.6 % at 9M, ahead to 7M, the same plateau at 8-9M.)
#   hct1v1      issue 4: 1v1 at reuse 256 with HCT (trained at 0.1 s, evaluated at 0.05 s), two seeds in
#               one program (SEEDS_1V1=1: seed 0 alone, about 6.5 minutes), otherwise ship1v1's run against
#               shipped:1v0, 9M steps, no selection. About 12 minutes. (Ran 2026-12-24, H200, seed 0 alone
#               to 7M: 80.1 %, against 73.2 % at 0.05 s; 25,995 env steps/s.)
#   gamma1v1    issue 4: the same at 0.05 s with gamma=0.995 (GAMMA1V1), one seed: HCT's longer horizon in
#               game time without its action repeat. About 6.5 minutes.
#   ct1v1       issue 4: 1v1 at a control step past HCT's (CT1V1, 0.2 s by default; evaluated at 0.05 s),
#               one seed, otherwise hct1v1's run, against shipped:1v0, STEPS_1V1 (6M by default), no
#               selection. About 6 minutes.
#   warm2v2     issue 4: 2v2 with HCT against shipped:1v1, the learners starting as that agent
#               (init_actor=opponent, actor_hold=500000; WARM sets other settings), target2v2's shape,
#               6M steps, no selection. About 6 minutes (H200). Run 2026-12-24 (H200): the start lost by 1M.
#   warmhold2v2 warm2v2 with actor_hold=2000000; warmlr2v2: with actor_lr=1e-4 (held 500k). About 6 minutes each.
#   anchor2v2   warm2v2 with actor_anchor=0.4 (ANCHOR; the actors kept near the start); anchordecay2v2: the
#               anchor decaying to 0 at 4M (ANCHOR_STEPS). About 5 minutes each (H200). Run 2026-12-24
#               (H200): the anchor keeps the start (49.8 % at 6M); decayed, it is lost (30.8 %).
#   anchorlo2v2, anchorhi2v2  anchor2v2 at actor_anchor=0.2 and 1.0. About 5.5 minutes each (H200).
#               Ran 2026-12-24 (H100): 0.2 ended at 42.7 % (6M); 1.0 (2026-12-25, H100) at 50.5 %, flat from 2M.
#   anchorone2v2  anchor2v2 with actor_anchor_learners=1: the teammate free. About 6 minutes (H100).
#               Ran 2026-12-25 (H100): 24.9 % at 1M, 43.2 % at 6M, still rising; warmlr2v2 39.9 %, rising.
#   longone2v2, longlr2v2  anchorone2v2 and warmlr2v2 for 12M steps (STEPS_2V2). About 10.5 minutes each (H100).
#               Ran 2026-12-25 (H200, side by side): level from 10M at 44.6 and 38.2 %, under the anchored 50 %.
#   team2v2, teamone2v2, sparse2v2  issue 4's 2v2 target through the reward: from scratch with
#               reward=team (each player paid its team's mean dense reward), anchorone2v2 with it, and
#               from scratch with reward=sparse; 6M steps each. About 5.5 minutes each (H200).
#   rewards2v2  the three, one after another. About 17 minutes (H200).
#               Ran 2026-12-25 (H200): team 29.2 %, teamone 41.5 %, sparse 33.9 % (seed 1: 31.2 %) at 6M,
#               against dense 30.0 and 43.2 %: no reward lever; teammate-spread-out unchanged (0.47-0.51).
#   reuse2v2s   issue 4: the 2v2 run from scratch (SHAPE2V2, 6M) at the 1v1 runs' sample reuse of 128
#               (updates_per_iter=64), then at the authors' 256 (updates_per_iter=128). About 15 minutes (H200).
#   share2v2    issue 4: the 2v2 run from scratch (SHAPE2V2, 6M) with a third of each batch from the frozen
#               opponents' buffers (es_share=0.333) instead of the paper's two thirds. About 5.5 minutes (H200).
#   wide2v2     issue 4: the same with trunks of 512 x 512 (actor and critics) instead of 256 x 256.
#               About 7 minutes (H200).
#   levers2v2   reuse2v2s's first run (reuse 128), share2v2 and wide2v2: one lever each on the learning
#               from the 2v2 critics, 6M steps each. About 19 minutes (H200).
#               Ran 2026-12-25 (H200): reuse 128 36.7 % (seed 1: 35.0 %), es_share=0.333 32.3 %, trunks of
#               512 x 512 30.2 % at 6M, against 30.0 %: the reuse alone a lever (+5.9 points).
#   reuse256v2  reuse2v2s's second run alone (reuse 256). About 8 minutes (H200, estimated).
#   reuseone2v2 anchorone2v2 at reuse 128 (64 updates an iteration). About 8 minutes (H200, estimated).
#   reuse256one2v2  the two, one after the other. About 17 minutes (H200, estimated).
#   evallatency issues 3 and 4: a run's evaluation (1,000 matches) with CUDA graphs over its loop, against
#               without, in one process (train_profile --eval-option). About 6 minutes.
#   compilepar  issue 4: the payoff call with XLA's LLVM compilation in parallel threads, against none,
#               twice each on one machine, then with the fusion autotuner and Triton GEMMs off. About 12 minutes.
#   longpair2v2 the two at the same time on the one GPU (`together`: two processes, each given MEM_SHARE
#               of the card's memory). Predicted: both done in about 14 minutes (H100) against 21 one
#               after the other: each one's start, compilation (45-80 s) and evaluations (about 9 s each,
#               launch-bound) overlap the other's training. Its env steps/s are not comparable with one run's.
#               Ran 2026-12-25 (H200): 19.8 minutes for both, about 16 % over one after the other
#               (estimated from lone runs' rates): the two processes take turns on the GPU (16.6k env
#               steps/s each while both train, 33k together, under one run's 39.6k alone).
#   shipanchor2v2 anchor2v2 with two seeds for 12M steps (STEPS_2V2), then its selection. About 12 minutes (H200, estimated).
#   warm1v1     issue 4: 1v1 against shipped:1v0, the learner starting as that agent (init_actor=opponent,
#               actor_hold=500000; WARM), hct1v1's seed 0 alone, 6M steps, no selection. About 6 minutes (H200).
#               Run 2026-12-24 (H200): under the run from scratch throughout.
#   repro2v2    the second half: 2v2 with HCT, 2 seeds, against OPPONENT_1V1 (repro1v1's selection) and
#               its selection, then the same without HCT (0.05 s). About 26 minutes. (Its first
#               half's selection, 2026-12-23, H200, came from `repro` with SEEDS_1V1=2 SEEDS_2V2=2;
#               ablate2v2 measures HCT against OLD1V1 without it.)
#   levers_repro  the training chunk as built, with unroll_solver=true and with flat_optimizer=false
#               (`levers`), then `repro` with those of them that ran more than 3 % faster. Its
#               two calls (2026-12-14, H100) ran the levers, 1v0 (one seed then) and 0.8M of 1v1.
#   ablations   issue 6's ablations against the shipped opponents, one run each at the repro's sizes:
#               1v1 with ES, without ES; 2v2 with HCT (train at 0.1 s), without (0.05 s); 1v1 with
#               the sparse reward. About 33 minutes in all at 9M and 10M steps (1v1 about 5.5
#               minutes a run, 2v2 about 8, from the third session's H200 rates), more than one
#               session's device time: shorten with STEPS_1V1/STEPS_2V2. The order puts each
#               pair's runs next to each other, so a cut loses the last comparison only.
#   targets     issue 4's two training targets, each stage in its 10 minutes against the shipped
#               opponents: 2v2 with HCT against shipped:1v1 (10M steps, about 9.5 minutes at the
#               third session's 28,400 env steps/s with compilation and five evaluations) and its
#               selection (the 2v2 team to ship, issue 6); then 1v1 against shipped:1v0 for 16M
#               steps (about 8.5 minutes at the ninth session's 47,000 env steps/s; 9M reached
#               75 %, still rising) and its selection. About 24 minutes of device time in all.
#               Its halves run alone as target2v2 and target1v1. One job (2026-12-14, H100,
#               `target2v2 batch1v1 target1v1`) ran the 2v2 half, its selection and the first
#               batch1v1 row before the device time ran out.
#               SELECT=0 leaves each half's selection out (plans select1v1, select2v2 run it later).
#   coarse      issue 2: env_sps for 2v2 and 1v1 at 65,536 matches: the defaults against the arena before
#               the fifteenth session's levers (ls 4, every contact), each lever alone, and physics
#               1/120 s (each passes parity), interleaved in one process per scenario. Its first
#               comparison ran 2026-12-15 on an H200 (RESULTS.md). About 5 minutes.
#   h100arena   on an H100 only: env_sps 2v2 and 1v1 at 65,536 matches, the defaults against the arena
#               before the fifteenth session's levers (its H200 figures: RESULTS.md). About 2 minutes.
#   payoffslots issue 4: the payoff benchmark (16 agents, 1,000 matches per pairing) at 16,384 and 32,768
#               slots, 16,384 without XLA's autotuning of the dots, and 8,192 slots, on target1v1's pool
#               (else the shipped 1v1 agent's copies); each prints its compilation's split. About 6 minutes.
#               Its first call (2026-12-15, H100) ran the first two rows.
#   payoffnext  issue 4: the payoff benchmark at 32,768 slots with the 1/120 s physics step, at 32,768
#               without XLA's autotuning, and at 8,192 slots (payoffslots's first rows: RESULTS.md,
#               2026-12-15, H100). About 5 minutes.
#   payoffpair  issue 4: the payoff benchmark at 32,768 slots in the default arena and with the 1/120 s physics
#               step, on the same card (payoffnext timed only the second on an H200). About 4 minutes.
#   bestarena   issue 2: env_sps 2v2 and 1v1 at 65,536 matches on any card: the defaults against physics
#               1/120 s (passes parity) and the arena before the fifteenth session's levers. About 3 minutes. Ran 2026-12-15 on an H100.
#   arenaprofile  issue 2: benchmarks/env_profile.py --cost, 2v2 at 65,536 matches (stage by stage: time and XLA's bytes). About 4 minutes.
#   blockmass   issue 2: env_sps 2v2 and 1v1 at 65,536 matches, the defaults (the mass matrix tree by tree,
#               eighteenth session) against block_mass=false, physics 1/120 s and ls_iterations=1. About 5 minutes.
#   leancarry   issue 2: env_sps 2v2 and 1v1 at 65,536 matches, the defaults against lean_carry=true (only the
#               physics state crosses substeps; thirty-third session) alone and with physics 1/120 s. About 4 minutes.
#   seeds1v1    issue 3's 1v1 throughput over the seeds of one program: the 1v1 training chunk at the
#               defaults with 1, 2 and 4 seeds (train_profile --parts chunk). About 5 minutes.
#   taus        issue 3's learning per env step: 1v0 at the defaults, two seeds per run, tau 0.005
#               (the default), 0.02 and 0.08, 3M steps each (README known limits: the target networks
#               per env step). About 13 minutes.
#   speed1v1    issue 3's 1v1 throughput after batch1v1 and seeds1v1 (2026-12-21, H200): chunks at
#               16 x 32,768 with the update products in bfloat16 (compute_dtype) and physics 1/120 s
#               first, then neither, each alone, both with 4 seeds, and last the profile split into
#               its parts (reuse 128 throughout). About 7 minutes.
#               Its halves alone: speed1v1pair (the first two rows, about 2.5 minutes), speed1v1rest.
#   fast1v1     issues 3, 4: 1v1 against shipped:1v0 in speed1v1's first shape (bf16, 1/120 s,
#               16 x 32,768), 16M steps as target1v1, then its selection; both play their matches
#               in the 0.005 s arena (eval_physics_timestep). About 6-8 minutes.
#   twoseeds1v1 issue 4's 1v1 target: 1v1 against shipped:1v0 with 2 seeds in one program, 9M steps each,
#               then the selection over both seeds' snapshots. About 9 minutes.
#   bf16train   issue 3: 1v0 with compute_dtype=bfloat16, 2 seeds, 3M steps (the float32 side: the authors
#               plan's 1v0, same features and arena, 2026-12-21, H200: 100 % and 99.6 %). About 5 minutes.
#   v1pair      issues 4, 6: the authors plan with features=v1 under /tmp/v1 (1v0 2 seeds 3M, its
#               selection, 1v1 9M against it, its selection), so that authors and v1 1v1 face opponents
#               selected the same way. About 12 minutes.
#   authors1v1  issues 4, 6: 1v1 with features=authors against shipped:1v0 (v1, acting on its own
#               observation: away_features), the ninth session's v1 run's shape and opponent (9M steps:
#               75 %, H100), then its selection: the two observations against the same opponent;
#               then a payoff of the shipped v1 1v1 agent against that selection. About 10 minutes.
#   fast64      issues 3, 4: fast1v1's two levers (bf16 updates, 1/120 s physics) in the shape the 1v1
#               runs learn in (8,192 x 64): the training chunk with both and with neither, then 1v1
#               against shipped:1v0 with both, 9M steps as authors1v1 (85.5 %), evaluated in the
#               0.005 s arena, and its selection. About 8 minutes.
#   fast2v2     issue 4's 2v2 target: target2v2 (authors, 2026-12-22, H100: 71.0 % after 10M steps in
#               8.9 minutes, flat from 8M) with fast64's levers (bf16 updates, 1/120 s physics; evaluated
#               in the 0.005 s arena), 18M steps in about target2v2's 8.9 minutes, then its selection (45 snapshot
#               teams: about 3 minutes). About 13 minutes.
#               Run 2026-12-23 (H100, 14M steps): 60.6 %, under target2v2 at every evaluation.
#   seeds64     issue 3: fast64's chunk (both levers, 8,192 x 64: 87,906 env steps/s on an H100) with 2
#               and 4 seeds in one program. About 3 minutes. Run 2026-12-23 (H100): 110,695 and 121,599.
#   reuse2v2    issue 4's 2v2 target: target2v2 (float32, 0.005 s) at twice its sample reuse (64
#               updates of 8,192 per iteration: 128 samples per env step a learner, as the 1v1
#               runs; the paper's is 256), 10M steps, then its selection. About 13 minutes.
#   batch1v1    issue 3's 1v1 throughput target (>= 100k env steps/s): the 1v1 training chunk at
#               4,096 matches and the same reuse (128 samples per env step) in fewer, larger
#               updates: 64 x 8,192 (the runs' setting, 47,000 env steps/s), 32 x 16,384, 16 x
#               32,768. About 4 minutes.
set -u
J=/tmp/job
cd "$J/repo" || exit 1
export PYTHONPATH=/tmp/site:$PWD PYTHONUNBUFFERED=1
step() { echo "[$(date +%T)] $*" >> "$J/steps.log"; }
quiet() { grep --line-buffered -v -e "Failed to import warp" -e "Failed to import mujoco_warp" -e "^$" ; }  # MJX's notes on MuJoCo Warp
# (line-buffered: plans run side by side, `together`, append to one log)
SEL="task_episodes=1000 payoff_episodes=500 max_finalists=4 slots=32768"  # every plan's selections
# the 1v1 agent shipped until the forty-third session (the 2026-12-23 curriculum's 1v1 selection,
# seed0@7819264): the opponent of the 2v2 baselines that plans ablate2v2 and anneal compare with,
# and the payoff plans' pool
OLD1V1=benchmarks/results/2026-12-23-h100-repro/1v1/selected.msgpack
CADENCE="snapshot_every=80000 eval_every=1000000"  # the runs' snapshots and evaluations (every stage)
UPD1V1="batch_size=8192 updates_per_iter=64 $CADENCE"  # and 4,096 matches: the
SHAPE1V1="num_envs=4096 $UPD1V1"  # 2026-12-23 curriculum's 1v1 stage (the baseline of repro1v1, ablate1v1
# and share1v1), total_steps apart; UPD1V1 alone for plans of other match counts (the CLI refuses a key twice)
SHAPE256="num_envs=2048 $UPD1V1"  # 1v1 at the authors' sample reuse of 256 (ship1v1, lr1v1, hct1v1,
# gamma1v1; reuse1v1 names num_envs in its run's folder instead), total_steps apart
SHAPE2V2="num_envs=4096 batch_size=8192 updates_per_iter=32 $CADENCE"  # its
# 2v2 stage (repro2v2's and ablate2v2's baseline; trained at 0.1 s), total_steps apart
AT005="control_timestep=0.05"  # the 1v1 stage's control step until 2026-12-24 (configs/1v1.yaml: HCT, 0.1 s,
# since): the 1v1 plans below pass it, so that they repeat the runs they record and compare with them
TR0="python3 -m mjx_soccer.train eval_every=2000000 snapshot_every=80000 num_envs=4096"  # the long runs' settings
TR="$TR0 batch_size=8192"  # target2v2, target1v1, twoseeds1v1, startup; fast1v1 gives $TR0 its own batch size

throughput() {
step "train_sps 1v0 defaults; 1v1 4096 x 8192 x 32"
python3 benchmarks/train_sps.py --stages 1v0 --num-envs 1024 --batch-size 4096 --updates 64 --iters 10 --repeats 2 2>&1 | quiet >> "$J/train_sps.log"
python3 benchmarks/train_sps.py --stages 1v1 --num-envs 4096 --batch-size 8192 --updates 32 --iters 5 --repeats 2 2>&1 | quiet >> "$J/train_sps.log"
}

curriculum() {
CUR="python3 -m mjx_soccer.curriculum root=/tmp/cur $CADENCE $SEL"
step "curriculum 1v0 (defaults: 1,024 matches, 64 x 4,096, 8M steps)"
$CUR stages=1v0 2>&1 | quiet >> "$J/curriculum.log"
step "curriculum 1v1 (4,096 matches, 64 x 8,192, 9M steps)"
$CUR stages=1v1 num_envs=4096 batch_size=8192 updates_per_iter=64 total_steps=9000000 $AT005 2>&1 | quiet >> "$J/curriculum.log"
step "curriculum 2v2 (HCT 0.1 s, 4,096 matches, 32 x 8,192, 12M steps)"
$CUR stages=2v2 control_timestep=0.1 num_envs=4096 batch_size=8192 updates_per_iter=32 total_steps=12000000 \
  2>&1 | quiet >> "$J/curriculum.log"
}

unroll() {  # issue 2: does the GPU wait for the host at each solver iteration?
step "env_sps: the solver's while loop against unroll_solver=true"
B="python3 benchmarks/env_sps.py --steps 40 --repeats 2 --dm-control-steps 0 --json $J/unroll.jsonl"
for set in "" "--set unroll_solver=true"; do
  $B --scenarios 1v1 --batch-sizes 1024,65536 $set 2>&1 | quiet >> "$J/env_sps.log"
  $B --scenarios 2v2 --batch-sizes 65536 $set 2>&1 | quiet >> "$J/env_sps.log"
done
step "train_profile chunk, 1v0 defaults: the solver's while loop against unroll_solver=true"
for set in "" "--set unroll_solver=true"; do
  python3 benchmarks/train_profile.py --parts chunk --json "$J/unroll_train.jsonl" $set 2>&1 | quiet >> "$J/profile.log"
done
}

levers() {  # issues 2 and 3: the 1v0 defaults' training chunk as built, with the solver loop unrolled,
  # and with Adam per parameter array (flat_optimizer=false: the default until the eighth
  # session, which measured flat Adam 3.5 % faster); each measured in the same call
step "train_profile chunk, 1v0 defaults: as built; unroll_solver=true; flat_optimizer=false"
for set in "" "--set unroll_solver=true" "--set flat_optimizer=false"; do
  python3 benchmarks/train_profile.py --parts chunk --json "$J/levers.jsonl" $set 2>&1 | quiet >> "$J/profile.log"
done
}

faster_overrides() {  # the levers' overrides whose chunk ran more than 3 % faster than as built
python3 - "$J/levers.jsonl" <<'PY'
import json, sys
try:
    rows = [json.loads(l) for l in open(sys.argv[1])]
except OSError:
    rows = []
base = [r for r in rows if not r["overrides"]]
print(" ".join(o for r in rows if base and r["overrides"] and r["env_sps"] > 1.03 * base[0]["env_sps"]
               for o in r["overrides"]))
PY
}

given() {  # $1 stage, $2 a policy file carried in the tree (a selection an earlier session brought
  # back): it becomes that stage's selection in /tmp/cur and the stage is skipped; none: false
[ -n "$2" ] || return 1
[ -f "$2" ] || { step "$1: $2 does not exist"; exit 2; }
mkdir -p "/tmp/cur/$1" && cp "$2" "/tmp/cur/$1/selected.msgpack"
step "curriculum $1 skipped: its selection is $2"
}

repro() {  # issues 4 and 6: the curriculum with three-step targets (the default since the seventh session)
# STEPS_1V0, STEPS_1V1, STEPS_2V2 (environment variables, for a session with less device time): 3M, 9M,
# 10M; SEEDS_1V0: 1v0 seeds in one program (2: one seed at 3M gave 65.8 %, 99.6 % and 99.8 % in
# three runs, and the selection takes the best snapshot of every seed); SEEDS_1V1, SEEDS_2V2: the same
# for the later stages (1: 2026-12-23's 21.6-minute curriculum; issue 6 asks for several seeds, and two
# 1v1 seeds in one program ran 1.26x one seed's env steps/s in all, bf16 + 1/120 s, H100); OPPONENT_1V0, OPPONENT_1V1: a
# selection an earlier session brought back (a file in the tree), which skips that stage, so that
# the curriculum can run over several sessions' device time
STEPS_1V0=${STEPS_1V0:-3000000} STEPS_1V1=${STEPS_1V1:-9000000} STEPS_2V2=${STEPS_2V2:-10000000}
SEEDS_1V0=${SEEDS_1V0:-2} SEEDS_1V1=${SEEDS_1V1:-1} SEEDS_2V2=${SEEDS_2V2:-1}
CUR="python3 -m mjx_soccer.curriculum root=/tmp/cur eval_every=1000000 $SEL ${FAST:-}"
S1V1="num_envs=4096 batch_size=8192 updates_per_iter=64 total_steps=$STEPS_1V1 snapshot_every=80000 $AT005"  # also the ablation's
if ! given 1v0 "${OPPONENT_1V0:-}"; then
  step "curriculum 1v0 (1,024 matches, 64 x 4,096, $SEEDS_1V0 seeds, $STEPS_1V0 steps, n_step=3, overrides '${FAST:-}')"
  $CUR stages=1v0 num_seeds=$SEEDS_1V0 total_steps=$STEPS_1V0 snapshot_every=40000 2>&1 | quiet >> "$J/curriculum.log"
fi
if ! given 1v1 "${OPPONENT_1V1:-}"; then
  step "curriculum 1v1 (4,096 matches, 64 x 8,192, $SEEDS_1V1 seeds, $STEPS_1V1 steps, n_step=3)"
  $CUR stages=1v1 $S1V1 num_seeds=$SEEDS_1V1 2>&1 | quiet >> "$J/curriculum.log"
fi
step "curriculum 2v2 (HCT 0.1 s, 4,096 matches, 32 x 8,192, $SEEDS_2V2 seeds, $STEPS_2V2 steps, n_step=3)"
$CUR stages=2v2 snapshot_every=80000 control_timestep=0.1 num_envs=4096 batch_size=8192 updates_per_iter=32 \
  num_seeds=$SEEDS_2V2 total_steps=$STEPS_2V2 2>&1 | quiet >> "$J/curriculum.log"
step "ablation: 1v1 without ES against the same selected 1v0 agent (otherwise as the curriculum's 1v1)"
python3 -m mjx_soccer.train stage=1v1 opponent=/tmp/cur/1v0 es=false $S1V1 ${FAST:-} eval_every=1000000 run_dir=/tmp/cur/1v1_noes \
  2>&1 | quiet >> "$J/curriculum.log"
}

repro1v1() {  # issue 6 over two sessions, first half: the curriculum's 1v1 stage with SEEDS_1V1 (2) seeds
# against OPPONENT_1V0 (the shipped 1v0 agent, the curriculum's 2026-12-23 selection), repro's
# sizes (9M steps a seed), and its selection (to carry into repro2v2); then the ES and reward
# ablations in the same shape, seeds and opponent: es=false, reward=sparse. About 23 minutes
# (two seeds in one program: 1.26x one seed's env steps/s, 2026-12-23, H100).
local n=${SEEDS_1V1:-2}
OPPONENT_1V0=${OPPONENT_1V0:-mjx_soccer/agents/shipped/1v0.msgpack}
given 1v0 "$OPPONENT_1V0"
local S="$SHAPE1V1 total_steps=${STEPS_1V1:-9000000} num_seeds=$n $AT005"
step "curriculum 1v1 (4,096 matches, 64 x 8,192, $n seeds, ${STEPS_1V1:-9000000} steps, n_step=3)"
python3 -m mjx_soccer.curriculum root=/tmp/cur stages=1v1 $S $SEL 2>&1 | quiet >> "$J/curriculum.log"
for set in es=false reward=sparse; do
  ablate 1v1 /tmp/cur/1v0 $set "$S"
done
}

ablate1v1() {  # issue 6's 1v1 ablations for a session with under 15 minutes of device time: es=false,
# then reward=sparse, one seed each, against shipped:1v0 (the 2026-12-23 curriculum's 1v0
# selection) in the shape of that curriculum's 1v1 stage (one seed, ES, dense: 68.6 % at 9M,
# RESULTS.md 2026-12-23), so that stage is the baseline. About 5.5 minutes a run (H100)
for set in es=false reward=sparse; do
  ablate 1v1 shipped:1v0 $set "$SHAPE1V1 total_steps=${STEPS_1V1:-9000000} $AT005"
done
}

repro2v2() {  # issue 6's second half: the curriculum's 2v2 stage (HCT: trained at 0.1 s) with SEEDS_2V2 (2)
# seeds against OPPONENT_1V1 (required: the selection repro1v1 brought back), 8M steps a seed,
# and its selection; then the HCT ablation: the same at 0.05 s. About 26 minutes.
local n=${SEEDS_2V2:-2}
given 1v1 "${OPPONENT_1V1:-}" || { step "repro2v2 needs OPPONENT_1V1"; exit 2; }
local S="$SHAPE2V2 total_steps=${STEPS_2V2:-8000000} num_seeds=$n"
step "curriculum 2v2 (HCT 0.1 s, 4,096 matches, 32 x 8,192, $n seeds, ${STEPS_2V2:-8000000} steps, n_step=3)"
python3 -m mjx_soccer.curriculum root=/tmp/cur stages=2v2 control_timestep=0.1 $S $SEL 2>&1 | quiet >> "$J/curriculum.log"
ablate 2v2 /tmp/cur/1v1 control_timestep=0.05 "$S"
}

ablate() {  # $1 stage, $2 the opponent, $3 the settings compared (one or more key=value; the run's
# folder is /tmp/cur/$1_ and them with '=' and ' ' as '_', then RUN_SUFFIX), $4 the stage's sizes
step "ablation $1 $3 against $2 ($4)"
python3 -m mjx_soccer.train stage=$1 opponent=$2 $3 $4 run_dir=/tmp/cur/$1_${3//[= ]/_}${RUN_SUFFIX:-} 2>&1 | quiet >> "$J/curriculum.log"
}

ablate2v2() {  # issue 6's 2v2 HCT ablation for a session with under 25 minutes of device time, against
# OLD1V1 (the 2026-12-23 curriculum's 1v1 selection) in the shape of that curriculum's 2v2
# stage, which is the baseline (HCT: trained at 0.1 s; seed 0; 46.1 % at 8M, RESULTS.md
# thirty-eighth session): first the same at 0.05 s, then a second seed of both (seed=1). About
# 7 minutes a run (H100: the baseline's commands took 419 s to train)
local S="$SHAPE2V2 total_steps=${STEPS_2V2:-8000000}"
ablate 2v2 $OLD1V1 control_timestep=0.05 "$S"
ablate 2v2 $OLD1V1 "control_timestep=0.05 seed=1" "$S"
ablate 2v2 $OLD1V1 "control_timestep=0.1 seed=1" "$S"
}

ablations() {  # issue 6's ablations, each stage against the shipped opponents (a bare machine has no
  # earlier stage): 1v1 with and without ES; 2v2 with and without HCT; 1v1 with the sparse reward
# STEPS_1V1, STEPS_2V2 as in repro (9M, 10M)
S1V1="num_envs=4096 batch_size=8192 updates_per_iter=64 total_steps=${STEPS_1V1:-9000000} eval_every=1000000 $AT005"
S2V2="num_envs=4096 batch_size=8192 updates_per_iter=32 total_steps=${STEPS_2V2:-10000000} eval_every=1000000"
ablate 1v1 shipped:1v0 es=true "$S1V1"
ablate 1v1 shipped:1v0 es=false "$S1V1"
ablate 2v2 shipped:1v1 control_timestep=0.1 "$S2V2"
ablate 2v2 shipped:1v1 control_timestep=0.05 "$S2V2"
ablate 1v1 shipped:1v0 reward=sparse "$S1V1"
}

target2v2() {  # [$1: the run's name under /tmp/cur, 2v2 by default]; STEPS_2V2, UPDATES_2V2 (32) vary it
local s2=${STEPS_2V2:-10000000} u=${UPDATES_2V2:-32} name=${1:-2v2}
step "2v2 with HCT 0.1 s against shipped:1v1 (4,096 matches, $u x 8,192, $s2 steps), then its selection"
$TR stage=2v2 opponent=shipped:1v1 control_timestep=0.1 updates_per_iter=$u total_steps=$s2 \
  run_dir=/tmp/cur/$name ${FAST:-} 2>&1 | quiet >> "$J/curriculum.log"
[ "${SELECT:-1}" = 1 ] && select_run $name
}

speed1v1() {  # issue 3's 1v1 target after 2026-12-21 (H200: 57k env steps/s at 64 x 8,192, 68k at
  # 16 x 32,768, 74k with 4 seeds; a fit put 77 % of the time in a part that does not depend on the
  # update count): the chunk with the networks' update products in bfloat16 (compute_dtype) and
  # the 1/120 s physics step (collection) first, as it decides, then its float32 0.005 s baseline,
  # each lever alone, both with 4 seeds, and last where the time goes (--parts all: collection,
  # critic and actor steps): reuse 128 throughout (bf16 at 64 x 8,192 and 8,192 matches were
  # dropped on 2026-12-22 to fit a shorter budget)
speed1v1pair
speed1v1rest
}
SPEED1V1="python3 benchmarks/train_profile.py --stage 1v1 --num-envs 4096 --batch-size 32768 --updates 16 --iters 5"
speed1v1pair() {  # speed1v1's first two rows alone (a short budget): the deciding row and its baseline
local P="$SPEED1V1 --json $J/speed1v1.jsonl"
step "train_profile 1v1 4,096 x (32,768 x 16) chunks: bf16 and 1/120 s, then neither"
{ $P --parts chunk --set compute_dtype=bfloat16 --set physics_timestep=1/120
  $P --parts chunk
} 2>&1 | quiet >> "$J/profile.log"
}
speed1v1rest() {  # the rest of speed1v1, after speed1v1pair
local P="$SPEED1V1 --json $J/speed1v1.jsonl"
step "train_profile 1v1 4,096 x (32,768 x 16) chunks: bf16, 1/120 s, both x 4 seeds; then the parts"
{ $P --parts chunk --set compute_dtype=bfloat16
  $P --parts chunk --set physics_timestep=1/120
  $P --num-seeds 4 --parts chunk --set compute_dtype=bfloat16 --set physics_timestep=1/120
  $P --parts all
} 2>&1 | quiet >> "$J/profile.log"
}

bf16train() {  # issue 3: does 1v0 learn as well with the update products in bfloat16? The authors
  # plan's 1v0 shape (2 seeds, 3M steps, snapshots every 40k, the defaults otherwise, features=authors
  # now the default), whose run of 2026-12-21 (H200: 100 % and 99.6 % at 3M) is the float32 side
step "1v0 defaults with compute_dtype=bfloat16, 2 seeds, 3M steps"
python3 -m mjx_soccer.train stage=1v0 eval_every=1000000 snapshot_every=40000 num_seeds=2 compute_dtype=bfloat16 \
  total_steps=3000000 run_dir=/tmp/bf16/1v0 2>&1 | quiet >> "$J/curriculum.log"
}

v1pair() {  # issues 4, 6: the authors plan with features=v1 (2026-12-21, H200: authors 1v0 at 100 % and
  # 99.6 % after 3M steps, then 1v1 at 65 % after 8.1M against that 100 % agent; the v1 1v1 run's
  # 76 % was against a 70 % one), so that both 1v1 runs face a 1v0 agent selected the same way
step "curriculum 1v0 -> 1v1 with features=v1 under /tmp/v1 (the authors plan's shapes)"
python3 -m mjx_soccer.curriculum root=/tmp/v1 stages=1v0,1v1 features=v1 eval_every=1000000 1v1.$AT005 $SEL \
  1v0.num_seeds=2 1v0.total_steps=3000000 1v0.snapshot_every=40000 1v1.num_envs=4096 1v1.batch_size=8192 \
  1v1.updates_per_iter=64 1v1.total_steps=9000000 1v1.snapshot_every=80000 2>&1 | quiet >> "$J/curriculum.log"
}

authors() {  # issues 4, 6: features=authors (2026-12-18: the authors' wrapper's distances over the field's
  # diagonal, kickable within 1.05-1.35 m instead of 1.5-1.8 m, its sigmoid feature and angles) through
  # 1v0 -> select -> 1v1 -> select, shaped as repro's v1 runs (1v0: 2 seeds, 3M steps: 65.8-99.8 %
  # a seed; 1v1: 9M steps against shipped:1v0: 75 %); predicted: 1v1 closer to the paper's 82.5 %
step "curriculum 1v0 -> 1v1 with features=authors under /tmp/authors (1v0: 2 seeds, 3M steps; 1v1: 4,096 x 8,192 x 64, 9M steps)"
python3 -m mjx_soccer.curriculum root=/tmp/authors stages=1v0,1v1 features=authors eval_every=1000000 1v1.$AT005 $SEL \
  1v0.num_seeds=2 1v0.total_steps=3000000 1v0.snapshot_every=40000 1v1.num_envs=4096 1v1.batch_size=8192 \
  1v1.updates_per_iter=64 1v1.total_steps=9000000 1v1.snapshot_every=80000 2>&1 | quiet >> "$J/curriculum.log"
}

select_run() {  # $1: a run under /tmp/cur; its selection (plans select1v1, select2v2 after SELECT=0 runs)
step "selection of /tmp/cur/$1"
python3 -m mjx_soccer.select /tmp/cur/$1 $SEL 2>&1 | quiet >> "$J/curriculum.log"
}

startup() {  # a run's start-up and first chunk (the tenth session's 2v2 run: 31 s to the first
  # chunk, 77 s in it; since then the chunk compiles during init, and init compiles less)
step "2v2 with HCT against shipped:1v1, target2v2's shapes, 100 iterations (409,600 steps): start-up"
$TR stage=2v2 opponent=shipped:1v1 control_timestep=0.1 updates_per_iter=32 total_steps=409600 \
  run_dir=/tmp/cur/startup2v2 2>&1 | quiet >> "$J/startup.log"  # its metrics and sessions: job.tgz
}

target1v1() {
local s1=${STEPS_1V1:-16000000}
step "1v1 against shipped:1v0 (4,096 matches, 64 x 8,192, $s1 steps), then its selection"
$TR stage=1v1 opponent=shipped:1v0 updates_per_iter=64 total_steps=$s1 $AT005 run_dir=/tmp/cur/1v1 ${FAST:-} \
  2>&1 | quiet >> "$J/curriculum.log"
[ "${SELECT:-1}" = 1 ] && select_run 1v1
}

fast1v1() {  # issues 3, 4: 1v1 in speed1v1's deciding shape (bf16 updates, 1/120 s physics, 16 x 32,768,
  # reuse 128) against shipped:1v0, 16M steps as target1v1, then its selection; run it after
  # speed1v1 and target1v1 (the float32 runs' shape) to see whether it learns as well. Its
  # evaluations and selection play in dm_control's 0.005 s arena (eval_physics_timestep)
step "1v1 against shipped:1v0 with bf16 and 1/120 s at 4,096 x (32,768 x 16), 16M steps, then its selection"
$TR0 stage=1v1 opponent=shipped:1v0 batch_size=32768 updates_per_iter=16 compute_dtype=bfloat16 $AT005 \
  physics_timestep=1/120 eval_physics_timestep=0.005 total_steps=16000000 run_dir=/tmp/cur/fast1v1 2>&1 | quiet >> "$J/curriculum.log"
[ "${SELECT:-1}" = 1 ] && select_run fast1v1
}

fast64() {  # issues 3, 4: fast1v1 (129k env steps/s at 16 x 32,768, but 61 % after 16M steps with v1, 2026-12-22,
  # H200) against authors1v1 (57k at 8,192 x 64, 85.5 % after 9M): its levers in authors1v1's shape and features.
  # Predicted: about 1.6-1.9x authors1v1's rate (near 100k) and, if only the update count cost
  # fast1v1 its learning, authors1v1's success
local P="python3 benchmarks/train_profile.py --stage 1v1 --num-envs 4096 --batch-size 8192 --updates 64 --iters 5 --json $J/speed1v1.jsonl"
step "train_profile 1v1 4,096 x (8,192 x 64) chunks: bf16 and 1/120 s, then neither"
{ $P --parts chunk --set compute_dtype=bfloat16 --set physics_timestep=1/120
  $P --parts chunk
} 2>&1 | quiet >> "$J/profile.log"
step "1v1 against shipped:1v0 with bf16 and 1/120 s at 4,096 x (8,192 x 64), 9M steps, then its selection"
$TR stage=1v1 opponent=shipped:1v0 updates_per_iter=64 compute_dtype=bfloat16 physics_timestep=1/120 $AT005 \
  eval_physics_timestep=0.005 total_steps=9000000 run_dir=/tmp/cur/fast64 2>&1 | quiet >> "$J/curriculum.log"
[ "${SELECT:-1}" = 1 ] && select_run fast64
}

fast2v2() {  # issue 4: target2v2 (71.0 % at 8M and 10M, 34,198 env steps/s, 2026-12-22, H100) with
  # fast64's levers (1.72x in 1v1's chunk, same H100). Predicted: about 1.6x target2v2's rate (near
  # 55,000), so 18M steps in target2v2's 8.9 minutes; whether 2v2 passes 71 % with the steps is the question.
# Measured (2026-12-23, H100, STEPS_2V2=14000000): 57,063 env steps/s, but 60.6 % at 14M, 8-14 points
# under target2v2 at every evaluation
# SEEDS_2V2=2 STEPS_2V2=12000000: two seeds in one program instead (its training return was flat from
# 7.5M: is 71 % the seed's?), 12M each, and the selection over both (about 60 teams, 4 minutes)
local s2=${STEPS_2V2:-18000000} seeds=${SEEDS_2V2:-1}
step "2v2 with HCT, bf16 and 1/120 s against shipped:1v1 (4,096 matches, 32 x 8,192, $seeds seed(s), $s2 steps each), then its selection"
$TR stage=2v2 opponent=shipped:1v1 control_timestep=0.1 updates_per_iter=32 compute_dtype=bfloat16 num_seeds=$seeds \
  physics_timestep=1/120 eval_physics_timestep=0.005 total_steps=$s2 run_dir=/tmp/cur/fast2v2 2>&1 | quiet >> "$J/curriculum.log"
[ "${SELECT:-1}" = 1 ] && select_run fast2v2
}

reuse1v1() {  # issue 4: 1v1 at the authors' sample reuse, 256 transitions into updates per env step
# (2,048 matches, 64 x 8,192; the runs so far use 4,096 matches: reuse 128), against shipped:1v0,
# 9M steps (STEPS_1V1), no selection; the baseline is the 2026-12-23 curriculum's 1v1 (68.6 % at
# 9M, 51,200 env steps/s, H100). Predicted: the chunk's time is mostly its update samples, which
# stay 524,288 an iteration, so about 0.55x the env steps/s (about 7 minutes) and more success at
# each 1M than the baseline's; whether 9M passes 82.5 % is the question
ablate 1v1 shipped:1v0 num_envs=2048 "$UPD1V1 total_steps=${STEPS_1V1:-9000000} $AT005"
}

ship1v1() {  # the curriculum's 1v1 stage as repro1v1's, at 2,048 matches (reuse 256), and its selection
OPPONENT_1V0=${OPPONENT_1V0:-mjx_soccer/agents/shipped/1v0.msgpack}
given 1v0 "$OPPONENT_1V0"
# HCT by default (configs/1v1.yaml; hct1v1's seed 0, 2026-12-24, H200: 80.1 % at 7M against 73.2 % at
# 0.05 s; two seeds to 5M: 31,589 env steps/s, 0.91x the 34,580 at 0.05 s); CT1V1 sets the control step
step "curriculum 1v1 (2,048 matches, 64 x 8,192, 2 seeds, ${STEPS_1V1:-9000000} steps${CT1V1:+, control $CT1V1 s})"
python3 -m mjx_soccer.curriculum root=/tmp/cur stages=1v1 $SHAPE256 total_steps=${STEPS_1V1:-9000000} \
  num_seeds=2 ${CT1V1:+control_timestep=$CT1V1} $SEL 2>&1 | quiet >> "$J/curriculum.log"
# whether it ships: the selection against shipped:1v1 as a team in 2v2 (the 2v2 stage's opponent)
# and against each of its agents in 1v1 (every agent of both sources; 2026-12-24's 9M selection,
# 1,000 matches: +0.163 in 2v2, +0.231 and +0.183 in 1v1 against the two-agent team then shipped)
step "payoffs: the selection against shipped:1v1 in 2v2 (teams=given) and its agents in 1v1, 1,000 matches a pairing"
python3 -m mjx_soccer.evaluate /tmp/cur/1v1 shipped:1v1 format=2v2 teams=given episodes=1000 \
  out=/tmp/cur/1v1/vs_shipped/2v2 2>&1 | quiet >> "$J/curriculum.log"
python3 -m mjx_soccer.evaluate /tmp/cur/1v1 shipped:1v1 format=1v1 episodes=1000 \
  out=/tmp/cur/1v1/vs_shipped/1v1 2>&1 | quiet >> "$J/curriculum.log"
}
anneal() {  # issue 4: the reuse-256 1v1 run levels off at 71-75 % from 7M; whether smaller steps
# late lift the plateau. At reuse 256 they did not (forty-third session, H200: 67.5 % at 9M, the
# same run without: 70.9-74.4 %); 2v2 was cut at 6.55M (38.9 % at 6.1M). Baselines, the same commands
# without anneal_lr: the 12-23 curriculum's 2v2 (H100: 46.1 %; seed 1 on an H200: 45.8 %; both
# against OLD1V1) and 1v1 (H100: 68.6 %). Predicted: below the baselines to about 4M (half the
# rate at mid-run; so it mostly was in 2v2 to 6.1M), above them from 7M. About 5 and 4 minutes (H200)
ablate 2v2 $OLD1V1 "control_timestep=0.1 anneal_lr=true" "$SHAPE2V2 total_steps=${STEPS_2V2:-8000000}"
ablate 1v1 shipped:1v0 anneal_lr=true "$SHAPE1V1 total_steps=${STEPS_1V1:-9000000} $AT005"
}
steps1v1() {  # issue 4: whether the reuse-256 runs' plateau (70.9-74.4 % at 9M in three runs, 2026-12-23)
# is the count of gradient steps: 281k steps of 8,192 in 9M env steps, where the authors took 9M
# of 256. The same samples in 128 x 4,096 (562k steps). Predicted: about 0.6x reuse1v1's 29,100
# env steps/s (the updates are bound by kernel launches: twice as many at half the size), and
# more success per env step than reuse1v1 if the step count is what holds the plateau
ablate 1v1 shipped:1v0 "num_envs=2048 batch_size=4096 updates_per_iter=128" \
  "$CADENCE total_steps=${STEPS_1V1:-9000000} $AT005"
}
lr1v1() {  # issue 4: whether the reuse-256 runs' plateau (70.9-74.4 % at 9M in three runs at the
# 3e-4 default, 2026-12-23) is the learning rate: 3e-4 was chosen in 1v0 at batch 4,096 (square-root
# scaling of the paper's 1e-4 at 256 gives 4e-4 there, 5.7e-4 at the runs' 8,192) and carried to
# 1v1 by analogy, never measured there. Two seeds in one program, lr_per_seed=6e-4,1e-3 (actor and
# critic), otherwise reuse1v1's run. Predicted: 34,580 env steps/s over both (ship1v1's two seeds),
# 9M each in about 9 minutes; more success per env step than 3e-4 if the rate holds the plateau.
# LR1V1 (a comma list, one seed per rate) varies it: LR1V1=6e-4 is one seed (about 5.5 minutes)
local lrs=${LR1V1:-6e-4,1e-3}
local commas=${lrs//[^,]/}
ablate 1v1 shipped:1v0 "num_seeds=$((${#commas} + 1)) lr_per_seed=$lrs" "$SHAPE256 total_steps=${STEPS_1V1:-9000000} $AT005"
}
hct1v1() {  # issue 4: whether the higher control timestep, worth 10 points in 2v2 (2026-12-23), lifts the
# 1v1 plateau (70.9-74.4 % at 9M in three reuse-256 runs; learning rates 6e-4 and 1e-3: the same,
# 2026-12-24). Its losses are kick-offs the 1v0 agent starts nearer (kickoff_races.py): at 0.1 s
# each env step covers twice the game time and the horizon halves in steps. ship1v1's run (two
# seeds, 3e-4) with control_timestep=0.1. Predicted: 0.85-0.95x its 34,580 env steps/s (twice
# the physics per env step, in a chunk mostly of updates) and more success per env step. SEEDS_1V1=1
# runs seed 0 alone (about 6.5 minutes; its baseline is reuse1v1's seed 0 alone, as gamma1v1's);
# CT1V1 sets the control step (as ship1v1's; ct1v1 runs it at 0.2 s)
ablate 1v1 shipped:1v0 "num_seeds=${SEEDS_1V1:-2} control_timestep=${CT1V1:-0.1}" "$SHAPE256 total_steps=${STEPS_1V1:-9000000}"
}
gamma1v1() {  # issue 4: HCT at gamma 0.99 discounts a goal 60 control steps (6 s) away by 0.55, where
# the 0.05 s runs discount it by 0.30 (120 steps): the 1v0 agent's goals after a lost kick-off
# race come 87-142 steps in, median 104 (quartiles; kickoff_races.py, 2026-12-24). gamma=0.995 at
# 0.05 s gives the 0.1 s horizon in game time without the action repeat; one seed (seed 0, as
# reuse1v1's run alone: 71.1 % at 9M, 385 s). Predicted: reuse1v1's speed (29,100 env steps/s)
# and, if the horizon is the lever, more success than 71.1 % from the middle of the run
# (Ran 2026-12-24 with STEPS_1V1=3000000, H200: 34.6 / 54.1 / 64.6 % at 1-3M against 36.3 / 58.7 /
# 58.6 % at gamma 0.99 and HCT's 60.7 / 70.8 / 72.4 %: the horizon alone is not HCT's lever.)
ablate 1v1 shipped:1v0 "gamma=${GAMMA1V1:-0.995}" "$SHAPE256 total_steps=${STEPS_1V1:-9000000} $AT005"
}
ct1v1() {  # issue 4: HCT's gain is its action repeat, not its horizon (gamma1v1 at 3M, 2026-12-24:
# gamma 0.995 at 0.05 s learnt as 0.05 s does, 22-27 points under HCT at 1-2M); whether a longer
# step still helps. The 1v1 losses left are kick-offs the 1v0 agent starts 7 m or more nearer
# (shipped:1v1 46 % there, kickoff_races.py). Seed 0 alone, as hct1v1's run with SEEDS_1V1=1 (the
# baseline: 60.7 / 70.8 / 72.4 / 76.3 / 79.3 / 78.7 % at 1-6M, 25,995 env steps/s). Predicted: about
# 0.8x its env steps/s (twice the physics per env step again) and, if the repeat is the lever,
# more success per env step early; evaluation at 0.05 s may cost it later (the policy acts four
# times as often as it was trained to)
# (Ran 2026-12-24 to 2.36M, H200, cut by the budget: 66.8 / 70.8 % at 1-2M, 21,468 env steps/s.)
SEEDS_1V1=${SEEDS_1V1:-1} CT1V1=${CT1V1:-0.2} STEPS_1V1=${STEPS_1V1:-6000000} hct1v1
}
warm2v2() {  # issue 4's 2v2 target: the learners start as the frozen 1v1 agent (init_actor=opponent:
# its own, opponent and trunk layers; the teammate head added with zero trunk rows, its one
# opponent head shared by both opponents, half its trunk rows to the min and half to the max),
# the actors held for the first 500k env steps while the critics learn. The baseline, from
# scratch in the same shape (2026-12-24, H200, 281 s): 7.2 / 15.9 / 26.6 / 27.8 / 30.3 / 30.0 % at
# 1-6M against shipped:1v1. Predicted: near 50 % from the first evaluation (a copy of the
# opponent in each position), then rising as team play is learnt; the same env steps/s
# (Ran 2026-12-24, H200: 6.4 / 15.8 / 27.8 / 27.7 / 29.3 / 34.4 %, 39,171 env steps/s: the start,
# 45.2 % on the CPU, is lost by 1M.)
# WARM sets the start's other settings (next: WARM="actor_hold=2000000", whether the critics
# need longer; WARM="actor_hold=500000 actor_lr=1e-4", whether the actor's steps undo the start)
# WARM_SHAPE: the sizes instead of SHAPE2V2 (reuseone2v2: 64 updates an iteration)
ablate 2v2 shipped:1v1 "init_actor=opponent ${WARM:-actor_hold=500000}" "${WARM_SHAPE:-$SHAPE2V2} total_steps=${STEPS_2V2:-6000000}"
}
warmhold2v2() {  # warm2v2 with the actors held four times as long (actor_hold=2000000): whether the
# critics, whose loss still rose at 500k, need longer before the actors follow them. Predicted: the
# start (about 45 % against shipped:1v1) holds to 2M, then keeps more of it than warm2v2 did
# (Ran 2026-12-24, H200: 48.4 % at 1M, 8.3 % at 2.05M, 30.2 % at 6M: the start lost as soon as
# the actors learn.)
WARM="actor_hold=2000000" warm2v2
}
warmlr2v2() {  # warm2v2 with the actor learning a third as fast after its hold (actor_lr=1e-4): whether
# the actor's steps on a young critic undo the start. Predicted: a slower drop from the start
WARM="actor_hold=500000 actor_lr=1e-4" warm2v2
}
# (Ran 2026-12-25, H100: 8.9 / 18.7 / 26.1 / 30.3 / 36.9 / 39.9 % at 1-6M, 33,990 env steps/s: the start
# lost as at 3e-4 (6.4 % at 1M), then a steadier climb past warm2v2's 34.4 % and from scratch's 30.0 %.)
anchor2v2() {  # warm2v2 with the anchor term (actor_anchor=0.4: TD3+BC's alpha 2.5) keeping the actors
# near the start after the hold: whether the team keeps the start's 45 % and builds on it.
# Predicted: about 45 % from 1M, rising slowly (the anchor limits how far the actors move)
# (Ran 2026-12-24, H200: 38.2 / 43.9 / 47.7 / 47.0 / 46.8 / 49.8 % at 1-6M, 38,287 env steps/s.)
# (ANCHOR_MORE: further settings, e.g. "seed=1"; STEPS_2V2=20000000: 20M steps, about 9 minutes)
WARM="actor_hold=500000 actor_anchor=${ANCHOR:-0.4} ${ANCHOR_STEPS:+actor_anchor_steps=$ANCHOR_STEPS} ${ANCHOR_MORE:-}" warm2v2
}
anchordecay2v2() {  # anchor2v2 with the anchor decaying to 0 at 4M env steps (actor_anchor_steps):
# the start kept early, the actors free by the end. Predicted: anchor2v2's early figures, then above them
# (Ran 2026-12-24, H200: 32.4 / 38.6 / 34.6 / 12.3 / 24.1 / 30.8 %: lost once the weight is small.)
ANCHOR_STEPS=${ANCHOR_STEPS:-4000000} anchor2v2
}
anchorlo2v2() {  # anchor2v2 at half its weight (actor_anchor=0.2): more room to move from the start,
# where anchordecay2v2 lost it once the weight fell below 0.1. Predicted: a lower start than 0.4's
# 38 % at 1M, and above its 49.8 % by 6M if the freedom is used, else the decay's collapse
# (Ran 2026-12-24, H100: 25.8 / 39.9 / 43.6 / 41.1 / 41.0 / 42.7 % at 1-6M, 33,189 env steps/s.)
ANCHOR=0.2 anchor2v2
}
anchorhi2v2() {  # anchor2v2 at 2.5 times its weight (actor_anchor=1.0). Predicted: nearer the start's 48 %
# from 1M, rising less than 0.4's run by 6M (the anchor holds the actors closer)
ANCHOR=1.0 anchor2v2
}
# (Ran 2026-12-25, H100: 45.5 / 49.1 / 48.2 / 49.3 / 47.2 / 50.5 % at 1-6M, 33,026 env steps/s: the start
# kept, nothing built on it, as at 0.4.)
team2v2() {  # issue 4's 2v2 target through the reward: with the dense reward every player is paid for
# its own run at the ball (-dd), so both learners chase it (teammate_spread_out 0.47-0.52 in the 12M
# runs, 2026-12-25; the 1v1 opponents' 0.45-0.46). reward=team pays each its team's mean (mjx_soccer/env/reward.py): a player may
# hold back while its teammate goes. From scratch, against the dense run from scratch in the same
# shape (2026-12-24, H200: 7.2 / 15.9 / 26.6 / 27.8 / 30.3 / 30.0 % at 1-6M). Predicted: slower at
# 1M (each player's own -dd halved), more spread out, above 30.0 % by 6M if a second role is worth
# more than a second chaser; the same env steps/s
ablate 2v2 shipped:1v1 reward=team "$SHAPE2V2 total_steps=${STEPS_2V2:-6000000}"
}
teamone2v2() {  # anchorone2v2 (one learner anchored to the 1v1 agent, its teammate free: 43.2 % at 6M,
# 2026-12-25, H100) with reward=team. Predicted: above 43.2 % at 6M if the free player takes a
# second role when it is paid for its teammate's runs
ANCHOR_MORE="reward=team ${ANCHOR_MORE:-}" anchorone2v2
}
reuse2v2s() {  # issue 4's 2v2 target through the sample reuse. Every 2v2 run since 2026-12-22 trains at
# reuse 64 (32 updates of 8,192 per 4,096 env steps), the 1v1 runs at 128 and the authors at about 256;
# the rewards do not move the run from scratch (2026-12-25, H200: dense 30.0, team 29.2, sparse 33.9
# and 31.2 % at 6M), so the learning per env step might. First 64 updates per iteration (reuse 128,
# the same matches): predicted above 30.0 % from 2M, at about 0.75x the env steps/s (2v2's chunk
# at 32 updates: 45,096 env steps/s on an H200, 2026-12-25). Then 128 (reuse 256, the authors' and
# the TrainConfig default's): predicted above the first, at about 0.45x. `reuse2v2s first`: the
# first alone; `reuse2v2s second`: the second alone
# (The first ran 2026-12-25, H200: 12.3 / 26.9 / 32.1 / 31.8 / 35.8 / 36.7 % at 1-6M, seed 1 35.0 %
# at 6M, 23,206 env steps/s: ahead from 1M, +5.9 points at 6M on the seeds' mean, levelling off.)
local S="num_envs=4096 batch_size=8192 $CADENCE total_steps=${STEPS_2V2:-6000000}"
[ "${1:-}" = second ] || ablate 2v2 shipped:1v1 updates_per_iter=64 "$S"
[ "${1:-}" = first ] || ablate 2v2 shipped:1v1 updates_per_iter=128 "$S"
}
reuseone2v2() {  # anchorone2v2 (43.2 % at 6M, H100) at reuse 128 (64 updates an iteration): the two
# largest 2v2 levers so far together, the reuse's +5.9 points from scratch (36.7 and 35.0 % against
# 30.0 % at 6M, 2026-12-25, H200) and the anchored teammate's start. Predicted: above 43.2 % from
# 2M and near 49 % at 6M if the two add; about 0.6x anchorone2v2's env steps/s (about 8 minutes, H200)
WARM_SHAPE="num_envs=4096 batch_size=8192 updates_per_iter=64 $CADENCE" anchorone2v2
}
wide2v2() {  # issue 4's 2v2 target through the networks' size: every run so far uses the paper's
# trunks of 256 x 256; a 2v2 learner reads 36 features of four players through them. trunk_sizes=512,512
# (actor and critics). Predicted: above the run from scratch's 30.0 % at 6M if the critics lack the
# capacity to tell a good action from a bad one in 2v2; about 0.8x its env steps/s (the trunk's
# updates cost about four times the FLOPs; the chunk is mostly the physics)
ablate 2v2 shipped:1v1 trunk_sizes=512,512 "$SHAPE2V2 total_steps=${STEPS_2V2:-6000000}"
}
share2v2() {  # issue 4's 2v2 target through experience sharing: with the paper's split two thirds of each
# 2v2 learner's batch are the two 1v1 opponents' transitions (their game: both at the ball), a third
# its own. es_share=0.333 turns that round. Predicted: slower to 2M (in 1v1 ES is worth 51 points, the
# most of it early), above the run from scratch's 30.0 % by 6M if the opponents' game is what the
# team cannot learn past; the same env steps/s
ablate 2v2 shipped:1v1 es_share=0.333 "$SHAPE2V2 total_steps=${STEPS_2V2:-6000000}"
}
sparse2v2() {  # the sparse reward in 2v2 from scratch (in 1v1 with ES it learnt as fast as the dense,
# 2026-12-23; never run in 2v2): no shaping that makes both players chase. Predicted: near the dense
# run's 30.0 % at 6M, and more spread out
ablate 2v2 shipped:1v1 reward=sparse "$SHAPE2V2 total_steps=${STEPS_2V2:-6000000}"
}
# (Ran 2026-12-25, H200: 5.6 / 16.5 / 28.2 / 31.5 / 32.9 / 33.9 % at 1-6M, seed 1 (the same command with
# seed=1) 31.2 %; 39,805 env steps/s. team2v2: 29.2 %, teamone2v2: 41.5 %.)
anchorone2v2() {  # anchor2v2 with the anchor on the first learner only (actor_anchor_learners=1): one
# player keeps the 1v1 agent's game, its teammate learns freely beside it. The anchored runs stay
# at the start's level (47.5 / 50.0 % at 12M, 2026-12-24, H100): two copies of the opponent's
# chaser. Predicted: a dip while the free player relearns (from scratch: 7.2 % at 1M), then above
# 50 % if it finds a second role beside a teammate that already scores; about 5.5 minutes (H200)
ANCHOR_MORE="actor_anchor_learners=1 ${ANCHOR_MORE:-}" anchor2v2
}
# (Ran 2026-12-25, H100: 24.9 / 31.0 / 31.2 / 37.5 / 41.2 / 43.2 % at 1-6M, 33,082 env steps/s: the dip
# and a steady climb, still 2-6 points a million steps at 6M, under the all-anchored 49.8 %.)
longone2v2() {  # anchorone2v2 for 12M steps: whether its climb (43.2 % at 6M, rising) passes the
# all-anchored runs' 47.5-50.0 % at 12M. Predicted: about 55 % at 12M if the climb slows by half
STEPS_2V2=${STEPS_2V2:-12000000} RUN_SUFFIX=_long anchorone2v2  # its own folder: a run_dir resumes only as it was
}
# (Ran 2026-12-25, H200, beside longlr2v2: 41.4 % at 6M, 45.1 / 44.4 / 44.6 % at 10-12M, level; its final
# team lost to shipped:2v2 on the CPU, 37.2 against 57.6 % of 500 matches, -0.204 +- 0.043 goals a match.)
together() {  # the plans given, at the same time on the one GPU: one process each (a subshell), each
# allowed MEM_SHARE (0.45) of the card's memory and its own compilation cache (JAX writes cache files
# without a lock unless eviction is on); returns when all have ended
local p pids=()
for p in "$@"; do
  step "together: $p"
  ( export XLA_PYTHON_CLIENT_MEM_FRACTION=${MEM_SHARE:-0.45} JAX_COMPILATION_CACHE_DIR=$J/cache_$p; $p ) &
  pids+=($!)
done
wait "${pids[@]}"
}
longlr2v2() {  # warmlr2v2 for 12M steps: whether its climb (39.9 % at 6M, 3-7 points a million steps)
# passes them. Predicted: about 55 % at 12M, the same reasoning
STEPS_2V2=${STEPS_2V2:-12000000} RUN_SUFFIX=_long warmlr2v2
}
# (Ran 2026-12-25, H200, beside longone2v2: 34.0 % at 6M, 38.6 / 42.6 / 38.2 % at 10-12M, level.)
shipanchor2v2() {  # issue 4's 2v2 target: anchor2v2's run with two seeds for STEPS_2V2 (12M by default),
# then its selection (the paper's, as target2v2's), so that the anchored team ships as a selection.
# shipped:2v2 since 2026-12-24 is anchor2v2's final team (49.8 % at 6M, one seed). Predicted:
# both seeds near 50 % by 6M, a little higher by 12M; about 12 minutes with the selection (H200;
# an estimate from two-seed 1v1 runs, not measured)
# (Ran 2026-12-24, H100: 47.5 and 50.0 % at 12M, level from 3M; 35,862 env steps/s over both seeds,
# 916 s to the end of training, the selection 321 s; its pick, seed0@10842112, 48.6 % in 62,000
# fresh matches, tied the shipped team on the CPU.)
step "2v2 anchored (init_actor=opponent actor_anchor=${ANCHOR:-0.4}), 2 seeds, ${STEPS_2V2:-12000000} steps, then its selection"
python3 -m mjx_soccer.train stage=2v2 opponent=shipped:1v1 init_actor=opponent actor_hold=500000 \
  actor_anchor=${ANCHOR:-0.4} num_seeds=2 $SHAPE2V2 total_steps=${STEPS_2V2:-12000000} run_dir=/tmp/cur/anchor2v2 \
  2>&1 | quiet >> "$J/curriculum.log"
[ "${SELECT:-1}" = 1 ] && select_run anchor2v2
}
warm1v1() {  # issue 4's 1v1 target: the learner starts as the frozen 1v0 agent (init_actor=opponent:
# an opponent head with zero trunk rows), its actor held for the first 500k env steps. hct1v1's
# seed 0 alone is the baseline (60.7 / 70.8 / 72.4 / 76.3 / 79.3 / 78.7 % at 1-6M, 2026-12-24,
# H200). Predicted: ahead of it from 1M (the 1v0 agent already scores alone), the same plateau
# or above it if the losses left are kick-offs a stronger start wins
# (Ran 2026-12-24, H200: 48.1 / 65.3 / 68.1 / 75.3 / 75.0 / 74.0 %, under the baseline throughout.)
ablate 1v1 shipped:1v0 "init_actor=opponent ${WARM:-actor_hold=500000}" "$SHAPE256 total_steps=${STEPS_1V1:-6000000}"  # WARM: as warm2v2's
}
share1v1() {  # issue 4: 1v1 with three quarters of each batch from the 1v0 opponent's buffer
# (es_share=0.75; the paper's ES: half), otherwise as the 2026-12-23 curriculum's 1v1 (68.6 % at 9M,
# H100; es=false 17.9 %, so the shared part carries most of the learning), against shipped:1v0,
# no selection. Predicted: the same env steps/s (the batch size stays), faster early learning;
# whether the plateau rises is the question. About 5.5 minutes
ablate 1v1 shipped:1v0 es_share=0.75 "$SHAPE1V1 total_steps=${STEPS_1V1:-9000000} $AT005"
}

reuse2v2() {  # issue 4: target2v2 (71.0 % at 8M and 10M, flat from 8M; reuse 64, 34,198 env steps/s,
  # 2026-12-22, H100) with 64 updates of 8,192 per 4,096 env steps instead of 32. fast2v2 (more
  # steps at less precision) learnt less; this tries more learning per step. Predicted: the 2v2
  # chunk is mostly collection (four players' physics), so about 0.85x its env steps/s (10M in
  # about 10 minutes); whether success passes 71 % is the question. UPDATES_2V2, STEPS_2V2 vary it
UPDATES_2V2=${UPDATES_2V2:-64} target2v2 reuse2v2
}

seeds64() {  # issue 3: fast64's chunk with 2 and 4 seeds (1 seed: 87,906 env steps/s, 2026-12-22, H100;
  # 4 seeds at 16 x 32,768: 133,514). Predicted from seeds1v1 (float32, 2026-12-21, H200: 57k, 67k, 74k
  # for 1, 2, 4 seeds): about 1.2x and 1.3x one seed, so 4 seeds past 100k in the shape that learns
local P="python3 benchmarks/train_profile.py --stage 1v1 --num-envs 4096 --batch-size 8192 --updates 64 --iters 5 --json $J/speed1v1.jsonl"
# Measured (2026-12-23, H100): 110,695 (2 seeds) and 121,599 (4 seeds)
step "train_profile 1v1 4,096 x (8,192 x 64) chunks, bf16 and 1/120 s, 2 and 4 seeds"
{ $P --num-seeds 2 --parts chunk --set compute_dtype=bfloat16 --set physics_timestep=1/120
  $P --num-seeds 4 --parts chunk --set compute_dtype=bfloat16 --set physics_timestep=1/120
} 2>&1 | quiet >> "$J/profile.log"
}

twoseeds1v1() {  # issue 4's 1v1 target (>= 82.5 % in <= 10 minutes) with two seeds in one program: 9M
  # steps each against shipped:1v0 (one seed, features=authors, the default now: 85.5 % at 9M,
  # authors1v1, 2026-12-22, H200), then the selection over both seeds' snapshots; 2 seeds ran 67k
  # env steps/s together (2026-12-21, H200)
step "1v1 against shipped:1v0, 2 seeds (4,096 matches each, 64 x 8,192, 9M steps each), then its selection"
$TR stage=1v1 opponent=shipped:1v0 updates_per_iter=64 num_seeds=2 total_steps=9000000 $AT005 run_dir=/tmp/cur/1v1s2 \
  2>&1 | quiet >> "$J/curriculum.log"
[ "${SELECT:-1}" = 1 ] && select_run 1v1s2
}

authors1v1() {  # issues 4, 6: the authors' observation against the opponent the v1 1v1 run faced (the
  # shipped 1v0 agent, trained with v1, acting on its own observation); predicted: above v1's 75 % at 9M
step "1v1 features=authors against shipped:1v0 (4,096 matches, 64 x 8,192, 9M steps), then its selection"
$TR stage=1v1 opponent=shipped:1v0 features=authors updates_per_iter=64 total_steps=9000000 $AT005 \
  run_dir=/tmp/cur/authors1v1 2>&1 | quiet >> "$J/curriculum.log"
[ "${SELECT:-1}" = 1 ] && { select_run authors1v1
  step "payoff: the shipped v1 1v1 agent against authors1v1's selection, each on its own observation"
  python3 -m mjx_soccer.evaluate shipped:1v1@0 /tmp/cur/authors1v1@0 episodes=1000 out=/tmp/cur/authors1v1/vs_v1 \
    2>&1 | quiet >> "$J/curriculum.log"; }
}

batch1v1() {
step "train_profile chunk, 1v1 at 4,096 matches, reuse 128: 64 x 8,192, 32 x 16,384, 16 x 32,768"
for bu in "8192 64" "16384 32" "32768 16"; do
  set -- $bu
  python3 benchmarks/train_profile.py --stage 1v1 --num-envs 4096 --batch-size $1 --updates $2 --iters 5 \
    --parts chunk --json "$J/batch1v1.jsonl" 2>&1 | quiet >> "$J/profile.log"
done
}

seeds1v1() {  # issue 3's 1v1 throughput target counted over the seeds of one program (the paper trains 5
  # seeds): the 1v1 chunk at the defaults (4,096 matches per seed, 64 x 8,192, reuse 128) with 1, 2 and
  # 4 seeds; six 1v0 seeds ran 1.93x one seed's env steps/s (fifth session, H200)
step "train_profile chunk, 1v1 at 4,096 matches per seed, 64 x 8,192: 1, 2 and 4 seeds"
for k in 1 2 4; do
  python3 benchmarks/train_profile.py --stage 1v1 --num-envs 4096 --batch-size 8192 --updates 64 --num-seeds $k \
    --iters 5 --parts chunk --json "$J/seeds1v1.jsonl" 2>&1 | quiet >> "$J/profile.log"
done
}

coarse() {  # issue 2: the fifteenth session's two exact-physics levers (a line search of 2 steps, the
  # ball's contacts with the nearest post and arm only; both the default since then, from CPU
  # timings), then the 1/120 s physics step (6 substeps; passes every parity quantity); one
  # env_sps call per scenario timing, interleaved: the default, the arena before both levers,
  # each lever alone, 1/120 s
step "env_sps 1v1, 2v2 at 65,536 matches: defaults against before (ls 4, every contact), ls 4, every contact, physics 1/120 s"
for sc in 2v2 1v1; do
  python3 benchmarks/env_sps.py --scenarios $sc --batch-sizes 65536 --steps 40 --repeats 3 --dm-control-steps 0 \
    --json $J/coarse.jsonl --against ls_iterations=4,nearest_contacts=false --against ls_iterations=4 \
    --against nearest_contacts=false --against physics_timestep=1/120 2>&1 | quiet >> "$J/env_sps.log"
done
}

blockmass() {  # issue 2: the eighteenth session's arena (the mass matrix factored and solved tree by tree in
  # elementwise code, block_mass, the default since; the solver's start context kept) against
  # block_mass=false (MJX's dense Cholesky and triangular solves: batched cuSOLVER/cuBLAS kernels)
  # and the 1/120 s physics step; the seventeenth session's H100 rows: 375,341 / 620,690 (2v2),
  # 798,083 / 1,322,179 (1v1). Also CG with one line-search step (passes the parity table, 76 KB
  # fewer of a 695 KB physics step on the CPU: twentieth session; predicted about 1.1x).
step "env_sps 2v2, 1v1 at 65,536 matches: defaults against block_mass=false, physics 1/120 s and ls_iterations=1"
for sc in 2v2 1v1; do
  python3 benchmarks/env_sps.py --scenarios $sc --batch-sizes 65536 --steps 40 --repeats 2 --dm-control-steps 0 \
    --json $J/blockmass.jsonl --against block_mass=false --against physics_timestep=1/120 \
    --against ls_iterations=1 2>&1 | quiet >> "$J/env_sps.log"
done
}

leancarry() {  # issue 2: lean_carry (the substep scan carries qpos, qvel, the warm start and the clock instead
  # of all of mjx.Data, rebuilding the rest from the control step's input; bit-identical physics). On the
  # 2-core CPU it cut XLA's bytes 546 -> 525 KB per 2v2 match step and ran 1.05x (2v2, batch 64); predicted
  # about 1.04x on a GPU, where the arena is bound by memory traffic (thirty-third session).
step "env_sps 2v2, 1v1 at 65,536 matches: defaults against lean_carry=true, alone and with physics 1/120 s"
for sc in 2v2 1v1; do
  python3 benchmarks/env_sps.py --scenarios $sc --batch-sizes 65536 --steps 40 --repeats 2 --dm-control-steps 0 \
    --json $J/leancarry.jsonl --against lean_carry=true --against physics_timestep=1/120 \
    --against lean_carry=true,physics_timestep=1/120 2>&1 | quiet >> "$J/env_sps.log"
done
}

h100arena() {  # issue 2's targets are stated for an H100: the arena, default against the one before the
  # fifteenth session's levers (ls 4, every contact), measured on an H100 only (the H200's: 2026-12-15)
nvidia-smi --query-gpu=name --format=csv,noheader | grep -q H100 || { step "h100arena skipped: not an H100"; return; }
step "env_sps 2v2, 1v1 at 65,536 matches on the H100: defaults against ls 4 + every contact"
for sc in 2v2 1v1; do
  python3 benchmarks/env_sps.py --scenarios $sc --batch-sizes 65536 --steps 40 --repeats 2 --dm-control-steps 0 \
    --json $J/h100arena.jsonl --against ls_iterations=4,nearest_contacts=false 2>&1 | quiet >> "$J/env_sps.log"
done
}

payoff_pool() {  # prints the payoff plans' pool: target1v1's snapshots when that run is here, else a
  # folder of 16 copies of OLD1V1, the shipped 1v1 agent of the earlier timings (payoff_sps spreads
  # 16 agents over its one file; today's shipped:1v1 holds a team of two)
local pool=/tmp/cur/1v1/snapshots
ls $pool/*.msgpack > /dev/null 2>&1 || { pool=$J/pool1v1; mkdir -p $pool; cp $OLD1V1 $pool/1v1.msgpack; }
echo $pool
}

compilepar() {  # issue 4's payoff target (<= 60 s with compilation): XLA's LLVM compilation in parallel
# threads (--xla_gpu_enable_llvm_module_compilation_parallelism=true: off in XLA's defaults, among NVIDIA
# JAX-Toolbox's recommended flags), against none, alternating twice on one machine. XLA's compilation of
# this call took 21.7 and 38.0 s on two H200s (2026-12-22, 2026-12-25), the warm call 46.4 and 47.2 s.
# Predicted: XLA's share well under half with the host's 16 cores, the warm call within 2 %. Then
# XLA's fusion autotuner off (--xla_gpu_experimental_enable_fusion_autotuner=false: it times Triton
# against the native emitter for fusions; reported to add minutes to some programs' compilation,
# tue-bmd/zea#599) with Triton's GEMMs off (the dots fall back to cuBLAS, no Triton candidates to
# time). Predicted: less compilation, the warm call within 2 % (the networks' dots are small). About
# 12 minutes; a flag this jaxlib's XLA does not know aborts its process (its rows missing from
# payoff_sps.log)
local pool f=--xla_gpu_enable_llvm_module_compilation_parallelism=true
local t="--xla_gpu_experimental_enable_fusion_autotuner=false --xla_gpu_enable_triton_gemm=false"
pool=$(payoff_pool)
payoff $pool 32768; payoff $pool 32768 $f; payoff $pool 32768; payoff $pool 32768 $f; payoff $pool 32768 "$t"
}

payoffslots() {  # issue 4's payoff target (16 agents, 1,000 matches per pairing, <= 60 s with compilation)
  # with the fifteenth session's faster arena, at 16,384 and 32,768 slots, 16,384 without XLA's
  # autotuning of the dots (level 0: compilation time, which the target counts), and 8,192. A
  # simulation of the loop (sixteenth session's model of match lengths) puts 16,384 at 0.81x the loop
  # time of 32,768 (the seventh session's 94.3 s used 32,768) if the batch runs as fast per match.
local pool; pool=$(payoff_pool)
payoff $pool 16384; payoff $pool 32768; payoff $pool 16384 --xla_gpu_autotune_level=0; payoff $pool 8192
}

payoffnext() {  # issue 4's payoff target after payoffslots's first H100 rows (2026-12-15: 85.4 s at
  # 32,768 slots, 58.0 s warm, 27-32 s compilation): the 1/120 s physics step (passes parity; 1.66x
  # the 1v1 arena on the H100; predicted about 63 s), no autotuning of the dots, and 8,192 slots
local pool; pool=$(payoff_pool)
payoff $pool 32768 "" --set=physics_timestep=1/120; payoff $pool 32768 --xla_gpu_autotune_level=0; payoff $pool 8192
}

payoffpair() {  # issue 4: the default arena and the 1/120 s one on the same card (2026-12-21, H200: 53.9 s
  # at 1/120 s; the default at 32,768 slots was not timed on that card), both with XLA's autotuning
local pool; pool=$(payoff_pool)
payoff $pool 32768; payoff $pool 32768 "" --set=physics_timestep=1/120
}

bestarena() {  # issue 2's targets count the best batch size and any physics step that passes parity:
  # the default arena, the 1/120 s physics step (6 substeps instead of 10; passes every parity
  # quantity, twelfth session; predicted 1.6-1.7x) and the arena before the fifteenth session's
  # levers, interleaved in one process per scenario, on whichever card comes (the name is printed)
step "env_sps 2v2, 1v1 at 65,536 matches: defaults against physics 1/120 s and ls 4 + every contact"
for sc in 2v2 1v1; do
  python3 benchmarks/env_sps.py --scenarios $sc --batch-sizes 65536 --steps 40 --repeats 2 --dm-control-steps 0 \
    --json $J/bestarena.jsonl --against physics_timestep=1/120 --against ls_iterations=4,nearest_contacts=false \
    2>&1 | quiet >> "$J/env_sps.log"
done
}

arenaprofile() {  # issue 2: where a physics step's time goes on the GPU, with the corrected profile
  # (every stage kept; the second session's GPU profile counted collision and constraints as solver)
step "env_profile 2v2 at 65,536 matches (the defaults)"
python3 benchmarks/env_profile.py --scenario 2v2 --batch 65536 --cost 2>&1 | quiet >> "$J/env_profile.log"
}

payoff() {  # $1: a folder of snapshots (none or empty: random agents, whose matches all run to the time
  # limit); $2: slots (default 32,768); $3: XLA flags for this run; further arguments go to payoff_sps.py
local pool=${1:-} slots=${2:-32768} flags=${3:-}
shift $(( $# < 3 ? $# : 3 ))
step "payoff benchmark: 16 agents of ${pool:-random weights}, 1,000 episodes per pairing, $slots slots $* XLA_FLAGS='$flags'"
XLA_FLAGS="${XLA_FLAGS:-} $flags" python3 benchmarks/payoff_sps.py ${pool:+--pool "$pool"} --agents 16 --episodes 1000 \
  --slots $slots "$@" 2>&1 | quiet >> "$J/payoff_sps.log"
}

solvers() {
step "env_sps: Newton with 2 iterations against CG with 3 (the defaults)"
B="python3 benchmarks/env_sps.py --scenarios 2v2,1v1 --batch-sizes 65536 --steps 40 --repeats 2 --dm-control-steps 0"
$B --set solver=newton --solver-iterations 2 2>&1 | quiet >> "$J/env_sps.log"
$B 2>&1 | quiet >> "$J/env_sps.log"
}

learning() {  # $1: batch_size, $2: lr_per_seed (one learning rate per seed, actor and critic), $3: env steps
n=$(echo "$2" | tr ',' '\n' | wc -l)
step "1v0, batch_size=$1, $n seeds at lr_per_seed=$2, $3 steps"
python3 -m mjx_soccer.train stage=1v0 batch_size=$1 num_seeds=$n lr_per_seed=$2 total_steps=$3 \
  snapshot_every=40000 eval_every=1000000 run_dir=/tmp/cur/b$1 2>&1 | quiet >> "$J/curriculum.log"
}

gl_probe() {  # issue 5: which EGL pieces the device image has (its libEGL was missing on 2026-12-13)
step "GL probe"
{ ldconfig -p | grep -i -E "egl|libGL|osmesa"; timeout 30 find /usr /lib /lib64 /etc /opt \( -name "libEGL*" -o -name "*nvidia*.json" \
  -o -name "libOSMesa*" \) 2>/dev/null | head -40; } > "$J/gl_probe.log" 2>&1
}

render_probe() {  # issue 5: a GIF through the NVIDIA EGL driver, with glvnd's loader carried in .gl/
nv=$(timeout 30 find /usr/lib /usr/lib64 /lib /usr/local -name "libEGL_nvidia.so.0" 2>/dev/null | head -1)
if [ -z "$nv" ] || [ ! -f .gl/libEGL.so.1 ]; then step "render probe skipped: libEGL_nvidia '$nv', .gl/ carried?"; return; fi
step "render probe: EGL through $nv"
printf '{"file_format_version": "1.0.0", "ICD": {"library_path": "%s"}}\n' "$nv" > "$J/10_nvidia.json"
LD_LIBRARY_PATH="$PWD/.gl:$(dirname "$nv"):${LD_LIBRARY_PATH:-}" __EGL_VENDOR_LIBRARY_FILENAMES="$J/10_nvidia.json" \
  MUJOCO_GL=egl timeout 300 python3 -m mjx_soccer.render shipped:1v0 format=1v0 matches=1 seconds=3 mp4=false \
  gif=true out="$J/video" 2>&1 | quiet >> "$J/render.log"
}

profile() {  # issue 3: where an iteration's time goes (benchmarks/train_profile.py), kernels from a trace
P="python3 benchmarks/train_profile.py --json $J/profile.jsonl"
step "train_profile: 1v0 defaults, with a trace"
$P --trace /tmp/trace_1v0 2>&1 | quiet >> "$J/profile.log"; rm -rf /tmp/trace_1v0
}

profile_more() {
P="python3 benchmarks/train_profile.py --json $J/profile.jsonl"
step "train_profile: 1v0 with 4 seeds, 1v0 with bf16 matmuls, 1v1 4096 x 8192 x 32 with a trace"
{ $P --num-seeds 4 --parts chunk
  JAX_DEFAULT_MATMUL_PRECISION=bfloat16 $P --parts chunk
  $P --stage 1v1 --num-envs 4096 --batch-size 8192 --updates 32 --iters 5 --trace /tmp/trace_1v1; } 2>&1 | quiet >> "$J/profile.log"
rm -rf /tmp/trace_1v1
}

T1="python3 -m mjx_soccer.train stage=1v0 $CADENCE"
learn256() {  # issue 3's 10-minute question at the 3e-4 default, reuse 256
step "1v0 defaults (reuse 256), 3 seeds, 5M steps"
$T1 num_seeds=3 total_steps=5000000 run_dir=/tmp/cur/r256 2>&1 | quiet >> "$J/curriculum.log"
}

learn64() {  # the same at 4,096 matches and reuse 64
step "1v0 at 4,096 matches, 32 x 8,192 (reuse 64), 2 seeds, 16M steps"
python3 -m mjx_soccer.train stage=1v0 eval_every=2000000 snapshot_every=80000 num_seeds=2 num_envs=4096 \
  batch_size=8192 updates_per_iter=32 total_steps=16000000 run_dir=/tmp/cur/r64 2>&1 | quiet >> "$J/curriculum.log"
}

CMDBUF="--xla_gpu_enable_command_buffer=FUSION,CUBLAS,CUBLASLT,CUSTOM_CALL,CUDNN,WHILE,CONDITIONAL"
evallatency() {  # issues 3 and 4's wall-clock: a run's evaluations (1,000 matches, 2v2 at 0.05 s: up
# to 900 control steps of 10 physics steps, launch-bound) took 8.7 s each of a 6M-step 2v2 run's 289 s
# (2026-12-25, H100: 6 of them, 18 %). The 2v2 runs' shape, random agents (every match to the time limit),
# the evaluation compiled with CUDA graphs over the loop's body (XLA's command buffers with WHILE and
# CONDITIONAL, for that program alone) beside the default, in one process; then 1v1's. Predicted: the
# graphs' call several times faster (launches, not bandwidth, bound it). About 6 minutes
local o="--eval-option ${CMDBUF#--}" P="python3 benchmarks/train_profile.py --parts chunk --iters 5 --repeats 2 --eval-episodes 1000 --json $J/evallatency.jsonl"
step "train_profile 2v2 and 1v1: the evaluation with and without $CMDBUF"
$P --stage 2v2 --num-envs 4096 --batch-size 8192 --updates 32 $o 2>&1 | quiet >> "$J/profile.log"
$P --stage 1v1 --num-envs 4096 --batch-size 8192 --updates 64 $o 2>&1 | quiet >> "$J/profile.log"
}
# (Ran 2026-12-25, H200, 2v2 only (the budget ended): 8.81 s a call by default, 8.71 s with the graphs
# (1.01x), compilation 58.2 and 54.7 s: launches do not bound it; 0.98 ms a physics step at 1,000 matches.)

speed_profile() {  # issue 3: the profile shows the GPU idle 44 % of a chunk (launch-bound updates)
P="python3 benchmarks/train_profile.py --json $J/speed.jsonl"
step "train_profile 1v0 defaults: as built, then its chunk with XLA_FLAGS=$CMDBUF"
$P 2>&1 | quiet >> "$J/profile.log"
XLA_FLAGS="$CMDBUF" $P --parts chunk 2>&1 | quiet >> "$J/profile.log"
}

faster_flags() {  # $CMDBUF if speed_profile found its chunk more than 5 % faster, else nothing
python3 - "$J/speed.jsonl" "$CMDBUF" <<'PY'
import json, sys
try:
    rows = [json.loads(l) for l in open(sys.argv[1])]
except OSError:
    rows = []
print(sys.argv[2] if len(rows) == 2 and rows[1]["env_sps"] > 1.05 * rows[0]["env_sps"] else "")
PY
}

speed() {
speed_profile
flags=$(faster_flags)
step "1v0 defaults, 1 seed, 8M steps, XLA_FLAGS='$flags'"
XLA_FLAGS="$flags" $T1 eval_every=1000000 run_dir=/tmp/cur/s1 2>&1 | quiet >> "$J/curriculum.log"
}

taus() {  # README known limits (2026-12-18): 64 updates per 1,024 env steps move the target networks
  # 16x more slowly per env step than the authors' one update per env step at the same tau. 1v0 at
  # the defaults, two seeds in one program per tau: 0.005 (the default), 0.02 and 0.08 (16 x 0.005),
  # 3M steps each (at tau 0.005 with features=authors, the default now: 100 % and 99.6 % at 3M, the
  # authors plan, 2026-12-21, H200; v1's 65.8-99.8 % in three H100 runs)
for tau in 0.005 0.02 0.08; do
  step "1v0 defaults, 2 seeds, tau=$tau, 3M steps"
  $T1 num_seeds=2 tau=$tau total_steps=3000000 run_dir=/tmp/cur/tau$tau 2>&1 | quiet >> "$J/curriculum.log"
done
}

nstep() {  # $1: n_step; with the command-buffer flags where speed_profile found them faster
flags=$(faster_flags)
step "1v0 defaults, 1 seed, n_step=$1, 4M steps, XLA_FLAGS='$flags'"
XLA_FLAGS="$flags" $T1 n_step=$1 total_steps=4000000 eval_every=1000000 run_dir=/tmp/cur/n$1 2>&1 \
  | quiet >> "$J/curriculum.log"
}

for PLAN in "${@:-curriculum}"; do  # several plans run one after another
case "$PLAN" in
  curriculum) throughput; curriculum; payoff /tmp/cur/1v0/snapshots ;;
  tune) gl_probe; render_probe; learning 4096 0.0001,0.0001,0.0003,0.0003,0.001,0.001 3000000; payoff
        learning 16384 0.0003,0.0003,0.001,0.001 3000000; throughput ;;
  solvers) solvers ;;
  speed) speed ;;
  speed_profile) speed_profile ;;
  next) speed_profile; nstep 1; nstep 3; payoff /tmp/cur/n3/snapshots ;;
  repro) repro ;;
  repro1v1) repro1v1 ;;
  ablate1v1) ablate1v1 ;;
  ablate2v2) ablate2v2 ;;
  repro2v2) repro2v2 ;;
  levers_repro) levers; FAST=$(faster_overrides); repro ;;
  ablations) ablations ;;
  targets) target2v2; target1v1 ;;
  target2v2) target2v2 ;;
  target1v1) target1v1 ;;
  startup) startup ;;
  batch1v1) batch1v1 ;;
  taus) taus ;;
  seeds1v1) seeds1v1 ;;
  unroll) unroll ;;
  coarse) coarse ;;
  h100arena) h100arena ;;
  blockmass) blockmass ;;
  leancarry) leancarry ;;
  arenaprofile) arenaprofile ;;
  bestarena) bestarena ;;
  payoffnext) payoffnext ;;
  payoffpair) payoffpair ;;
  payoffslots) payoffslots ;;
  compilepar) compilepar ;;
  evallatency) evallatency ;;
  authors) authors ;;
  speed1v1) speed1v1 ;;
  speed1v1pair) speed1v1pair ;;
  speed1v1rest) speed1v1rest ;;
  twoseeds1v1) twoseeds1v1 ;;
  fast1v1) fast1v1 ;;
  fast64) fast64 ;;
  fast2v2) fast2v2 ;;
  seeds64) seeds64 ;;
  reuse2v2) reuse2v2 ;;
  reuse1v1) reuse1v1 ;;
  anneal) anneal ;;
  ship1v1) ship1v1 ;;
  steps1v1) steps1v1 ;;
  share1v1) share1v1 ;;
  lr1v1) lr1v1 ;;
  hct1v1) hct1v1 ;;
  gamma1v1) gamma1v1 ;;
  ct1v1) ct1v1 ;;
  warm2v2) warm2v2 ;;
  warm1v1) warm1v1 ;;
  warmhold2v2) warmhold2v2 ;;
  warmlr2v2) warmlr2v2 ;;
  anchor2v2) anchor2v2 ;;
  anchordecay2v2) anchordecay2v2 ;;
  shipanchor2v2) shipanchor2v2 ;;
  anchorlo2v2) anchorlo2v2 ;;
  anchorhi2v2) anchorhi2v2 ;;
  anchorone2v2) anchorone2v2 ;;
  longone2v2) longone2v2 ;;
  longlr2v2) longlr2v2 ;;
  longpair2v2) together longone2v2 longlr2v2 ;;
  team2v2) team2v2 ;;
  teamone2v2) teamone2v2 ;;
  sparse2v2) sparse2v2 ;;
  rewards2v2) team2v2; teamone2v2; sparse2v2 ;;
  reuse2v2s) reuse2v2s ;;
  share2v2) share2v2 ;;
  wide2v2) wide2v2 ;;
  levers2v2) reuse2v2s first; share2v2; wide2v2 ;;
  reuse256v2) reuse2v2s second ;;
  reuseone2v2) reuseone2v2 ;;
  reuse256one2v2) reuse2v2s second; reuseone2v2 ;;
  bf16train) bf16train ;;
  v1pair) v1pair ;;
  authors1v1) authors1v1 ;;
  select1v1) select_run 1v1 ;;
  select2v2) select_run 2v2 ;;
  learn) profile; learn256; payoff /tmp/cur/r256/snapshots; learn64; profile_more ;;
  *) step "unknown plan $PLAN"; exit 2 ;;
esac
done
step done
touch "$J/done"
