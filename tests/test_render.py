"""Offscreen rendering: context reuse across recompiles, depth in metres, segmentation ids."""

import mujoco
import numpy as np
import pytest

from s2g_bench.sim.camera import PinholeCamera
from s2g_bench.sim.render import OffscreenRenderer

_XML = """
<mujoco>
  <visual><global offwidth="96" offheight="96"/><quality offsamples="0"/></visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" width="64" height="64"
             rgb1=".2 .3 .4" rgb2=".5 .5 .5"/>
    <material name="grid" texture="grid" texrepeat="4 4"/>
  </asset>
  <worldbody>
    <light pos="0 0 3" castshadow="false"/>
    <geom name="floor" type="plane" size="1 1 .1" material="grid"/>
    <camera name="top" pos="0 0 1" xyaxes="1 0 0 0 1 0" fovy="60"/>
  </worldbody>
</mujoco>"""


def _spec(seed: int) -> mujoco.MjSpec:
    spec = mujoco.MjSpec.from_string(_XML)
    rng = np.random.default_rng(seed)
    for i in range(3):
        verts = rng.uniform(-0.05, 0.05, (12, 3)) + [0.15 * (i - 1), 0, 0.1]
        spec.add_mesh(name=f"m{i}", uservert=verts.ravel().tolist())
        body = spec.worldbody.add_body(name=f"b{i}")
        body.add_geom(
            name=f"g{i}",
            type=mujoco.mjtGeom.mjGEOM_MESH,
            meshname=f"m{i}",
            rgba=[0.9, 0.1 * i, 0.2, 1],
        )
    return spec


def _render(renderer, model):
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    rgb, depth = renderer.rgb_depth(data, "top")
    return rgb, depth, renderer.segmentation(data, "top"), data


def test_reused_context_matches_fresh_renderer():
    spec_a, spec_b = _spec(0), _spec(1)
    model_a, model_b = spec_a.compile(), spec_b.compile()
    reused = OffscreenRenderer(96, 96, mesh_capacity=8)
    reused.set_model(model_a, spec_a)
    rgb_a, *_ = _render(reused, model_a)
    reused.set_model(model_b, spec_b)
    rgb_b, depth_b, seg_b, _ = _render(reused, model_b)
    fresh = OffscreenRenderer(96, 96)
    fresh.set_model(model_b, spec_b)
    rgb_f, depth_f, seg_f, _ = _render(fresh, model_b)
    assert not np.array_equal(rgb_a, rgb_b)  # the meshes did change
    assert np.array_equal(rgb_b, rgb_f)
    assert np.allclose(depth_b, depth_f)
    assert np.array_equal(seg_b, seg_f)
    reused.close()
    fresh.close()


def test_depth_is_metres_and_segmentation_names_geoms():
    spec = _spec(2)
    model = spec.compile()
    renderer = OffscreenRenderer(96, 96)
    renderer.set_model(model, spec)
    _, depth, seg, data = _render(renderer, model)
    floor = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    floor_px = seg == floor
    assert floor_px.mean() > 0.3
    assert np.allclose(depth[floor_px], 1.0, atol=2e-3)  # camera 1 m above the floor
    cam = PinholeCamera.from_mujoco(model, data, "top", 96, 96)
    # Deprojected floor pixels land on z = 0.
    v, u = np.nonzero(floor_px)
    pts = cam.deproject(np.column_stack([u, v]).astype(float), depth[v, u])
    assert np.allclose(pts[:, 2], 0.0, atol=3e-3)
    for i in range(3):
        assert (seg == mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"g{i}")).any()
    renderer.close()


def test_render_size_larger_than_buffer_is_refused():
    spec = _spec(0)
    model = spec.compile()
    renderer = OffscreenRenderer(128, 128)
    with pytest.raises(ValueError, match="offscreen buffer"):
        renderer.set_model(model, spec)
    renderer.close()
