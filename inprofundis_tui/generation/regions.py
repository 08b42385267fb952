"""Connected regions of open cells, and the tunnels that join them.

``label_regions`` flood-fills 4-connected open regions.  ``tunnel_tree`` joins regions with
winding tunnels: a Dijkstra search grows from the main region through rock, where each rock
cell costs ``1 + cost[y, x]`` (a smooth noise field, so the cheapest paths follow soft "veins"
and meander) and open cells cost nothing.  Every region to keep is reached by its cheapest path;
tracing those paths back and opening their rock cells gives a tree of tunnels that share trunks.
"""

from __future__ import annotations

import numpy as np

from inprofundis_tui.core.jitconfig import kernel


@kernel
def label_regions(open_):
    """int32 labels (H, W): -1 for rock, 0.. for 4-connected open regions; and their sizes.

    Labels are given in scan order (top-left first), so they are deterministic.
    """
    H, W = open_.shape
    labels = np.full((H, W), -1, np.int32)
    stack = np.empty(H * W, np.int32)
    sizes_buf = np.zeros(H * W // 2 + 2, np.int64)
    n = 0
    for y0 in range(H):
        for x0 in range(W):
            if open_[y0, x0] == 0 or labels[y0, x0] >= 0:
                continue
            labels[y0, x0] = n
            top = 0
            stack[top] = y0 * W + x0
            top += 1
            size = 0
            while top > 0:
                top -= 1
                p = stack[top]
                y = p // W
                x = p - y * W
                size += 1
                if x > 0 and open_[y, x - 1] != 0 and labels[y, x - 1] < 0:
                    labels[y, x - 1] = n
                    stack[top] = p - 1
                    top += 1
                if x + 1 < W and open_[y, x + 1] != 0 and labels[y, x + 1] < 0:
                    labels[y, x + 1] = n
                    stack[top] = p + 1
                    top += 1
                if y > 0 and open_[y - 1, x] != 0 and labels[y - 1, x] < 0:
                    labels[y - 1, x] = n
                    stack[top] = p - W
                    top += 1
                if y + 1 < H and open_[y + 1, x] != 0 and labels[y + 1, x] < 0:
                    labels[y + 1, x] = n
                    stack[top] = p + W
                    top += 1
            sizes_buf[n] = size
            n += 1
    return labels, sizes_buf[:n].copy()


@kernel
def tunnel_tree(labels, keep, main, cost):
    """Open tunnels (in place on a copy returned) joining every region with ``keep[r]`` to
    region ``main``.  ``cost`` int32 (H, W) >= 0: extra cost of digging each rock cell.

    Returns uint8 (H, W): 1 where a rock cell was opened.
    """
    H, W = labels.shape
    N = H * W
    INF = 1 << 60
    dist = np.full(N, INF, np.int64)
    parent = np.full(N, -1, np.int32)
    done = np.zeros(N, np.uint8)
    # Binary heap of (dist << 32 | cell); stale entries are skipped on pop.
    cap = 2 * N + 16  # one push per improvement; a 4096x2048 cave peaked at 0.4 N entries
    heap = np.empty(cap, np.int64)
    hn = 0
    for p in range(N):
        y = p // W
        x = p - y * W
        if labels[y, x] == main:
            dist[p] = 0
            # push
            i = hn
            heap[i] = p
            hn += 1
            while i > 0:
                j = (i - 1) >> 1
                if heap[j] <= heap[i]:
                    break
                heap[i], heap[j] = heap[j], heap[i]
                i = j
    n_regions = keep.shape[0]
    best = np.full(n_regions, -1, np.int32)
    remaining = 0
    for r in range(n_regions):
        if keep[r] != 0 and r != main:
            remaining += 1
    while hn > 0 and remaining > 0:
        top = heap[0]
        hn -= 1
        heap[0] = heap[hn]
        i = 0
        while True:
            a = 2 * i + 1
            if a >= hn:
                break
            b = a + 1
            m = a
            if b < hn and heap[b] < heap[a]:
                m = b
            if heap[i] <= heap[m]:
                break
            heap[i], heap[m] = heap[m], heap[i]
            i = m
        p = top & 0xFFFFFFFF
        d = top >> 32
        if done[p] != 0 or d != dist[p]:
            continue
        done[p] = 1
        y = p // W
        x = p - y * W
        r = labels[y, x]
        if r >= 0 and r != main and keep[r] != 0 and best[r] < 0:
            best[r] = p
            remaining -= 1
        for k in range(4):
            if k == 0:
                if x == 0:
                    continue
                q = p - 1
            elif k == 1:
                if x + 1 >= W:
                    continue
                q = p + 1
            elif k == 2:
                if y == 0:
                    continue
                q = p - W
            else:
                if y + 1 >= H:
                    continue
                q = p + W
            if done[q] != 0:
                continue
            qy = q // W
            qx = q - qy * W
            step = 0 if labels[qy, qx] >= 0 else 1 + cost[qy, qx]
            nd = d + step
            if nd < dist[q]:
                dist[q] = nd
                parent[q] = p
                if hn < cap:
                    i = hn
                    heap[i] = (nd << 32) | q
                    hn += 1
                    while i > 0:
                        j = (i - 1) >> 1
                        if heap[j] <= heap[i]:
                            break
                        heap[i], heap[j] = heap[j], heap[i]
                        i = j
    dug = np.zeros((H, W), np.uint8)
    for r in range(n_regions):
        p = best[r]
        while p >= 0:
            y = p // W
            x = p - y * W
            if labels[y, x] == main or dug[y, x] != 0:
                break
            if labels[y, x] < 0:
                dug[y, x] = 1
            p = parent[p]
    return dug


@kernel
def bfs_distance(open_, x0, y0):
    """int32 (H, W): steps from (x0, y0) through 4-connected open cells; -1 where unreachable."""
    H, W = open_.shape
    dist = np.full((H, W), -1, np.int32)
    if open_[y0, x0] == 0:
        return dist
    queue = np.empty(H * W, np.int32)
    head = 0
    tail = 0
    dist[y0, x0] = 0
    queue[tail] = y0 * W + x0
    tail += 1
    while head < tail:
        p = queue[head]
        head += 1
        y = p // W
        x = p - y * W
        d = dist[y, x] + 1
        if x > 0 and open_[y, x - 1] != 0 and dist[y, x - 1] < 0:
            dist[y, x - 1] = d
            queue[tail] = p - 1
            tail += 1
        if x + 1 < W and open_[y, x + 1] != 0 and dist[y, x + 1] < 0:
            dist[y, x + 1] = d
            queue[tail] = p + 1
            tail += 1
        if y > 0 and open_[y - 1, x] != 0 and dist[y - 1, x] < 0:
            dist[y - 1, x] = d
            queue[tail] = p - W
            tail += 1
        if y + 1 < H and open_[y + 1, x] != 0 and dist[y + 1, x] < 0:
            dist[y + 1, x] = d
            queue[tail] = p + W
            tail += 1
    return dist
