"""``--jobs``: the per-node queries of one check in forked worker processes
(issue 19).  The workers are forked after the tree, its encoding and the
query closures exist, so nothing but the item lists and the results (typed
witnesses) is pickled; each worker decides its contiguous share of the items
exactly as one process would (:meth:`btmc.queries.Queries.decide_batch`),
then the shares are merged.  ``tests/test_jobs.py`` checks that the statuses
and failing nodes are those of one process."""

from __future__ import annotations

from collections import Counter

_JOB = None                           # (queries, check id, (build, validate, levels)) in a forked worker


def parallel(q, cid: str, items: list, batch: int, how: tuple) -> dict:
    """``q.decide_batch(cid, items, *how)`` split between ``q.jobs`` forked
    workers, at most one per ``batch`` items."""
    import multiprocessing
    global _JOB
    n = min(q.jobs, -(-len(items) // batch))
    shares = [items[i * len(items) // n:(i + 1) * len(items) // n] for i in range(n)]
    _JOB = (q, cid, how)
    try:
        with multiprocessing.get_context("fork").Pool(n) as pool:
            out: dict = {}
            for decided, stats in pool.imap_unordered(_decide_share, shares):
                out.update(decided)
                q.stats.update(stats)
                q.progress(cid, len(out), len(items))
    finally:
        _JOB = None
    return out


def _decide_share(share: list):
    """In a worker: the parent's queries, on one share, one process."""
    q, cid, how = _JOB
    q.jobs, q.progress, q.stats = 1, (lambda *a: None), Counter()
    return q.decide_batch(cid, share, *how), q.stats
