"""Shared fixtures: the `edhdp` command-line binary the rollouts are compared with; pygame's
headless video driver."""

import os
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]

# render_mode="human" (Gymnasium's check_env opens every mode of the metadata) draws into a
# window without a display.
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")


@pytest.fixture(scope="session")
def edhdp_bin() -> str:
    """The `edhdp` binary: $EDHDP_BIN, or the workspace's target/release/edhdp."""
    path = os.environ.get("EDHDP_BIN") or str(ROOT / "target" / "release" / "edhdp")
    if not os.access(path, os.X_OK):
        pytest.fail(
            f"no edhdp binary at {path}: run `cargo build --release` in {ROOT}, "
            "or set EDHDP_BIN to the binary"
        )
    return path
