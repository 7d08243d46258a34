"""Test set-up: offscreen rendering through EGL, caches out of the home directory."""

import os
import tempfile

os.environ.setdefault("MUJOCO_GL", "egl")
_tmp = tempfile.mkdtemp(prefix="s2g-test-")
os.environ.setdefault("MESA_SHADER_CACHE_DIR", os.path.join(_tmp, "mesa"))
os.environ.setdefault("XDG_CACHE_HOME", os.path.join(_tmp, "xdg-cache"))
os.environ.setdefault("XDG_DATA_HOME", os.path.join(_tmp, "xdg-data"))
