"""Offscreen RGB, depth and segmentation rendering that survives model recompiles.

Every reset compiles a new model (the objects' meshes differ per instance). Creating a MuJoCo
render context costs 30-500 ms on software OpenGL, so one GL context and one ``MjrContext``
are kept and the new model's meshes are re-uploaded into it (``mjr_uploadMesh``). The context
is rebuilt only when the new model has more meshes than it has room for or other textures.
"""

from __future__ import annotations

import atexit
import os
import weakref

import mujoco
import numpy as np

from s2g_bench.errors import ConfigError, RenderBackendError

_BACKENDS = ("egl", "osmesa")
_LIVE: weakref.WeakSet = weakref.WeakSet()
_GL_PID: int | None = None  # the process that started OpenGL first; a fork inherits it


@atexit.register
def _close_all() -> None:
    """Frees GL contexts before interpreter teardown, when the GL bindings still work."""
    for renderer in list(_LIVE):
        renderer.close()


def _make_gl_context(width: int, height: int):
    """Creates an offscreen GL context for the backend ``MUJOCO_GL`` names (egl by default).

    The backend class is imported here rather than through ``mujoco.gl_context``, which reads
    ``MUJOCO_GL`` once at ``import mujoco`` and so misses a value set after that import.
    """
    global _GL_PID
    if _GL_PID is not None and _GL_PID != os.getpid():
        raise RenderBackendError(
            f"OpenGL was started in process {_GL_PID} before this process was forked from it, "
            "and a GL context does not survive a fork (rendering would hang): start worker "
            "processes with the 'spawn' or 'forkserver' context (for the S2G envs, "
            "gym.make_vec(env_id, num_envs=n) does; see docs/envs.md)"
        )
    backend = os.environ.get("MUJOCO_GL", "") or "egl"
    if backend not in _BACKENDS:
        raise RenderBackendError(
            f"MUJOCO_GL={backend!r} cannot render offscreen here: set MUJOCO_GL=egl (Mesa or "
            "NVIDIA EGL) or MUJOCO_GL=osmesa (Debian libosmesa6)"
        )
    hint = {
        "egl": "apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri",
        "osmesa": "apt-get install libosmesa6",
    }[backend]
    try:
        if backend == "egl":
            from mujoco.egl import GLContext
        else:
            from mujoco.osmesa import GLContext
        ctx = GLContext(width, height)
        ctx.make_current()
    except Exception as exc:  # The backends raise a zoo of types (ImportError, EGLError...).
        other = "osmesa" if backend == "egl" else "egl"
        raise RenderBackendError(
            f"could not start an offscreen OpenGL context with MUJOCO_GL={backend}: {exc!r}. "
            f"Install the backend ({hint}) or try MUJOCO_GL={other}."
        ) from exc
    _GL_PID = _GL_PID or os.getpid()
    return ctx


class OffscreenRenderer:
    """Renders named cameras of a model to numpy arrays.

    Args:
        width: Image width in pixels.
        height: Image height in pixels.
        mesh_capacity: Mesh slots reserved in the render context, so that models with up to
            this many meshes reuse it without a rebuild.
        max_geom: Maximum geoms in the abstract scene.
    """

    def __init__(
        self, width: int, height: int, mesh_capacity: int = 512, max_geom: int = 4000
    ) -> None:
        if width < 8 or height < 8:
            raise ConfigError(f"render size must be at least 8x8 pixels, got {width}x{height}")
        self.width, self.height = int(width), int(height)
        self._capacity = int(mesh_capacity)
        self._max_geom = int(max_geom)
        self._gl = _make_gl_context(self.width, self.height)
        self._con: mujoco.MjrContext | None = None
        self._ntex = -1
        self._model: mujoco.MjModel | None = None
        self._scene: mujoco.MjvScene | None = None
        self._option = mujoco.MjvOption()
        self._camera = mujoco.MjvCamera()
        self._rect = mujoco.MjrRect(0, 0, self.width, self.height)
        _LIVE.add(self)

    def set_model(self, model: mujoco.MjModel, spec: mujoco.MjSpec | None = None) -> None:
        """Points the renderer at a (newly compiled) model, re-uploading its meshes.

        Args:
            model: The compiled model to render.
            spec: The spec ``model`` was compiled from; when the context must be rebuilt it is
                padded with spare mesh slots, so that later, larger models reuse the context.
        """
        if model.vis.global_.offwidth < self.width or model.vis.global_.offheight < self.height:
            raise ConfigError(
                f"model offscreen buffer {model.vis.global_.offwidth}x"
                f"{model.vis.global_.offheight} is smaller than the render size "
                f"{self.width}x{self.height}"
            )
        self._gl.make_current()
        if self._con is None or model.nmesh > self._capacity or model.ntex != self._ntex:
            self._build_context(model, spec)
        else:
            for mesh_id in range(model.nmesh):
                mujoco.mjr_uploadMesh(model, self._con, mesh_id)
        self._model = model
        self._scene = mujoco.MjvScene(model, maxgeom=self._max_geom)

    def _build_context(self, model: mujoco.MjModel, spec: mujoco.MjSpec | None) -> None:
        if self._con is not None:
            self._con.free()
        self._capacity = max(self._capacity, model.nmesh)
        padded = model if spec is None else _with_mesh_slots(spec, model.nmesh, self._capacity)
        self._con = mujoco.MjrContext(padded, mujoco.mjtFontScale.mjFONTSCALE_50.value)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN.value, self._con)
        self._con.readDepthMap = mujoco.mjtDepthMap.mjDEPTH_ZEROFAR
        self._ntex = model.ntex
        for mesh_id in range(model.nmesh):
            mujoco.mjr_uploadMesh(model, self._con, mesh_id)

    def _update(self, data: mujoco.MjData, camera: str, segmentation: bool) -> None:
        if self._model is None or self._scene is None or self._con is None:
            raise RuntimeError("OffscreenRenderer.set_model must be called before rendering")
        cam_id = mujoco.mj_name2id(self._model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
        if cam_id < 0:
            raise ConfigError(f"camera {camera!r} is not in the model")
        self._camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self._camera.fixedcamid = cam_id
        mujoco.mjv_updateScene(
            self._model,
            data,
            self._option,
            None,
            self._camera,
            mujoco.mjtCatBit.mjCAT_ALL,
            self._scene,
        )
        self._scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = False
        self._scene.flags[mujoco.mjtRndFlag.mjRND_SEGMENT] = segmentation
        self._scene.flags[mujoco.mjtRndFlag.mjRND_IDCOLOR] = segmentation
        self._gl.make_current()
        mujoco.mjr_render(self._rect, self._scene, self._con)

    def rgb_depth(self, data: mujoco.MjData, camera: str) -> tuple[np.ndarray, np.ndarray]:
        """Renders colour and depth in one pass.

        Returns:
            rgb: (H, W, 3) uint8. depth: (H, W) float32, metres along the optical axis.
        """
        self._update(data, camera, segmentation=False)
        rgb = np.empty((self.height, self.width, 3), np.uint8)
        raw = np.empty((self.height, self.width), np.float32)
        mujoco.mjr_readPixels(rgb, raw, self._rect, self._con)
        assert self._model is not None  # _update raised otherwise
        extent = self._model.stat.extent
        near = np.float64(self._model.vis.map.znear * extent)
        far = np.float64(self._model.vis.map.zfar * extent)
        # Inverts the perspective depth mapping (as mujoco.Renderer does).
        c = 0.5 * (far + near) / (far - near) - 0.5
        d = far * near / (far - near)
        depth = (d / (raw.astype(np.float64) + c)).astype(np.float32)
        return np.ascontiguousarray(rgb[::-1]), np.ascontiguousarray(depth[::-1])

    def segmentation(self, data: mujoco.MjData, camera: str) -> np.ndarray:
        """Renders geom ids: (H, W) int32, -1 where no geom is seen."""
        self._update(data, camera, segmentation=True)
        rgb = np.empty((self.height, self.width, 3), np.uint8)
        mujoco.mjr_readPixels(rgb, None, self._rect, self._con)
        assert self._scene is not None  # _update raised otherwise
        seg = rgb.astype(np.int32)
        seg = seg[..., 0] + (seg[..., 1] << 8) + (seg[..., 2] << 16)
        lut = np.full(self._scene.ngeom + 2, -1, np.int32)
        for i in range(self._scene.ngeom):
            geom = self._scene.geoms[i]
            if geom.segid >= 0 and geom.objtype == mujoco.mjtObj.mjOBJ_GEOM:
                lut[geom.segid + 1] = geom.objid
        seg = lut[np.clip(seg, 0, lut.size - 1)]
        return np.ascontiguousarray(seg[::-1])

    def close(self) -> None:
        """Frees the GL resources; the renderer cannot be used afterwards."""
        if self._con is not None:
            self._con.free()
            self._con = None
        if self._gl is not None:
            self._gl.free()
            self._gl = None

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:  # Interpreter shutdown may have torn down the GL library.
            pass


def _with_mesh_slots(spec: mujoco.MjSpec, nmesh: int, capacity: int) -> mujoco.MjModel:
    """Compiles a copy of ``spec`` padded with tiny meshes up to ``capacity`` meshes.

    The copy keeps the textures of the real model, so texture ids match; the padding meshes
    only reserve slots in the render context.
    """
    padded = spec.copy()
    tetra = [0, 0, 0, 0.01, 0, 0, 0, 0.01, 0, 0, 0, 0.01]
    for i in range(capacity - nmesh):
        padded.add_mesh(name=f"_render_slot_{i}", uservert=tetra)
    return padded.compile()
