"""One MJX physics step: MJX's own pipeline, with a leaner start of the constraint solver.

`step(m, d)` runs exactly what `mjx.step` runs for this arena (Euler integration, the JAX backend)
except at the solver's start. MJX's `solver.solve` builds a warm-start context and a smooth-start
context, keeps only their costs to pick the better starting acceleration, and then builds the
chosen context a third time from scratch (`Context.create`: J·qacc, M·qacc and the constraint
update, cone terms included). Here the chosen one of the two contexts already built is kept (a
select per field) and only its gradient is computed: the same numbers, bit for bit
(tests/test_env.py), with one constraint evaluation fewer per physics step.

`unroll_solver=True` also runs the solver's iterations as straight-line code instead of MJX's
while loop, whose predicate a GPU evaluates on the host every iteration: `opt.iterations` copies of
MJX's own loop body, each applied only where MJX's loop condition still holds. So each match gets
the iterations it would get from the while loop under vmap (which also runs every element until
all are done and keeps the finished ones unchanged). Measured on an H100 (benchmarks/RESULTS.md,
eighth session): the 1v0 training chunk ran at 1.001x the while loop's speed, so those round trips
cost nothing measurable there; the option stays off.

This module calls MJX's internals (mujoco.mjx._src, pinned by mujoco-mjx==3.17.0): its forward
pass as `mujoco.mjx._src.forward.forward` composes it, with `solver.solve`'s loop and body.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import mujoco
from mujoco import mjx
from mujoco.mjx._src import forward as _forward
from mujoco.mjx._src import math as _math
from mujoco.mjx._src import sensor as _sensor
from mujoco.mjx._src import solver as _solver
from mujoco.mjx._src.types import DisableBit, IntegratorType, SolverType


def _initial_context(m: mjx.Model, d: mjx.Data) -> tuple[mjx.Data, _solver.Context]:
    """solver.solve's start: the warm or smooth acceleration, whichever costs less, and its context.

    MJX builds both contexts without gradients, compares their costs and calls Context.create on
    the winner; the winner's constraint terms are the ones already built, so they are kept."""
    if m.opt.disableflags & DisableBit.WARMSTART:
        d = d.replace(qacc=d.qacc_smooth)
        return d, _solver.Context.create(m, d)
    warm = _solver.Context.create(m, d.replace(qacc=d.qacc_warmstart), grad=False)
    smooth = _solver.Context.create(m, d.replace(qacc=d.qacc_smooth), grad=False)
    use_warm = warm.cost < smooth.cost
    ctx = jax.tree.map(lambda a, b: jnp.where(use_warm, a, b), warm, smooth)
    # the winner's constraint force in joint space, once (as Context.create computes it), rather
    # than the two contexts' each
    ctx = ctx.replace(qfrc_constraint=d._impl.efc_J.T @ ctx.efc_force)
    d = d.replace(qacc=ctx.qacc)
    ctx = _solver._update_gradient(m, d, ctx)
    return d, ctx.replace(search=-ctx.Mgrad)  # Context.create's start: the preconditioned gradient


def solve(m: mjx.Model, d: mjx.Data, unroll: bool = False) -> mjx.Data:
    """mujoco.mjx._src.solver.solve from _initial_context; unroll: its while loop written out."""

    def running(ctx) -> jax.Array:  # solver.solve's loop condition
        improvement = _solver._rescale(m, d, ctx.prev_cost - ctx.cost)
        gradient = _solver._rescale(m, d, _math.norm(ctx.grad))
        done = ctx.solver_niter >= m.opt.iterations
        done |= improvement < m.opt.tolerance
        done |= gradient < m.opt.tolerance
        return ~done

    def body(ctx):  # solver.solve's loop body
        ctx = _solver._linesearch(m, d, ctx)
        prev_grad, prev_mgrad = ctx.grad, ctx.Mgrad
        ctx = _solver._update_constraint(m, d, ctx)
        ctx = _solver._update_gradient(m, d, ctx)
        if m.opt.solver == SolverType.NEWTON:
            search = -ctx.Mgrad
        else:  # Polak-Ribiere
            beta = jnp.dot(ctx.grad, ctx.Mgrad - prev_mgrad)
            beta = beta / jnp.maximum(mujoco.mjMINVAL, jnp.dot(prev_grad, prev_mgrad))
            search = -ctx.Mgrad + jnp.maximum(0, beta) * ctx.search
        return ctx.replace(search=search, solver_niter=ctx.solver_niter + 1)

    d, ctx = _initial_context(m, d)
    if m.opt.iterations == 1:  # as solve: one iteration, unconditionally
        ctx = body(ctx)
    elif unroll:
        for _ in range(m.opt.iterations):
            go = running(ctx)
            ctx = jax.tree.map(lambda new, old: jnp.where(go, new, old), body(ctx), ctx)
    else:
        ctx = jax.lax.while_loop(running, body, ctx)
    return d.tree_replace({"qfrc_constraint": ctx.qfrc_constraint, "qacc": ctx.qacc,
                           "_impl.efc_force": ctx.efc_force})


def forward(m: mjx.Model, d: mjx.Data, unroll_solver: bool = False) -> mjx.Data:
    """mujoco.mjx._src.forward.forward (JAX backend) with this module's solve."""
    d = _forward.fwd_position(m, d)
    d = _sensor.sensor_pos(m, d)
    d = _forward.fwd_velocity(m, d)
    d = _sensor.sensor_vel(m, d)
    d = _forward.fwd_actuation(m, d)
    d = _forward.fwd_acceleration(m, d)
    if d._impl.efc_J.size == 0:
        return d.replace(qacc=d.qacc_smooth)
    d = solve(m, d, unroll_solver)
    return _sensor.sensor_acc(m, d)


def step(m: mjx.Model, d: mjx.Data, unroll_solver: bool = False) -> mjx.Data:
    """mjx.step for the arena's Euler integrator, with this module's solve."""
    if m.opt.integrator != IntegratorType.EULER:
        raise ValueError(f"the arena's physics step supports the Euler integrator only, not {m.opt.integrator!r}")
    return _forward.euler(m, forward(m, d, unroll_solver))
