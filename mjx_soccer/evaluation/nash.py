"""Nash averaging (Balduzzi et al. 2018, "Re-evaluating evaluation"), as the paper rates agents.

For an antisymmetric payoff matrix A (A[i, j]: expected goal difference of i against j) the
symmetric zero-sum game has value 0 and its Nash equilibria form a polytope. Nash averaging takes
the maximum-entropy equilibrium p* of that polytope (unique, and unchanged when copies of an agent
are added) and rates agent i by its payoff against it, (A p*)_i: 0 for agents in the support of
p*, negative for agents that some equilibrium beats.

Computed in two exact steps with scipy (a dependency of jax):
1. the support S shared by every maximally mixed equilibrium: i is in S iff some equilibrium
   plays i (one linear program per agent, HiGHS). Every equilibrium p has (A p)_S = 0.
2. the maximum-entropy point of {p >= 0, sum p = 1, p = 0 off S, (A p)_S = 0, (A p)_{~S} <= 0}
   through its smooth convex dual: p_S = softmax(A[S, S] mu + A[S, ~S] lam) with mu free and
   lam >= 0 minimising the log-partition function (L-BFGS-B).
"""

from __future__ import annotations

import numpy as np
from scipy import optimize, special


def check_payoff(payoff, atol: float = 1e-6) -> np.ndarray:
    """The payoff as a float64 array, or ValueError naming what is wrong with it."""
    a = np.asarray(payoff, dtype=np.float64)
    if a.ndim != 2 or a.shape[0] != a.shape[1] or a.shape[0] == 0:
        raise ValueError(f"payoff of shape {a.shape} is not allowed: a non-empty square matrix")
    if not np.all(np.isfinite(a)):
        raise ValueError("payoff with non-finite entries is not allowed: every entry must be finite")
    gap = float(np.max(np.abs(a + a.T)))
    scale = max(1.0, float(np.max(np.abs(a))))
    if gap > atol * scale:
        raise ValueError(f"payoff is not antisymmetric (max |A + A^T| = {gap:.3g}): "
                         f"antisymmetrise it first, e.g. (A - A.T) / 2")
    return (a - a.T) / 2.0


def _support(a: np.ndarray, tol: float) -> np.ndarray:
    """bool[n]: agents played by some Nash equilibrium of the symmetric zero-sum game a."""
    n = a.shape[0]
    support = np.zeros(n, bool)
    a_eq, b_eq = np.ones((1, n)), np.ones(1)
    for i in range(n):
        if support[i]:
            continue
        c = np.zeros(n)
        c[i] = -1.0  # maximise p_i
        res = optimize.linprog(c, A_ub=a, b_ub=np.zeros(n), A_eq=a_eq, b_eq=b_eq, bounds=(0, None),
                               method="highs")
        if res.status != 0:
            raise RuntimeError(f"Nash support LP failed for agent {i}: {res.message}")
        support |= res.x > tol  # an equilibrium found for i shows every agent it plays
    return support


def nash_averaging(payoff, *, tol: float = 1e-9) -> tuple[np.ndarray, np.ndarray]:
    """Returns (ratings, mixture) as float64 numpy arrays of shape [n].

    payoff: antisymmetric [n, n] (A[i, j] = -A[j, i]). mixture is the maximum-entropy Nash
    equilibrium, ratings = payoff @ mixture.
    """
    a = check_payoff(payoff)
    n = a.shape[0]
    s = _support(a, tol)
    a_ss, a_sn = a[np.ix_(s, s)], a[np.ix_(s, ~s)]
    k, m = int(s.sum()), int((~s).sum())

    def dual(x):
        logits = a_ss @ x[:k] + a_sn @ x[k:]
        lse = special.logsumexp(logits)
        p = np.exp(logits - lse)
        return lse, np.concatenate([a_ss.T @ p, a_sn.T @ p])

    x0 = np.zeros(k + m)
    res = optimize.minimize(dual, x0, jac=True, method="L-BFGS-B", bounds=[(None, None)] * k + [(0, None)] * m,
                            options={"maxiter": 10_000, "gtol": 1e-12, "ftol": 1e-15})
    logits = a_ss @ res.x[:k] + a_sn @ res.x[k:]
    mixture = np.zeros(n)
    mixture[s] = special.softmax(logits)
    return a @ mixture, mixture
