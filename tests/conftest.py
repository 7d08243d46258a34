"""Test set-up: offscreen rendering through EGL, caches out of the home directory."""

import os
import tempfile

os.environ.setdefault("MUJOCO_GL", "egl")
_tmp = tempfile.mkdtemp(prefix="s2g-test-")
os.environ.setdefault("MESA_SHADER_CACHE_DIR", os.path.join(_tmp, "mesa"))
os.environ.setdefault("XDG_CACHE_HOME", os.path.join(_tmp, "xdg-cache"))
os.environ.setdefault("XDG_DATA_HOME", os.path.join(_tmp, "xdg-data"))

try:  # Hypothesis profiles for tests/test_fuzz.py: "ci" by default, --hypothesis-profile thorough
    from hypothesis import settings

    settings.register_profile("ci", max_examples=25, deadline=None, print_blob=True)
    settings.register_profile("thorough", max_examples=500, deadline=None, print_blob=True)
    settings.load_profile("ci")
except ImportError:  # the dev extra is not installed: test_fuzz.py skips itself
    pass
