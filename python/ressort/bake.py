"""Reading a bake directory with numpy alone (see docs/bake-format.md)."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np

from ressort.errors import BakeError, ParameterError

BAKE_FORMAT_VERSION = 1


class Bake:
    """A bake directory: ``manifest.json`` plus one float32 file per frame."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        manifest_path = self.path / "manifest.json"
        if not self.path.is_dir():
            raise BakeError(f"{self.path}: not a bake directory (no such folder)")
        try:
            self.manifest = json.loads(manifest_path.read_text())
        except FileNotFoundError:
            raise BakeError(f"{self.path}: not a bake directory (no manifest.json)") from None
        except (json.JSONDecodeError, UnicodeDecodeError) as error:
            raise BakeError(f"{manifest_path}: not valid JSON ({error})") from None
        if not isinstance(self.manifest, dict) or self.manifest.get("format") != "ressort-bake":
            raise BakeError(f'{manifest_path}: not a ressort bake manifest (no "format": "ressort-bake")')
        version = self.manifest.get("format_version")
        if version != BAKE_FORMAT_VERSION:
            raise BakeError(
                f"{manifest_path}: bake format version {version}; this ressort reads version {BAKE_FORMAT_VERSION}"
            )
        self._objects = {o["name"]: o for o in self.manifest["objects"]}

    @property
    def fps(self) -> float:
        return float(self.manifest["settings"]["fps"])

    @property
    def frame_count(self) -> int:
        """Frames on disk (the initial state is frame 0)."""
        return int(self.manifest["frames_complete"])

    @property
    def frames_planned(self) -> int:
        return int(self.manifest["frames_planned"])

    @property
    def status(self) -> str:
        return str(self.manifest["status"])

    @property
    def objects(self) -> list[str]:
        return list(self._objects)

    @property
    def point_count(self) -> int:
        return int(self.manifest["point_count"])

    def times(self) -> np.ndarray:
        return np.array([f["time"] for f in self.manifest["frames"]], dtype=np.float64)

    def _object(self, name: str) -> dict:
        try:
            return self._objects[name]
        except KeyError:
            raise ParameterError(f"no object named {name!r}; objects: {', '.join(map(repr, self._objects))}") from None

    def _frame_file(self, frame: int, key: str) -> Path:
        if not 0 <= frame < self.frame_count:
            raise ParameterError(f"frame {frame} out of range: the bake has frames 0..{self.frame_count - 1}")
        entry = self.manifest["frames"][frame]
        if entry.get(key) is None:
            raise ParameterError(f"the bake has no {key} (set [output] velocities = true in the scene)")
        return self.path / entry[key]

    def _read(self, frame: int, key: str, name: str) -> np.ndarray:
        obj = self._object(name)
        path = self._frame_file(frame, key)
        data = np.fromfile(path, dtype="<f4")
        if data.size != 3 * self.point_count:
            raise BakeError(f"{path}: truncated frame ({data.size} floats, expected {3 * self.point_count})")
        rows = data.reshape(-1, 3)
        return rows[obj["first_point"] : obj["first_point"] + obj["point_count"]]

    def positions(self, name: str, frame: int) -> np.ndarray:
        """Positions of object ``name`` at ``frame``: a (points, 3) float32 array [m]."""
        return self._read(frame, "positions", name)

    def velocities(self, name: str, frame: int) -> np.ndarray:
        """Velocities (only when the scene asked for them): (points, 3) float32 [m/s]."""
        return self._read(frame, "velocities", name)

    def springs(self, name: str) -> np.ndarray | None:
        """Spring end points of ``name`` as (springs, 2) uint32 object-local indices, or None."""
        topology = self._object(name).get("springs")
        if topology is None:
            return None
        return np.fromfile(self.path / topology["file"], dtype="<u4").reshape(-1, 2)

    def triangles(self, name: str) -> np.ndarray | None:
        """Surface triangles of ``name`` (cloth) as (triangles, 3) uint32 object-local indices, or None."""
        topology = self._object(name).get("triangles")
        if topology is None:
            return None
        return np.fromfile(self.path / topology["file"], dtype="<u4").reshape(-1, 3)

    def verify(self) -> list[int]:
        """Indices of frames whose files do not match their checksum."""
        bad = []
        for entry in self.manifest["frames"]:
            for key in ("positions", "velocities"):
                if entry.get(key) is None:
                    continue
                try:
                    digest = hashlib.sha256((self.path / entry[key]).read_bytes()).hexdigest()
                except FileNotFoundError:
                    digest = ""
                if digest != entry[f"{key}_sha256"]:
                    bad.append(int(entry["index"]))
                    break
        return bad

    def __repr__(self) -> str:
        return f"Bake({str(self.path)!r}, frames={self.frame_count}/{self.frames_planned}, objects={self.objects})"


def open_bake(path: str | Path) -> Bake:
    """Opens a bake directory for reading."""
    return Bake(path)
