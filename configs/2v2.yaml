# Stage 3: two learners against the selected frozen 1v1 team (needs the curriculum).
stage: 2v2
buffer_size: 2500000
random_steps: 10000
learning_starts: 10000
# HCT, the paper's 2v2 scheme (DR + ES + HCT): trained at a 0.1 s control step, evaluated at
# eval_control_timestep (0.05 s). Worth about 10 points against the 1v1 team (benchmarks/RESULTS.md,
# 2026-12-23, plan ablate2v2); control_timestep=0.05 trains without it.
control_timestep: 0.1
# Default opponent: the 1v1 team that ships with the package (mjx_soccer/agents/shipped/); the
# curriculum passes its own selection instead.
opponent: shipped:1v1
