"""Shared by the Python tests: paths, and running the mmca CLI for its JSON (the oracle the
module's results are compared with)."""
import json
import os
import subprocess

SRC = os.environ.get("MMCA_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
EXE = os.environ.get("MMCA_EXE", "mmca")
DOOR = os.path.join(SRC, "examples", "door_opening", "door.mmca")
DOOR_VERIFIED = os.path.join(SRC, "examples", "door_opening", "door_verified.mmca")


def cli_json(*args):
    p = subprocess.run([EXE, *args, "--format", "json"], capture_output=True, text=True, cwd=SRC)
    return p.returncode, json.loads(p.stdout)


def read(path):
    with open(path, encoding="utf-8") as f:
        return f.read()
