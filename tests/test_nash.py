"""Nash averaging: known games, invariance to copies, and a general-purpose convex solver."""

import numpy as np
import pytest
from scipy import optimize

from mjx_soccer.evaluation.nash import nash_averaging


def _random_game(rng, n):
    b = rng.normal(size=(n, n))
    return b - b.T


def _entropy(p):
    p = p[p > 0]
    return float(-np.sum(p * np.log(p)))


def test_rock_paper_scissors_is_uniform_with_zero_ratings():
    rps = np.array([[0, 1, -1], [-1, 0, 1], [1, -1, 0]], float)
    ratings, mixture = nash_averaging(rps)
    np.testing.assert_allclose(mixture, [1 / 3] * 3, atol=1e-8)
    np.testing.assert_allclose(ratings, 0.0, atol=1e-8)


def test_a_dominant_agent_takes_the_whole_mixture():
    rng = np.random.default_rng(1)
    a = _random_game(rng, 5)
    a[2, :] = np.abs(a[2, :]) + 0.1  # agent 2 beats everyone
    a[:, 2] = -a[2, :]
    a[2, 2] = 0.0
    ratings, mixture = nash_averaging(a)
    np.testing.assert_allclose(mixture, np.eye(5)[2], atol=1e-8)
    np.testing.assert_allclose(ratings, a[:, 2], atol=1e-8)
    assert np.argmax(ratings) == 2


def test_copies_of_an_agent_do_not_change_the_others_ratings():
    rng = np.random.default_rng(2)
    for _ in range(5):
        a = _random_game(rng, 7)
        ratings, mixture = nash_averaging(a)
        idx = np.r_[np.arange(7), [0, 0, 4]]  # agent 0 three times, agent 4 twice
        r2, m2 = nash_averaging(a[np.ix_(idx, idx)])
        np.testing.assert_allclose(r2[:7], ratings, atol=1e-6)
        np.testing.assert_allclose(r2[7:], ratings[[0, 0, 4]], atol=1e-6)
        # The maximum-entropy equilibrium splits an agent's mass evenly over its copies.
        np.testing.assert_allclose(m2[[0, 7, 8]], mixture[0] / 3, atol=1e-6)
        np.testing.assert_allclose(m2[[4, 9]], mixture[4] / 2, atol=1e-6)


def test_agrees_with_a_linear_program_on_random_games():
    # A random antisymmetric game has one equilibrium almost surely: the LP's solution.
    rng = np.random.default_rng(3)
    for n in (2, 5, 9, 16, 33):
        a = _random_game(rng, n)
        ratings, mixture = nash_averaging(a)
        lp = optimize.linprog(np.zeros(n), A_ub=a, b_ub=np.zeros(n), A_eq=np.ones((1, n)), b_eq=[1.0],
                              bounds=(0, None), method="highs")
        np.testing.assert_allclose(mixture, lp.x, atol=1e-6)
        np.testing.assert_allclose(ratings, a @ lp.x, atol=1e-6)
        assert np.all(ratings <= 1e-7) and np.all(mixture >= 0) and abs(mixture.sum() - 1) < 1e-9


def test_entropy_at_least_a_general_convex_solver_on_games_with_many_equilibria():
    rng = np.random.default_rng(4)
    for _ in range(4):
        base = _random_game(rng, 6)
        idx = np.r_[np.arange(6), rng.integers(0, 6, size=4)]
        a = base[np.ix_(idx, idx)]
        n = len(a)
        _, mixture = nash_averaging(a)
        ref = optimize.minimize(lambda p: np.sum(p * np.log(np.maximum(p, 1e-300))), np.full(n, 1 / n),
                                method="SLSQP", bounds=[(0, 1)] * n,
                                constraints=[{"type": "ineq", "fun": lambda p: -(a @ p)},
                                             {"type": "eq", "fun": lambda p: p.sum() - 1}],
                                options={"ftol": 1e-14, "maxiter": 1000})
        assert np.max(a @ mixture) <= 1e-7  # an equilibrium
        assert np.max(a @ ref.x) <= 1e-6
        assert _entropy(mixture) >= _entropy(ref.x) - 1e-9


@pytest.mark.parametrize("bad, match", [
    (np.zeros((2, 3)), "square"),
    (np.zeros(3), "square"),
    (np.array([[0.0, np.nan], [np.nan, 0.0]]), "non-finite"),
    (np.array([[0.0, 1.0], [1.0, 0.0]]), "antisymmetric"),
])
def test_bad_payoffs_raise_clear_errors(bad, match):
    with pytest.raises(ValueError, match=match):
        nash_averaging(bad)
