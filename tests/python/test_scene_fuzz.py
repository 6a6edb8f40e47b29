"""Property tests: whatever a scene holds, loading it either builds a World or raises ressort.SceneError — never
another exception, never a crash. Scenes are mutated from the canonical ones (keys deleted, unknown keys added,
values replaced by wrong types, NaN, huge or negative numbers, empty lists, strings, ragged arrays) or made up
from scratch; scene files are random bytes, random text and truncated or spliced TOML and JSON."""

from __future__ import annotations

import copy
import json
import math
import shutil
import tempfile
import tomllib
from pathlib import Path

import pytest
from conftest import canonical_scenes, net_scene
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

import ressort
from ressort import _ressort


def with_absolute_meshes(scene: dict, folder: Path) -> dict:
    """The scene with its mesh files given relative to ``folder`` made absolute (a dict has no file of its own
    to resolve them against)."""
    for cloth in scene.get("cloth", []):
        mesh = cloth.get("mesh", {})
        if "file" in mesh:
            mesh["file"] = str(folder / mesh["file"])
    for holder in [*scene.get("emitter", []), *scene.get("collider", []), *scene.get("rigid_body", [])]:
        shape = holder.get("shape", {})
        mesh = shape.get("mesh") or shape.get("convex")
        if mesh and "file" in mesh:
            mesh["file"] = str(folder / mesh["file"])
    for body in scene.get("soft_body", []):
        mesh = body.get("mesh", {})
        for key in ("file", "surface"):
            if key in mesh:
                mesh[key] = str(folder / mesh[key])
    return scene


BASES = [with_absolute_meshes(tomllib.loads(p.read_text()), p.parent) for p in canonical_scenes()] + [
    net_scene(3, integrator="step_doubling")
]
TEXTS = [p.read_text() for p in canonical_scenes()] + [json.dumps(net_scene(3), indent=1)]
# The field names of each table, so that made-up scenes get past the unknown-key check now and then.
SECTION_FIELDS = {
    "": ["format", "settings", "output", "particles", "spring_network", "collider", "force", "expect", "cloth"],
    "settings": ["duration", "fps", "integrator", "substeps", "gravity", "seed", "threads", "adaptive", "implicit",
                 "linear_solver"],
    "adaptive": ["rtol", "atol", "dt_min", "dt_max", "e_max", "e_min", "base"],
    "solvers": ["method", "iterations", "kind", "tolerance", "max_iterations"],
    "object": ["name", "positions", "velocities", "mass", "springs", "stiffness", "damping", "rest_lengths", "pins"],
    "collider": ["name", "shape", "plane", "normal", "offset", "friction", "restitution", "motion"],
    "force": ["wind", "drag", "velocity", "coefficient", "turbulence", "objects", "attractor"],
    "expect": ["frames", "min_height", "max_stretch", "energy_min", "energy_max"],
}  # fmt: skip
FIELDS = sorted({name for names in SECTION_FIELDS.values() for name in names})


def fields(section: str):
    return st.sampled_from(SECTION_FIELDS[section])


FUZZ = settings(
    max_examples=80,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much],
)

SPECIAL_NUMBERS = st.sampled_from(
    [math.nan, math.inf, -math.inf, 1e308, -1e308, 1e-320, 0.0, -0.0, -1.0, -1, 0, 2**31, 2**63, 2**64, -(2**63) - 1]
)
SCALARS = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.floats(allow_nan=True, allow_infinity=True),
    SPECIAL_NUMBERS,
    st.text(max_size=8),
    st.sampled_from([*FIELDS, "rk45", "implicit_euler", "newton", "cg", "plane", ""]),
)
RAGGED = st.lists(st.lists(st.floats(-10, 10) | SPECIAL_NUMBERS, max_size=5), min_size=1, max_size=5)
JUNK = st.one_of(
    SCALARS,
    st.builds(list),  # a new empty list each draw: a shared one would carry one example's mutations into the next
    st.builds(dict),
    RAGGED,
    st.lists(SCALARS, max_size=4),
    st.dictionaries(st.sampled_from(FIELDS) | st.text(max_size=6), SCALARS, max_size=3),
)
# Made-up JSON-like values whose keys are mostly real field names.
VALUES = st.recursive(
    SCALARS,
    lambda inner: (
        st.lists(inner, max_size=4) | st.dictionaries(st.sampled_from(FIELDS) | st.text(max_size=4), inner, max_size=5)
    ),
    max_leaves=25,
)


def loads_or_scene_error(scene) -> None:
    """The property: ressort.World.from_dict builds, or raises a SceneError with a message and issues."""
    try:
        ressort.World.from_dict(scene)
        event("builds")
    except ressort.SceneError as error:
        event("SceneError")
        assert str(error), "a SceneError without a message"
        assert isinstance(error.issues, list) and error.issues
        for issue in error.issues:
            assert isinstance(issue, dict) and {"file", "line", "column", "path", "message"} <= issue.keys()
            assert issue["message"]
    except (KeyboardInterrupt, SystemExit):
        raise
    except BaseException as error:  # a pyo3 PanicException derives from BaseException
        raise AssertionError(f"{type(error).__name__} instead of SceneError: {error}\nscene: {scene!r}") from error


def paths_of(value, prefix=()) -> list[tuple]:
    """Every path (a tuple of keys and indices) into a nested dict/list value, the value itself included."""
    out = [prefix]
    if isinstance(value, dict):
        for key, item in value.items():
            out += paths_of(item, (*prefix, key))
    elif isinstance(value, list):
        for index, item in enumerate(value):
            out += paths_of(item, (*prefix, index))
    return out


def at(value, path):
    for key in path:
        value = value[key]
    return value


@st.composite
def mutated_scenes(draw):
    scene = copy.deepcopy(draw(st.sampled_from(BASES)))
    for _ in range(draw(st.integers(1, 4))):
        paths = paths_of(scene)
        path = draw(st.sampled_from(paths[1:])) if len(paths) > 1 else ()
        parent, key = (at(scene, path[:-1]), path[-1]) if path else (None, None)
        kind = draw(st.sampled_from(["delete", "replace", "unknown_key", "wrap", "ragged", "empty", "duplicate"]))
        target = at(scene, path)
        if kind == "delete" and parent is not None:
            del parent[key]
        elif kind == "replace" and parent is not None:
            parent[key] = draw(JUNK)
        elif kind == "unknown_key":
            holder = target if isinstance(target, dict) else parent if isinstance(parent, dict) else scene
            holder[draw(st.sampled_from(FIELDS) | st.text(min_size=1, max_size=6))] = draw(JUNK)
        elif kind == "wrap" and parent is not None:
            parent[key] = draw(st.sampled_from([[target], {"value": target}, str(target)]))
        elif kind == "ragged" and isinstance(target, list) and target and isinstance(target[0], list):
            row = draw(st.integers(0, len(target) - 1))
            target[row] = target[row][: draw(st.integers(0, len(target[row])))] + draw(st.lists(JUNK, max_size=2))
        elif kind == "empty" and parent is not None:
            parent[key] = type(target)() if isinstance(target, list | dict | str) else []
        elif kind == "duplicate" and isinstance(target, list):
            target.extend(copy.deepcopy(target))
        if not isinstance(scene, dict):
            break
    return scene


@settings(FUZZ, max_examples=120)
@given(mutated_scenes())
def test_mutated_scenes_build_or_raise_scene_error(scene):
    loads_or_scene_error(scene)


@FUZZ
@given(
    st.one_of(
        VALUES,
        st.dictionaries(fields("") | st.text(max_size=5), VALUES, max_size=6),
        st.fixed_dictionaries(
            {"format": st.just(1) | SCALARS},
            optional={
                "settings": st.dictionaries(fields("settings"), VALUES, max_size=5)
                | st.fixed_dictionaries({}, optional={"adaptive": st.dictionaries(fields("adaptive"), VALUES)}),
                "particles": st.lists(st.dictionaries(fields("object"), VALUES, max_size=5), max_size=2),
                "spring_network": st.lists(st.dictionaries(fields("object"), VALUES, max_size=9), max_size=2),
                "collider": st.lists(st.dictionaries(fields("collider"), VALUES, max_size=4), max_size=2),
                "force": st.lists(st.dictionaries(fields("force"), VALUES, max_size=3), max_size=2),
                "expect": st.dictionaries(fields("expect"), VALUES, max_size=4),
            },
        ),
    )
)
def test_made_up_scenes_build_or_raise_scene_error(scene):
    loads_or_scene_error(scene)


def test_the_canonical_bases_build():
    for scene in BASES:
        ressort.World.from_dict(scene)


# --- scene files --------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def scratch():
    path = Path(tempfile.mkdtemp(prefix="ressort-fuzz-"))
    yield path
    shutil.rmtree(path, ignore_errors=True)


def check_file(folder: Path, data: bytes, suffix: str) -> None:
    path = folder / f"scene{suffix}"
    path.write_bytes(data)
    try:
        result = _ressort.check_scene(str(path))
    except (KeyboardInterrupt, SystemExit):
        raise
    except BaseException as error:
        raise AssertionError(f"check_scene raised {type(error).__name__}: {error}\nfile: {data!r}") from error
    ok, messages, warnings = result
    assert isinstance(ok, bool) and isinstance(messages, list) and isinstance(warnings, list)
    if ok:
        assert messages == []
    else:
        assert messages and all(isinstance(m, str) and m.startswith(str(path)) for m in messages), messages


@st.composite
def spliced_texts(draw):
    text = draw(st.sampled_from(TEXTS))
    cut = draw(st.integers(0, len(text)))
    if draw(st.booleans()):
        return text[:cut]  # truncated
    end = draw(st.integers(cut, min(len(text), cut + 20)))
    insert = draw(st.text(max_size=10) | st.sampled_from(['"', "[", "]", "{", "=", "\n", "nan", "1e999"]))
    return text[:cut] + insert + text[end:]


@settings(FUZZ, max_examples=40)
@given(data=st.binary(max_size=400), suffix=st.sampled_from([".toml", ".json"]))
def test_check_scene_survives_random_bytes(scratch, data, suffix):
    check_file(scratch, data, suffix)


@FUZZ
@given(text=st.text(max_size=300) | spliced_texts(), suffix=st.sampled_from([".toml", ".json"]))
def test_check_scene_survives_random_and_truncated_text(scratch, text, suffix):
    check_file(scratch, text.encode("utf-8", errors="surrogatepass"), suffix)
