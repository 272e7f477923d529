r"""Exact dynamic programming on a finite MDP with a known model.

The model is a transition array ``P`` of shape ``(S, A, S)``, ``P[s, a, s']`` the
probability of moving from ``s`` to ``s'`` under action ``a``; a reward vector ``R`` of
shape ``(S,)``, ``R[s']`` the reward of any transition into ``s'``; and a boolean vector
``terminal`` of shape ``(S,)`` marking the states that end an episode. This is the
shape of the 687-GridWorld's model (:class:`rl687.envs.GridWorld687Env` exposes
``P``, ``R`` and ``terminal``).

A terminal state is worth nothing, :math:`v(s) = 0` for terminal :math:`s`; the
reward for entering it is still paid. With discount :math:`\gamma \in [0, 1)`, the
action value of a value function :math:`v` is (Sutton & Barto, 2nd ed., eq. 4.2 and 4.6)

.. math::

    q(s, a) = \sum_{s'} P(s' \mid s, a)
        \bigl[ R(s') + \gamma \, (1 - \mathrm{terminal}(s')) \, v(s') \bigr],

and the optimal value function :math:`v_*` is the unique fixed point of the Bellman
optimality operator :math:`(T v)(s) = \max_a q(s, a)` on the non-terminal states.

*Value iteration* (§4.4) applies :math:`T` until successive iterates differ by less
than ``tol`` in the sup norm. :math:`T` is a :math:`\gamma`-contraction, so when
:math:`\|v_{k+1} - v_k\|_\infty < \mathrm{tol}` the last iterate satisfies
:math:`\|v_{k+1} - v_*\|_\infty < \gamma \, \mathrm{tol} / (1 - \gamma)`.
A greedy policy :math:`\pi_*(s) = \arg\max_a q_*(s, a)` is then optimal.

*Policy evaluation* of a fixed policy :math:`\pi` is exact here: :math:`v_\pi` solves the
linear system (eq. 4.4)

.. math::

    (I - \gamma \, P_\pi M) \, v_\pi = r_\pi,

with :math:`P_\pi(s, s') = \sum_a \pi(a \mid s) P(s' \mid s, a)`,
:math:`r_\pi(s) = \sum_a \pi(a \mid s) \sum_{s'} P(s' \mid s, a) R(s')`,
:math:`M = \mathrm{diag}(1 - \mathrm{terminal})`, and the rows of terminal states replaced
by :math:`v_\pi(s) = 0`.

*Policy iteration* (§4.3) alternates exact evaluation and greedy improvement until the
policy is stable; it reaches :math:`\pi_*` in finitely many steps and gives a second,
independent route to :math:`v_*`.
"""

from typing import NamedTuple

import numpy as np
import numpy.typing as npt

__all__ = [
    "DPSolution",
    "optimal_actions",
    "policy_evaluation",
    "policy_iteration",
    "q_from_v",
    "value_iteration",
]


class DPSolution(NamedTuple):
    """The solution of an MDP by dynamic programming.

    Attributes
    ----------
    v : ndarray(float, ndim=1)
        Shape ``(S,)``; the optimal state values :math:`v_*` (0 at terminal states).
    q : ndarray(float, ndim=2)
        Shape ``(S, A)``; the optimal action values :math:`q_*` (0 at terminal states).
    pi : ndarray(int, ndim=1)
        Shape ``(S,)``; a greedy optimal action per state (the lowest-numbered one among
        ties), -1 at terminal states.
    iterations : int
        Number of sweeps (value iteration) or improvement steps (policy iteration).

    Examples
    --------
    In state 0, action 0 stays (reward 0) and action 1 enters the terminal state 1
    (reward 1): the best is to leave at once.

    >>> import numpy as np
    >>> from rl687.analysis.dp import value_iteration
    >>> P = np.array([[[1.0, 0.0], [0.0, 1.0]], [[0.0, 1.0], [0.0, 1.0]]])
    >>> R, terminal = np.array([0.0, 1.0]), np.array([False, True])
    >>> v, q, pi, iterations = value_iteration(P, R, 0.5, terminal)
    >>> v, pi, iterations
    (array([1., 0.]), array([ 1, -1]), 2)
    """

    v: npt.NDArray[np.float64]
    q: npt.NDArray[np.float64]
    pi: npt.NDArray[np.int64]
    iterations: int


def _check_model(
    P: npt.ArrayLike, R: npt.ArrayLike, gamma: float, terminal: npt.ArrayLike
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.bool_]]:
    """Validate and convert a model; raise ValueError naming the offending argument."""
    P = np.asarray(P, dtype=np.float64)
    R = np.asarray(R, dtype=np.float64)
    terminal = np.asarray(terminal)
    if not (isinstance(gamma, int | float | np.floating | np.integer) and 0.0 <= gamma < 1.0):
        raise ValueError(f"gamma must be a number in [0, 1), got {gamma!r}")
    if P.ndim != 3 or P.shape[0] != P.shape[2]:
        raise ValueError(f"P must have shape (S, A, S), got {P.shape}")
    S = P.shape[0]
    if R.shape != (S,):
        raise ValueError(f"R must have shape ({S},) to match P {P.shape}, got {R.shape}")
    if terminal.shape != (S,) or terminal.dtype != np.bool_:
        raise ValueError(
            f"terminal must be a bool array of shape ({S},), got {terminal.dtype} {terminal.shape}"
        )
    if np.any(P < 0) or not np.allclose(P.sum(axis=2), 1.0, rtol=0.0, atol=1e-12):
        raise ValueError("P[s, a] must be a probability vector for every s, a")
    return P, R, terminal


def _q(
    P: npt.NDArray[np.float64],
    R: npt.NDArray[np.float64],
    gamma: float,
    terminal: npt.NDArray[np.bool_],
    v: npt.NDArray[np.float64],
) -> npt.NDArray[np.float64]:
    """Back up ``v`` into action values on a validated model, 0 in terminal rows."""
    q = P @ (R + gamma * np.where(terminal, 0.0, v))
    q[terminal] = 0.0
    return q


def q_from_v(
    P: npt.ArrayLike,
    R: npt.ArrayLike,
    gamma: float,
    terminal: npt.ArrayLike,
    v: npt.ArrayLike,
) -> npt.NDArray[np.float64]:
    """Return the action values of a state-value function (one Bellman backup).

    Parameters
    ----------
    P : array_like(float, ndim=3)
        Shape ``(S, A, S)``; transition probabilities.
    R : array_like(float, ndim=1)
        Shape ``(S,)``; reward of a transition into each state.
    gamma : float
        Discount factor in ``[0, 1)``.
    terminal : array_like(bool, ndim=1)
        Shape ``(S,)``; True at terminal states.
    v : array_like(float, ndim=1)
        Shape ``(S,)``; state values (ignored at terminal states).

    Returns
    -------
    q : ndarray(float, ndim=2)
        Shape ``(S, A)``; ``q[s, a] = sum_s' P[s, a, s'] (R[s'] + gamma v[s'] (1 - terminal[s']))``,
        and 0 in the rows of terminal states.

    Examples
    --------
    Two states: in state 0, action 0 stays (reward 0) and action 1 enters the
    terminal state 1 (reward 1).

    >>> import numpy as np
    >>> from rl687.analysis.dp import q_from_v
    >>> P = np.array([[[1.0, 0.0], [0.0, 1.0]], [[0.0, 1.0], [0.0, 1.0]]])
    >>> R, terminal = np.array([0.0, 1.0]), np.array([False, True])
    >>> q_from_v(P, R, 0.5, terminal, v=[1.0, 0.0])
    array([[0.5, 1. ],
           [0. , 0. ]])
    """
    P, R, terminal = _check_model(P, R, gamma, terminal)
    v = np.asarray(v, dtype=np.float64)
    if v.shape != R.shape:
        raise ValueError(f"v must have shape {R.shape}, got {v.shape}")
    return _q(P, R, gamma, terminal, v)


def _greedy(q: npt.NDArray[np.float64], terminal: npt.NDArray[np.bool_]) -> npt.NDArray[np.int64]:
    pi = np.argmax(q, axis=1).astype(np.int64)
    pi[terminal] = -1
    return pi


def value_iteration(
    P: npt.ArrayLike,
    R: npt.ArrayLike,
    gamma: float,
    terminal: npt.ArrayLike,
    tol: float = 1e-12,
    max_iter: int = 100_000,
) -> DPSolution:
    """Solve for the optimal values and a greedy optimal policy by value iteration.

    Parameters
    ----------
    P : array_like(float, ndim=3)
        Shape ``(S, A, S)``; ``P[s, a, s']`` transition probabilities.
    R : array_like(float, ndim=1)
        Shape ``(S,)``; reward of a transition into each state.
    gamma : float
        Discount factor in ``[0, 1)``.
    terminal : array_like(bool, ndim=1)
        Shape ``(S,)``; True at terminal states (their value is 0).
    tol : float, optional
        Stop when successive iterates differ by less than ``tol`` in the sup norm.
    max_iter : int, optional
        Maximum number of sweeps.

    Returns
    -------
    DPSolution
        ``(v, q, pi, iterations)``; ``q`` is the backup of the final ``v``.

    Raises
    ------
    ValueError
        If ``gamma`` is outside ``[0, 1)`` or the arrays have inconsistent shapes.
    RuntimeError
        If the iterates have not converged after ``max_iter`` sweeps.

    Examples
    --------
    The 687-GridWorld at γ = 0.9 (`rl687.envs.gridworld`):

    >>> from rl687.analysis.dp import value_iteration
    >>> from rl687.envs.gridworld import START, build_model, format_policy
    >>> P, R, terminal = build_model()
    >>> solution = value_iteration(P, R, 0.9, terminal)
    >>> round(float(solution.v[START]), 4), solution.iterations
    (4.0187, 45)
    >>> print(format_policy(solution.pi), end="")
    →→→↓↓
    →→→↓↓
    ↑↑#↓↓
    ↑↑#↓↓
    ↑↑→→G
    """
    P, R, terminal = _check_model(P, R, gamma, terminal)
    if max_iter < 1:
        raise ValueError(f"max_iter must be at least 1, got {max_iter!r}")
    v = np.zeros(R.shape[0], dtype=np.float64)
    iterations = 0
    while iterations < max_iter:
        v_new = _q(P, R, gamma, terminal, v).max(axis=1)
        delta = np.max(np.abs(v_new - v))
        v = v_new
        iterations += 1
        if delta < tol:
            break
    else:
        raise RuntimeError(
            f"value iteration did not reach tol={tol} in max_iter={max_iter} sweeps "
            f"(last change {delta:.3e})"
        )
    q = _q(P, R, gamma, terminal, v)
    return DPSolution(v=v, q=q, pi=_greedy(q, terminal), iterations=iterations)


def _policy_matrix(
    pi: npt.ArrayLike, S: int, A: int, terminal: npt.NDArray[np.bool_]
) -> npt.NDArray[np.float64]:
    """Turn a policy (actions or probabilities) into a probability matrix of shape (S, A)."""
    pi = np.asarray(pi)
    if pi.shape == (S,):
        if not np.issubdtype(pi.dtype, np.integer):
            raise ValueError(f"pi of shape ({S},) must hold int actions, got dtype {pi.dtype}")
        live = ~terminal
        if np.any((pi[live] < 0) | (pi[live] >= A)):
            raise ValueError(f"pi must hold actions in 0..{A - 1} at non-terminal states")
        matrix = np.zeros((S, A), dtype=np.float64)
        matrix[np.flatnonzero(live), pi[live]] = 1.0
        return matrix
    if pi.shape == (S, A):
        matrix = np.array(pi, dtype=np.float64)  # a copy: the caller's array is not touched
        live = ~terminal
        if np.any(matrix[live] < 0) or not np.allclose(matrix[live].sum(axis=1), 1.0, atol=1e-9):
            raise ValueError(
                "pi of shape (S, A) must be probability vectors at non-terminal states"
            )
        return matrix
    raise ValueError(f"pi must have shape ({S},) or ({S}, {A}), got {pi.shape}")


def policy_evaluation(
    P: npt.ArrayLike,
    R: npt.ArrayLike,
    gamma: float,
    terminal: npt.ArrayLike,
    pi: npt.ArrayLike,
) -> npt.NDArray[np.float64]:
    r"""Return the exact state values of a policy by solving the Bellman linear system.

    Parameters
    ----------
    P : array_like(float, ndim=3)
        Shape ``(S, A, S)``; transition probabilities.
    R : array_like(float, ndim=1)
        Shape ``(S,)``; reward of a transition into each state.
    gamma : float
        Discount factor in ``[0, 1)``.
    terminal : array_like(bool, ndim=1)
        Shape ``(S,)``; True at terminal states.
    pi : array_like
        Either int actions of shape ``(S,)`` (any value, e.g. -1, at terminal states) or
        action probabilities ``pi[s, a]`` of shape ``(S, A)`` (rows of terminal states
        ignored).

    Returns
    -------
    v_pi : ndarray(float, ndim=1)
        Shape ``(S,)``; :math:`v_\pi`, 0 at terminal states.

    Examples
    --------
    The uniformly random policy on the 687-GridWorld at γ = 0.9, at the start,
    the water and the goal:

    >>> import numpy as np
    >>> from rl687.analysis.dp import policy_evaluation
    >>> from rl687.envs.gridworld import GOAL, START, WATER, build_model
    >>> P, R, terminal = build_model()
    >>> v = policy_evaluation(P, R, 0.9, terminal, np.full((23, 4), 0.25))
    >>> v[[START, WATER, GOAL]].round(4)
    array([ -0.5979, -17.4913,   0.    ])
    """
    P, R, terminal = _check_model(P, R, gamma, terminal)
    S, A, _ = P.shape
    pi_matrix = _policy_matrix(pi, S, A, terminal)
    pi_matrix[terminal] = 0.0
    P_pi = np.einsum("sa,sat->st", pi_matrix, P)
    r_pi = P_pi @ R
    # Terminal rows of P_pi and r_pi are zero, so those rows of the system read v(s) = 0.
    system = np.eye(S) - gamma * P_pi * np.where(terminal, 0.0, 1.0)[None, :]
    return np.linalg.solve(system, r_pi)


def policy_iteration(
    P: npt.ArrayLike,
    R: npt.ArrayLike,
    gamma: float,
    terminal: npt.ArrayLike,
    max_iter: int = 1_000,
) -> DPSolution:
    """Solve for the optimal values and policy by policy iteration with exact evaluation.

    Parameters
    ----------
    P : array_like(float, ndim=3)
        Shape ``(S, A, S)``; transition probabilities.
    R : array_like(float, ndim=1)
        Shape ``(S,)``; reward of a transition into each state.
    gamma : float
        Discount factor in ``[0, 1)``.
    terminal : array_like(bool, ndim=1)
        Shape ``(S,)``; True at terminal states.
    max_iter : int, optional
        Maximum number of improvement steps.

    Returns
    -------
    DPSolution
        ``(v, q, pi, iterations)``. The policy changes only where an action beats the
        current one by more than 1e-12, so ties keep the earlier choice.

    Examples
    --------
    A second route to the GridWorld's optimum, which `value_iteration` finds too:

    >>> import numpy as np
    >>> from rl687.analysis.dp import policy_iteration, value_iteration
    >>> from rl687.envs.gridworld import build_model
    >>> P, R, terminal = build_model()
    >>> exact = policy_iteration(P, R, 0.9, terminal)
    >>> swept = value_iteration(P, R, 0.9, terminal)
    >>> exact.iterations, bool(np.array_equal(exact.pi, swept.pi))
    (6, True)
    >>> bool(np.abs(exact.v - swept.v).max() < 1e-10)
    True
    """
    P, R, terminal = _check_model(P, R, gamma, terminal)
    S, A, _ = P.shape
    pi = np.where(terminal, -1, 0).astype(np.int64)
    for k in range(1, max_iter + 1):
        v = policy_evaluation(P, R, gamma, terminal, pi)
        q = _q(P, R, gamma, terminal, v)
        current = np.take_along_axis(q, np.maximum(pi, 0)[:, None], axis=1)[:, 0]
        improve = (q.max(axis=1) > current + 1e-12) & ~terminal
        if not np.any(improve):
            return DPSolution(v=v, q=q, pi=pi, iterations=k)
        pi = np.where(improve, np.argmax(q, axis=1), pi)
    raise RuntimeError(f"policy iteration did not stabilise in max_iter={max_iter} steps")


def optimal_actions(
    q: npt.ArrayLike, atol: float = 1e-9, *, terminal: npt.ArrayLike | None = None
) -> npt.NDArray[np.bool_]:
    """Mark every action whose value is within ``atol`` of the best in its state.

    Parameters
    ----------
    q : array_like(float, ndim=2)
        Shape ``(S, A)``; action values, e.g. ``value_iteration(...).q``.
    atol : float, optional
        Actions with ``q[s, a] >= max_a q[s, a] - atol`` count as optimal.
    terminal : array_like(bool, ndim=1), optional
        Shape ``(S,)``; if given, the rows of terminal states are all False.

    Returns
    -------
    ndarray(bool, ndim=2)
        Shape ``(S, A)``; True where the action is optimal. A row with more than one
        True is a tie: ``np.flatnonzero(result.sum(axis=1) > 1)`` lists those states.

    Examples
    --------
    >>> from rl687.analysis.dp import optimal_actions
    >>> optimal_actions([[1.0, 1.0, 0.5], [0.0, 2.0, 1.0]])  # state 0 has a tie
    array([[ True,  True, False],
           [False,  True, False]])
    """
    q = np.asarray(q, dtype=np.float64)
    if q.ndim != 2:
        raise ValueError(f"q must have shape (S, A), got {q.shape}")
    best = q >= q.max(axis=1, keepdims=True) - atol
    if terminal is not None:
        terminal = np.asarray(terminal, dtype=bool)
        if terminal.shape != (q.shape[0],):
            raise ValueError(f"terminal must have shape ({q.shape[0]},), got {terminal.shape}")
        best[terminal] = False
    return best
