"""run, loads and simulate: the same content as the command line's --json, numpy histories."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

import paramass

HISTORY_COLUMNS = [
    "time_s",
    "speed_m_s",
    "path_angle_deg",
    "altitude_m",
    "x_m",
    "drag_area_m2",
    "filling_radius_m",
    "added_mass_axial_kg",
    "added_mass_radial_kg",
    "added_moment_of_inertia_kg_m2",
    "added_mass_axial_rate_kg_s",
    "added_mass_radial_rate_kg_s",
    "added_moment_of_inertia_rate_kg_m2_s",
    "added_mass_rate_force_n",
    "canopy_drag_n",
    "riser_load_n",
    "deceleration_g",
]


@pytest.mark.parametrize("deck", ["drogue.toml", "drogue-dynamics.toml"])
def test_run_and_loads_equal_the_cli(cli, deck: str) -> None:
    p = Path(__file__).resolve().parents[2] / "examples" / deck
    assert paramass.run(p) == cli.json("run", p)
    assert paramass.loads(p) == cli.json("loads", p)


def test_example_deck_equals_paramass_example(cli) -> None:
    assert paramass.run(paramass.Deck.example()) == cli.json("example")


def test_run_keys_and_types(drogue: Path) -> None:
    r = paramass.run(drogue)
    assert r["title"] == "Conical-ribbon drogue (Pak, Mun & Pak 2025)"
    assert isinstance(r["warnings"], list) and all(isinstance(w, str) for w in r["warnings"])
    assert isinstance(r["warning_details"], list)
    assert isinstance(r["assumptions"], list)
    methods = {m["method"]: m for m in r["methods"]}
    # The paper: 0.0314 kg axial, 0.0247 kg radial (filling-radius, eqs. 10-15).
    assert methods["filling-radius"]["axial_kg"] == pytest.approx(0.0314, rel=2e-3)
    assert methods["filling-radius"]["radial_kg"] == pytest.approx(0.0247, rel=2e-3)


@pytest.mark.parametrize("deck,method", [("drogue.toml", None), ("drogue-dynamics.toml", None), ("drogue.toml", "none")])
def test_simulate_equals_the_cli(cli, tmp_path: Path, deck: str, method) -> None:
    p = Path(__file__).resolve().parents[2] / "examples" / deck
    out = tmp_path / "sim"
    args = ["simulate", p, "--out", out] + (["--method", method] if method else [])
    want = cli.json(*args)
    r = paramass.simulate(p, method=method)
    assert set(r) == {"history", "summary"}
    want.pop("files")
    assert r["summary"] == want
    h = r["history"]
    with open(out / "history.csv", newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    assert header == HISTORY_COLUMNS
    n = len(body)
    assert n > 10
    for i, name in enumerate(header):
        cells = [row[i] for row in body]
        if all(c == "" for c in cells):
            assert name not in h, name
            continue
        a = h[name]
        assert a.dtype == np.float64 and a.shape == (n,), name
        want = np.array([float(c) if c else np.nan for c in cells])
        # The CSV has 10 significant digits; a term missing at some samples is NaN.
        np.testing.assert_allclose(a, want, rtol=1e-9, atol=0, equal_nan=True, err_msg=name)
        assert not np.isinf(a).any(), name
    extra = set(h) - set(HISTORY_COLUMNS)
    assert extra <= {"riser_length_m"}
    assert ("riser_length_m" in h) == r["summary"]["two_body"]


def test_simulate_peak_and_errors(drogue: Path) -> None:
    r = paramass.simulate(drogue)
    h, s = r["history"], r["summary"]
    peak = s["peak_riser_load"]
    assert h["riser_load_n"].max() == pytest.approx(peak["value_n"], rel=1e-3)
    assert peak["value_n"] == pytest.approx(10540, rel=3e-3)
    assert np.all(np.diff(h["time_s"]) >= 0) and h["time_s"][0] == 0.0
    with pytest.raises(ValueError, match="method `fast` is not allowed"):
        paramass.simulate(drogue, method="fast")
    with pytest.raises(paramass.DeckError):
        paramass.simulate(drogue.read_text().replace("mass_kg = 14.0", "mass_kg = -1.0"))
