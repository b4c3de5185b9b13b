"""paramass.distributed on a real Dask LocalCluster with two worker processes: the Monte Carlo
study from chunks equals the local study bit for bit; a sweep over decks equals the local
calls; errors on the workers reach the caller."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

import paramass
import paramass.distributed as pd

from test_montecarlo import equal_results

distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        dashboard_address=None,
        silence_logs=40,
    )
    c = distributed.Client(cluster)
    try:
        yield c
    finally:
        c.close()
        cluster.close()


def test_two_worker_processes(client) -> None:
    pids = set(client.run(os.getpid).values())
    assert len(pids) == 2 and os.getpid() not in pids


def test_montecarlo_equals_the_local_study(client, mc_deck: Path) -> None:
    local = paramass.montecarlo(mc_deck, 500, 3)
    for chunks in (None, 2, 9):
        remote = pd.montecarlo(mc_deck, 500, 3, client, chunks=chunks)
        equal_results(remote, local)
    # Another seed is another study.
    other = pd.montecarlo(mc_deck, 500, 4, client, chunks=3)
    assert other["summary"] != local["summary"]


def test_montecarlo_errors(client, mc_deck: Path, tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="chunks must be at most runs"):
        pd.montecarlo(mc_deck, 5, 1, client, chunks=6)
    with pytest.raises(paramass.DeckError):
        pd.montecarlo(mc_deck.read_text().replace("mass_kg = 14.0", "mass_kg = -14.0"), 5, 1, client)
    with pytest.raises(TypeError, match="client"):
        pd.montecarlo(mc_deck, 5, 1)


def test_map_decks_is_a_sweep(client, drogue: Path, dynamics_deck: Path) -> None:
    decks = [drogue, dynamics_deck, drogue.read_text().replace("speed_m_s = 400.0", "speed_m_s = 300.0")]
    remote = pd.map_decks(paramass.loads, decks, client)
    assert remote == [paramass.loads(d) for d in decks]

    # A function of the user's (defined here, so sent by value), with keyword arguments.
    def peak(deck, method=None) -> float:
        return float(paramass.simulate(deck, method=method)["history"]["riser_load_n"].max())

    peaks = pd.map_decks(peak, decks, client, method="none")
    assert peaks == [peak(d, method="none") for d in decks]
