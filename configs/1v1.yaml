# Stage 2: one learner against the selected frozen 1v0 agent (needs the curriculum).
stage: 1v1
buffer_size: 2500000
random_steps: 10000
learning_starts: 10000
