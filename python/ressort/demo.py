"""``ressort demo``: a built-in scene — a net of point masses pinned at two corners, swinging under
gravity, with a handful of balls bouncing on the ground beside it — baked and ready to look at."""

from __future__ import annotations

from pathlib import Path

from ressort.lattice import grid_net

NET_SIZE = 12  # points per side
NET_SPACING = 0.05  # m


def net_scene_toml() -> str:
    """The demo scene as TOML text."""
    n = NET_SIZE
    x, pairs = grid_net(n, NET_SPACING)
    positions = ", ".join(f"[{a:.3f}, {b:.3f}, {c:.3f}]" for a, b, c in x)
    springs = ", ".join(f"[{i}, {j}]" for i, j in pairs)
    balls = ", ".join(f"[{0.8 + 0.1 * k:.2f}, {0.6 + 0.15 * k:.2f}, {0.1 * k:.2f}]" for k in range(5))
    return f"""# ressort demo: a net pinned at two corners swings down; balls bounce on the ground.
format = 1

[settings]
duration = 3.0
fps = 60
integrator = "implicit_euler"
substeps = 2

[[spring_network]]
name = "net"
positions = [{positions}]
springs = [{springs}]
mass = 0.002
stiffness = 400.0
damping = 0.02
pins = [0, {n - 1}]

[[particles]]
name = "balls"
positions = [{balls}]
velocities = [[-0.5, 0.0, 0.2], [-0.3, 1.0, 0.0], [0.0, 2.0, -0.2], [0.3, 0.5, 0.1], [0.5, 0.0, 0.0]]
mass = 0.1

[[collider]]
name = "ground"
shape = {{ plane = {{ normal = [0.0, 1.0, 0.0], offset = 0.0 }} }}
restitution = 0.6
friction = 0.3

[[force]]
drag = {{ coefficient = 0.1 }}

[expect]
frames = 180
min_height = -0.001
max_stretch = 1.2
"""


def write_demo_scene(path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(net_scene_toml())
    return path
