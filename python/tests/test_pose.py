"""Posing from Python, and the CLI's glTF export read by an independent reader."""

import time

import numpy as np

import facevo
from conftest import seconds_to_interrupt


def test_pose_gives_vertices_per_frame_and_faces():
    c = facevo.Chromosome.random(3)
    verts, faces = facevo.pose(c, frame_cap=4)
    p = facevo.Poser()
    assert verts.dtype == np.float32 and faces.dtype == np.uint32
    assert verts.shape == (p.frame_count(c, 4), len(p.rest_vertices), 3)
    assert faces.shape[1] == 3 and faces.max() < verts.shape[1]
    assert p.colors.shape == p.rest_vertices.shape
    assert np.array_equal(verts, p.pose(c, 4))
    # Frame 0 is the neutral face (SPEC §3); the animation moves it later.
    assert np.allclose(verts[0], p.rest_vertices, atol=1e-6)
    assert not np.allclose(verts[len(verts) // 2], p.rest_vertices, atol=1e-4)


def test_ctrl_c_stops_a_long_pose():
    """An interrupt a quarter into a pose of about 1,700 frames ends the call with the handler's
    exception within a few frames: well within half the pose's duration (measured just
    before), where a pose that did not look would only end after the remaining three
    quarters. Relative to that duration, so a slow machine does not change it."""
    p = facevo.Poser()
    c = facevo.Chromosome.random(7)
    assert p.frame_count(c, frame_cap=300) > 1500
    start = time.monotonic()
    p.pose(c, frame_cap=300)
    whole = time.monotonic() - start
    waited = seconds_to_interrupt(lambda: p.pose(c, frame_cap=300), whole / 4)
    assert waited < whole / 2, f"interrupt handled {waited:.2f} s after it came; pose {whole:.2f} s"
    assert p.pose(facevo.Chromosome.neutral()).shape[0] == 1


def test_the_neutral_chromosome_is_one_rest_frame():
    verts, _ = facevo.pose(facevo.Chromosome.neutral())
    assert verts.shape[0] == 1


def test_glb_export_loads_with_pygltflib_and_its_counts_match(tmp_path, cli):
    from conftest import need
    try:
        import pygltflib
    except ImportError:
        need(False, "pygltflib is not installed")
    c = facevo.Chromosome.random(9)
    facevo.write_population(tmp_path / "pop.tsv", [facevo.Individual("nine", c)])
    cli("export", tmp_path / "pop.tsv", "--id", "nine", "--format", "glb", "--frame-cap", "3",
        "-o", tmp_path / "out")
    files = list((tmp_path / "out").rglob("*.glb"))
    assert len(files) == 1, files
    g = pygltflib.GLTF2().load(str(files[0]))
    verts, faces = facevo.pose(c, frame_cap=3)
    blob = g.binary_blob()
    for a in g.accessors:
        view = g.bufferViews[a.bufferView]
        assert view.byteOffset + view.byteLength <= len(blob)
    prims = [p for m in g.meshes for p in m.primitives]
    assert sum(g.accessors[p.attributes.POSITION].count for p in prims) == verts.shape[1]
    assert sum(g.accessors[p.indices].count for p in prims) == faces.size
    for p in prims:
        pos = g.accessors[p.attributes.POSITION]
        assert pos.min is not None and pos.max is not None
        assert p.attributes.COLOR_0 is not None
    (anim,) = g.animations
    times = {g.accessors[s.input].count for s in anim.samplers}
    assert times == {verts.shape[0]}
