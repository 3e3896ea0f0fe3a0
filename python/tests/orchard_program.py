"""The orchard-hand program for the cross-check suites: `$ORCHARD_HAND` if set, else
`target/debug/orchard-hand` (built with cargo when missing)."""

import os
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def program():
    exe = os.environ.get("ORCHARD_HAND")
    if exe:
        return exe
    exe = ROOT / "target/debug/orchard-hand"
    if not exe.exists():
        subprocess.run(["cargo", "build", "-q", "-p", "orchard-cli"], cwd=ROOT, check=True)
    return str(exe)


def run(args):
    """The program's stdout for `args` (run from the repository root; fails on a non-zero exit)."""
    out = subprocess.run([program(), *args], cwd=ROOT, check=True, capture_output=True, text=True)
    return out.stdout
