# Stage 3: two learners against the selected frozen 1v1 team (needs the curriculum).
stage: 2v2
buffer_size: 2500000
random_steps: 10000
learning_starts: 10000
# Default opponent: the 1v1 team that ships with the package (mjx_soccer/agents/shipped/); the
# curriculum passes its own selection instead.
opponent: shipped:1v1
