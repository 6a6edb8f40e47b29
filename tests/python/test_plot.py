"""``ressort plot OUT``: PNGs of a bake's report.json whose plotted lines are exactly the report's series, and
one clear message (exit code 1) for a missing or malformed report."""

from __future__ import annotations

import json
import shutil
import struct
from pathlib import Path

import numpy as np
import pytest
from conftest import run_cli

from ressort import cli, plot

NET_SCENE = """\
format = 1
[settings]
duration = 0.25
fps = 40
integrator = "rk45"

[[spring_network]]
name = "chain"
positions = [[0.0, 1.0, 0.0], [0.1, 1.0, 0.0], [0.2, 1.0, 0.0], [0.3, 1.0, 0.0]]
springs = [[0, 1], [1, 2], [2, 3]]
mass = 0.01
stiffness = 50.0
pins = [0]

[[particles]]
name = "ball"
positions = [[0.0, 0.5, 0.0]]
mass = 0.1
"""

BALLS_SCENE = """\
format = 1
[settings]
duration = 0.2
fps = 30
integrator = "midpoint"

[[particles]]
name = "balls"
positions = [[0.0, 0.5, 0.0], [0.3, 1.0, 0.0]]
mass = 0.1
"""


def bake_of(root: Path, text: str) -> Path:
    scene = root / "scene.toml"
    scene.write_text(text)
    out = root / "bake"
    result = run_cli("run", scene, "-o", out, "--quiet")
    assert result.returncode == 0, result.stderr
    return out


@pytest.fixture(scope="module")
def net_bake(tmp_path_factory) -> Path:
    """A chain on rk45 (adaptive steps per frame vary) and a falling ball: energy, stretch and steps."""
    return bake_of(tmp_path_factory.mktemp("net"), NET_SCENE)


@pytest.fixture(scope="module")
def balls_bake(tmp_path_factory) -> Path:
    return bake_of(tmp_path_factory.mktemp("balls"), BALLS_SCENE)


def png_size(path: Path) -> tuple[int, int]:
    """Width and height from a PNG's signature and IHDR chunk (asserting both are there)."""
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    assert data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


def report_column(bake: Path, key: str) -> np.ndarray:
    frames = json.loads((bake / "report.json").read_text())["frames"]
    return np.array([np.nan if f.get(key) is None else f[key] for f in frames], dtype=np.float64)


def test_plot_writes_valid_pngs_beside_the_bake(net_bake, capsys):
    before = sorted(p.relative_to(net_bake) for p in net_bake.rglob("*"))
    assert cli.main(["plot", str(net_bake)]) == 0
    out = capsys.readouterr().out
    folder = net_bake.parent / "bake-plots"
    assert f"4 plots of {net_bake}/report.json in {folder}/" in out
    for name in ("energy", "stretch", "height", "steps"):
        width, height = png_size(folder / f"{name}.png")
        assert width >= 400 and height >= 300
        import matplotlib.image

        pixels = matplotlib.image.imread(folder / f"{name}.png")
        assert pixels.shape[:2] == (height, width) and pixels.std() > 0  # a picture, not a blank
    assert sorted(p.relative_to(net_bake) for p in net_bake.rglob("*")) == before  # the bake is untouched


def test_the_plotted_lines_are_the_report(net_bake, tmp_path):
    result = plot.plot(net_bake, tmp_path / "plots")
    assert set(result.files) == {"energy", "stretch", "height", "steps"}
    time = report_column(net_bake, "time")
    np.testing.assert_array_equal(result.series["time"], time)
    for key, name in plot.FIELDS.items():
        np.testing.assert_array_equal(result.series[name], report_column(net_bake, key))
    assert len(time) == 11 and time[-1] == pytest.approx(0.25)
    figures, skipped = plot.figures(result.series)
    assert skipped == {"volume": "the scene has no soft bodies"}

    def lines(fig, axis=0):
        return {line.get_label(): (line.get_xdata(), line.get_ydata()) for line in fig.axes[axis].get_lines()}

    energy = lines(figures["energy"])
    for label, key in (("kinetic", "kinetic_energy"), ("potential", "potential_energy"), ("total", "energy")):
        x, y = energy[label]
        np.testing.assert_array_equal(x, time)
        np.testing.assert_array_equal(y, report_column(net_bake, key))
    np.testing.assert_allclose(energy["total"][1], energy["kinetic"][1] + energy["potential"][1], rtol=1e-12)
    stretch = lines(figures["stretch"])["largest spring length / rest length"]
    np.testing.assert_array_equal(stretch[1], report_column(net_bake, "max_stretch"))
    assert stretch[1].max() > 1.0  # the chain sags: its springs stretch
    steps = figures["steps"]
    np.testing.assert_array_equal(lines(steps, 0)["accepted"][1], report_column(net_bake, "steps_accepted"))
    np.testing.assert_array_equal(lines(steps, 0)["rejected"][1], report_column(net_bake, "steps_rejected"))
    np.testing.assert_array_equal(lines(steps, 1)["evaluations"][1], report_column(net_bake, "function_evaluations"))
    np.testing.assert_array_equal(lines(steps, 2)["CG iterations"][1], report_column(net_bake, "cg_iterations"))
    np.testing.assert_array_equal(
        lines(figures["height"])["lowest point (y)"][1], report_column(net_bake, "min_height")
    )


def test_a_scene_without_springs_has_no_stretch_plot(balls_bake, tmp_path, capsys):
    assert cli.main(["plot", str(balls_bake), "-o", str(tmp_path / "p")]) == 0
    out = capsys.readouterr().out
    assert "(no stretch.png: the scene has no springs)" in out
    assert sorted(p.name for p in (tmp_path / "p").iterdir()) == ["energy.png", "height.png", "steps.png"]


def error_line(argv: list, capsys) -> str:
    code = cli.main([str(a) for a in argv])
    err = capsys.readouterr().err
    assert code == 1, err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("ressort: error: ") and "Traceback" not in err
    return lines[0]


@pytest.fixture
def copy(net_bake, tmp_path) -> Path:
    target = tmp_path / "copy"
    shutil.copytree(net_bake, target)
    return target


def test_a_missing_report(copy, tmp_path, capsys):
    (copy / "report.json").unlink()
    line = error_line(["plot", copy, "-o", tmp_path / "p"], capsys)
    assert f"{copy / 'report.json'}: no report" in line
    assert not (tmp_path / "p").exists()


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("{ not json", "not valid JSON"),
        ("[1, 2]", 'malformed report: no "frames" list'),
        ('{"frames": []}', 'malformed report: no "frames" list'),
        ('{"frames": [{"frame": 0}]}', 'malformed report: frames[0] has no "time"'),
    ],
)
def test_a_malformed_report(copy, tmp_path, capsys, text, message):
    (copy / "report.json").write_text(text)
    line = error_line(["plot", copy, "-o", tmp_path / "p"], capsys)
    assert "report.json: " in line and message in line


def test_not_a_bake_and_an_unwritable_output(net_bake, tmp_path, capsys):
    assert "not a bake directory" in error_line(["plot", tmp_path / "none"], capsys)
    line = error_line(["plot", net_bake, "-o", tmp_path / "no" / "such"], capsys)
    assert f"cannot write: the folder {tmp_path / 'no'} does not exist" in line
