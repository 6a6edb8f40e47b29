"""``ressort demo``: a built-in scene — a cloth falls onto a ball and a crate and folds over them, while
balls bounce on the ground in front — baked and ready to look at."""

from __future__ import annotations

from pathlib import Path

DEMO_SCENE = """# ressort demo: a cloth falls onto a ball and a crate and folds over them; balls bounce on the ground
# in front. Every solver setting is the default (implicit Euler, CG with its Cholesky fallback, the cloth's
# strain limit of 1.1).
format = 1

[settings]
duration = 3.0
fps = 60
integrator = "implicit_euler"
substeps = 2

[[cloth]]
name = "sheet"
mesh = { grid = { size = [0.8, 0.8], resolution = [24, 24], center = [0.0, 1.2, 0.0] } }
areal_density = 0.2
stretch_stiffness = 800.0
shear_stiffness = 100.0
bend_stiffness = 2.0
spring_damping = 0.02
air_drag = 0.04
thickness = 0.005
friction = 0.6

[[particles]]
name = "balls"
positions = [[-0.3, 0.3, 0.5], [-0.15, 0.45, 0.55], [0.0, 0.6, 0.6], [0.15, 0.75, 0.55], [0.3, 0.9, 0.5]]
velocities = [[0.5, 0.0, -0.2], [0.3, 1.0, 0.0], [0.0, 2.0, -0.2], [-0.3, 0.5, -0.1], [-0.5, 0.0, 0.0]]
mass = 0.1

[[collider]]
name = "ball"
shape = { sphere = { center = [-0.14, 0.28, -0.02], radius = 0.28 } }
friction = 0.6

[[collider]]
name = "crate"
shape = { box = { center = [0.24, 0.17, 0.08], size = [0.28, 0.34, 0.28], rotate_deg = [0.0, 25.0, 0.0] } }
friction = 0.6

[[collider]]
name = "ground"
shape = { plane = { normal = [0.0, 1.0, 0.0], offset = 0.0 } }
restitution = 0.6
friction = 0.3

[[force]]
drag = { coefficient = 0.05 }
objects = ["balls"]

[expect]
frames = 180
min_height = -0.000001
max_stretch = 1.2
"""


def write_demo_scene(path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(DEMO_SCENE)
    return path
