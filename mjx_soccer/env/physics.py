"""One MJX physics step, with the constraint solver's iterations optionally unrolled.

`mjx.step` runs the solver's iterations in a `lax.while_loop` that stops when every match in the
batch has converged or reached `opt.iterations`. On a GPU, XLA evaluates such a data-dependent
loop's predicate on the host: each iteration copies it from the device and waits, so every
physics step pays a few round trips between host and GPU. `step(..., unroll_solver=True)` runs
the same iterations as straight-line code: `opt.iterations` copies of MJX's own loop body, each
applied only where MJX's loop condition still holds. So each match gets the iterations it would
get from the while loop under vmap (which also runs every element until all are done and keeps
the finished ones unchanged), and the GPU never waits for the host within a step. Measured on an
H100 (benchmarks/RESULTS.md, eighth session): the 1v0 training chunk ran at 1.001x the while
loop's speed, so those round trips cost nothing measurable there; the option stays off.

The unrolled path calls MJX's internals (mujoco.mjx._src, pinned by mujoco-mjx==3.17.0): its
forward pass as `mujoco.mjx._src.forward.forward` composes it, with `solver.solve`'s body.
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


def _solve_unrolled(m: mjx.Model, d: mjx.Data) -> mjx.Data:
    """mujoco.mjx._src.solver.solve with its while loop written out opt.iterations times."""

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

    qacc = d.qacc_smooth
    if not m.opt.disableflags & DisableBit.WARMSTART:
        warm = _solver.Context.create(m, d.replace(qacc=d.qacc_warmstart), grad=False)
        smooth = _solver.Context.create(m, d.replace(qacc=d.qacc_smooth), grad=False)
        qacc = jnp.where(warm.cost < smooth.cost, d.qacc_warmstart, d.qacc_smooth)
    d = d.replace(qacc=qacc)
    ctx = _solver.Context.create(m, d)
    if m.opt.iterations == 1:  # as solve: one iteration, unconditionally
        ctx = body(ctx)
    else:
        for _ in range(m.opt.iterations):
            go = running(ctx)
            ctx = jax.tree.map(lambda new, old: jnp.where(go, new, old), body(ctx), ctx)
    return d.tree_replace({"qfrc_constraint": ctx.qfrc_constraint, "qacc": ctx.qacc,
                           "_impl.efc_force": ctx.efc_force})


def _forward_unrolled(m: mjx.Model, d: mjx.Data) -> mjx.Data:
    """mujoco.mjx._src.forward.forward (JAX backend) with _solve_unrolled as its solver."""
    d = _forward.fwd_position(m, d)
    d = _sensor.sensor_pos(m, d)
    d = _forward.fwd_velocity(m, d)
    d = _sensor.sensor_vel(m, d)
    d = _forward.fwd_actuation(m, d)
    d = _forward.fwd_acceleration(m, d)
    if d._impl.efc_J.size == 0:
        return d.replace(qacc=d.qacc_smooth)
    d = _solve_unrolled(m, d)
    return _sensor.sensor_acc(m, d)


def step(m: mjx.Model, d: mjx.Data, unroll_solver: bool = False) -> mjx.Data:
    """mjx.step, or with unroll_solver the same step with the solver loop unrolled (Euler only)."""
    if not unroll_solver:
        return mjx.step(m, d)
    if m.opt.integrator != IntegratorType.EULER:
        raise ValueError(f"unroll_solver=True supports the Euler integrator only, not {m.opt.integrator!r}")
    return _forward.euler(m, _forward_unrolled(m, d))
