"""What your own samplers and families are written with (all numba-callable).

A sampler (see `ncrrt.Sampler`) and a family's loop (see `ncrrt.Family`) run inside the
compiled code; they draw random numbers, ask about validity and grow trees only through
the functions here, so runs stay reproducible from their seed and every check is counted.

Random numbers (``rng`` is the run's state, uint64[4]):
    uniform(rng) -> float in [0, 1); integer_below(rng, n) -> int in [0, n);
    normal(rng) -> a standard normal draw.
The world (``world``: what a sampler receives, ``run.world`` in a loop):
    point_free(world, p) -> bool; motion_free(world, a, b) -> bool;
    random_state(world, rng, out) -> bool (a uniform free point, RANDOM_STATE);
    uniform_in_bounds(world, rng, out); dist2(world, a, b) -> squared distance (the
    shortest way round on wrapped axes); steer(world, src, target, dd, step, out);
    wrap_point(world, p) (wrapped axes back into range, in place);
    ``world.lo``, ``world.hi`` (bounds), ``world.counts`` (counters, `ncrrt.codes.C_*`),
    ``world.vecs`` (4 x d scratch), ``world.buf`` / ``world.okbuf`` (scratch rows);
    best_cost(world) -> the best solution's cost the run's family has published (rrt-star:
    its best path length; inf before the first solution or when the family publishes
    none) and goal_slack(world) -> how far from the goal point a solution may end (0, a
    ball's tolerance, inf when unbounded): what the informed sampler aims with. An
    anytime family of your own publishes with publish_best(world, best) (best: float64[2]
    = (cost, slack), alive until unpublish_best(world)).
Trees and moves (``tree`` is ``run.tree`` or ``run.tree2``):
    draw_target(run, tree, k) -> (slot, outcome) into ``run.target``; record(run, k, slot,
    outcome); nearest(world, tree, q) -> index; extend(world, tree, target, step, goal,
    src, new) -> (outcome, index); extend_from(...); goal_step(world, tree, goal, step, src,
    new) -> index on the exact goal point or -1; connect(...); tree_root(tree, root, goal);
    tree_add(tree, parent, p, goal) -> index; tree_size(tree).
Goals (a point, a tolerance, a box, a disc or a predicate; see `ncrrt.goals`):
    reach_goal(run, tree) -> the goal step for the run's goal: index of the node that
    satisfies it, or -1 (use it instead of goal_step so your family takes goal regions);
    reach_goal_check(run, tree) -> (node, extend): the same without its EXTEND, for a
    loop that EXTENDs from ``tree.meta[T_BEST]`` toward ``run.goal`` itself (as rrt's
    does, so its loop compiles one copy of EXTEND) when `extend` is True;
    goal_node_in_tree(run, tree) -> a node already satisfying it (before the first
    iteration: start == goal, a start in the region), or -1; in_goal(world, goal,
    run.region, kind, fn, p) -> bool; tree_start(run, tree, root): tree_root, or the
    previous tree when ``plan(resume=...)`` continues one.
Budgets (iterations, collision checks, time, the stop flag) as one predicate:
    budget_start(run) once; budget_stop(run, k) -> 0 or a stop reason before each
    iteration; stop_status(reason) -> the run status to report.
A loop's frame: loop_begin(run, tree) -> (status, goal node) roots the tree (tree_start),
    starts the clock and looks for a node already on the goal; next_target(run, tree, k)
    -> (k + 1, -1) with the iteration's target in ``run.target``, or (k, status) when
    the run ends there (a budget, an exhausted sampler); loop_end(run, status, k, goal
    node, join) reports it all in ``run.out`` (a goal node >= 0 is success; join: tree2's
    node, -1 for one tree). Two trees: two_tree_begin(run) -> (status, joint, join2)
    roots ``run.tree`` at the start and ``run.tree2`` at the goal (start == goal: joined
    at once); two_tree_end(run, status, k, joint, join2) reports.
The loop's parameters: step_of(run) (EXTEND's step), max_iterations_of(run); a family's
    own at the slots `ncrrt.loop_slots` gives them (``run.fp[P.name]``).
Codes: TRAPPED, ADVANCED, REACHED; FALLBACK, EXHAUSTED (what a sampler returns); the
statuses EXACT_SOLUTION, TIMEOUT, SAMPLER_EXHAUSTED, CRASH. (The index constants
L_STEP, L_MAX_ITER, O_* stay exported for loops written against them.)
"""

from __future__ import annotations

from ._config import JIT_RECORD
from ._jit import njit
from ._kernels.rng import next_below as integer_below
from ._kernels.rng import next_double as uniform
from ._kernels.rng import next_normal as normal
from ._kernels.run import (
    L_GOAL_FN,
    L_GOAL_KIND,
    L_MAX_ITER,
    L_STEP,
    O_GOAL_NODE,
    O_ITERATIONS,
    O_STATUS,
    budget_start,
    budget_stop,
    draw_target,
    goal_node_in_tree,
    loop_begin,
    loop_end,
    next_target,
    reach_goal,
    reach_goal_check,
    record,
    stop_status,
    tree_start,
    two_tree_begin,
    two_tree_end,
)
from ._kernels.tree import (
    T_BEST,
    T_N,
    connect,
    extend,
    extend_from,
    goal_step,
    in_goal,
    nearest,
    tree_add,
    tree_root,
)
from ._kernels.world import (
    F_ABORT,
    best_cost,
    dist2,
    goal_slack,
    motion_free,
    point_free,
    publish_best,
    random_state,
    steer,
    uniform_in_bounds,
    unpublish_best,
    wrap_point,
)
from .codes import (
    ADVANCED,
    CRASH,
    EXACT_SOLUTION,
    EXHAUSTED,
    FALLBACK,
    REACHED,
    SAMPLER_EXHAUSTED,
    TIMEOUT,
    TRAPPED,
)


@njit(**JIT_RECORD)
def tree_size(tree):
    """Number of nodes in `tree`."""
    return tree.meta[T_N]


@njit(**JIT_RECORD)
def step_of(run):
    """EXTEND's step for this run (the ``step`` parameter)."""
    return run.fp[L_STEP]


@njit(**JIT_RECORD)
def max_iterations_of(run):
    """The run's iteration budget (``max_iterations``)."""
    return run.ip[L_MAX_ITER]


@njit(**JIT_RECORD)
def aborted(run):
    """True when a Python validity function failed and the loop must stop."""
    return run.world.flags[F_ABORT] != 0


__all__ = [
    "ADVANCED",
    "CRASH",
    "EXACT_SOLUTION",
    "EXHAUSTED",
    "FALLBACK",
    "L_GOAL_FN",
    "L_GOAL_KIND",
    "L_MAX_ITER",
    "L_STEP",
    "O_GOAL_NODE",
    "O_ITERATIONS",
    "O_STATUS",
    "REACHED",
    "SAMPLER_EXHAUSTED",
    "TIMEOUT",
    "TRAPPED",
    "T_BEST",
    "aborted",
    "best_cost",
    "budget_start",
    "budget_stop",
    "connect",
    "dist2",
    "draw_target",
    "extend",
    "extend_from",
    "goal_node_in_tree",
    "goal_slack",
    "goal_step",
    "in_goal",
    "integer_below",
    "loop_begin",
    "loop_end",
    "max_iterations_of",
    "motion_free",
    "nearest",
    "next_target",
    "normal",
    "point_free",
    "publish_best",
    "random_state",
    "reach_goal",
    "reach_goal_check",
    "record",
    "steer",
    "step_of",
    "stop_status",
    "tree_add",
    "tree_root",
    "tree_size",
    "tree_start",
    "two_tree_begin",
    "two_tree_end",
    "uniform",
    "uniform_in_bounds",
    "unpublish_best",
    "wrap_point",
]
