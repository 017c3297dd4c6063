"""Crack tips, branches and the crack path, from the broken-bond events.

Input is an :class:`~viscocrack.analysis.readers.Events` (see
:func:`~viscocrack.analysis.readers.read_events`): one entry per broken bond,
with the time it broke and its midpoint. Lengths are in length units; the
length parameters (``link``, ``min_branch``, ``branch_length``) are given in
units of the lattice spacing ``a`` (lattice units: a = 1). The crack
direction ``axis`` is ``"y"`` by default (the paper's orientation: the crack
runs along +y from the lower edge); ``"x"``, ``"-x"`` and ``"-y"`` are allowed.
Coordinates along the axis are ``s`` (signed: ``s = -y`` for ``"-y"``).

The main tip
------------
At time t the main tip is the bond furthest along the axis among the bonds
of the main crack (defined below: normally the crack grown from the seed)
broken by t: ``s(t) = max{s_i : t_i <= t}`` (:func:`tip_history`). It is
monotone by construction. Bonds that break away from the main crack and are
never joined to it (e.g. along a grip) are not counted; pass
``main_cluster=False`` to count every broken bond. A bond that breaks ahead of
the tip and is joined to the crack later counts from the time it broke.

The crack tree (rule)
---------------------
Two broken bonds are *linked* if their midpoints are at most ``link * a``
apart (default 1.5 a; neighbouring broken bonds on a triangular lattice are
0.5 a, 0.87 a or a apart). The broken bonds are put into a forest by growing
it in time order (:func:`crack_tree`):

1. Bonds are taken by time step; bonds of one step are simultaneous.
2. A new bond is attached to the nearest linked bond broken before it (its
   *parent*). Among simultaneous bonds, the one nearest to any bond already
   placed is placed first (Prim's rule), so simultaneous bonds chain up as
   they lie, e.g. a seed cut made in one step.
3. A bond with no linked earlier bond starts a new tree (a *root*: the crack
   origin, or a break detached from every crack). Among simultaneous
   unattached bonds the one furthest back along the axis becomes the root.
4. A new bond linked to bonds of several trees joins them: it attaches to
   the tree whose root broke first; every other tree is re-hung from the
   new bond at its nearest bond (its parent pointers are reversed from there
   to its old root). So a tree is always a connected cluster of the link
   graph, rooted at its first broken bond.

Trees are numbered by the time of their root (then by the position of the
root along the axis, then by file order). The *main crack* is tree 0, the
tree of the first broken bond (``main="first"``, default: in a crack scene
the seed cut is the first thing to break), or the tree with the most broken
bonds (``main="largest"``). Its bond furthest along the axis is the final main
tip.

Branches (rule)
---------------
Each tree is split into paths (:func:`find_branches`), by arc length along
the tree (the sum of midpoint-to-midpoint distances):

* the *trunk* of the main crack runs from its root to its bond furthest
  along the axis: the ``"main"`` path. The trunk of any other tree runs from
  its root to the bond furthest from it along the tree: a ``"detached"``
  crack (kept if at least ``min_branch`` long).
* Every subtree hanging off a path at a node P (the *branch point*) gives a
  branch: the path from P to the subtree's bond furthest from P along the
  tree. Its *length* is that arc length (from P, P excluded as a bond of the
  branch, so the first step from P counts). Its own subtrees are split in
  the same way, with this branch as their parent.
* A branch is a crack tip only if ``length >= min_branch * a`` (default
  3 a); shorter ones are roughness (a few extra broken bonds beside the
  path) and are dropped with everything hanging off them (a sub-branch is
  never longer than the branch it hangs from).
* A tip with ``length >= branch_length * a`` (default 10 a) is a
  macroscopic ``"branch"``; a shorter one is a ``"side"`` branch.

The branch point, the start time (when the branch's first bond broke), the
tip, the tip time (when its last bond broke), the length and the direction
(:attr:`Branch.angle`, from branch point to tip, against the axis) are
reported for each. Every bond of a path broke no earlier than the bond
before it on the path (a parent is never younger than its child, except
across a join of trees, rule 4), so a branch's path is its tip's history:
see :meth:`Branch.position_at`.
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass

import numpy as np

from .checks import positive as _positive
from .readers import Events
from .readers import check_events as _check_events

__all__ = [
    "AXES",
    "Branch",
    "CrackPath",
    "CrackTree",
    "TipTrack",
    "crack_path",
    "crack_tree",
    "find_branches",
    "tip_history",
    "tip_track",
]

#: Allowed crack directions.
AXES = ("x", "y", "-x", "-y")
KINDS = ("main", "branch", "side", "detached")
_MAIN = ("first", "largest")


def _axis(axis):
    """(column along, column across, sign) for an axis name."""
    if axis not in AXES:
        raise ValueError(f"axis = {axis!r} is not allowed: need one of {AXES}")
    sign = -1.0 if axis.startswith("-") else 1.0
    along = 0 if axis.endswith("x") else 1
    return along, 1 - along, sign


# ---------------------------------------------------------------------------
# main tip
# ---------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class TipTrack:
    """The main tip over time, sampled at every distinct event time.

    Attributes
    ----------
    t : numpy.ndarray
        Distinct event times, increasing (time units).
    s : numpy.ndarray
        Tip coordinate along the axis at t, after every bond broken at t
        (length units); non-decreasing.
    x, y : numpy.ndarray
        Midpoint of the bond that is the tip at t (length units).
    axis : str
        The crack direction.
    """

    t: np.ndarray
    s: np.ndarray
    x: np.ndarray
    y: np.ndarray
    axis: str

    def __len__(self):
        return int(self.t.size)


def tip_track(events: Events, axis: str = "y", a: float = 1.0, *,
              main_cluster: bool = True, link: float = 1.5,
              main: str = "first") -> TipTrack:
    """The main crack tip over time (position and the bond that is the tip).

    ``s(t) = max{s_i : t_i <= t}`` over the broken bonds i, with
    ``s_i`` the midpoint coordinate along ``axis``; sampled at every distinct
    event time (after all bonds of that time). At equal ``s`` the earlier
    bond stays the tip.

    Parameters
    ----------
    events : Events
    axis : {"y", "x", "-y", "-x"}, default "y"
        Crack direction.
    a : float, default 1.0
        Lattice spacing (length units); scales ``link``.
    main_cluster : bool, default True
        Count only the bonds of the main crack (module docstring), i.e.
        ignore breaks never joined to it. False: every broken bond.
    link : float, default 1.5
        Link distance (units of a) of the crack tree, used if ``main_cluster``.
    main : {"first", "largest"}, default "first"
        Which tree is the main crack, used if ``main_cluster``.

    Returns
    -------
    TipTrack
        Empty arrays if there are no events.
    """
    _check_events(events)
    a = _positive("a", a)
    along, _, sign = _axis(axis)
    if main_cluster and len(events):
        tree = crack_tree(events, axis=axis, a=a, link=link, main=main)
        events = events.subset(tree.component == tree.main_component)
    n = len(events)
    if n == 0:
        e = np.zeros(0)
        return TipTrack(e, e.copy(), e.copy(), e.copy(), axis)
    xy = events.xy
    s_all = sign * xy[:, along]
    order = np.lexsort((np.arange(n), events.time))
    t_sorted = events.time[order]
    s_sorted = s_all[order]
    # index (into order) of the running maximum; first occurrence wins ties
    run = np.maximum.accumulate(s_sorted)
    is_new = np.r_[True, s_sorted[1:] > run[:-1]]
    idx = np.maximum.accumulate(np.where(is_new, np.arange(n), 0))
    last = np.r_[t_sorted[1:] != t_sorted[:-1], True]   # last bond of each time
    pick = order[idx[last]]
    return TipTrack(t=t_sorted[last].copy(), s=run[last].copy(),
                    x=events.x[pick].copy(), y=events.y[pick].copy(), axis=axis)


def tip_history(events: Events, axis: str = "y", a: float = 1.0, **kwargs):
    """Main tip position ``s(t)`` along ``axis``, at every distinct event time.

    ``s(t) = max{s_i : t_i <= t}`` (monotone); see :func:`tip_track`, which
    also gives the tip's midpoint, and takes the same keyword arguments.

    Returns
    -------
    t : numpy.ndarray
        Distinct event times, increasing (time units).
    s : numpy.ndarray
        Tip position along the axis (length units), non-decreasing.
    """
    tr = tip_track(events, axis=axis, a=a, **kwargs)
    return tr.t, tr.s


# ---------------------------------------------------------------------------
# crack tree
# ---------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class CrackTree:
    """The forest of broken bonds grown in time order (module docstring, rules 1-4).

    Attributes
    ----------
    parent : numpy.ndarray of int
        Parent event index of each event, -1 for a root.
    component : numpy.ndarray of int
        Tree (cluster) label 0, 1, ... of each event, numbered by root time.
    arc : numpy.ndarray
        Arc length from the event's root along the tree (length units).
    main_component : int
        Label of the main crack: 0 for ``main="first"``, the tree with the
        most events (lowest label on a tie) for ``main="largest"``.
    main_tip : int
        Event index of the main crack's bond furthest along the axis (the
        first broken on ties).
    link : float
        Link distance used (length units).
    axis : str
    """

    parent: np.ndarray
    component: np.ndarray
    arc: np.ndarray
    main_component: int
    main_tip: int
    link: float
    axis: str

    @property
    def roots(self) -> np.ndarray:
        """Event indices of the roots, one per tree, in tree order."""
        r = np.flatnonzero(self.parent < 0)
        return r[np.argsort(self.component[r])]

    @property
    def n_clusters(self) -> int:
        """Number of trees (connected clusters of broken bonds)."""
        return int(np.count_nonzero(self.parent < 0))


def _neighbours(xy, radius):
    from scipy.spatial import cKDTree

    n = len(xy)
    pairs = cKDTree(xy).query_pairs(radius, output_type="ndarray")
    if len(pairs) == 0:
        return [[] for _ in range(n)]
    src = np.r_[pairs[:, 0], pairs[:, 1]]
    dst = np.r_[pairs[:, 1], pairs[:, 0]]
    d = np.hypot(*(xy[src] - xy[dst]).T)
    order = np.lexsort((d, src))
    src, dst, d = src[order], dst[order], d[order]
    bounds = np.searchsorted(src, np.arange(n + 1))
    dst_l, d_l = dst.tolist(), d.tolist()
    return [list(zip(dst_l[bounds[i]:bounds[i + 1]], d_l[bounds[i]:bounds[i + 1]]))
            for i in range(n)]


def crack_tree(events: Events, axis: str = "y", a: float = 1.0, *,
               link: float = 1.5, main: str = "first") -> CrackTree:
    """Grow the forest of broken bonds in time order (module docstring, rules 1-4).

    Parameters
    ----------
    events : Events
    axis : {"y", "x", "-y", "-x"}, default "y"
        Crack direction: picks the root among simultaneous unattached bonds
        and the main tip.
    a : float, default 1.0
        Lattice spacing (length units).
    link : float, default 1.5
        Two broken bonds are linked if their midpoints are at most
        ``link * a`` apart (units of a).
    main : {"first", "largest"}, default "first"
        The main crack: the tree of the first broken bond, or the tree with
        the most broken bonds.

    Returns
    -------
    CrackTree
    """
    _check_events(events)
    if main not in _MAIN:
        raise ValueError(f"main = {main!r} is not allowed: need one of {_MAIN}")
    a = _positive("a", a)
    radius = _positive("link", link) * a
    along, _, sign = _axis(axis)
    n = len(events)
    if n == 0:
        e = np.zeros(0, dtype=np.int64)
        return CrackTree(e, e.copy(), np.zeros(0), -1, -1, radius, axis)
    xy = events.xy
    s = sign * xy[:, along]
    nbrs = _neighbours(xy, radius)
    step = events.step

    parent = np.full(n, -1, dtype=np.int64)
    placed = np.zeros(n, dtype=bool)
    uf = list(range(n))             # union-find over events
    root_of = list(range(n))        # root event of each union-find representative

    def find(i):
        while uf[i] != i:
            uf[i] = uf[uf[i]]
            i = uf[i]
        return i

    def age(rep):                   # order of trees: root's step, position, index
        r = root_of[rep]
        return (int(step[r]), float(s[r]), r)

    def reroot(k):                  # make k the root of its tree (reverse parents)
        prev, u = -1, k
        while u != -1:
            nxt = int(parent[u])
            parent[u] = prev
            prev, u = u, nxt

    order = np.lexsort((np.arange(n), step))
    in_group = np.zeros(n, dtype=bool)
    group_starts = np.flatnonzero(np.r_[True, step[order][1:] != step[order][:-1]])
    group_ends = np.r_[group_starts[1:], n]
    for g0, g1 in zip(group_starts, group_ends):
        group = order[g0:g1]
        in_group[group] = True
        # roots among simultaneous bonds: furthest back along the axis first
        root_queue = sorted(group.tolist(), key=lambda i: (s[i], i))
        rq = 0
        heap = []
        for i in group.tolist():
            for j, d in nbrs[i]:
                if placed[j]:
                    heap.append((d, i, j))
        heapq.heapify(heap)
        remaining = len(group)
        while remaining:
            while heap and placed[heap[0][1]]:
                heapq.heappop(heap)
            if heap:
                _, i, j = heapq.heappop(heap)
            else:
                while placed[root_queue[rq]]:
                    rq += 1
                i, j = root_queue[rq], -1
            placed[i] = True
            remaining -= 1
            if j >= 0:
                # linked trees (rule 4): nearest placed bond of each tree
                touching = {}
                for k, d in nbrs[i]:
                    if placed[k] and k != i:
                        rep = find(k)
                        if rep not in touching or d < touching[rep][0]:
                            touching[rep] = (d, k)
                oldest = min(touching, key=age)
                parent[i] = touching[oldest][1]
                uf[i] = oldest
                for rep, (_, k) in touching.items():
                    if rep == oldest:
                        continue
                    reroot(k)
                    parent[k] = i
                    uf[rep] = oldest
            for k, d in nbrs[i]:
                if not placed[k] and in_group[k]:
                    heapq.heappush(heap, (d, k, i))
        in_group[group] = False

    # components numbered by root time; arc length from the root
    reps = np.array([find(i) for i in range(n)])
    roots = np.flatnonzero(parent < 0)
    roots = roots[np.lexsort((roots, s[roots], step[roots]))]
    label = {int(find(r)): c for c, r in enumerate(roots)}
    component = np.array([label[int(r)] for r in reps], dtype=np.int64)
    children = _children(parent)
    arc = np.zeros(n)
    for r in roots.tolist():
        stack = [r]
        while stack:
            u = stack.pop()
            for c in children[u]:
                arc[c] = arc[u] + float(np.hypot(*(xy[c] - xy[u])))
                stack.append(c)
    label_main = 0 if main == "first" else int(np.argmax(np.bincount(component)))
    members = np.flatnonzero(component == label_main)
    tip = int(members[np.lexsort((members, events.time[members], -s[members]))[0]])
    return CrackTree(parent=parent, component=component, arc=arc,
                     main_component=label_main, main_tip=tip, link=radius, axis=axis)


def _children(parent):
    children = [[] for _ in range(len(parent))]
    for i, p in enumerate(parent.tolist()):
        if p >= 0:
            children[p].append(i)
    return children


# ---------------------------------------------------------------------------
# branches
# ---------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Branch:
    """One crack path: the main crack, a branch, a side branch or a detached crack.

    Attributes
    ----------
    kind : {"main", "branch", "side", "detached"}
        See the module docstring (Branches).
    parent : int
        Index (in the list of :func:`find_branches`) of the path it leaves;
        -1 for "main" and "detached".
    start : numpy.ndarray, shape (2,)
        Branch point: midpoint of the bond on the parent path where it leaves
        (for "main"/"detached": the root bond) (length units).
    start_time : float
        Time its first bond broke (time units). For "main"/"detached", the
        root's time.
    tip : numpy.ndarray, shape (2,)
        Midpoint of its last bond (length units).
    tip_time : float
        Time the tip bond broke (time units).
    length : float
        Arc length from ``start`` to ``tip`` along the tree (length units).
    nodes : numpy.ndarray of int
        Event indices of its bonds, in path order, tip last (for "main" and
        "detached" the root first; otherwise the branch point is excluded).
    path_t : numpy.ndarray
        Times the bonds of ``nodes`` broke (time units).
    path_xy : numpy.ndarray, shape (len(nodes), 2)
        Their midpoints (length units).
    path_arc : numpy.ndarray
        Arc length from ``start`` to each bond of ``nodes`` (length units).
    angle : float
        Direction from ``start`` to ``tip`` against the axis, degrees in
        (-180, 180]; positive towards +x for axis "y"/"-y", towards +y for
        "x"/"-x".
    """

    kind: str
    parent: int
    start: np.ndarray
    start_time: float
    tip: np.ndarray
    tip_time: float
    length: float
    nodes: np.ndarray
    path_t: np.ndarray
    path_xy: np.ndarray
    path_arc: np.ndarray
    angle: float

    def position_at(self, t: float) -> np.ndarray:
        """Tip of this path at time t (time units): its last bond broken by t.

        Returns the midpoint (length units), or NaNs before its first bond
        broke (``t < start_time``: the tip does not exist yet).
        """
        k = np.flatnonzero(self.path_t <= t)
        if k.size:
            return self.path_xy[k[-1]].copy()
        return np.full(2, np.nan)


def find_branches(events: Events, axis: str = "y", a: float = 1.0, *,
                  link: float = 1.5, min_branch: float = 3.0,
                  branch_length: float = 10.0, main: str = "first",
                  tree: CrackTree | None = None) -> list[Branch]:
    """Split the crack into its main path, branches and side branches.

    Rules in the module docstring (The crack tree, Branches).

    Parameters
    ----------
    events : Events
    axis : {"y", "x", "-y", "-x"}, default "y"
        Crack direction.
    a : float, default 1.0
        Lattice spacing (length units).
    link : float, default 1.5
        Link distance of the tree (units of a).
    min_branch : float, default 3.0
        Shortest path that counts as a tip (units of a); shorter side paths
        are roughness.
    branch_length : float, default 10.0
        Shortest macroscopic branch (units of a); tips between ``min_branch``
        and this are side branches. Must be >= ``min_branch``.
    main : {"first", "largest"}, default "first"
        Which tree is the main crack (see :func:`crack_tree`).
    tree : CrackTree, optional
        A tree already built by :func:`crack_tree` for these events (then
        ``link`` and ``main`` are not used).

    Returns
    -------
    list of Branch
        ``[0]`` is the main crack (if there are events), then its branches
        depth first (each after its parent), then detached cracks with theirs.
        Empty if there are no events.
    """
    _check_events(events)
    a = _positive("a", a)
    min_len = _positive("min_branch", min_branch) * a
    macro = _positive("branch_length", branch_length) * a
    if macro < min_len:
        raise ValueError(f"branch_length = {branch_length!r} is out of range: need "
                         f"branch_length >= min_branch = {min_branch!r}")
    if tree is None:
        tree = crack_tree(events, axis=axis, a=a, link=link, main=main)
    n = len(events)
    if n == 0:
        return []
    along, across, sign = _axis(axis)
    xy = events.xy
    parent, arc = tree.parent, tree.arc
    children = _children(parent)

    # furthest (by arc) event in every subtree: post-order over each tree
    far = np.arange(n)
    for r in tree.roots.tolist():
        post, stack = [], [r]
        while stack:
            u = stack.pop()
            post.append(u)
            stack.extend(children[u])
        for u in reversed(post):
            for c in children[u]:
                if arc[far[c]] > arc[far[u]]:
                    far[u] = far[c]

    def path_up(leaf, stop):        # leaf ... child of stop (stop excluded), tip last
        out, u = [], leaf
        while u != stop:
            out.append(u)
            u = int(parent[u])
        return out[::-1]

    def make(kind, par, start_node, nodes, base_arc):
        nodes = np.asarray(nodes, dtype=np.int64)
        start = xy[start_node].copy()
        tip = xy[nodes[-1]].copy()
        d = tip - start
        angle = float(np.degrees(np.arctan2(d[across], sign * d[along])))
        first = nodes[0] if len(nodes) else start_node
        return Branch(kind=kind, parent=par, start=start,
                      start_time=float(events.time[first]), tip=tip,
                      tip_time=float(events.time[nodes[-1]]),
                      length=float(arc[nodes[-1]] - base_arc), nodes=nodes,
                      path_t=events.time[nodes].copy(), path_xy=xy[nodes].copy(),
                      path_arc=arc[nodes] - base_arc, angle=angle)

    out: list[Branch] = []
    main_comp = tree.main_component
    roots = tree.roots.tolist()
    roots.sort(key=lambda r: (tree.component[r] != main_comp, tree.component[r]))
    for r in roots:
        is_main = tree.component[r] == main_comp
        far_s = tree.main_tip if is_main else int(far[r])
        trunk = path_up(int(far_s), -1)
        if not is_main and arc[far_s] < min_len:
            continue
        out.append(make("main" if is_main else "detached", -1, r, trunk, 0.0))
        stack = [(len(out) - 1, trunk)]
        while stack:
            bi, path = stack.pop(0)
            on_path = set(path)
            for p in path:
                for c in children[p]:
                    if c in on_path:
                        continue
                    leaf = int(far[c])
                    length = arc[leaf] - arc[p]
                    if length < min_len:
                        continue
                    nodes = path_up(leaf, p)
                    out.append(make("branch" if length >= macro else "side", bi, p,
                                    nodes, arc[p]))
                    stack.append((len(out) - 1, nodes))
    return out


# ---------------------------------------------------------------------------
# summary
# ---------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class CrackPath:
    """Summary of a crack's geometry (see :func:`crack_path`).

    Attributes
    ----------
    branches : list of Branch
        As :func:`find_branches`; ``branches[0]`` is the main crack.
    n_tips : int
        Number of crack tips: paths of every kind at least ``min_branch`` long.
    n_branches : int
        Number of macroscopic branches (kind "branch").
    n_side : int
        Number of side branches (kind "side").
    branched : bool
        True if there is at least one macroscopic branch.
    side_lengths : numpy.ndarray
        Lengths of the side branches of the main crack, ordered by branch
        point along the axis (length units).
    side_positions : numpy.ndarray
        Their branch points' coordinate along the axis (length units).
    side_spacings : numpy.ndarray
        Differences of consecutive ``side_positions`` (length units).
    side_spacing : float
        Mean of ``side_spacings`` (NaN with fewer than two side branches).
    n_clusters : int
        Number of connected clusters of broken bonds (trees), including
        single isolated breaks.
    tree : CrackTree
    """

    branches: list
    n_tips: int
    n_branches: int
    n_side: int
    branched: bool
    side_lengths: np.ndarray
    side_positions: np.ndarray
    side_spacings: np.ndarray
    side_spacing: float
    n_clusters: int
    tree: CrackTree

    @property
    def main(self) -> Branch | None:
        """The main crack path (None without events)."""
        return self.branches[0] if self.branches else None


def crack_path(events: Events, axis: str = "y", a: float = 1.0, *,
               link: float = 1.5, min_branch: float = 3.0,
               branch_length: float = 10.0, main: str = "first") -> CrackPath:
    """Tips, branches and side branches of a crack, summarised.

    Parameters are those of :func:`find_branches`. Side-branch statistics
    are over the side branches whose parent is the main crack.

    Returns
    -------
    CrackPath
    """
    tree = crack_tree(events, axis=axis, a=a, link=link, main=main)
    br = find_branches(events, axis=axis, a=a, link=link, min_branch=min_branch,
                       branch_length=branch_length, tree=tree)
    along, _, sign = _axis(axis)
    side = [b for b in br if b.kind == "side" and b.parent == 0]
    pos = np.array([sign * b.start[along] for b in side])
    order = np.argsort(pos, kind="stable")
    pos = pos[order]
    lengths = np.array([b.length for b in side])[order] if side else np.zeros(0)
    spacings = np.diff(pos)
    return CrackPath(
        branches=br,
        n_tips=len(br),
        n_branches=sum(b.kind == "branch" for b in br),
        n_side=sum(b.kind == "side" for b in br),
        branched=any(b.kind == "branch" for b in br),
        side_lengths=lengths,
        side_positions=pos,
        side_spacings=spacings,
        side_spacing=float(spacings.mean()) if spacings.size else float("nan"),
        n_clusters=tree.n_clusters,
        tree=tree,
    )


# ---------------------------------------------------------------------------
# picture
# ---------------------------------------------------------------------------


