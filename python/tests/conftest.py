"""Shared fixtures: the command-line binary for the agreement tests."""

import os
import pathlib
import shutil

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def cli() -> str:
    """The `hunting` binary: $HUNTING_CLI, else target/debug/hunting (built by
    `cargo build -p hunting-cli`, which tools/python-test.sh runs first)."""
    path = os.environ.get("HUNTING_CLI") or str(ROOT / "target" / "debug" / "hunting")
    if not (os.path.isfile(path) and os.access(path, os.X_OK)):
        if os.environ.get("CI"):
            pytest.fail(f"the hunting binary is missing at {path}")
        pytest.skip(f"no hunting binary at {path} (cargo build -p hunting-cli)")
    return path


@pytest.fixture()
def tmp(tmp_path):
    return tmp_path


def which(name: str):
    return shutil.which(name)
