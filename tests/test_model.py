import pinocchio as pin
import pytest

from hpp_irrt import ModelError, load_robot, load_scene
from hpp_irrt.model import build_collision_model
from hpp_irrt.resources import robots_dir

CUBE = robots_dir() / "cube" / "cube.urdf"


@pytest.mark.parametrize(
    ("root_joint", "nq", "nv"), [("freeflyer", 7, 6), ("planar", 4, 3), ("translation2d", 2, 2)]
)
def test_dimensions_per_root_joint(root_joint, nq, nv):
    robot = load_robot(CUBE, root_joint)
    assert (robot.nq, robot.nv) == (nq, nv)
    assert len(robot.collision_model.geometryObjects) == 1


def test_unknown_root_joint_is_named():
    with pytest.raises(ModelError, match="unknown root joint type 'spherical'"):
        load_robot(CUBE, "spherical")


def test_malformed_urdf_names_file_and_line(tmp_path):
    bad = tmp_path / "bad.urdf"
    bad.write_text('<robot name="x">\n  <link name="a">\n</robot>\n')
    with pytest.raises(ModelError, match=r"bad\.urdf: malformed URDF \(XML error at line 3"):
        load_robot(bad, "freeflyer")


def test_missing_file(tmp_path):
    with pytest.raises(ModelError, match="no such URDF file"):
        load_robot(tmp_path / "nope.urdf", "freeflyer")


def test_missing_mesh_names_link_and_mesh(tmp_path):
    urdf = tmp_path / "meshy.urdf"
    urdf.write_text(
        '<robot name="m"><link name="body"><collision><geometry>'
        '<mesh filename="meshes/missing.stl"/></geometry></collision></link></robot>'
    )
    with pytest.raises(
        ModelError, match=r"link 'body' \(collision\): mesh file 'meshes/missing.stl' not found"
    ):
        load_robot(urdf, "freeflyer")


def test_scene_with_movable_joint_is_refused(tmp_path):
    urdf = tmp_path / "door.urdf"
    urdf.write_text(
        '<robot name="d"><link name="a"/><link name="b"><collision><geometry><box size="1 1 1"/>'
        '</geometry></collision></link><joint name="hinge" type="revolute"><parent link="a"/>'
        '<child link="b"/><axis xyz="0 0 1"/><limit lower="0" upper="1" effort="1" velocity="1"/>'
        "</joint></robot>"
    )
    with pytest.raises(ModelError, match="fixed joints only; movable joints: \\['hinge'\\]"):
        load_scene([urdf])


def test_scene_objects_are_world_fixed_and_paired(tmp_path):
    urdf = tmp_path / "two.urdf"
    urdf.write_text(
        '<robot name="s"><link name="root"/>'
        '<link name="a"><collision><geometry><box size="1 1 1"/></geometry></collision></link>'
        '<joint name="ja" type="fixed"><parent link="root"/><child link="a"/>'
        '<origin xyz="1 2 3"/></joint>'
        '<link name="b"><collision><origin xyz="0 0 1"/><geometry><sphere radius="0.1"/>'
        "</geometry></collision></link>"
        '<joint name="jb" type="fixed"><parent link="a"/><child link="b"/>'
        '<origin xyz="0 1 0"/></joint>'
        "</robot>"
    )
    scene = load_scene([urdf])
    positions = sorted(tuple(o.placement.translation) for o in scene.collision_objects)
    assert positions == [(1.0, 2.0, 3.0), (1.0, 3.0, 4.0)]
    assert all(o.parentJoint == 0 for o in scene.collision_objects)
    geometry = build_collision_model(load_robot(CUBE, "freeflyer"), scene)
    assert len(geometry.collisionPairs) == 2
    assert isinstance(geometry, pin.GeometryModel)


def test_robot_radius_of_cube():
    assert load_robot(CUBE, "freeflyer").radius() == pytest.approx(0.1 * 3**0.5)


@pytest.mark.parametrize(
    ("geometry", "match"),
    [
        ('<box size="1 1"/>', r"link 'a' \(collision\): <box size='1 1'> must be 3 positive"),
        ('<cylinder radius="0.1"/>', r"<cylinder length=None> must be 1 positive"),
        ('<sphere radius="-1"/>', r"<sphere radius='-1'> must be 1 positive"),
        ("<cone/>", "unknown geometry <cone>"),
    ],
)
def test_geometry_that_urdfdom_would_drop_silently_is_refused(tmp_path, geometry, match):
    urdf = tmp_path / "scene.urdf"
    urdf.write_text(
        f'<robot name="s"><link name="a"><collision><geometry>{geometry}</geometry>'
        "</collision></link></robot>"
    )
    with pytest.raises(ModelError, match=match):
        load_scene([urdf])


def test_joint_to_a_missing_link_is_named(tmp_path):
    urdf = tmp_path / "scene.urdf"
    urdf.write_text(
        '<robot name="b"><link name="a"/><joint name="j" type="fixed"><parent link="a"/>'
        '<child link="zzz"/></joint></robot>'
    )
    with pytest.raises(ModelError, match="joint 'j' has child link 'zzz', which is not a <link>"):
        load_scene([urdf])


def test_horizontal_radius_of_the_character_box():
    robot = load_robot(robots_dir() / "character" / "character_box.urdf", "planar")
    assert robot.radius(horizontal=True) == pytest.approx((0.25**2 + 0.15**2) ** 0.5, abs=0.01)
    assert robot.radius() > 1.7  # the 3-D radius reaches the top of the 1.75 m box


def _robot_with_mesh(tmp_path, mesh: str, content: str):
    (tmp_path / mesh).write_text(content)
    urdf = tmp_path / "meshy.urdf"
    urdf.write_text(
        f'<robot name="m"><link name="body"><collision><geometry><mesh filename="{mesh}"/>'
        "</geometry></collision></link></robot>"
    )
    return urdf


@pytest.mark.parametrize(
    ("mesh", "content", "match"),
    [
        (
            "part.xyz",
            "1 2 3\n",
            r"part\.xyz: unsupported mesh format '\.xyz'; supported formats: STL",
        ),
        ("part", "1 2 3\n", r"unsupported mesh format '\(no extension\)'"),
        ("empty.stl", "", r"empty\.stl is not a readable STL file: "),
        ("flat.stl", "solid f\nendsolid f\n", r"flat\.stl is not a readable STL file: Mesh with"),
    ],
)
def test_unreadable_mesh_is_named_with_the_supported_formats(tmp_path, mesh, content, match):
    urdf = _robot_with_mesh(tmp_path, mesh, content)
    with pytest.raises(
        ModelError, match=r"meshy\.urdf: link 'body' \(collision\): mesh .*" + match
    ):
        load_robot(urdf, "freeflyer")
    with pytest.raises(ModelError) as error:
        load_scene([urdf])
    assert "mesh directory may be wrong" not in str(error.value)
    assert "From file" not in str(error.value)  # no C++ dump


def test_robot_and_scene_know_their_files():
    silencer = load_robot(robots_dir() / "silencer" / "silencer.urdf", "freeflyer")
    assert [p.name for p in silencer.files] == ["silencer.urdf", "silencer.stl"]
    assert all(p.is_absolute() and p.is_file() for p in silencer.files)
    scene = load_scene([robots_dir() / "silencer" / "silencer.urdf"])
    assert [p.name for p in scene.files] == ["silencer.urdf", "silencer.stl"]


def test_smallest_width_of_the_robots():
    assert load_robot(CUBE, "freeflyer").min_width() == pytest.approx(0.2)
    box = load_robot(robots_dir() / "character" / "character_box.urdf", "planar")
    assert box.min_width() == pytest.approx(0.3)
    cylinder = load_robot(robots_dir() / "character" / "character_cylinder.urdf", "planar")
    assert cylinder.min_width() == pytest.approx(2 * 0.28, rel=0.01)
    silencer = load_robot(robots_dir() / "silencer" / "silencer.urdf", "freeflyer")
    assert 0.1 < silencer.min_width() < silencer.radius()
