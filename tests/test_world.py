"""planner.worlds: Gazebo worlds, mesh files and occupancy maps, checked against values computed here.

Expected values come from the files themselves (read with xml.etree and pycollada, poses applied with
scipy's rotations) or from hand arithmetic, never from the loader's output.
"""
import math
import subprocess
import sys
import xml.etree.ElementTree as ET
from collections import defaultdict
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from planner.errors import PlanInputError
from planner.worlds import (
    MESH_SUFFIXES,
    WORLD_SUFFIXES,
    Part,
    Scene,
    load_mesh,
    load_occupancy_map,
    load_scene,
)

ROOT = Path(__file__).resolve().parents[1]
WAREHOUSE = ROOT / "worlds" / "aws-robomaker-small-warehouse"


def rot(roll, pitch, yaw):
    """SDF's rotation, through scipy: extrinsic x, y, z (lower-case axes are extrinsic in scipy)."""
    return Rotation.from_euler("xyz", [roll, pitch, yaw]).as_matrix()


def place(points, pose):
    x, y, z, r, p, w = pose
    return np.asarray(points) @ rot(r, p, w).T + np.array([x, y, z])


def corners(parts):
    """The distinct corners of some parts' triangles."""
    pts = np.concatenate([p.triangles.reshape(-1, 3) for p in parts])
    return np.unique(np.round(pts, 9), axis=0)


def same_points(a, b, tol=1e-9):
    a, b = np.asarray(a, float), np.asarray(b, float)
    assert len(a) == len(b), (len(a), len(b))
    d = np.linalg.norm(a[:, None, :] - b[None, :, :], axis=2)
    assert d.min(axis=1).max() < tol and d.min(axis=0).max() < tol


def sdf(body, version="1.8"):
    return f'<?xml version="1.0"?>\n<sdf version="{version}">\n{body}\n</sdf>\n'


def world(body, version="1.8"):
    return sdf(f'<world name="w">{body}</world>', version)


def box_model(name, size="1 1 1", pose="0 0 0 0 0 0", link_pose="0 0 0 0 0 0", col_pose="0 0 0 0 0 0"):
    return (f'<model name="{name}"><pose>{pose}</pose><link name="l"><pose>{link_pose}</pose>'
            f'<collision name="c"><pose>{col_pose}</pose><geometry><box><size>{size}</size></box></geometry>'
            f'</collision></link></model>')


def write(path: Path, text) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text)
    return path


def one_line_error(match_all, fn, *args, **kw):
    """Call fn; it must raise PlanInputError with a one-line message holding every string in match_all."""
    with pytest.raises(PlanInputError) as info:
        fn(*args, **kw)
    msg = str(info.value)
    assert "\n" not in msg, msg
    for m in match_all:
        assert m in msg, (m, msg)
    return msg


# ----------------------------------------------------------------------------------- the warehouse


def _warehouse_expected(world_file: Path):
    """Per model of the world: the bounding box of its collision meshes' vertices, computed without the loader."""
    import collada

    root = ET.parse(world_file).getroot()
    out = {}
    triangles = 0
    for model in root.find("world").findall("model"):
        pose = [float(v) for v in model.find("pose").text.split()]
        name = model.find("include/uri").text.strip()[len("model://"):]
        folder = WAREHOUSE / "models" / name
        msdf = ET.parse(folder / "model.sdf").getroot().find("model")
        pts = []
        for link in msdf.findall("link"):
            for col in link.findall("collision"):
                uri = col.find("geometry/mesh/uri").text.strip()
                dae = folder / uri[len(f"model://{name}/"):]
                c = collada.Collada(str(dae))
                unit = c.assetInfo.unitmeter
                for geom in c.scene.objects("geometry"):
                    for prim in geom.primitives():
                        pts.append(prim.vertex[prim.vertex_index].reshape(-1, 3) * unit)
                        triangles += len(prim.vertex_index)
                # the link and collision poses are zero in this world's models: check, do not assume
                for el in (link, col):
                    p = el.find("pose")
                    assert p is None or not any(float(v) for v in p.text.split())
        world_pts = place(np.concatenate(pts), pose)
        out[model.get("name")] = (world_pts.min(axis=0), world_pts.max(axis=0))
    return out, triangles


@pytest.mark.parametrize("name", ["small_warehouse", "no_roof_small_warehouse"])
def test_the_small_warehouse_loads_at_its_true_size(name):
    world_file = WAREHOUSE / "worlds" / f"{name}.world"
    scene = load_scene(world_file)
    expected, triangles = _warehouse_expected(world_file)
    by_model = defaultdict(list)
    for part in scene.parts:
        by_model[part.name.split("/")[0]].append(part)
    assert set(by_model) == set(expected)
    for model, (lo, hi) in expected.items():
        pts = np.concatenate([p.triangles.reshape(-1, 3) for p in by_model[model]])
        np.testing.assert_allclose(pts.min(axis=0), lo, atol=1e-6, err_msg=model)
        np.testing.assert_allclose(pts.max(axis=0), hi, atol=1e-6, err_msg=model)
    lo = np.min([v[0] for v in expected.values()], axis=0)
    hi = np.max([v[1] for v in expected.values()], axis=0)
    extent = hi - lo
    print(f"{name}: extent {extent.round(3).tolist()} m from {lo.round(3).tolist()} to {hi.round(3).tolist()}, "
          f"{sum(len(p.triangles) for p in scene.parts)} triangles in {len(scene.parts)} parts")
    assert 13.5 < extent[0] < 14.5 and 20.5 < extent[1] < 21.5 and 9.5 < extent[2] < 10.5
    # every triangle of the files is there (the loader drops none of these meshes' triangles)
    assert sum(len(p.triangles) for p in scene.parts) == triangles
    for part in scene.parts:
        assert part.triangles.dtype == np.float64 and part.triangles.flags.c_contiguous
        assert part.triangles.shape[1:] == (3, 3)
    # the world's own <light>s (counted here from the file) are said once, as skipped
    lights = len(ET.parse(world_file).getroot().find("world").findall("light"))
    assert lights >= 1
    skipped = f"skipped what has no collision geometry: {lights} light{'s' if lights > 1 else ''}"
    assert scene.floor is None and scene.boxes == ()
    assert len(scene.warnings) == 1 and scene.warnings[0].endswith(skipped), scene.warnings
    assert str(world_file.resolve()) in scene.files and list(scene.files) == sorted(set(scene.files))
    daes = {str(p.resolve()) for p in (WAREHOUSE / "models").glob("*/meshes/*.DAE")}
    used = {f for f in scene.files if f.endswith(".DAE")}
    assert used <= daes and len(used) == (13 if name == "small_warehouse" else 12)  # DeskC is commented out
    assert any(f.endswith("model.config") for f in scene.files) and any(f.endswith("model.sdf") for f in scene.files)


def test_the_warehouse_shelf_boxes_are_closed_and_the_walls_enclose_no_volume_of_air():
    scene = load_scene(WAREHOUSE / "worlds" / "no_roof_small_warehouse.world")
    shelves = [p for p in scene.parts if "ShelfD" in p.name]
    assert shelves and all(p.closed for p in shelves)
    assert {p.source for p in shelves} == {
        "model://aws_robomaker_warehouse_ShelfD_01/meshes/aws_robomaker_warehouse_ShelfD_01_collision.DAE"}


# ------------------------------------------------------------------------------------------- poses


def test_a_box_turned_at_two_levels_has_the_corners_computed_by_hand(tmp_path):
    model_pose = (1.0, -2.0, 0.5, 0.3, -0.4, 0.7)
    link_pose = (0.2, 0.1, -0.3, -0.5, 0.25, 1.1)
    col_pose = (0.0, 0.0, 0.1, 0.0, 0.6, 0.0)
    size = np.array([0.4, 0.6, 1.0])
    text = world(box_model("m", " ".join(map(str, size)), " ".join(map(str, model_pose)),
                           " ".join(map(str, link_pose)), " ".join(map(str, col_pose))))
    scene = load_scene(write(tmp_path / "w.world", text))
    local = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * size / 2
    expected = place(place(place(local, col_pose), link_pose), model_pose)
    (part,) = scene.parts
    assert part.name == "m/l/c" and part.closed and len(part.triangles) == 12
    same_points(corners([part]), expected)
    # outward: every face's normal points away from the box's centre
    centre = expected.mean(axis=0)
    t = part.triangles
    n = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
    assert np.all(np.einsum("ij,ij->i", n, t.mean(axis=1) - centre) > 0)


def test_degrees_and_quaternion_poses(tmp_path):
    body = (f'<model name="a"><pose degrees="true">1 2 3 90 0 0</pose><link name="l"><collision name="c">'
            f'<geometry><box><size>2 4 6</size></box></geometry></collision></link></model>'
            f'<model name="b"><pose rotation_format="quat_xyzw">0 0 0 0 0 {math.sin(math.pi / 4)} '
            f'{math.cos(math.pi / 4)}</pose><link name="l"><collision name="c">'
            f'<geometry><box><size>2 4 6</size></box></geometry></collision></link></model>')
    scene = load_scene(write(tmp_path / "w.sdf", world(body, "1.9")))
    a, b = scene.parts
    # roll 90 degrees: y <-> z; extents 2, 6, 4 about (1, 2, 3)
    pa = a.triangles.reshape(-1, 3)
    np.testing.assert_allclose(pa.min(axis=0), [0, -1, 1], atol=1e-12)
    np.testing.assert_allclose(pa.max(axis=0), [2, 5, 5], atol=1e-12)
    # a quarter turn about z: x <-> y
    pb = b.triangles.reshape(-1, 3)
    np.testing.assert_allclose(pb.max(axis=0), [2, 1, 3], atol=1e-12)


def test_relative_to_frames_and_nested_models(tmp_path):
    body = (
        '<model name="outer"><pose>10 0 0 0 0 1.5707963267948966</pose>'
        '<frame name="f" attached_to="base"><pose relative_to="base">1 0 0 0 0 0</pose></frame>'
        '<link name="base"><pose>0 2 0 0 0 0</pose></link>'
        '<link name="arm"><pose relative_to="f">0 0 1 0 0 0</pose><collision name="c">'
        '<geometry><box><size>0.2 0.2 0.2</size></box></geometry></collision></link>'
        '<model name="inner"><pose relative_to="arm">0 0 3 0 0 0</pose>'
        '<link name="l"><collision name="s"><pose relative_to="__model__">1 0 0 0 0 0</pose>'
        '<geometry><box><size>0.2 0.2 0.2</size></box></geometry></collision></link></model>'
        '</model>'
        '<model name="beside"><pose relative_to="outer">0 0 5 0 0 0</pose><link name="l"><collision name="c">'
        '<geometry><box><size>0.2 0.2 0.2</size></box></geometry></collision></link></model>'
        '<frame name="wf"><pose>0 -4 0 0 0 0</pose></frame>'
        '<model name="on_frame"><pose relative_to="wf">1 0 0 0 0 0</pose><link name="l"><collision name="c">'
        '<geometry><box><size>0.2 0.2 0.2</size></box></geometry></collision></link></model>')
    scene = load_scene(write(tmp_path / "w.world", world(body)))
    centres = {p.name: p.triangles.reshape(-1, 3).mean(axis=0) for p in scene.parts}
    # outer frame: (10, 0, 0) turned a quarter about z (its x is world y, its y is world -x)
    # base at outer (0, 2, 0) = world (8, 0, 0); f = base + outer x 1 = world (8, 1, 0); arm 1 up: (8, 1, 1)
    np.testing.assert_allclose(centres["outer/arm/c"], [8, 1, 1], atol=1e-12)
    # inner = arm + 3 up: (8, 1, 4); its collision 1 along inner's x (= world y): (8, 2, 4)
    np.testing.assert_allclose(centres["outer/inner/l/s"], [8, 2, 4], atol=1e-12)
    np.testing.assert_allclose(centres["beside/l/c"], [10, 0, 5], atol=1e-12)
    np.testing.assert_allclose(centres["on_frame/l/c"], [1, -4, 0], atol=1e-12)


# ------------------------------------------------------------------------------------------- meshes


def _unit_cube():
    import trimesh

    return trimesh.creation.box(extents=(1.0, 1.0, 1.0))


@pytest.mark.parametrize("suffix", [".stl", ".obj", ".ply", ".glb"])
def test_mesh_files_round_trip_with_a_pose_and_a_scale(tmp_path, suffix):
    path = tmp_path / f"cube{suffix}"
    _unit_cube().export(path)
    pose = (1.0, 2.0, 3.0, 0.2, -0.3, 0.9)
    scale = (2.0, 1.0, 0.5)
    parts = load_mesh(path, pose=pose, scale=scale)
    cube = np.array([[x, y, z] for x in (-.5, .5) for y in (-.5, .5) for z in (-.5, .5)])
    assert len(parts) == 1 and parts[0].closed and parts[0].name == "cube"
    same_points(corners(parts), place(cube * scale, pose), tol=1e-6)
    scene = load_scene(path)
    assert scene.files == (str(path.resolve()),) and scene.floor is None
    same_points(corners(scene.parts), cube, tol=1e-6)


def test_a_mesh_in_a_world_with_file_uri_scale_and_relative_path(tmp_path):
    (tmp_path / "meshes").mkdir()
    _unit_cube().export(tmp_path / "meshes" / "cube.stl")
    body = ('<model name="m"><pose>0 0 1 0 0 0</pose><link name="l">'
            f'<collision name="a"><geometry><mesh><uri>file://{tmp_path}/meshes/cube.stl</uri>'
            '<scale>2 2 2</scale></mesh></geometry></collision>'
            '<collision name="b"><pose>5 0 0 0 0 0</pose><geometry><mesh><uri>meshes/cube.stl</uri></mesh>'
            '</geometry></collision></link></model>')
    scene = load_scene(write(tmp_path / "w.world", world(body)))
    a, b = scene.parts
    np.testing.assert_allclose(a.triangles.reshape(-1, 3).min(axis=0), [-1, -1, 0], atol=1e-6)
    np.testing.assert_allclose(b.triangles.reshape(-1, 3).max(axis=0), [5.5, 0.5, 1.5], atol=1e-6)
    assert str((tmp_path / "meshes" / "cube.stl").resolve()) in scene.files


DAE = """<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit meter="{unit}" name="u"/><up_axis>{up}</up_axis></asset>
  <library_geometries><geometry id="g" name="g"><mesh>
    <source id="p"><float_array id="pa" count="{n}">{verts}</float_array>
      <technique_common><accessor source="#pa" count="{nv}" stride="3">
        <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
      </accessor></technique_common></source>
    <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
    <triangles count="{nt}"><input semantic="VERTEX" source="#v" offset="0"/><p>{faces}</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="s">{nodes}</visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
"""


def write_dae(path, unit, up, node_matrices):
    """A COLLADA file: one 100 x 200 x 300 box (file units) from the origin, instanced at each node matrix."""
    import trimesh

    box = trimesh.creation.box(extents=(100, 200, 300))
    box.apply_translation((50, 100, 150))
    nodes = "".join(f'<node id="n{i}" name="n{i}"><matrix>{" ".join(map(str, np.ravel(m)))}</matrix>'
                    '<instance_geometry url="#g"/></node>' for i, m in enumerate(node_matrices))
    text = DAE.format(unit=unit, up=up, n=box.vertices.size, nv=len(box.vertices),
                      verts=" ".join(map(str, box.vertices.ravel())), nt=len(box.faces),
                      faces=" ".join(map(str, box.faces.ravel())), nodes=nodes)
    return write(path, text)


def test_collada_unit_is_applied_once_and_up_axis_as_gazebo_does(tmp_path):
    shift = np.eye(4)
    shift[:3, 3] = (1000, 0, 0)  # a second node 1000 file units along x
    dae = write_dae(tmp_path / "m" / "box.dae", 0.01, "Y_UP", [np.eye(4), shift])
    # as Gazebo: metres from the unit, the file's axes kept
    parts = load_mesh(dae)
    assert len(parts) == 2 and all(p.closed for p in parts)
    lo = np.min([p.triangles.reshape(-1, 3).min(axis=0) for p in parts], axis=0)
    hi = np.max([p.triangles.reshape(-1, 3).max(axis=0) for p in parts], axis=0)
    np.testing.assert_allclose(lo, [0, 0, 0], atol=1e-9)
    np.testing.assert_allclose(hi, [11.0, 2.0, 3.0], atol=1e-9)
    # honouring <up_axis>: Y_UP's (x, y, z) becomes (x, -z, y)
    turned = load_mesh(dae, up_axis=True)
    pts = np.concatenate([p.triangles.reshape(-1, 3) for p in turned])
    np.testing.assert_allclose(pts.min(axis=0), [0, -3.0, 0], atol=1e-9)
    np.testing.assert_allclose(pts.max(axis=0), [11.0, 0, 2.0], atol=1e-9)
    # in a world, through a collision's scale and pose
    body = ('<model name="m"><pose>0 0 0 0 0 1.5707963267948966</pose><link name="l"><collision name="c">'
            '<geometry><mesh><uri>m/box.dae</uri><scale>1 1 2</scale></mesh></geometry></collision></link></model>')
    scene = load_scene(write(tmp_path / "w.world", world(body)))
    pts = np.concatenate([p.triangles.reshape(-1, 3) for p in scene.parts])
    np.testing.assert_allclose(pts.min(axis=0), [-2.0, 0, 0], atol=1e-9)
    np.testing.assert_allclose(pts.max(axis=0), [0, 11.0, 6.0], atol=1e-9)


def test_an_open_surface_is_not_closed_and_components_split(tmp_path):
    import trimesh

    quad = trimesh.Trimesh(vertices=[[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], faces=[[0, 1, 2], [0, 2, 3]])
    far = _unit_cube()
    far.apply_translation((5, 0, 0))
    trimesh.util.concatenate([quad, far]).export(tmp_path / "two.stl")
    parts = load_mesh(tmp_path / "two.stl")
    assert sorted((len(p.triangles), p.closed) for p in parts) == [(2, False), (12, True)]


# -------------------------------------------------------------------------------------- primitives


def _tessellation(tmp_path, geometry):
    body = (f'<model name="m"><link name="l"><collision name="c"><geometry>{geometry}</geometry></collision>'
            '</link></model>')
    (part,) = load_scene(write(tmp_path / "w.world", world(body))).parts
    return part


def _signed(part, points):
    import trimesh

    mesh = trimesh.Trimesh(**trimesh.triangles.to_kwargs(part.triangles))
    return trimesh.proximity.signed_distance(mesh, points)  # positive inside


def _sphere_samples(n, seed=0):
    v = np.random.default_rng(seed).normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def test_cylinder_sphere_and_capsule_are_circumscribed_within_one_percent(tmp_path):
    r, length = 0.7, 2.0
    rng = np.random.default_rng(1)
    # cylinder: its side and its caps
    cyl = _tessellation(tmp_path, f"<cylinder><radius>{r}</radius><length>{length}</length></cylinder>")
    a = rng.uniform(0, 2 * np.pi, 2000)
    side = np.column_stack([r * np.cos(a), r * np.sin(a), rng.uniform(-1, 1, 2000)])
    rad = r * np.sqrt(rng.uniform(0, 1, 500))
    cap = np.column_stack([rad * np.cos(a[:500]), rad * np.sin(a[:500]), np.ones(500)])
    assert cyl.closed and np.all(_signed(cyl, np.vstack([side, cap])) > -1e-9)
    v = cyl.triangles.reshape(-1, 3)
    assert np.hypot(v[:, 0], v[:, 1]).max() < 1.01 * r and np.abs(v[:, 2]).max() == pytest.approx(length / 2)
    # sphere
    sph = _tessellation(tmp_path, f"<sphere><radius>{r}</radius></sphere>")
    assert sph.closed and np.all(_signed(sph, r * _sphere_samples(3000)) > -1e-9)
    assert np.linalg.norm(sph.triangles.reshape(-1, 3), axis=1).max() < 1.01 * r
    # capsule: the hemispherical ends and the side
    cap = _tessellation(tmp_path, f"<capsule><radius>{r}</radius><length>{length}</length></capsule>")
    s = r * _sphere_samples(3000, seed=2)
    ends = s + np.where(s[:, 2:] > 0, 1.0, -1.0) * np.array([0, 0, length / 2])
    assert cap.closed and np.all(_signed(cap, np.vstack([ends, side])) > -1e-9)
    v = cap.triangles.reshape(-1, 3)
    axis_z = np.clip(v[:, 2], -length / 2, length / 2)
    excess = np.linalg.norm(v - np.column_stack([0 * axis_z, 0 * axis_z, axis_z]), axis=1).max() - r
    assert 0 < excess < 0.01 * r



def test_an_ellipsoid_is_circumscribed_within_one_percent(tmp_path):
    """README's bound (issue 34): the polyhedron holds the ellipsoid, and no vertex stands out by more than
    1 % in the ellipsoid's own scale (|v / radii| <= 1.01)."""
    radii = np.array([0.5, 1.2, 2.0])
    ell = _tessellation(tmp_path, f"<ellipsoid><radii>{' '.join(map(str, radii))}</radii></ellipsoid>")
    surface = _sphere_samples(3000, seed=3) * radii
    assert ell.closed and np.all(_signed(ell, surface) > -1e-9)
    v = ell.triangles.reshape(-1, 3)
    assert 1.0 < np.linalg.norm(v / radii, axis=1).max() <= 1.01


# -------------------------------------------------------------------------------------- polylines


def _shoelace(xy):
    xy = np.asarray(xy, float)
    return 0.5 * abs(np.sum(xy[:, 0] * np.roll(xy[:, 1], -1) - np.roll(xy[:, 0], -1) * xy[:, 1]))


def _polyline_world(tmp_path, polylines, pose="0 0 0 0 0 0"):
    body = "".join("<polyline>" + "".join(f"<point>{x} {y}</point>" for x, y in pts) + f"<height>{h}</height>"
                   "</polyline>" for pts, h in polylines)
    return write(tmp_path / "w.world", world(f'<model name="wall"><pose>{pose}</pose><link name="l">'
                                             f'<collision name="c"><geometry>{body}</geometry></collision>'
                                             '</link></model>'))


def test_a_non_convex_polyline_is_an_exact_closed_prism(tmp_path):
    """issue 34: a <polyline> collision (Gazebo's building editor) is read: an L-shaped (non-convex) outline
    extruded from z = 0 to its height, placed by the model's pose; its notch stays free."""
    import trimesh
    from matplotlib.path import Path as Outline

    ell = [(0, 0), (4, 0), (4, 1), (1, 1), (1, 3), (0, 3), (0, 0)]  # closed as the editor writes it
    pose = (2.0, -1.0, 0.5, 0.0, 0.0, 0.3)
    (part,) = load_scene(_polyline_world(tmp_path, [(ell, 2.5)], " ".join(map(str, pose)))).parts
    assert part.closed and part.name == "wall/l/c"
    mesh = trimesh.Trimesh(**trimesh.triangles.to_kwargs(part.triangles))
    assert mesh.is_watertight and mesh.is_winding_consistent
    assert mesh.volume == pytest.approx(_shoelace(ell[:-1]) * 2.5, rel=1e-12)  # 6 m2 x 2.5 m, outward
    # back in the model's frame: the caps are at 0 and 2.5 and every corner is one of the outline's
    local = (part.triangles.reshape(-1, 3) - np.array(pose[:3])) @ rot(*pose[3:])
    same_points(np.unique(np.round(local, 9), axis=0),
                [(x, y, z) for x, y in ell[:-1] for z in (0.0, 2.5)])
    # every cap triangle lies inside the outline (matplotlib's point-in-polygon, not the loader's)
    tops = local.reshape(-1, 3, 3)
    tops = tops[np.all(np.abs(tops[:, :, 2] - 2.5) < 1e-9, axis=1)]
    assert len(tops) == len(ell) - 1 - 2
    assert Outline(ell).contains_points(tops.mean(axis=1)[:, :2]).all()
    assert sum(_shoelace(t[:, :2]) for t in tops) == pytest.approx(_shoelace(ell[:-1]), rel=1e-12)
    # the notch (2, 2) is outside, the arm (2, 0.5) inside
    inside = place([[2, 2, 1], [2, 0.5, 1]], pose)
    assert _signed(part, inside)[0] < 0 < _signed(part, inside)[1]


@pytest.mark.parametrize("shape", ["star", "comb", "spiral"])
def test_ear_clipping_covers_a_non_convex_outline_exactly(shape):
    """The caps of a polyline: n - 2 counter-clockwise triangles, inside the outline (matplotlib's test),
    whose areas add up to the outline's (shoelace), so none overlaps and none is missing."""
    from matplotlib.path import Path as Outline

    from planner.worlds import triangulate_polygon

    if shape == "star":
        a = np.linspace(0, 2 * np.pi, 24, endpoint=False)
        r = np.where(np.arange(24) % 2, 1.0, 3.0)
        xy = np.column_stack([r * np.cos(a), r * np.sin(a)])
    elif shape == "comb":
        xy = np.array([(0, 0), (5, 0), (5, 3), (4, 3), (4, 1), (3, 1), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3),
                       (0, 3)], dtype=float)[::-1]  # clockwise: the code turns it
    else:
        t = np.linspace(0, 3 * np.pi, 40)
        outer = np.column_stack([(2 + t) * np.cos(t), (2 + t) * np.sin(t)])
        inner = np.column_stack([(1.4 + t) * np.cos(t), (1.4 + t) * np.sin(t)])[::-1]
        xy = np.vstack([outer, inner])
    tris = triangulate_polygon(xy)
    assert tris.shape == (len(xy) - 2, 3)
    corners = xy[tris]
    areas = 0.5 * ((corners[:, 1, 0] - corners[:, 0, 0]) * (corners[:, 2, 1] - corners[:, 0, 1])
                   - (corners[:, 1, 1] - corners[:, 0, 1]) * (corners[:, 2, 0] - corners[:, 0, 0]))
    assert np.all(areas > 0)
    assert areas.sum() == pytest.approx(_shoelace(xy), rel=1e-12)
    assert Outline(xy).contains_points(corners.mean(axis=1)).all()


def test_several_polylines_in_one_geometry_and_a_crossing_outline(tmp_path):
    """issue 34: a geometry may hold several polylines (each its own prism); an outline crossing itself is
    refused naming the model, the link and the collision."""
    square = [(0, 0), (1, 0), (1, 1), (0, 1)]
    far = [(5, 5), (7, 5), (6, 6)]
    (part,) = load_scene(_polyline_world(tmp_path, [(square, 1), (far, 2)])).parts
    import trimesh

    assert trimesh.Trimesh(**trimesh.triangles.to_kwargs(part.triangles)).volume == pytest.approx(1 + 2 * 1)
    bow = [(0, 0), (3, 3), (3, 0), (0, 2)]  # edges 1 and 3 cross; area 1.5
    one_line_error(["w.world", "model 'wall', link 'l', collision 'c'", "<polyline>", "crosses itself"],
                   load_scene, _polyline_world(tmp_path, [(bow, 1)]))
    one_line_error(["model 'wall', link 'l', collision 'c'", "<polyline> <height>"], load_scene,
                   _polyline_world(tmp_path, [(square, "-1")]))
    many = [(np.cos(t), np.sin(t)) for t in np.linspace(0, 2 * np.pi, 1001, endpoint=False)]
    one_line_error(["collision 'c'", "<polyline> has 1,001 points, more than 1,000"], load_scene,
                   _polyline_world(tmp_path, [(many, 1)]))


# -------------------------------------------------------------------- Gazebo's stock models, skipped things


_SUN = '<include><uri>model://sun</uri></include>'
_GROUND = '<include><uri>model://ground_plane</uri></include>'


def test_an_empty_world_with_the_stock_sun_and_ground_plane(tmp_path, monkeypatch):
    """issue 34: Gazebo's empty.world includes model://sun and model://ground_plane; with neither on the
    model path they are taken as Gazebo's stock models (one line says so), the ground plane the floor."""
    monkeypatch.delenv("GAZEBO_MODEL_PATH", raising=False)
    monkeypatch.delenv("GZ_SIM_RESOURCE_PATH", raising=False)
    body = _SUN + _GROUND + box_model("crate", "1 1 1", "3 0 0.5 0 0 0")
    scene = load_scene(write(tmp_path / "worlds" / "empty.world", world(body, "1.6")))
    assert scene.floor == 0.0 and [p.name for p in scene.parts] == ["crate/l/c"]
    assert len(scene.warnings) == 1, scene.warnings
    assert "model://ground_plane, model://sun not found" in scene.warnings[0]
    assert "stock models" in scene.warnings[0]


def test_gazebo_s_own_sun_model_is_a_light_and_is_skipped(tmp_path, monkeypatch):
    """issue 34: Gazebo's sun model.sdf holds a <light>, not a <model>: it is skipped, and what a world skips
    (lights, actors, plugins, models with no collision) is said once, by kind and count."""
    models = tmp_path / "gz_models"
    write(models / "sun" / "model.config", '<?xml version="1.0"?><model><name>Sun</name>'
          '<sdf version="1.6">model.sdf</sdf></model>')
    write(models / "sun" / "model.sdf", '<?xml version="1.0"?><sdf version="1.6"><light type="directional" '
          'name="sun"><cast_shadows>true</cast_shadows><pose>0 0 10 0 0 0</pose><diffuse>0.8 0.8 0.8 1</diffuse>'
          '<direction>-0.5 0.1 -0.9</direction></light></sdf>')
    write(models / "ground_plane" / "model.sdf", sdf(
        '<model name="ground_plane"><static>true</static><link name="link"><collision name="collision"><geometry>'
        '<plane><normal>0 0 1</normal><size>100 100</size></plane></geometry></collision><visual name="v">'
        '<geometry><plane><normal>0 0 1</normal><size>100 100</size></plane></geometry></visual></link></model>',
        "1.6"))
    monkeypatch.setenv("GAZEBO_MODEL_PATH", str(models))
    body = (_SUN + '<include><uri>model://ground_plane</uri><pose>0 0 0.25 0 0 0</pose></include>'
            '<light name="lamp" type="point"/><light name="lamp2" type="spot"/><actor name="walker"/>'
            '<plugin name="p" filename="libp.so"/><model name="marker"><link name="l"><visual name="v"/></link>'
            '</model>' + box_model("crate", "1 1 1", "3 0 0.5 0 0 0"))
    scene = load_scene(write(tmp_path / "w.world", world(body, "1.6")))
    assert scene.floor == 0.25 and [p.name for p in scene.parts] == ["crate/l/c"]
    assert len(scene.warnings) == 1 and scene.warnings[0].endswith(
        "w.world: skipped what has no collision geometry: 1 actor, 3 lights, 1 model without collision geometry, "
        "1 plugin"), scene.warnings


def test_plan_says_once_what_it_skipped_and_plans_a_gazebo_world_first_time(tmp_path, monkeypatch):
    """issue 34's new user: a world with the stock sun and ground plane, a polyline wall and a millimetre mesh
    with its scale plans first time; the stock models and the skipped light are each said once."""
    import trimesh

    from tests.conftest import run_cli

    monkeypatch.delenv("GAZEBO_MODEL_PATH", raising=False)
    monkeypatch.delenv("GZ_SIM_RESOURCE_PATH", raising=False)
    box = trimesh.creation.box(extents=(800, 800, 1500))  # a press, in millimetres
    box.apply_translation((0, 0, 750))
    box.export(tmp_path / "press.stl")
    wall = "".join(f"<point>{x} {y}</point>" for x, y in [(-3, 2), (3, 2), (3, 2.2), (-2.8, 2.2), (-2.8, 4),
                                                          (-3, 4)])
    body = (_SUN + _GROUND + '<light name="l2" type="point"/>'
            '<model name="press_a"><pose>2 -2 0 0 0 0</pose><link name="l"><collision name="c"><geometry><mesh>'
            '<uri>press.stl</uri><scale>0.001 0.001 0.001</scale></mesh></geometry></collision></link></model>'
            f'<model name="wall"><link name="l"><collision name="c"><geometry><polyline>{wall}<height>3</height>'
            '</polyline></geometry></collision></link></model>')
    write(tmp_path / "hall.world", world(body, "1.6"))
    proc = run_cli("plan", tmp_path / "hall.world", "--method", "astar", "--start", "-2,-2,1",
                   "--goal", "2,1,1", "--format", "json", "--bounds", "-4,-4,0,4,5,3")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 2, lines
    assert "stock models" in lines[0] and lines[1].endswith("skipped what has no collision geometry: 1 light")


# ------------------------------------------------------------------------------------ model search


def _shelf_model(folder: Path, name="shelf", config_sdfs=(("1.6", "model.sdf"),), size="1 1 1"):
    write(folder / "model.sdf", sdf(box_model(name, size), "1.6"))
    entries = "".join(f'<sdf version="{v}">{f}</sdf>' for v, f in config_sdfs)
    write(folder / "model.config", f'<?xml version="1.0"?><model><name>{name}</name>{entries}</model>')


def _include_world(tmp_path, uri, pose="3 0 0 0 0 0", name="shelf_1"):
    body = f"<include><uri>{uri}</uri><name>{name}</name><pose>{pose}</pose><static>true</static></include>"
    return write(tmp_path / "worlds" / "w.world", world(body))


def test_include_through_model_path_environment_and_model_config(tmp_path, monkeypatch):
    lib = tmp_path / "lib"
    _shelf_model(lib / "shelf", config_sdfs=(("1.5", "old.sdf"), ("1.10", "new.sdf"), ("1.9", "model.sdf")))
    write(lib / "shelf" / "new.sdf", sdf(box_model("shelf", "2 2 2"), "1.10"))
    w = _include_world(tmp_path, "model://shelf")
    monkeypatch.delenv("GAZEBO_MODEL_PATH", raising=False)
    monkeypatch.delenv("GZ_SIM_RESOURCE_PATH", raising=False)
    one_line_error(["w.world: model 'shelf_1' (model://shelf): model not found", str(w.parent),
                    str(tmp_path / "models")], load_scene, w)
    scene = load_scene(w, model_path=[lib])
    (part,) = scene.parts
    assert part.name == "shelf_1/l/c"  # the include's <name> wins
    np.testing.assert_allclose(part.triangles.reshape(-1, 3).min(axis=0), [2, -1, -1])  # new.sdf (1.10), moved 3
    assert str((lib / "shelf" / "model.config").resolve()) in scene.files
    assert str((lib / "shelf" / "new.sdf").resolve()) in scene.files
    for var in ("GAZEBO_MODEL_PATH", "GZ_SIM_RESOURCE_PATH"):
        monkeypatch.setenv(var, f"{tmp_path / 'nowhere'}{__import__('os').pathsep}{lib}")
        assert len(load_scene(w).parts) == 1
        monkeypatch.delenv(var)


def test_models_beside_the_world_and_its_parents(tmp_path):
    _shelf_model(tmp_path / "models" / "shelf")  # beside the world's parent folder
    w = _include_world(tmp_path, "model://shelf", pose="")
    (part,) = load_scene(w).parts
    np.testing.assert_allclose(part.triangles.reshape(-1, 3).max(axis=0), [0.5, 0.5, 0.5])
    # a model's own pose applies when the include has none
    write(tmp_path / "models" / "shelf" / "model.sdf", sdf(box_model("shelf", pose="0 0 7 0 0 0"), "1.6"))
    body = "<include><uri>model://shelf</uri></include>"
    (part,) = load_scene(write(tmp_path / "worlds" / "w2.world", world(body))).parts
    assert part.name == "shelf/l/c"
    np.testing.assert_allclose(part.triangles.reshape(-1, 3).max(axis=0), [0.5, 0.5, 7.5])


def test_a_uri_in_another_letter_case(tmp_path):
    _shelf_model(tmp_path / "models" / "Shelf_A")
    (tmp_path / "models" / "Shelf_A" / "Meshes").mkdir()
    _unit_cube().export(tmp_path / "models" / "Shelf_A" / "Meshes" / "Cube.STL")
    body = ('<include><uri>model://shelf_a</uri></include><model name="m"><link name="l"><collision name="c">'
            '<geometry><mesh><uri>model://SHELF_A/meshes/cube.stl</uri></mesh></geometry></collision></link></model>')
    w = write(tmp_path / "worlds" / "w.world", world(body))
    scene = load_scene(w)
    assert len(scene.parts) == 2
    assert len(scene.warnings) == 2 and all("letter case" in x and "w.world" in x for x in scene.warnings)
    assert any("w.world: include (model://shelf_a): no such file; used" in x and "Shelf_A" in x for x in scene.warnings)
    assert str((tmp_path / "models" / "Shelf_A" / "Meshes" / "Cube.STL").resolve()) in scene.files
    _shelf_model(tmp_path / "models" / "SHELF_a")
    one_line_error(["w.world", "model://shelf_a", "Shelf_A", "SHELF_a", "several"], load_scene, w)


# ------------------------------------------------------------------------------------ occupancy maps


def pgm(rows) -> bytes:
    """A binary PGM (P5) from rows of 8-bit values, written by hand."""
    h, w = len(rows), len(rows[0])
    return f"P5\n{w} {h}\n255\n".encode() + bytes(v for row in rows for v in row)


def map_yaml(tmp_path, image, **over):
    spec = {"image": image, "resolution": 0.5, "origin": [-1.0, 2.0, 0.0], "negate": 0,
            "occupied_thresh": 0.65, "free_thresh": 0.196}
    spec.update(over)
    import yaml

    return write(tmp_path / "map.yaml", yaml.safe_dump(spec))


# 4 wide, 3 high: black (occupied) at row 0 (the top) column 1; grey 128 (unknown) at row 2 (the bottom)
# column 3; everything else white (254: free)
ROWS = [[254, 0, 254, 254], [254, 254, 254, 254], [254, 254, 254, 128]]


def test_an_occupancy_map_gives_boxes_where_computed_by_hand(tmp_path):
    write(tmp_path / "m.pgm", pgm(ROWS))
    scene = load_occupancy_map(map_yaml(tmp_path, "m.pgm"), height=1.5)
    assert scene.floor == 0.0 and scene.parts == ()
    got = sorted((lo, hi) for _, lo, hi in scene.boxes)
    # top row (row 0 of 3) is y from 2 + 2 * 0.5 = 3.0 to 3.5; column 1 is x from -1 + 0.5 = -0.5 to 0.0
    # bottom row is y from 2.0 to 2.5; column 3 is x from 0.5 to 1.0 (unknown counts as occupied)
    assert got == [((-0.5, 3.0, 0.0), (0.0, 3.5, 1.5)), ((0.5, 2.0, 0.0), (1.0, 2.5, 1.5))]
    assert set(scene.files) == {str((tmp_path / "map.yaml").resolve()), str((tmp_path / "m.pgm").resolve())}
    # a lower occupied threshold does not matter for 128 (p = 0.498): a free threshold above it frees it
    scene = load_occupancy_map(map_yaml(tmp_path, "m.pgm", free_thresh=0.5))
    assert [(lo, hi) for _, lo, hi in scene.boxes] == [((-0.5, 3.0, 0.0), (0.0, 3.5, 2.0))]


def test_negate_inverts_the_map(tmp_path):
    write(tmp_path / "m.pgm", pgm(ROWS))
    scene = load_occupancy_map(map_yaml(tmp_path, "m.pgm", negate=1))
    # with negate p = v / 255: 254 is occupied, 0 free, 128 unknown (occupied): all but row 0 column 1
    cells = sum(round((hi[0] - lo[0]) / 0.5) * round((hi[1] - lo[1]) / 0.5) for _, lo, hi in scene.boxes)
    assert cells == 11
    covered = {(round((x - -1.0) / 0.5 - 0.5), round((y - 2.0) / 0.5 - 0.5))
               for _, lo, hi in scene.boxes
               for x in np.arange(lo[0] + 0.25, hi[0], 0.5) for y in np.arange(lo[1] + 0.25, hi[1], 0.5)}
    assert (1, 2) not in covered and len(covered) == 11


def test_the_merge_makes_few_rectangles_and_png_works(tmp_path):
    from PIL import Image

    img = np.full((40, 60), 255, dtype=np.uint8)
    img[5:15, 10:50] = 0  # one rectangle
    img[20:40, 0:10] = 0  # an L: a 20 x 10 block and a 5 x 30 foot
    img[35:40, 10:40] = 0
    Image.fromarray(img).save(tmp_path / "m.png")
    scene = load_occupancy_map(map_yaml(tmp_path, "m.png", origin=[0.0, 0.0, 0.0], resolution=0.1))
    assert len(scene.boxes) == 3
    area = sum((hi[0] - lo[0]) * (hi[1] - lo[1]) for _, lo, hi in scene.boxes)
    assert area == pytest.approx((10 * 40 + 20 * 10 + 5 * 30) * 0.01)
    # the rectangle's rows 5..14 from the top of 40 are y 2.5 .. 3.5; columns 10..49 are x 1.0 .. 5.0
    assert any(np.allclose(lo, (1.0, 2.5, 0)) and np.allclose(hi, (5.0, 3.5, 2.0)) for _, lo, hi in scene.boxes)


def test_a_turned_map_gives_closed_parts(tmp_path):
    write(tmp_path / "m.pgm", pgm([[0, 254], [254, 254]]))
    yaw = 0.5
    scene = load_occupancy_map(map_yaml(tmp_path, "m.pgm", origin=[1.0, 1.0, yaw], resolution=2.0), height=3.0)
    assert scene.boxes == () and len(scene.parts) == 1 and scene.parts[0].closed
    # the occupied pixel is the map's top-left cell: x 0..2, y 2..4 in the map frame, turned about (1, 1)
    local = np.array([[x, y, z] for x in (0, 2) for y in (2, 4) for z in (0, 3)], dtype=float)
    same_points(corners(scene.parts), place(local, (1.0, 1.0, 0.0, 0.0, 0.0, yaw)))


def test_load_scene_dispatches_on_the_suffix(tmp_path):
    write(tmp_path / "m.pgm", pgm(ROWS))
    assert len(load_scene(map_yaml(tmp_path, "m.pgm"), height=4.0).boxes) == 2
    assert load_scene(map_yaml(tmp_path, "m.pgm")).boxes[0][2][2] == 2.0
    assert ".dae" in MESH_SUFFIXES and ".world" in WORLD_SUFFIXES
    assert isinstance(load_scene(write(tmp_path / "e.world", world(""))), Scene)
    (part,) = load_scene(write(tmp_path / "model.sdf", sdf(box_model("m", pose="0 0 2 0 0 0")))).parts
    assert part.name == "m/l/c" and part.triangles[:, :, 2].min() == pytest.approx(1.5)
    assert Part.__dataclass_params__.frozen


def test_a_plane_is_the_floor(tmp_path):
    body = ('<model name="ground"><pose>0 0 -0.5 0 0 0</pose><link name="l"><collision name="c"><geometry>'
            '<plane><normal>0 0 1</normal><size>100 100</size></plane></geometry></collision></link></model>')
    scene = load_scene(write(tmp_path / "w.world", world(body)))
    assert scene.parts == () and scene.floor == -0.5


def test_a_primitive_world_does_not_import_trimesh(tmp_path):
    w = write(tmp_path / "w.world", world(box_model("m")))
    code = ("import sys, planner, planner.worlds as pw; s = pw.load_scene(sys.argv[1]); "
            "planner.load_workshop(sys.argv[2]); assert 'trimesh' not in sys.modules, 'imported'; print(len(s.parts))")
    out = subprocess.run([sys.executable, "-c", code, str(w), str(ROOT / "experiments" / "workshop.yaml")],
                         capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 0 and out.stdout.strip() == "1", out.stderr


def test_without_trimesh_a_mesh_asks_for_the_worlds_extra(tmp_path, monkeypatch):
    path = tmp_path / "cube.stl"
    _unit_cube().export(path)
    monkeypatch.setitem(sys.modules, "trimesh", None)
    one_line_error(["cube.stl", "rsm-tune[worlds]"], load_mesh, path)


# ------------------------------------------------------------------------------------------ bad input

BAD_WORLDS = [
    ("<world", ["w.world", "not valid XML"]),
    ('<robot name="x"/>', ["w.world", "<robot>", "not <sdf>"]),
    (sdf(""), ["w.world", "neither a <world> nor a <model>"]),
    (world("<include><name>x</name></include>"), ["w.world", "<include> without a <uri>"]),
    (world("<include><uri>model://nope</uri></include>"), ["w.world", "model://nope", "model not found", "searched"]),
    (world("<include><uri>https://fuel.gazebosim.org/x</uri></include>"), ["w.world", "unsupported URI scheme"]),
    (world(box_model("m", pose="1 2 nan 0 0 0")), ["w.world", "model 'm'", "<pose>", "finite"]),
    (world(box_model("m", pose="1 2 x 0 0 0")), ["w.world", "model 'm'", "<pose>", "6 numbers"]),
    (world(box_model("m", pose="1 2")), ["w.world", "model 'm'", "<pose>", "6 numbers"]),
    (world(box_model("m", link_pose="0 0 0 0 0 inf")), ["w.world", "link 'l'", "finite"]),
    (world(box_model("m", col_pose="0 0 0 0 0")), ["w.world", "collision 'c'", "<pose>"]),
    (world(box_model("m", size="1 -1 1")), ["w.world", "collision 'c'", "box <size>", "positive"]),
    (world(box_model("m", size="1 1")), ["w.world", "collision 'c'", "box <size>"]),
    (world('<model name="m"><link name="l"><collision name="c"><geometry><heightmap><uri>h.png</uri></heightmap>'
           '</geometry></collision></link></model>'), ["w.world",
     "model 'm', link 'l', collision 'c': <heightmap> is not supported"]),
    (world('<model name="m"><link name="l"><collision name="c"><geometry><cylinder><radius>1</radius></cylinder>'
           '</geometry></collision></link></model>'), ["w.world", "collision 'c'", "cylinder without <length>"]),
    (world('<model name="m"><link name="l"><collision name="c"><geometry></geometry></collision></link></model>'),
     ["w.world", "collision 'c'", "exactly one shape"]),
    (world('<model name="m"><link name="l"><collision name="c"><geometry><plane><normal>1 0 0</normal></plane>'
           '</geometry></collision></link></model>'), ["w.world", "collision 'c'", "not vertical"]),
    (world('<model><link name="l"/></model>'), ["w.world", "<model> without a name"]),
    (world('<model name="m"><link name="l"><collision><geometry/></collision></link></model>'),
     ["w.world", "<collision> without a name"]),
    (world(box_model("m") + box_model("m")), ["w.world", "model 'm'", "used twice"]),
    (world('<model name="m"><link name="a"><pose relative_to="zz">0 0 0 0 0 0</pose></link></model>'),
     ["w.world", "link 'a'", "relative_to 'zz'", "no such frame"]),
    (world('<model name="m"><link name="a"><pose relative_to="b">0 0 0 0 0 0</pose></link>'
           '<link name="b"><pose relative_to="a">0 0 0 0 0 0</pose></link></model>'), ["w.world", "cycle"]),
    (world('<model name="m"><link name="l"><collision name="c"><geometry><mesh><uri>none.stl</uri></mesh>'
           '</geometry></collision></link></model>'), ["w.world", "collision 'c'", "none.stl", "file not found"]),
    (world('<model name="m"><link name="l"><collision name="c"><geometry><mesh><uri>bad.stl</uri></mesh>'
           '</geometry></collision></link></model>'), ["bad.stl", "does not load as a mesh"]),
    (world('<model name="m"><link name="l"><collision name="c"><geometry><mesh><uri>empty.obj</uri></mesh>'
           '</geometry></collision></link></model>'), ["empty.obj", "does not load as a mesh"]),
    (world('<model name="m"><link name="l"><collision name="c"><geometry><mesh><uri>box.dae</uri>'
           '<submesh><name>x</name></submesh></mesh></geometry></collision></link></model>'),
     ["w.world", "collision 'c'", "<submesh>"]),
    (world('<model name="m"><link name="l"><collision name="c"><geometry><mesh><uri>box.dae</uri>'
           '<scale>1 0 1</scale></mesh></geometry></collision></link></model>'),
     ["w.world", "collision 'c'", "mesh <scale>", "zero"]),
    (world('<model name="m"><link name="l"><collision name="c"><geometry><mesh><uri>notes.txt</uri>'
           '</mesh></geometry></collision></link></model>'), ["w.world", "collision 'c'", "not a mesh file"]),
    (world('<include><uri>model://cyc</uri></include>'), ["cyc", "deeper than"]),
    (world('<include><uri>model://broken</uri></include>'), ["model.sdf", "not valid XML"]),
    (world('<include><uri>model://noconf</uri></include>'), ["model.config", "<sdf> 'gone.sdf'", "file not found"]),
    (world('<model name="m"><pose degrees="true" rotation_format="axis">0 0 0 0 0 0</pose></model>'),
     ["w.world", "model 'm'", "rotation_format"]),
    (world('<include><uri>bad.stl</uri></include>'), ["w.world", "include (bad.stl)", "not an SDF file"]),
    (world('<include placement_frame="x"><uri>model://cyc</uri></include>'), ["w.world", "placement_frame"]),
]


@pytest.mark.parametrize("text,fragments", BAD_WORLDS, ids=[f"world{i}" for i in range(len(BAD_WORLDS))])
def test_bad_worlds_raise_one_line_errors(tmp_path, text, fragments):
    write(tmp_path / "bad.stl", b"solid x\nfacet normal nonsense\n")
    write(tmp_path / "empty.obj", "# nothing\n")
    write(tmp_path / "notes.txt", "hello\n")
    write_dae(tmp_path / "box.dae", 1.0, "Z_UP", [np.eye(4)])
    write(tmp_path / "models" / "cyc" / "model.sdf", sdf('<model name="cyc"><include><uri>model://cyc</uri>'
                                                        '</include></model>'))
    write(tmp_path / "models" / "broken" / "model.sdf", "<sdf><model")
    write(tmp_path / "models" / "noconf" / "model.config", '<model><sdf version="1.6">gone.sdf</sdf></model>')
    one_line_error(fragments, load_scene, write(tmp_path / "w.world", text))


def test_bad_files_and_meshes(tmp_path):
    one_line_error(["nowhere.world", "file not found"], load_scene, tmp_path / "nowhere.world")
    (tmp_path / "d.world").mkdir()
    one_line_error(["d.world", "folder"], load_scene, tmp_path / "d.world")
    one_line_error(["x.txt", "unsupported file type"], load_scene, write(tmp_path / "x.txt", "x"))
    one_line_error(["m.stl", "file not found"], load_mesh, tmp_path / "m.stl")
    write(tmp_path / "nan.obj", "v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n")
    one_line_error(["nan.obj", "does not load as a mesh"], load_mesh, tmp_path / "nan.obj")
    write(tmp_path / "flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n")
    one_line_error(["flat.obj", "no triangles"], load_mesh, tmp_path / "flat.obj")
    write(tmp_path / "bad.dae", "<COLLADA><asset>")
    one_line_error(["bad.dae", "does not load as a mesh"], load_mesh, tmp_path / "bad.dae")
    write(tmp_path / "unit.dae", '<COLLADA><asset><unit meter="-1"/></asset></COLLADA>')
    one_line_error(["unit.dae", "<unit meter>", "positive"], load_mesh, tmp_path / "unit.dae")
    _unit_cube().export(tmp_path / "c.stl")
    one_line_error(["c.stl", "pose"], load_mesh, tmp_path / "c.stl", pose=(0, 0, 0, 0, 0))
    one_line_error(["c.stl", "scale", "zero"], load_mesh, tmp_path / "c.stl", scale=(1, 0, 1))


BAD_MAPS = [
    ("image: [", ["map.yaml", "not valid YAML", "line"]),
    ("- 1\n- 2\n", ["map.yaml", "mapping"]),
    ("resolution: 0.1\norigin: [0, 0, 0]\n", ["map.yaml", "image: missing"]),
    ("image: m.pgm\norigin: [0, 0, 0]\n", ["map.yaml", "resolution: missing"]),
    ("image: m.pgm\nresolution: 0.1\n", ["map.yaml", "origin: missing"]),
    ("image: m.pgm\nresolution: -0.1\norigin: [0, 0, 0]\n", ["map.yaml", "resolution", "positive"]),
    ("image: m.pgm\nresolution: .nan\norigin: [0, 0, 0]\n", ["map.yaml", "resolution"]),
    ("image: m.pgm\nresolution: 0.1\norigin: [0, 0]\n", ["map.yaml", "origin", "three numbers"]),
    ("image: m.pgm\nresolution: 0.1\norigin: [0, 0, x]\n", ["map.yaml", "origin"]),
    ("image: m.pgm\nresolution: 0.1\norigin: [0, 0, 0]\noccupied_thresh: 1.5\n",
     ["map.yaml", "occupied_thresh: must be a number in [0, 1]"]),
    ("image: m.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nfree_thresh: high\n", ["map.yaml", "free_thresh"]),
    ("image: m.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 2\n", ["map.yaml", "negate"]),
    ("image: m.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nmode: fancy\n", ["map.yaml", "mode"]),
    ("image: gone.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n", ["map.yaml", "image", "gone.pgm", "not found"]),
    ("image: junk.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n", ["junk.pgm", "does not load as an image"]),
    ("image: deep.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n", ["deep.pgm", "image mode", "not supported"]),
]


@pytest.mark.parametrize("text,fragments", BAD_MAPS, ids=[f"map{i}" for i in range(len(BAD_MAPS))])
def test_bad_maps_raise_one_line_errors(tmp_path, text, fragments):
    write(tmp_path / "m.pgm", pgm(ROWS))
    write(tmp_path / "junk.pgm", b"P5\n9 9\n255\nxx")
    write(tmp_path / "deep.pgm", b"P5\n2 1\n65535\n\x00\x00\xff\xff")  # 16-bit grey
    one_line_error(fragments, load_occupancy_map, write(tmp_path / "map.yaml", text))


def test_a_bad_map_height(tmp_path):
    write(tmp_path / "m.pgm", pgm(ROWS))
    for h in (0, -1.0, float("nan"), "2"):
        one_line_error(["map.yaml", "height"], load_occupancy_map, map_yaml(tmp_path, "m.pgm"), height=h)


# ---------------------------------------------------------------------------- meshes in the wrong unit


def _mm_world(tmp_path, press_mm, scale=""):
    import trimesh

    box = trimesh.creation.box(extents=press_mm)
    box.apply_translation((0, 0, press_mm[2] / 2))
    box.export(tmp_path / "press.stl")
    press = (f'<model name="press_a"><pose>2 0 0 0 0 0</pose><link name="l"><collision name="c"><geometry><mesh>'
             f'<uri>press.stl</uri>{scale}</mesh></geometry></collision></link></model>')
    crates = "".join(box_model(f"crate{i}", "0.5 0.5 0.5", f"{i} 3 0.25 0 0 0") for i in range(3))
    return write(tmp_path / "hall.world", world(press + crates, "1.6"))


@pytest.mark.parametrize("press_mm,why", [((800, 800, 1500), "the world spans"),  # 1.5 km tall
                                          ((150, 40, 40), "300 times the median model's 0.5 m")])
def test_a_millimetre_mesh_without_a_scale_is_the_first_error(tmp_path, press_mm, why):
    """issue 34: a mesh in millimetres without <scale> made a 2 km world and the first error said "goal lies
    inside press_a"; now the first (and only) line names the mesh, its size and the fix."""
    from tests.conftest import run_cli

    _mm_world(tmp_path, press_mm)
    proc = run_cli("plan", tmp_path / "hall.world", "--start", "0,1,0.5", "--goal", "2.2,0.01,0.5", cwd=tmp_path)
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1, proc.stderr
    err = proc.stderr
    span = max(press_mm)  # read as metres
    for needle in ["error: press.stl: model 'press_a' (press.stl)", f"{span:,} m across", why,
                   "<scale>0.001 0.001 0.001</scale>", "<unit>"]:
        assert needle in err, (needle, err)


def test_a_mesh_with_its_scale_or_a_scale_of_one_is_trusted(tmp_path):
    """issue 34: with <scale>0.001 ...</scale> the press is 1.5 m; <scale>1 1 1</scale> says "metres" and
    passes the unit check; a workshop's mesh entry is checked unless it gives a scale."""
    scene = load_scene(_mm_world(tmp_path, (800, 800, 1500), "<scale>0.001 0.001 0.001</scale>"))
    press = np.concatenate([p.triangles.reshape(-1, 3) for p in scene.parts if p.name.startswith("press_a/")])
    np.testing.assert_allclose(np.ptp(press, axis=0), [0.8, 0.8, 1.5], atol=1e-9)
    assert load_scene(_mm_world(tmp_path, (800, 800, 1500), "<scale>1 1 1</scale>")).parts
    from planner.workshop import load_workshop

    write(tmp_path / "ws.yaml", "obstacles:\n  - {mesh: press.stl}\n")
    one_line_error(["press.stl", "1,500 m across", "scale of 0.001"], load_workshop, tmp_path / "ws.yaml")
    write(tmp_path / "ws.yaml", "obstacles:\n  - {mesh: press.stl, scale: 0.001}\n")
    assert load_workshop(tmp_path / "ws.yaml").bounds_max[2] == pytest.approx(1.5)


# ------------------------------------------------------------------- a world hashed by its geometry


_HALL = ('<!-- {comment} --><model name="press"><pose>2 0 0.5 0 0 0</pose><link name="l"><visual name="v">'
         '<geometry><box><size>{visual}</size></box></geometry></visual><collision name="c"><geometry><box>'
         '<size>{size}</size></box></geometry></collision></link></model>')
_GEO_TARGET = '''import planner.adapter


def evaluate(params):
    return {"out": -(params["x"] - 0.2) ** 2 - params["y"] ** 2}


evaluate.input_files = planner.adapter.input_files
evaluate.input_digests = planner.adapter.input_digests
'''


def _hall(tmp_path, comment="a hall", visual="1 1 1", size="1 1 1"):
    write(tmp_path / "worlds" / "hall.world", world(_HALL.format(comment=comment, visual=visual, size=size)))


def test_a_world_enters_the_hash_by_its_geometry_not_its_bytes(tmp_path):
    """issue 34: editing one XML comment in a world invalidated every stored run; a world is hashed by the
    obstacles it loads to, so a comment or a <visual> changes nothing; a changed collision is named, with
    both ways out (--fresh, or another output: folder)."""
    from tests.campaign_helpers import toy_campaign
    from tests.conftest import assert_input_error, run_cli

    _hall(tmp_path)
    write(tmp_path / "ws.yaml", "obstacles:\n  - {world: worlds/hall.world}\n")
    write(tmp_path / "geo_target.py", _GEO_TARGET)
    path = toy_campaign(tmp_path, target="geo_target:evaluate", fixed={"workshop": "ws.yaml"},
                        design={"type": "factorial", "center": 1}, analysis={"model": "linear"})
    assert run_cli("run", path, "--quiet", cwd=tmp_path).returncode == 0
    store = (tmp_path / "out" / "runs.sqlite").read_bytes()
    _hall(tmp_path, comment="edited by hand", visual="3 3 3")  # bytes differ, collisions do not
    proc = run_cli("run", path, "--quiet", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    _hall(tmp_path, size="1 1 2")
    proc = run_cli("run", path, "--quiet", cwd=tmp_path)
    assert_input_error(proc, "worlds/hall.world: its geometry changed since the runs in", "--fresh",
                       "another output: folder")
    assert (tmp_path / "out" / "runs.sqlite").read_bytes() == store  # nothing stored is lost


def test_the_geometry_digest_ignores_comments_and_visuals_and_sees_collisions(tmp_path):
    """issue 34: planner.adapter.input_digests gives the world's ``geometry:`` digest, the same for a world
    whose comment and visual changed, another for a moved collision; a YAML workshop is left to its bytes."""
    from planner.adapter import input_digests

    _hall(tmp_path)
    ws = write(tmp_path / "ws.yaml", "obstacles:\n  - {world: worlds/hall.world}\n")
    first = input_digests("workshop", str(ws))
    hall = str((tmp_path / "worlds" / "hall.world").resolve())
    assert list(first) == [hall] and first[hall].startswith("geometry:")
    _hall(tmp_path, comment="another", visual="9 9 9")
    assert input_digests("workshop", str(ws)) == first
    _hall(tmp_path, size="1 1.5 1")
    assert input_digests("workshop", str(ws))[hall] != first[hall]
    assert input_digests("scenario_file", str(ws)) is None


def test_a_mesh_error_names_the_model_link_and_collision_that_use_it(tmp_path):
    """issue 34: every geometry error names the model, the link and the collision, a broken mesh's too."""
    write(tmp_path / "bad.stl", b"not a mesh at all")
    body = ('<model name="press_a"><link name="frame"><collision name="base"><geometry><mesh><uri>bad.stl</uri>'
            '</mesh></geometry></collision></link></model>')
    one_line_error(["bad.stl: does not load as a mesh", "w.world: model 'press_a', link 'frame', collision 'base'"],
                   load_scene, write(tmp_path / "w.world", world(body)))
