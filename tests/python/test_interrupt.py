"""Ctrl-C during `ressort run` stops cleanly: every finished frame kept, the bake resumable."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time

import numpy as np

from ressort import open_bake
from ressort.bench import grid_scene


def test_sigint_keeps_every_finished_frame_and_the_bake_resumes(tmp_path):
    scene = tmp_path / "net.json"
    scene.write_text(json.dumps(grid_scene(40, frames=600, substeps=8)))
    out = tmp_path / "bake"
    command = [sys.executable, "-m", "ressort.cli", "run", str(scene), "-o", str(out)]
    process = subprocess.Popen(command, stderr=subprocess.PIPE, text=True)
    manifest = out / "manifest.json"
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        if manifest.exists() and json.loads(manifest.read_text())["frames_complete"] >= 5:
            break
        time.sleep(0.02)
    process.send_signal(signal.SIGINT)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 130, stderr
    assert "Traceback" not in stderr
    assert f"ressort run --resume {out}" in stderr
    bake = open_bake(out)
    assert bake.status == "interrupted"
    assert 5 <= bake.frame_count < bake.frames_planned
    assert bake.verify() == []
    assert np.isfinite(bake.positions("net", bake.frame_count - 1)).all()
    resumed = subprocess.run([sys.executable, "-m", "ressort.cli", "run", "--resume", str(out), "--quiet"], check=False)
    assert resumed.returncode == 0
    assert open_bake(out).status == "complete"
