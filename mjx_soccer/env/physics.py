"""One MJX physics step: MJX's own pipeline, with a leaner start of the constraint solver.

`step(m, d)` runs exactly what `mjx.step` runs for this arena (Euler integration, the JAX backend)
except at the solver's start. MJX's `solver.solve` builds a warm-start context and a smooth-start
context, keeps only their costs to pick the better starting acceleration, and then builds the
chosen context a third time from scratch (`Context.create`: J·qacc, M·qacc and the constraint
update, cone terms included). Here the chosen one of the two contexts already built is kept (a
select per field) and only its gradient is computed: the same arithmetic, with one constraint
evaluation fewer per physics step. The test's batched program gives mjx.step's numbers bit for bit
(tests/test_env.py); XLA may still round differently in another program.

`unroll_solver=True` also runs the solver's iterations as straight-line code instead of MJX's
while loop, whose predicate a GPU evaluates on the host every iteration: `opt.iterations` copies of
MJX's own loop body, each applied only where MJX's loop condition still holds. So each match gets
the iterations it would get from the while loop under vmap (which also runs every element until
all are done and keeps the finished ones unchanged). Measured on an H100 (benchmarks/RESULTS.md,
eighth session): the 1v0 training chunk ran at 1.001x the while loop's speed, so those round trips
cost nothing measurable there; the option stays off.

`block_mass=True` (EnvConfig's default; this module's functions default to MJX's dense path) factors and solves the mass matrix one kinematic tree at a time (the ball's 6
dofs, each walker's 5: the matrix couples no dofs of different trees) in straight-line elementwise
code, instead of MJX's dense nv x nv Cholesky factorisation and triangular solves, which a GPU runs
as batched cuSOLVER/cuBLAS kernels, one factorisation and five solves (ten triangular solves) per
physics step. The same physics to float noise (tests/test_env.py); the factor is stored where MJX
keeps its own (`qLD`, upper triangular), so MJX's factorisation is dead code that XLA drops.

This module calls MJX's internals (mujoco.mjx._src, pinned by mujoco-mjx==3.17.0): its forward
pass as `mujoco.mjx._src.forward.forward` composes it, with `solver.solve`'s loop and body.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
from mujoco import mjx
from mujoco.mjx._src import forward as _forward
from mujoco.mjx._src import math as _math
from mujoco.mjx._src import sensor as _sensor
from mujoco.mjx._src import smooth as _smooth
from mujoco.mjx._src import solver as _solver
from mujoco.mjx._src.types import DisableBit, IntegratorType, SolverType


def _trees(m: mjx.Model) -> dict[int, np.ndarray]:
    """{dofs per tree: first dofs of the kinematic trees of that size}. MuJoCo numbers a tree's
    dofs consecutively (depth first), and the mass matrix couples a dof only with its ancestors and
    descendants, so M is block diagonal with one block per tree."""
    parent = np.asarray(m.dof_parentid)
    starts = [i for i in range(m.nv) if parent[i] < 0]
    groups: dict[int, list[int]] = {}
    for a, b in zip(starts, starts[1:] + [m.nv]):
        if not all(a <= parent[i] < i for i in range(a + 1, b)):
            raise ValueError(f"dofs {a}..{b - 1} are not one kinematic tree numbered in order")
        groups.setdefault(b - a, []).append(a)
    return {n: np.asarray(firsts) for n, firsts in groups.items()}


def _block_index(firsts: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """rows, cols [trees, n, n] of the trees' blocks in the nv x nv matrix."""
    dofs = firsts[:, None] + np.arange(n)[None, :]
    return dofs[:, :, None], dofs[:, None, :]


def block_factor(m: mjx.Model, mass: jax.Array) -> jax.Array:
    """The upper Cholesky factor U (M = U^T U) of a block-diagonal mass matrix, tree by tree.

    The same factor as jax.scipy.linalg.cho_factor(M) (MJX's qLD, to float noise), with zeros off
    the blocks; each block's Cholesky is written out entry by entry, so that it is elementwise over
    the trees and the batch of matches."""
    upper = jnp.zeros_like(mass)
    for n, firsts in _trees(m).items():
        rows, cols = _block_index(firsts, n)
        a = mass[rows, cols]  # [trees, n, n]
        low = [[None] * n for _ in range(n)]
        for j in range(n):
            diag = a[:, j, j] - sum(low[j][k] * low[j][k] for k in range(j))
            low[j][j] = jnp.sqrt(diag)
            for i in range(j + 1, n):
                low[i][j] = (a[:, i, j] - sum(low[i][k] * low[j][k] for k in range(j))) / low[j][j]
        zero = jnp.zeros_like(low[0][0])
        lower = jnp.stack([jnp.stack([low[i][j] if j <= i else zero for j in range(n)], -1)
                           for i in range(n)], -2)  # [trees, n, n]
        upper = upper.at[rows, cols].set(jnp.swapaxes(lower, -1, -2))
    return upper


def block_solve(m: mjx.Model, upper: jax.Array, x: jax.Array) -> jax.Array:
    """M^-1 x from block_factor's U: per tree, forward then back substitution, written out."""
    out = jnp.zeros_like(x)
    for n, firsts in _trees(m).items():
        dofs = firsts[:, None] + np.arange(n)[None, :]
        rows, cols = _block_index(firsts, n)
        u = upper[rows, cols]  # [trees, n, n], upper triangular: L = U^T
        b = x[dofs]  # [trees, n]
        y = []
        for i in range(n):  # L y = b, L[i, k] = U[k, i]
            y.append((b[:, i] - sum(u[:, k, i] * y[k] for k in range(i))) / u[:, i, i])
        z = [None] * n
        for i in reversed(range(n)):  # U z = y
            z[i] = (y[i] - sum(u[:, i, k] * z[k] for k in range(i + 1, n))) / u[:, i, i]
        out = out.at[dofs].set(jnp.stack(z, -1))
    return out


def _gradient(m: mjx.Model, d: mjx.Data, ctx: _solver.Context, block_mass: bool) -> _solver.Context:
    """solver._update_gradient; with block_mass, CG's M^-1 grad by block_solve (MJX's own solve
    of it is then unused, and XLA drops it)."""
    ctx = _solver._update_gradient(m, d, ctx)
    if not block_mass or m.opt.solver != SolverType.CG:
        return ctx
    return ctx.replace(Mgrad=block_solve(m, d._impl.qLD, ctx.grad))


def _initial_context(m: mjx.Model, d: mjx.Data, block_mass: bool = False) -> tuple[mjx.Data, _solver.Context]:
    """solver.solve's start: the warm or smooth acceleration, whichever costs less, and its context.

    MJX builds both contexts without gradients, compares their costs and calls Context.create on
    the winner; the winner's constraint terms are the ones already built, so they are kept."""
    if m.opt.disableflags & DisableBit.WARMSTART:
        d = d.replace(qacc=d.qacc_smooth)
        ctx = _solver.Context.create(m, d, grad=False)
        ctx = _gradient(m, d, ctx, block_mass)
        return d, ctx.replace(search=-ctx.Mgrad)
    warm = _solver.Context.create(m, d.replace(qacc=d.qacc_warmstart), grad=False)
    smooth = _solver.Context.create(m, d.replace(qacc=d.qacc_smooth), grad=False)
    use_warm = warm.cost < smooth.cost
    ctx = jax.tree.map(lambda a, b: jnp.where(use_warm, a, b), warm, smooth)
    # the winner's constraint force in joint space, once (as Context.create computes it), rather
    # than the two contexts' each
    ctx = ctx.replace(qfrc_constraint=d._impl.efc_J.T @ ctx.efc_force)
    d = d.replace(qacc=ctx.qacc)
    ctx = _gradient(m, d, ctx, block_mass)
    return d, ctx.replace(search=-ctx.Mgrad)  # Context.create's start: the preconditioned gradient


def solve(m: mjx.Model, d: mjx.Data, unroll: bool = False, block_mass: bool = False) -> mjx.Data:
    """mujoco.mjx._src.solver.solve from _initial_context; unroll: its while loop written out;
    block_mass: M^-1 by block_solve (d's qLD must then be block_factor's)."""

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
        ctx = _gradient(m, d, ctx, block_mass)
        if m.opt.solver == SolverType.NEWTON:
            search = -ctx.Mgrad
        else:  # Polak-Ribiere
            beta = jnp.dot(ctx.grad, ctx.Mgrad - prev_mgrad)
            beta = beta / jnp.maximum(mujoco.mjMINVAL, jnp.dot(prev_grad, prev_mgrad))
            search = -ctx.Mgrad + jnp.maximum(0, beta) * ctx.search
        return ctx.replace(search=search, solver_niter=ctx.solver_niter + 1)

    d, ctx = _initial_context(m, d, block_mass)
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


def factor_mass(m: mjx.Model, d: mjx.Data, block_mass: bool = False) -> mjx.Data:
    """smooth.factor_m, or with block_mass block_factor, into d's qLD."""
    if not block_mass:
        return _smooth.factor_m(m, d)
    return d.tree_replace({"_impl.qLD": block_factor(m, d._impl.M)})


def acceleration(m: mjx.Model, d: mjx.Data, block_mass: bool = False) -> mjx.Data:
    """forward.fwd_acceleration (qfrc_smooth, qacc_smooth); with block_mass M^-1 by block_solve
    (MJX's own solve is then unused, and XLA drops it)."""
    d = _forward.fwd_acceleration(m, d)
    if not block_mass:
        return d
    return d.replace(qacc_smooth=block_solve(m, d._impl.qLD, d.qfrc_smooth))


def forward(m: mjx.Model, d: mjx.Data, unroll_solver: bool = False, block_mass: bool = False) -> mjx.Data:
    """mujoco.mjx._src.forward.forward (JAX backend) with this module's solve; block_mass: the
    mass matrix factored and solved tree by tree (fwd_acceleration's M^-1 too)."""
    d = _forward.fwd_position(m, d)
    if block_mass:  # replaces fwd_position's dense factor, which XLA then drops as dead code
        d = factor_mass(m, d, block_mass)
    d = _sensor.sensor_pos(m, d)
    d = _forward.fwd_velocity(m, d)
    d = _sensor.sensor_vel(m, d)
    d = _forward.fwd_actuation(m, d)
    d = acceleration(m, d, block_mass)
    if d._impl.efc_J.size == 0:
        return d.replace(qacc=d.qacc_smooth)
    d = solve(m, d, unroll_solver, block_mass)
    return _sensor.sensor_acc(m, d)


def step(m: mjx.Model, d: mjx.Data, unroll_solver: bool = False, block_mass: bool = False) -> mjx.Data:
    """mjx.step for the arena's Euler integrator, with this module's solve (and block_mass's
    tree-by-tree mass matrix)."""
    if m.opt.integrator != IntegratorType.EULER:
        raise ValueError(f"the arena's physics step supports the Euler integrator only, not {m.opt.integrator!r}")
    return _forward.euler(m, forward(m, d, unroll_solver, block_mass))
