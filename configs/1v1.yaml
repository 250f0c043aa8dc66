# Stage 2: one learner against the selected frozen 1v0 agent (needs the curriculum).
stage: 1v1
buffer_size: 2500000
random_steps: 10000
learning_starts: 10000
# HCT: trained at a 0.1 s control step, evaluated at eval_control_timestep (0.05 s). Not the
# paper's 1v1 (it used HCT in 2v2 only), but here 8-24 points ahead of 0.05 s at every evaluation
# to 5M in two seeds, and ahead of 0.05 s's 9M finish at 4M (benchmarks/RESULTS.md, 2026-12-24,
# plans hct1v1 and ship1v1 with CT1V1=0.1); control_timestep=0.05 trains as the paper.
control_timestep: 0.1
# Default opponent: the 1v0 agent that ships with the package (mjx_soccer/agents/shipped/); the
# curriculum passes its own selection instead.
opponent: shipped:1v0
