"""RRT* tree growth compiled with numba: `rrtstar._PlainTree.consume`, step for step.

Imported only on demand, so the package works without numba. The caller draws the samples (so
the generator is consumed exactly as by the plain search) and the kernel takes them one by one
with the plain search's arithmetic, in its orders: the nearest node is the first of the least
squared distance, near nodes come in index order, choose-parent tries them by increasing cost
through them (ties by index, as a stable sort), rewiring goes in index order over the nodes
whose cost the new node lowered at first. Squared distances between cells are whole numbers,
so they are exact and the same however they are found: where the plain tree measures every
node, this one looks in the blocks of cells around, and where it looks a cell up in a dict,
this one reads the node at each cell from an array. Child lists are linked through the nodes."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .smooth import visible

FIRST, NEXT, PREV = 0, 1, 2  # rows of `links`: first child, next sibling, previous sibling
BLOCK = 8  # nodes are also listed by blocks of BLOCK x BLOCK cells, for the nearest searches


@njit(cache=True, inline="always")
def _round(x):
    return math.floor(x + 0.5)


#: `smooth.visible` itself, compiled: the same supercover walk in both searches
_visible = njit(cache=True)(visible)


@njit(cache=True)
def _nearest(rr, cc, n, blocks, members, box, bcols, r, c):
    """(index, squared distance) of the first of the n nodes nearest cell (r, c).

    Looks through the blocks around (r, c) ring by ring, within the box of blocks that hold
    nodes, while a ring has fewer blocks than there are nodes, then at every node: the same
    answer as argmin over all of them (ties are looked at: the lowest index wins)."""
    br, bc = r // BLOCK, c // BLOCK
    best, best_d2 = -1, np.inf
    k = max(box[0] - br, br - box[1], box[2] - bc, bc - box[3], 0)
    while (2 * k + 1) * (2 * k + 1) <= n:
        if _beyond(k, best_d2):
            return best, best_d2
        for i in range(max(br - k, box[0]), min(br + k, box[1]) + 1):
            gap_r = max(i * BLOCK - r, r - i * BLOCK - BLOCK + 1, 0)
            if abs(i - br) == k:  # a whole row of the ring, else its two ends
                j0, j1, j_step = max(bc - k, box[2]), min(bc + k, box[3]), 1
            else:
                j0, j1, j_step = bc - k, bc + k, 2 * k
            for j in range(j0, j1 + 1, j_step):
                gap_c = max(j * BLOCK - c, c - j * BLOCK - BLOCK + 1, 0)
                if not (box[2] <= j <= box[3]) or gap_r * gap_r + gap_c * gap_c > best_d2:
                    continue  # no node there, or all of them farther than the best
                b = i * bcols + j
                for q in range(blocks[b]):
                    m = members[b, q]
                    dr, dc = rr[m] - r, cc[m] - c
                    d2 = dr * dr + dc * dc
                    if d2 < best_d2 or (d2 == best_d2 and m < best):
                        best, best_d2 = m, d2
        k += 1
    if _beyond(k, best_d2):
        return best, best_d2
    best, best_d2 = 0, np.inf
    for m in range(n):
        dr, dc = rr[m] - r, cc[m] - c
        d2 = dr * dr + dc * dc
        if d2 < best_d2:
            best, best_d2 = m, d2
    return best, best_d2


@njit(cache=True, inline="always")
def _beyond(k, best_d2):
    """True if every node in block ring k and beyond is farther than best_d2: such a node is
    more than (k - 1)·BLOCK cells away along a row or a column."""
    return k > 0 and ((k - 1) * BLOCK + 1) ** 2 > best_d2


@njit(cache=True)
def _near(rr, cc, n, blocks, members, bcols, r, c, r2, near, d2):
    """The nodes within sqrt(r2) of cell (r, c) into `near`, in index order, and their squared
    distances into `d2`; returns how many. From the blocks around when they are fewer than
    the nodes, else from every node."""
    brows = blocks.size // bcols
    w = int(min(math.sqrt(r2), (brows + bcols) * BLOCK)) + 1
    i0, i1 = max((r - w) // BLOCK, 0), min((r + w) // BLOCK, brows - 1)
    j0, j1 = max((c - w) // BLOCK, 0), min((c + w) // BLOCK, bcols - 1)
    count = 0
    if (i1 - i0 + 1) * (j1 - j0 + 1) >= n:
        for m in range(n):
            dr, dc = rr[m] - r, cc[m] - c
            if dr * dr + dc * dc <= r2:
                near[count] = m
                d2[count] = dr * dr + dc * dc
                count += 1
        return count
    for i in range(i0, i1 + 1):
        for j in range(j0, j1 + 1):
            b = i * bcols + j
            for q in range(blocks[b]):
                m = members[b, q]
                dr, dc = rr[m] - r, cc[m] - c
                e = dr * dr + dc * dc
                if e <= r2:
                    p = count  # insertion sort by index: a few dozen nodes
                    while p > 0 and near[p - 1] > m:
                        near[p] = near[p - 1]
                        d2[p] = d2[p - 1]
                        p -= 1
                    near[p] = m
                    d2[p] = e
                    count += 1
    return count


@njit(cache=True)
def _reparent(j, new_parent, new_cost, cost, parent, links, stack):
    """Hang node j under `new_parent` and lower the cost of its whole subtree alike."""
    before, after = links[PREV, j], links[NEXT, j]
    if before >= 0:
        links[NEXT, before] = after
    else:
        links[FIRST, parent[j]] = after
    if after >= 0:
        links[PREV, after] = before
    _link(j, new_parent, parent, links)
    drop = cost[j] - new_cost
    stack[0] = j
    top = 1
    while top:
        top -= 1
        k = stack[top]
        cost[k] -= drop
        child = links[FIRST, k]
        while child >= 0:
            stack[top] = child
            top += 1
            child = links[NEXT, child]


@njit(cache=True, inline="always")
def _link(j, p, parent, links):
    """Make node j the first child of p (the order of children changes no cost)."""
    first = links[FIRST, p]
    links[NEXT, j] = first
    links[PREV, j] = -1
    if first >= 0:
        links[PREV, first] = j
    links[FIRST, p] = j
    parent[j] = p


@njit(cache=True)
def _extend(pr, pc, n, flat, cols, step, r2, rr, cc, cost, parent, links, node_at, blocks,
            members, box, work, lists):
    """`_PlainTree._extend` up to the goal test: True if node n was added.

    `work` rows hold the near nodes' distances and the costs through them; `lists` rows the
    near nodes, their flags and the subtree stack."""
    r, c = _round(pr), _round(pc)
    if node_at[r * cols + c] >= 0:
        return False
    dists, via = work[0], work[1]
    near, flags, stack = lists[0], lists[1], lists[2]
    bcols = (cols + BLOCK - 1) // BLOCK
    i, d2i = _nearest(rr, cc, n, blocks, members, box, bcols, r, c)
    if d2i > step * step:
        dr, dc = pr - rr[i], pc - cc[i]
        f = min(1.0, step / math.sqrt(dr * dr + dc * dc))
        r, c = _round(rr[i] + dr * f), _round(cc[i] + dc * f)
        if node_at[r * cols + c] >= 0:
            return False
        dr, dc = rr[i] - r, cc[i] - c
        d2i = dr * dr + dc * dc
    if not _visible(flat, cols, (int(rr[i]), int(cc[i])), (r, c)):
        return False
    count = _near(rr, cc, n, blocks, members, bcols, r, c, r2, near, dists)
    for q in range(count):
        dists[q] = math.sqrt(dists[q])
        via[q] = cost[near[q]] + dists[q]
        flags[q] = 0
    best_parent, best = i, cost[i] + math.sqrt(d2i)
    while True:  # untried candidates by increasing `via`, ties by index: a stable sort's order
        pick = -1
        for q in range(count):
            if not flags[q] and (pick < 0 or via[q] < via[pick]):
                pick = q
        if pick < 0 or via[pick] >= best:
            break
        flags[pick] = 1
        j = near[pick]
        if _visible(flat, cols, (int(rr[j]), int(cc[j])), (r, c)):
            best_parent, best = j, via[pick]
            break
    rr[n], cc[n], cost[n] = r, c, best
    node_at[r * cols + c] = n
    b = r // BLOCK * bcols + c // BLOCK
    members[b, blocks[b]] = n
    blocks[b] += 1
    box[0], box[1] = min(box[0], r // BLOCK), max(box[1], r // BLOCK)
    box[2], box[3] = min(box[2], c // BLOCK), max(box[3], c // BLOCK)
    _link(n, best_parent, parent, links)
    for q in range(count):  # the nodes to rewire, chosen before any cost falls
        flags[q] = best + dists[q] < cost[near[q]]
    for q in range(count):
        k, ck = near[q], best + dists[q]
        if (flags[q] and k != best_parent and ck < cost[k]
                and _visible(flat, cols, (r, c), (int(rr[k]), int(cc[k])))):
            _reparent(k, n, ck, cost, parent, links, stack)
    return True


@njit(cache=True)
def consume(flat, cols, coins, points, goal_r, goal_c, step, goal_bias, r2, goal_tolerance,
            stop_at_goal, rr, cc, cost, parent, links, node_at, blocks, members, box, ends,
            counts):
    """`_PlainTree.consume` on the tree in these arrays; `counts` holds (nodes, nodes that see
    the goal) and is updated. True when the tree is full or, if asked, at the goal."""
    capacity = rr.size
    size, reached = counts[0], counts[1]
    work = np.empty((2, capacity))
    lists = np.empty((3, capacity), dtype=np.int64)
    gr, gc = int(goal_r), int(goal_c)
    done = False
    for k in range(coins.size):
        if size == capacity:
            done = True
            break
        if coins[k] < goal_bias:
            pr, pc = goal_r, goal_c
        else:
            pr, pc = points[k, 0], points[k, 1]
            if flat[_round(pr) * cols + _round(pc)]:
                continue
        if _extend(pr, pc, size, flat, cols, step, r2, rr, cc, cost, parent, links, node_at,
                   blocks, members, box, work, lists):
            r, c = int(rr[size]), int(cc[size])
            dr, dc = r - gr, c - gc
            if (math.sqrt(dr * dr + dc * dc) <= goal_tolerance
                    and _visible(flat, cols, (r, c), (gr, gc))):
                ends[reached] = size
                reached += 1
            size += 1
        if stop_at_goal and reached:
            done = True
            break
    counts[0], counts[1] = size, reached
    return done
