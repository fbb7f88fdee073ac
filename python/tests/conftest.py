"""The CLI the module is compared with, and the shipped assets (set by CTest, see python/)."""
import json
import os
import pathlib
import subprocess

import pytest

CLI = os.environ.get("QOCSIM_CLI", "qocsim")
ASSETS = pathlib.Path(os.environ.get("QOCSIM_ASSETS",
                                     pathlib.Path(__file__).resolve().parents[2] / "assets"))


class Cli:
    """Runs the qocsim executable; returns (exit code, stdout, stderr)."""

    def __call__(self, *args, check=True):
        p = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True)
        if check and p.returncode != 0:
            raise AssertionError(f"qocsim {' '.join(map(str, args))}: {p.stderr}")
        return p.returncode, p.stdout, p.stderr

    def json(self, *args):
        return json.loads(self(*args)[1])

    def error(self, *args):
        """The message of a refused command: 'qocsim: error: --flag: message' -> 'message'."""
        code, _, err = self(*args, check=False)
        assert code == 2, err
        line = err.strip().splitlines()[-1]
        assert line.startswith("qocsim: error: "), line
        return line[len("qocsim: error: "):]


@pytest.fixture
def cli():
    return Cli()


@pytest.fixture
def assets():
    return ASSETS
