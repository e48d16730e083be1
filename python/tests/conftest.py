"""Shared fixtures: the `edhdp` command-line binary the rollouts are compared with; pygame's
headless video driver; Gymnasium's environment checker with the advice the spaces knowingly
do not follow left out."""

import os
import pathlib
import warnings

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


# check_env's advice that our spaces knowingly do not follow (documented in edhdp/envs.py):
# unbounded components, and commands in physical units rather than [-1, 1].
ALLOWED_WARNINGS = (
    "is probably too low",
    "is probably too high",
    "we recommend using a symmetric and normalized space",
)


def unexpected_check_env_warnings(env) -> list:
    """The warnings of Gymnasium's `check_env` on `env` (unwrapped), but `ALLOWED_WARNINGS`."""
    from gymnasium.utils.env_checker import check_env

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    return [
        str(w.message)
        for w in caught
        if not any(a in str(w.message) for a in ALLOWED_WARNINGS)
    ]
