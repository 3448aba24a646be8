"""The code checks CI runs: ruff (lint and format) over the repo and mypy over warpevo/ and tools/."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("cmd", [["ruff", "check", "."], ["ruff", "format", "--check", "."], ["mypy"]], ids=["ruff-check", "ruff-format", "mypy"])
def test_checks_pass(cmd):
  if shutil.which(cmd[0]) is None:
    pytest.fail(f"{cmd[0]} is not installed: pip install -e '.[test]'")
  p = subprocess.run([sys.executable, "-m", *cmd], cwd=ROOT, capture_output=True, text=True, timeout=600)
  assert p.returncode == 0, p.stdout + p.stderr
