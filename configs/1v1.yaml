# Stage 2: one learner against the selected frozen 1v0 agent (needs the curriculum).
stage: 1v1
buffer_size: 2500000
random_steps: 10000
learning_starts: 10000
# Default opponent: the 1v0 agent that ships with the package (mjx_soccer/agents/shipped/); the
# curriculum passes its own selection instead.
opponent: shipped:1v0
