"""paramass on a Dask cluster: Monte Carlo studies split into chunks, and sweeps over decks.

Dask is an optional extra (``pip install .[dask]``); this module imports nothing from it:
pass a ``distributed.Client`` (a ``LocalCluster``'s, or one connected to a real scheduler,
``Client("tcp://scheduler:8786")``).

Decks travel to the workers as their TOML text (a :class:`paramass.Deck` pickles so): the
workers need paramass installed, and tables a deck names by a file path must be readable at
the same path on the workers (a shared file system); inline tables travel with the deck.
"""

from __future__ import annotations

import uuid
from typing import Any, Callable, Dict, Iterable, List, Optional

from . import DeckLike, _count, _mc_result, _paramass
from ._paramass import Deck

__all__ = ["montecarlo", "map_decks"]


def _chunk(
    deck: Deck, runs: int, seed: int, index: int, count: int, method: Optional[str]
) -> Dict[str, Any]:
    """One chunk of a study, on a worker: its records and what the merge checks."""
    return _paramass._montecarlo_chunk(deck, runs, seed, index, count, method)


def montecarlo(
    deck: DeckLike,
    runs: int,
    seed: int = 1,
    client: Any = None,
    chunks: Optional[int] = None,
    method: Optional[str] = None,
) -> Dict[str, Any]:
    """:func:`paramass.montecarlo` with its runs computed on a Dask cluster.

    The study is split into ``chunks`` chunks (runs ``k*N/M .. (k+1)*N/M``, as
    ``paramass montecarlo --chunk k/M``; default: four per worker thread, at most ``runs``),
    one task each; the records come back to this process, which checks that every chunk
    belongs to this deck, seed and method and that they cover every run once, and computes the
    statistics from them in run order. The result is exactly that of
    ``paramass.montecarlo(deck, runs, seed, method)``, bit for bit.

    ``client``: a ``distributed.Client``. Errors on a worker (a bad deck, a table missing
    there) are raised here.
    """
    if client is None:
        raise TypeError("montecarlo: client must be a distributed.Client")
    d = deck if isinstance(deck, Deck) else Deck(deck)
    runs = _count(runs, "runs")
    seed = _count(seed, "seed", 0)
    if chunks is None:
        threads = sum(client.nthreads().values()) or 1
        chunks = min(runs, 4 * threads)
    chunks = _count(chunks, "chunks")
    if chunks > runs:
        raise ValueError(f"chunks must be at most runs ({runs}), got {chunks}")
    # The study is checked here first (deck, dispersions, method): a bad one fails at once.
    _paramass._montecarlo_check(d, runs, method)
    token = uuid.uuid4().hex[:12]
    futures = [
        client.submit(
            _chunk,
            d,
            runs,
            seed,
            k,
            chunks,
            method,
            key=f"paramass-montecarlo-{token}-{k}-of-{chunks}",
            pure=False,
        )
        for k in range(chunks)
    ]
    try:
        parts = client.gather(futures)
    finally:
        for f in futures:
            f.release()
    return _mc_result(_paramass._montecarlo_merge(d, runs, seed, list(parts), method))


def map_decks(
    fn: Callable[..., Any],
    decks: Iterable[DeckLike],
    client: Any,
    **kwargs: Any,
) -> List[Any]:
    """``[fn(deck, **kwargs) for deck in decks]``, each call a task on the Dask cluster.

    For sweeps over decks or canopy shapes: ``fn`` is any picklable function of a deck, e.g.
    ``paramass.loads``, ``paramass.simulate`` or one of yours that builds a result from them.
    Each deck is parsed here first (a bad deck raises :class:`paramass.DeckError` before
    anything is sent) and sent as a :class:`paramass.Deck`. Results come back in the order of
    ``decks``.
    """
    ds = [d if isinstance(d, Deck) else Deck(d) for d in decks]
    token = uuid.uuid4().hex[:12]
    futures = client.map(
        fn,
        ds,
        key=[f"paramass-deck-{token}-{i}" for i in range(len(ds))],
        pure=False,
        **kwargs,
    )
    try:
        return list(client.gather(futures))
    finally:
        for f in futures:
            f.release()
