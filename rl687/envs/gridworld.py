"""The 687-GridWorld: a 5 x 5 stochastic grid with obstacles, water and a goal.

The environment keeps its exact model (``P``, ``R``, ``terminal``) as a dense transition
table, in the manner of gymnasium's FrozenLake, so the same table both drives sampling
and feeds exact dynamic programming (:mod:`rl687.analysis.dp`).
"""

import functools
from typing import Any

import gymnasium as gym
import numpy as np
import numpy.typing as npt
from gymnasium import spaces

N_ROWS = 5
N_COLS = 5
OBSTACLES = frozenset({(2, 2), (3, 2)})
WATER_CELL = (4, 2)
GOAL_CELL = (4, 4)
START_CELL = (0, 0)

#: ``CELLS[i]`` is the ``(r, c)`` cell of state index ``i`` (row-major, obstacles skipped).
CELLS: list[tuple[int, int]] = [
    (r, c) for r in range(N_ROWS) for c in range(N_COLS) if (r, c) not in OBSTACLES
]
_INDEX = {cell: i for i, cell in enumerate(CELLS)}

N_STATES = len(CELLS)
N_ACTIONS = 4
WATER = _INDEX[WATER_CELL]
GOAL = _INDEX[GOAL_CELL]
START = _INDEX[START_CELL]

AU, AD, AL, AR = 0, 1, 2, 3
ACTION_NAMES = ("AU", "AD", "AL", "AR")
ACTION_ARROWS = ("↑", "↓", "←", "→")
#: Row and column offset of each action.
MOVES = {AU: (-1, 0), AD: (1, 0), AL: (0, -1), AR: (0, 1)}
#: The direction 90 degrees clockwise ("right of") and anticlockwise ("left of") each action.
VEER_RIGHT = {AU: AR, AR: AD, AD: AL, AL: AU}
VEER_LEFT = {AU: AL, AL: AD, AD: AR, AR: AU}

P_INTENDED = 0.8
P_VEER_RIGHT = 0.05
P_VEER_LEFT = 0.05
P_STAY = 0.1

REWARD_WATER = -10.0
REWARD_GOAL = 10.0


def cell_to_index(cell: tuple[int, int]) -> int:
    """Return the state index of a cell.

    Parameters
    ----------
    cell : tuple of int
        ``(r, c)`` with ``r = 0`` the top row and ``c = 0`` the left column.

    Returns
    -------
    int
        The index in ``range(N_STATES)``.

    Raises
    ------
    ValueError
        If the cell is off the grid or an obstacle.

    Examples
    --------
    >>> from rl687.envs.gridworld import CELLS, cell_to_index
    >>> cell_to_index((0, 0)), cell_to_index((4, 2)), cell_to_index((4, 4))
    (0, 20, 22)
    >>> CELLS[12]
    (2, 3)
    """
    key = (int(cell[0]), int(cell[1]))
    if key not in _INDEX:
        raise ValueError(
            f"cell {cell!r} is not a state: it is off the 5 x 5 grid or an obstacle "
            f"{sorted(OBSTACLES)}"
        )
    return _INDEX[key]


def _move(cell: tuple[int, int], a: int) -> tuple[int, int]:
    """Return the cell reached by moving one step in direction ``a`` (blocked moves stay)."""
    dr, dc = MOVES[a]
    r, c = cell[0] + dr, cell[1] + dc
    if not (0 <= r < N_ROWS and 0 <= c < N_COLS) or (r, c) in OBSTACLES:
        return cell
    return (r, c)


def build_model() -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.bool_]]:
    """The exact model of the 687-GridWorld: fresh copies of the one `_model` builds.

    Returns
    -------
    P : ndarray(float, ndim=3)
        Shape ``(N_STATES, N_ACTIONS, N_STATES)``; ``P[s, a, s']`` is the probability of
        moving to ``s'`` when taking ``a`` in ``s``. The goal row is an absorbing self-loop.
    R : ndarray(float, ndim=1)
        Shape ``(N_STATES,)``; the reward of a transition whose next state is ``s'``.
    terminal : ndarray(bool, ndim=1)
        Shape ``(N_STATES,)``; True only at the goal.

    Examples
    --------
    Attempting right (AR) from the start: right with 0.8, down (veering right)
    with 0.05, and up (veering left, blocked by the edge) or no move with 0.15:

    >>> from rl687.envs.gridworld import AR, START, build_model
    >>> P, R, terminal = build_model()
    >>> P.shape
    (23, 4, 23)
    >>> {s: round(float(p), 2) for s, p in enumerate(P[START, AR]) if p}
    {0: 0.15, 1: 0.8, 5: 0.05}
    >>> R[[20, 22]], terminal.nonzero()[0]  # the water and the goal
    (array([-10.,  10.]), array([22]))
    """
    return tuple(x.copy() for x in _model())


@functools.cache
def _model() -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.bool_]]:
    """Build the model of `build_model` from the grid's layout and move probabilities."""
    P = np.zeros((N_STATES, N_ACTIONS, N_STATES), dtype=np.float64)
    for s, cell in enumerate(CELLS):
        if s == GOAL:
            P[s, :, s] = 1.0
            continue
        for a in range(N_ACTIONS):
            outcomes = (
                (P_INTENDED, _move(cell, a)),
                (P_VEER_RIGHT, _move(cell, VEER_RIGHT[a])),
                (P_VEER_LEFT, _move(cell, VEER_LEFT[a])),
                (P_STAY, cell),
            )
            for p, next_cell in outcomes:
                P[s, a, _INDEX[next_cell]] += p
    R = np.zeros(N_STATES, dtype=np.float64)
    R[WATER] = REWARD_WATER
    R[GOAL] = REWARD_GOAL
    terminal = np.zeros(N_STATES, dtype=bool)
    terminal[GOAL] = True
    return P, R, terminal


def format_policy(pi: npt.ArrayLike) -> str:
    """Draw a deterministic policy as a grid of arrows.

    Parameters
    ----------
    pi : array_like(int, ndim=1)
        Shape ``(N_STATES,)``; the action taken in each state (any value at the goal).

    Returns
    -------
    str
        Five lines of five characters: an arrow per state, ``#`` for an obstacle and
        ``G`` for the goal.

    Examples
    --------
    >>> from rl687.envs.gridworld import AD, AR, CELLS, format_policy
    >>> print(format_policy([AD if c < 4 else AR for r, c in CELLS]), end="")
    ↓↓↓↓→
    ↓↓↓↓→
    ↓↓#↓→
    ↓↓#↓→
    ↓↓↓↓G
    """
    pi = np.asarray(pi)
    if pi.shape != (N_STATES,):
        raise ValueError(f"pi must have shape ({N_STATES},), got {pi.shape}")
    rows = []
    for r in range(N_ROWS):
        line = []
        for c in range(N_COLS):
            if (r, c) in OBSTACLES:
                line.append("#")
            elif (r, c) == GOAL_CELL:
                line.append("G")
            else:
                line.append(ACTION_ARROWS[int(pi[_INDEX[(r, c)]])])
        rows.append("".join(line))
    return "\n".join(rows) + "\n"


class GridWorld687Env(gym.Env[int, int]):
    """The 687-GridWorld of UMass CMPSCI 687: reach the goal, avoid the water.

    Description
    -----------
    A 5 x 5 grid of cells ``(r, c)``, ``r = 0`` the top row and ``c = 0`` the left
    column. Cells ``(2, 2)`` and ``(3, 2)`` are obstacles, ``(4, 2)`` is water and
    ``(4, 4)`` is the goal. The agent starts in the top-left corner ``(0, 0)``::

        . . . . .
        . . . . .
        . . # . .
        . . # . .
        . . ~ . G

    The floor is unreliable: an attempted move goes in the intended direction with
    probability 0.8, veers 90 degrees to the right of it with probability 0.05 (right
    of up is right, right of right is down), veers 90 degrees to the left with
    probability 0.05, and fails, leaving the agent where it is, with probability 0.1.
    A move off the grid or into an obstacle leaves the agent where it is.

    The exact model is exposed on the environment for dynamic programming:
    ``P`` (shape ``(23, 4, 23)``, transition probabilities), ``R`` (shape ``(23,)``,
    the reward of a transition into each state) and ``terminal`` (shape ``(23,)``,
    True at the goal).

    Action Space
    ------------
    The action is an ``int`` in ``{0, 1, 2, 3}``: 0 = AU (attempt up), 1 = AD
    (attempt down), 2 = AL (attempt left), 3 = AR (attempt right).

    Observation Space
    -----------------
    The observation is an ``int`` in ``{0, ..., 22}``: the index of the agent's cell
    in row-major order with the two obstacles skipped (the course's state ``k`` is
    index ``k - 1``). ``CELLS[i]`` gives the cell of index ``i``.

    =====  ==========  =====
    Index  Cell        What
    =====  ==========  =====
    0      ``(0, 0)``  start
    12     ``(2, 3)``
    20     ``(4, 2)``  water
    22     ``(4, 4)``  goal
    =====  ==========  =====

    Rewards
    -------
    The reward depends only on the next cell: -10 for every transition whose next
    cell is the water, staying in it included; +10 for the transition into the
    goal; 0 otherwise.

    Starting State
    --------------
    The agent starts in state 0, cell ``(0, 0)``, unless
    ``reset(options={"start": i})`` names another non-goal index ``i``.

    Episode End
    -----------
    Termination: the agent enters the goal ``(4, 4)``; the water is not terminal.
    Truncation (the time limit that ``gymnasium.make`` adds): 500 steps. Stepping
    after termination leaves the agent in the goal with reward 0.

    Information
    -----------
    ``step()`` and ``reset()`` return ``{"cell": (r, c)}``, the agent's cell.

    Arguments
    ---------
    ``render_mode=None``: ``"ansi"`` makes ``render()`` return a text drawing of
    the grid, ``.`` a free cell, ``#`` an obstacle, ``~`` the water, ``G`` the goal
    and ``A`` the agent::

        gym.make("rl687/GridWorld687-v0", render_mode="ansi")

    Version History
    ---------------
    v0: the dynamics and rewards of the CMPSCI 687 (Fall 2023) GridWorld.

    Examples
    --------
    ``import rl687`` registers the environment with gymnasium. With a seed, the
    moves it draws are the same on every machine:

    >>> import gymnasium as gym
    >>> import rl687
    >>> env = gym.make("rl687/GridWorld687-v0", render_mode="ansi")
    >>> env.reset(seed=0)
    (0, {'cell': (0, 0)})
    >>> env.step(3)  # AR: attempt right
    (1, 0.0, False, False, {'cell': (0, 1)})
    >>> env.step(1)  # AD: attempt down
    (6, 0.0, False, False, {'cell': (1, 1)})
    >>> print(env.render(), end="")
      (AD)
    .....
    .A...
    ..#..
    ..#..
    ..~.G
    >>> env.unwrapped.P.shape, env.spec.max_episode_steps
    ((23, 4, 23), 500)
    """

    metadata = {"render_modes": ["ansi"], "render_fps": 4}

    def __init__(self, render_mode: str | None = None):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode must be None or one of {self.metadata['render_modes']}, "
                f"got {render_mode!r}"
            )
        self.render_mode = render_mode

        self.P, self.R, self.terminal = build_model()
        # Sampling by cumulative sums is gymnasium's categorical_sample; the batched
        # environment uses the same table and rule to reproduce these trajectories exactly.
        self.P_cumsum = np.cumsum(self.P, axis=2)

        self.observation_space = spaces.Discrete(N_STATES)
        self.action_space = spaces.Discrete(N_ACTIONS)

        self.s = START
        self.lastaction: int | None = None

    def _get_obs(self) -> int:
        return int(self.s)

    def _get_info(self) -> dict[str, Any]:
        return {"cell": CELLS[self.s]}

    def step(self, action: int) -> tuple[int, float, bool, bool, dict[str, Any]]:
        """Take one action; see the class docstring for the dynamics and rewards."""
        a = int(action)
        if not self.action_space.contains(a):
            raise ValueError(f"action must be in {{0, 1, 2, 3}}, got {action!r}")
        s = self.s
        u = self.np_random.random()
        s_next = int(np.argmax(self.P_cumsum[s, a] > u))
        # The goal is absorbing: once there, further steps earn nothing.
        reward = 0.0 if self.terminal[s] else float(self.R[s_next])
        self.s = s_next
        self.lastaction = a
        terminated = bool(self.terminal[s_next])
        # truncated=False: the time limit is the `TimeLimit` wrapper added by `gymnasium.make`.
        return self._get_obs(), reward, terminated, False, self._get_info()

    def reset(
        self,
        *,
        seed: int | None = None,
        options: dict[str, Any] | None = None,
    ) -> tuple[int, dict[str, Any]]:
        """Start an episode in state 0, or in ``options["start"]`` if given.

        No random numbers are drawn: the start is deterministic.
        """
        super().reset(seed=seed)
        start = START if options is None else options.get("start", START)
        if (
            isinstance(start, bool)
            or not isinstance(start, int | np.integer)
            or not 0 <= start < N_STATES
            or start == GOAL
        ):
            raise ValueError(
                f"options['start'] must be an int state index in 0..{N_STATES - 1} other than "
                f"the goal {GOAL}, got {start!r}"
            )
        self.s = int(start)
        self.lastaction = None
        return self._get_obs(), self._get_info()

    def render(self) -> str | None:
        """Return a text drawing of the grid (``render_mode="ansi"``)."""
        if self.render_mode is None:
            env_id = self.spec.id if self.spec is not None else "rl687/GridWorld687-v0"
            gym.logger.warn(
                "You are calling render method without specifying any render mode. "
                "You can specify the render_mode at initialization, "
                f'e.g. gym.make("{env_id}", render_mode="ansi")'
            )
            return None
        return self._render_text()

    def _render_text(self) -> str:
        agent = CELLS[self.s]
        lines = []
        if self.lastaction is not None:
            lines.append(f"  ({ACTION_NAMES[self.lastaction]})")
        for r in range(N_ROWS):
            line = []
            for c in range(N_COLS):
                if (r, c) == agent:
                    line.append("A")
                elif (r, c) in OBSTACLES:
                    line.append("#")
                elif (r, c) == WATER_CELL:
                    line.append("~")
                elif (r, c) == GOAL_CELL:
                    line.append("G")
                else:
                    line.append(".")
            lines.append("".join(line))
        return "\n".join(lines) + "\n"
