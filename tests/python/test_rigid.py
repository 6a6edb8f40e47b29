"""Rigid bodies from Python: ``ressort.RigidBody`` in a ``Simulation`` (free motion under every integrator),
``World`` poses, transforms and velocities of scene bodies, bakes read back with their poses, bad input refused."""

from __future__ import annotations

import numpy as np
import pytest

import ressort

BOX = {"box": {"size": [0.4, 0.2, 0.1]}}


def spinning(integrator: str, **options) -> ressort.Simulation:
    body = ressort.RigidBody(BOX, density=800.0, angular_velocity=[0.4, 3.0, 1.2], name="slab")
    return ressort.Simulation(body, integrator=integrator, dt=0.01, gravity=[0, 0, 0], **options)


def test_a_body_has_its_shapes_mass_and_inertia():
    body = ressort.RigidBody(BOX, density=800.0)
    m = 800.0 * 0.4 * 0.2 * 0.1
    assert body.mass == pytest.approx(m, rel=1e-12)
    expected = sorted(m * (a * a + b * b) / 12 for a, b in [(0.2, 0.1), (0.4, 0.1), (0.4, 0.2)])
    assert sorted(body.inertia) == pytest.approx(expected, rel=1e-9)
    assert ressort.RigidBody({"sphere": {"radius": 0.1}}, mass=2.0).mass == pytest.approx(2.0)


@pytest.mark.parametrize("integrator", ressort.INTEGRATORS)
def test_every_integrator_keeps_a_free_bodys_angular_momentum(integrator):
    sim = spinning(integrator)
    l0 = sim.angular_momentum("slab")
    sim.advance(2.0)
    assert np.allclose(sim.angular_momentum("slab"), l0, rtol=1e-10, atol=0)
    _, q = sim.pose("slab")
    assert np.linalg.norm(q) == pytest.approx(1.0, abs=1e-12)


def test_symplectic_euler_keeps_a_spinning_bodys_energy():
    sim = spinning("symplectic_euler")
    e0 = sim.energy()["kinetic"]
    sim.advance(10.0)
    assert sim.energy()["kinetic"] == pytest.approx(e0, rel=1e-12)


def test_a_thrown_body_follows_the_parabola():
    v0 = np.array([3.0, 4.0, -1.0])
    body = ressort.RigidBody({"sphere": {"radius": 0.1}}, position=[0, 1, 0], velocity=v0, name="ball")
    sim = ressort.Simulation(body, integrator="rk4", dt=0.05)
    sim.advance(1.0)
    position, _ = sim.pose("ball")
    assert np.allclose(position, np.array([0, 1, 0]) + v0 + 0.5 * np.array([0, -9.81, 0]), atol=1e-12)
    velocity, omega = sim.body_velocity("ball")
    assert np.allclose(velocity, v0 + np.array([0, -9.81, 0]), atol=1e-12) and np.allclose(omega, 0)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"shape": BOX, "orientation": [1.0, 0.2, 0.0, 0.0]}, "unit quaternion"),
        ({"shape": BOX, "density": -1.0}, "density = -1"),
        ({"shape": BOX, "density": 1.0, "mass": 1.0}, "not both"),
        ({"shape": {"torus": {"radius": 1.0}}}, "not a shape"),
        ({"shape": {"box": {"size": [1.0, 0.0, 1.0]}}}, "every edge must be finite and > 0"),
        ({"shape": {"convex": {"points": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]]}}}, "no volume"),
    ],
)
def test_bad_bodies_are_refused_with_the_field(kwargs, message):
    with pytest.raises(ressort.ParameterError, match=message):
        ressort.RigidBody(**kwargs)


SCENE = {
    "format": 1,
    "settings": {"duration": 1.0, "fps": 60, "substeps": 4, "integrator": "symplectic_euler"},
    "rigid_body": [
        {
            "name": "crate",
            "shape": {"box": {"size": [0.2, 0.2, 0.2]}},
            "position": [0.0, 0.5, 0.0],
            "rotate_deg": [0.0, 30.0, 0.0],
        },
        {"name": "ball", "shape": {"sphere": {"radius": 0.1}}, "position": [1.0, 0.1, 0.0], "velocity": [1, 0, 0]},
    ],
    "collider": [{"name": "ground", "shape": {"plane": {"normal": [0, 1, 0]}}}],
}


def test_world_gives_poses_transforms_and_velocities_of_its_bodies():
    world = ressort.World.from_dict(SCENE)
    position, q = world.pose("crate")
    assert np.allclose(position, [0, 0.5, 0]) and q[0] == pytest.approx(np.cos(np.radians(15)))
    for _ in range(60):
        world.step_frame()
    position, q = world.pose("crate")
    assert position[1] == pytest.approx(0.1, abs=2e-3), "the crate rests on the ground"
    m = world.transforms("crate")
    assert m.shape == (4, 4) and np.allclose(m[3], [0, 0, 0, 1]) and np.allclose(m[:3, 3], position)
    w, x, y, z = q
    rotation = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )
    assert np.allclose(m[:3, :3], rotation, atol=1e-12)
    assert np.linalg.norm(world.velocity("crate")) < 1e-3 and world.angular_velocity("ball").shape == (3,)
    corners = world.positions("crate")
    assert corners.shape == (8, 3) and corners[:, 1].min() > -5e-3
    with pytest.raises(ressort.ParameterError, match=r"no object named .ground."):
        world.pose("ground")


def test_a_bake_of_bodies_reads_back_their_poses(tmp_path):
    world = ressort.World.from_dict(SCENE)
    world.bake(tmp_path / "out")
    bake = ressort.open_bake(tmp_path / "out", verify=True)
    assert bake.kind("crate") == "rigid_body" and bake.triangles("crate").shape == (12, 3)
    last = bake.frame_count - 1
    position, q = bake.pose("crate", last)
    for _ in range(last):
        world.step_frame()
    expected_position, expected_q = world.pose("crate")
    assert np.allclose(position, expected_position, atol=1e-6) and np.allclose(q, expected_q, atol=1e-6)
    assert np.allclose(bake.positions("crate", last), world.positions("crate"), atol=1e-5)
    assert bake.verify() == []


def test_the_report_and_plot_count_the_contacts(tmp_path):
    from ressort import plot

    world = ressort.World.from_dict(SCENE)
    reports = [world.step_frame() for _ in range(30)]
    assert all(r["rigid_contacts"] >= 1 for r in reports[-10:]), "the crate rests on the ground"
    events = [e for r in reports for e in r["contact_events"]]
    landing = next(e for e in events if e["bodies"] == ["ground", "crate"])
    assert landing["kind"] == "begin" and landing["impulse"] > 0
    # At rest the ground carries the crate's weight, m g h each substep, over its four corners (how it is shared
    # between coplanar points is not determined by statics): the largest corner's share is within [¼, 1] of it.
    weight = 1000 * 0.2**3 * 9.81 / 240
    assert weight / 4 <= reports[-1]["max_contact_impulse"] <= weight * 1.001
    figures, skipped = plot.figures(plot.series({"frames": reports}))
    assert "contacts" in figures and "contacts" not in skipped


ROPE = {
    "format": 1,
    "settings": {"duration": 1.0, "fps": 60, "substeps": 8, "integrator": "symplectic_euler"},
    "rigid_body": [{"name": "ball", "shape": {"sphere": {"radius": 0.05}}, "position": [1.0, 2.0, 0.0]}],
    "joint": [
        {
            "name": "rope",
            "kind": "distance",
            "bodies": ["world", "ball"],
            "anchors": [[0.0, 2.0, 0.0], [1.0, 2.0, 0.0]],
            # the tension of a rope let go horizontal reaches 3 m g: this one breaks at 2 m g, at 48.2°
            "break_force": 2.0 * 1000 * 4 / 3 * np.pi * 0.05**3 * 9.81,
        }
    ],
}


def test_world_reports_its_joints_their_error_and_when_they_break():
    world = ressort.World.from_dict(ROPE)
    assert world.joints == ["rope"] and world.joint_broken("rope") is False
    reports = [world.step_frame() for _ in range(40)]
    broke = [r["frame"] for r in reports if r["broken_joints"]]
    assert len(broke) == 1 and reports[broke[0] - 1]["broken_joints"] == ["rope"]
    before = [r["max_joint_error"] for r in reports[: broke[0] - 1]]
    assert max(before) < 1e-3, "held, the rope stays 1 m long"
    assert reports[-1]["max_joint_error"] is None, "no joint holds any more"
    assert world.joint_broken("rope") is True
    position, _ = world.pose("ball")
    assert np.linalg.norm(position - [0.0, 2.0, 0.0]) > 1.05, "broken, the rope lets the ball fly"
    with pytest.raises(ressort.ParameterError, match=r"no joint named .hook.; joints: rope"):
        world.joint_broken("hook")


def test_a_scene_with_a_joint_to_a_missing_body_is_refused_with_the_field():
    scene = {**ROPE, "joint": [{**ROPE["joint"][0], "bodies": ["world", "bal"]}]}
    with pytest.raises(ressort.SceneError, match=r'joint\[0\]\.bodies\[1\]: no rigid body named "bal"'):
        ressort.World.from_dict(scene)
