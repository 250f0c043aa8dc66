# Stage 1: one learner scores into an empty goal. GPU defaults; sample reuse
# updates_per_iter * batch_size / num_envs = 64 * 4096 / 1024 = 256 transitions per env step,
# as the authors' one 256-sample update per env step.
stage: 1v0
num_envs: 1024
total_steps: 8000000
batch_size: 4096
updates_per_iter: 64
buffer_size: 2000000
random_steps: 50000
learning_starts: 10000
eval_every: 2000000
checkpoint_every: 2000000
