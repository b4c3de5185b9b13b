"""Shared fixtures: the repository's decks, and the ``paramass`` binary for agreement tests.

The binary is ``$PARAMASS_BIN`` if set (an error if it does not exist), else
``target/release/paramass`` or ``target/debug/paramass`` of this repository; tests that need
it are skipped when none is built.
"""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path
from typing import Any, List

import pytest

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"

MC_EXTRA = """
[montecarlo]
fill_constant = { distribution = "normal", sigma = 1.0 }
growth_exponent = { distribution = "uniform", min = 0.8, max = 1.2 }
speed_m_s = { distribution = "uniform", min = 380.0, max = 420.0 }
payload_mass_kg = { distribution = "normal", sigma = 0.5 }
"""


def _binary() -> Path | None:
    env = os.environ.get("PARAMASS_BIN")
    if env:
        p = Path(env)
        if not p.is_file():
            raise RuntimeError(f"PARAMASS_BIN={env} does not exist")
        return p
    for profile in ("release", "debug"):
        p = ROOT / "target" / profile / "paramass"
        if p.is_file():
            return p
    return None


@pytest.fixture(scope="session")
def paramass_bin() -> Path:
    p = _binary()
    if p is None:
        pytest.skip("no paramass binary built (cargo build --release --bin paramass)")
    return p


class Cli:
    def __init__(self, binary: Path) -> None:
        self.binary = binary

    def run(self, *args: Any, check: bool = True) -> subprocess.CompletedProcess:
        r = subprocess.run(
            [str(self.binary), *map(str, args)], capture_output=True, text=True, timeout=600
        )
        if check and r.returncode != 0:
            raise AssertionError(f"paramass {' '.join(map(str, args))}: exit {r.returncode}: {r.stderr}")
        return r

    def json(self, *args: Any) -> Any:
        return json.loads(self.run(*args, "--json").stdout)

    def error(self, *args: Any) -> str:
        """The one-line message of a refused command (exit code 2), without ``error: ``."""
        r = self.run(*args, check=False)
        assert r.returncode == 2, (r.returncode, r.stderr)
        lines: List[str] = [l for l in r.stderr.splitlines() if l.startswith("error: ")]
        assert len(lines) == 1, r.stderr
        return lines[0][len("error: "):]


@pytest.fixture(scope="session")
def cli(paramass_bin: Path) -> Cli:
    return Cli(paramass_bin)


@pytest.fixture(scope="session")
def drogue() -> Path:
    return EXAMPLES / "drogue.toml"


@pytest.fixture(scope="session")
def dynamics_deck() -> Path:
    return EXAMPLES / "drogue-dynamics.toml"


@pytest.fixture(scope="session")
def mc_deck(tmp_path_factory: pytest.TempPathFactory) -> Path:
    p = tmp_path_factory.mktemp("decks") / "mc.toml"
    p.write_text((EXAMPLES / "drogue.toml").read_text() + MC_EXTRA)
    return p
