"""Shared helpers: where the repository's test data and the Rust parity example are."""

import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
GOLDEN = REPO / "tests" / "data" / "reference-traces.json"


def require_or_skip(reason: str):
    """Skip with a message, or fail where CI demands everything run (as the Rust tests do)."""
    if os.environ.get("THRONG_REQUIRE_REFERENCE") == "1":
        pytest.fail(f"{reason} and THRONG_REQUIRE_REFERENCE=1")
    pytest.skip(reason)


@pytest.fixture(scope="session")
def golden():
    if not GOLDEN.exists():
        require_or_skip(f"golden traces not found at {GOLDEN}")
    return json.loads(GOLDEN.read_text())


@pytest.fixture(scope="session")
def rust_trace():
    """Runs `examples/py_parity.rs` (throng's Rust CrowdEnv) on a config and actions."""
    cargo = shutil.which("cargo")
    if cargo is None or not (REPO / "Cargo.toml").exists():
        require_or_skip("cargo or the throng checkout is not available for the Rust side")

    def run(config: dict, actions) -> dict:
        payload = json.dumps({"config": config, "actions": [list(map(float, a)) for a in actions]})
        out = subprocess.run(
            [cargo, "run", "--quiet", "--release", "--example", "py_parity"],
            cwd=REPO, input=payload, capture_output=True, text=True, check=False,
        )
        assert out.returncode == 0, out.stderr
        return json.loads(out.stdout)

    return run
