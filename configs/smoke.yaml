# A tiny run that finishes on a 2-core CPU in a few minutes: every artefact, nothing learnt.
num_envs: 8
total_steps: 800
batch_size: 64
updates_per_iter: 2
buffer_size: 4096
random_steps: 160
learning_starts: 80
head_sizes: [16, 16]
trunk_sizes: [32, 32]
time_limit: 2.0
iters_per_chunk: 10
eval_episodes: 8
eval_every: 400
checkpoint_every: 320
snapshot_every: 80
# The curriculum's selections at smoke size (python -m mjx_soccer.curriculum preset=smoke).
selection:
  task_episodes: 8
  payoff_episodes: 8
  max_finalists: 3
  slots: 64
