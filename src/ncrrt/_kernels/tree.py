"""A tree and the moves every family is built from: nearest, EXTEND, the goal step,
CONNECT.

`Tree` holds the nodes, the parent links, the nearest-neighbour index and the node
nearest the goal (kept up to date on every insertion). The kernels take the `World`
(validity, counters) and the tree; none allocates.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import njit

from .._config import JIT, JIT_INLINE
from ..codes import (
    ADVANCED,
    C_EXTEND_ADVANCED,
    C_EXTEND_REACHED,
    C_EXTEND_TRAPPED,
    C_NN_QUERIES,
    REACHED,
    TRAPPED,
)
from .nn import nn_alloc, nn_insert, nn_query
from .world import motion_free, pdist2, steer

#: nodes: float64[cap, d]; parents: int64[cap] (the root's is -1); meta: int64[4] =
#: (nodes used, index of the node nearest the goal, -, -); fmeta: float64[2] = (squared
#: distance of that node to the goal, -); nn_*: the k-d index (see nn.py); stack: its
#: query scratch; period: the space's axis periods (empty: flat; see world.py).
Tree = namedtuple("Tree", "nodes parents meta fmeta nn_i nn_f leaf_i leaf_p nn_meta stack period")
T_N = 0
T_BEST = 1


@njit(**JIT)
def make_tree(nodes, parents, period):
    """A Tree over the output arrays `nodes` and `parents`, with its index allocated, in a
    space with axis periods `period` (``world.period``)."""
    d = nodes.shape[1]
    nn_i, nn_f, leaf_i, leaf_p, nn_meta = nn_alloc(nodes.shape[0], d)
    stack = np.empty((nn_i.shape[0] + 1, 2))
    meta = np.zeros(4, dtype=np.int64)
    fmeta = np.zeros(2)
    return Tree(nodes, parents, meta, fmeta, nn_i, nn_f, leaf_i, leaf_p, nn_meta, stack, period)


@njit(**JIT_INLINE)
def tree_root(tree, root, goal):
    """Start `tree` with the single node `root`; `goal` is what `T_BEST` tracks."""
    for j in range(root.shape[0]):
        tree.nodes[0, j] = root[j]
    tree.parents[0] = -1
    nn_insert(tree.nn_i, tree.nn_f, tree.leaf_i, tree.leaf_p, tree.nn_meta, 0, root)
    tree.meta[T_N] = 1
    tree.meta[T_BEST] = 0
    tree.fmeta[0] = pdist2(tree.period, root, goal)


@njit(**JIT_INLINE)
def tree_add(tree, parent, p, goal):
    """Append node `p` with parent index `parent`; returns its index, or -1 (nothing
    added) when the tree is full."""
    i = tree.meta[T_N]
    if i >= tree.nodes.shape[0]:
        return -1
    for j in range(p.shape[0]):
        tree.nodes[i, j] = p[j]
    tree.parents[i] = parent
    nn_insert(tree.nn_i, tree.nn_f, tree.leaf_i, tree.leaf_p, tree.nn_meta, i, p)
    tree.meta[T_N] = i + 1
    gd = pdist2(tree.period, p, goal)
    if gd < tree.fmeta[0]:
        tree.fmeta[0] = gd
        tree.meta[T_BEST] = i
    return i


@njit(**JIT_INLINE)
def nearest(world, tree, q):
    """Index of the tree node nearest to `q` (ties: the lowest index); one query counted."""
    world.counts[C_NN_QUERIES] += 1
    return nn_query(
        tree.nn_i,
        tree.nn_f,
        tree.leaf_i,
        tree.leaf_p,
        tree.nn_meta,
        tree.nodes,
        tree.meta[T_N],
        q,
        tree.stack,
        tree.period,
    )


@njit(**JIT_INLINE)
def extend_from(world, tree, near, target, step, goal, src, new):
    """EXTEND from node `near` toward `target` (SPEC section 2): steer by `step`, check the
    motion, add the node. `src` and `new` are d-vector scratch. Returns (outcome, index of
    the new node or -1). A target at distance 0 from `near` is TRAPPED (no duplicate)."""
    d = target.shape[0]
    for j in range(d):  # no array views on the hot path
        src[j] = tree.nodes[near, j]
    dd = pdist2(tree.period, src, target)
    if dd == 0.0:
        world.counts[C_EXTEND_TRAPPED] += 1
        return TRAPPED, -1
    rc = steer(world, src, target, dd, step, new)
    if not motion_free(world, src, new):
        world.counts[C_EXTEND_TRAPPED] += 1
        return TRAPPED, -1
    i = tree_add(tree, near, new, goal)
    if i < 0:  # the tree is full
        world.counts[C_EXTEND_TRAPPED] += 1
        return TRAPPED, -1
    if rc == REACHED:
        world.counts[C_EXTEND_REACHED] += 1
    else:
        world.counts[C_EXTEND_ADVANCED] += 1
    return rc, i


@njit(**JIT_INLINE)
def extend(world, tree, target, step, goal, src, new):
    """EXTEND toward `target` from its nearest tree node; (outcome, new index or -1)."""
    near = nearest(world, tree, target)
    return extend_from(world, tree, near, target, step, goal, src, new)


@njit(**JIT_INLINE)
def goal_step(world, tree, goal, step, src, new):
    """The goal step after every EXTEND (SPEC section 2): when the node nearest `goal` is
    within `step`, EXTEND toward the goal. Returns the index of the node on the goal (a
    node already on it counts: the run succeeds), or -1."""
    if tree.fmeta[0] == 0.0:
        return tree.meta[T_BEST]
    if tree.fmeta[0] > step * step:
        return -1
    rc, i = extend_from(world, tree, tree.meta[T_BEST], goal, step, goal, src, new)
    if rc == REACHED:
        return i
    return -1


@njit(**JIT_INLINE)
def connect(world, tree, target, step, goal, src, new):
    """CONNECT (Kuffner and LaValle 2000): EXTEND toward `target` until it is reached or
    the tree is trapped. Returns (last outcome, index of the last node added or -1)."""
    last = -1
    while True:
        rc, i = extend(world, tree, target, step, goal, src, new)
        if i >= 0:
            last = i
        if rc != ADVANCED or tree.meta[T_N] + 1 >= tree.nodes.shape[0]:
            return rc, last
