"""Hypothesis over what users hand in: audio, command lines and damaged files.

Every generated input either works as documented or raises the project's own error with a
message; nothing escapes as another exception or a traceback. The "ci" profile (conftest.py)
runs ~25 examples a test; ``pytest tests/test_fuzz.py --hypothesis-profile thorough`` runs 500.
"""

import contextlib
import io
import json
import shutil
import tempfile
import warnings
from pathlib import Path
from types import SimpleNamespace
from unittest import mock

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from s2g_bench.cli import main  # noqa: E402
from s2g_bench.data.dataset import GraspDataset  # noqa: E402
from s2g_bench.data.generate import DataConfig, generate  # noqa: E402
from s2g_bench.data.verify import verify_dataset  # noqa: E402
from s2g_bench.errors import AudioError, DataError  # noqa: E402
from s2g_bench.speech.audio import SAMPLE_RATE, AudioWarning, prepare  # noqa: E402
from s2g_bench.speech.cache import ArrayCache  # noqa: E402

TINY = DataConfig(samples={"train": 6, "val": 2, "test": 4}, samples_per_shard=3)
FILES = ("manifest.json", "train-0000.npz", "val-0000.npz", "test-0001.npz")
SHARED = settings(suppress_health_check=[HealthCheck.function_scoped_fixture])


# --- audio ---------------------------------------------------------------------------------


@st.composite
def audio(draw):
    """Samples of any dtype, layout, level and rate, with NaN or inf now and then."""
    dtype = draw(
        st.sampled_from(["float32", "float64", "float16", "int16", "int32", "uint8", "bool"])
    )
    n = draw(st.integers(0, 20_000))
    channels = draw(st.integers(1, 10))
    layout = draw(st.sampled_from(["mono", "frames_first", "channels_first", "cube"]))
    level = draw(st.sampled_from([0.0, 1e-6, 1e-3, 0.5, 1.0, 3.0, 1e39]))
    special = draw(st.sampled_from([None, np.nan, np.inf, -np.inf]))
    rate = draw(
        st.one_of(
            st.sampled_from([8000, 16000, 22050, 44100, 48000]),
            st.integers(-10, 500_000),
            st.sampled_from([16000.0, None, "16k"]),
        )
    )
    shape = {
        "mono": (n,),
        "frames_first": (n, channels),
        "channels_first": (channels, n),
        "cube": (2, n, channels),
    }[layout]
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    with np.errstate(over="ignore"):
        x = rng.standard_normal(shape) * level
        if special is not None and x.size:
            x.flat[int(rng.integers(x.size))] = special
        if dtype.startswith("float"):
            x = x.astype(dtype)
        elif dtype == "bool":
            x = x > 0
        else:
            info = np.iinfo(dtype)
            x = np.clip(np.nan_to_num(x) * info.max, info.min, info.max).astype(dtype)
    return x, rate


@given(audio())
def test_prepare_returns_16k_mono_or_raises_audio_error(case):
    x, rate = case
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", AudioWarning)
            y = prepare(x, rate)
    except AudioError as exc:
        assert str(exc)
        return
    assert y.dtype == np.float32 and y.ndim == 1 and np.all(np.isfinite(y))
    assert np.abs(y).max() <= 1.0
    frames = max(x.shape) if x.ndim == 2 else x.shape[0]
    assert abs(len(y) - frames * SAMPLE_RATE / rate) <= 1


# --- command lines -------------------------------------------------------------------------


@pytest.fixture(scope="module")
def places(tmp_path_factory):
    """Paths of every kind the argument strategies choose from, all inside a temporary folder."""
    root = tmp_path_factory.mktemp("fuzz-cli")
    (root / "a_file").write_text("x")
    (root / "a_dir").mkdir()
    return root


PATHS = ["new", "new/deeper", "a_file", "a_file/under", "a_dir", "out.wav", "out.mp3", "x.ogg", ""]
VALUES = st.one_of(
    st.integers(-(2**40), 2**40).map(str),
    st.sampled_from(["0", "-1", "1", "nan", "inf", "-inf", "1e-3", "2.5", "", "--", "-x", "joe"]),
    st.text(max_size=30),
)
FLAGS = {
    "say": ["--voice", "--condition", "--seed", "--out", "--list", None],
    "generate": ["--out", "--size", "--train-samples", "--shard-size", "--seed", "--quiet"],
    "oracle": ["--env", "--split", "--episodes", "--seed", "--resolution"],
    "record": ["--env", "--episodes", "--seed", "--out"],
    "evaluate": ["--out", "--reruns", "--workers", "--record", "--seed", "--episodes", "--list"],
    "train-teacher": ["--epochs", "--batch-size", "--lr", "--seed", "--threads", "--out"],
    "verify": [None],
    "transcribe": [None, "--asr"],
}
TAKES_PATH = {"--out"}
SWITCHES = {"--list", "--quiet"}


@st.composite
def command_lines(draw):
    command = draw(st.sampled_from(sorted(FLAGS)))
    argv = [command]
    for flag in draw(st.lists(st.sampled_from(FLAGS[command]), max_size=4)):
        if flag in SWITCHES:
            argv.append(flag)
            continue
        if flag is not None:
            argv.append(flag)
        path = flag in TAKES_PATH or (flag is None and command in ("verify", "transcribe"))
        argv.append(draw(st.sampled_from(PATHS)) if path else draw(VALUES))
    if command == "say" and draw(st.booleans()):
        argv[1:1] = [draw(st.text(min_size=1, max_size=40).filter(lambda t: "\0" not in t))]
    return argv


def _stubs():
    """The commands' work replaced by stubs: the fuzz checks arguments, not training runs."""
    report = SimpleNamespace(line=lambda: "stub")
    return contextlib.ExitStack(), [
        mock.patch("s2g_bench.data.generate.generate", return_value={"counts": {}}),
        mock.patch("s2g_bench.bench.oracle.run_oracle", return_value=report),
        mock.patch("s2g_bench.viz.record.record_oracle_episodes", return_value=[]),
        mock.patch("s2g_bench.bench.evaluate.evaluate_suite", return_value={"aggregated": []}),
        mock.patch("s2g_bench.train.teacher.train_teacher", return_value=Path("stub.json")),
    ]


@SHARED
@given(command_lines())
def test_random_command_lines_exit_0_or_2_without_a_traceback(places, argv):
    argv = [str(places / a) if a in PATHS and a else a for a in argv]
    stack, patches = _stubs()
    err, out = io.StringIO(), io.StringIO()
    with stack, contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
        for p in patches:
            stack.enter_context(p)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            code = main(argv)
    text = err.getvalue()
    hypothesis.event(f"{argv[0]} exit {code}")
    assert code in (0, 2), (argv, code, text)
    assert "Traceback" not in text, (argv, text)
    if code == 2:
        lines = [line for line in text.splitlines() if not line.startswith("note:")]
        assert lines and "error:" in lines[-1], (argv, text)


@SHARED
@given(
    text=st.one_of(st.text(max_size=60), st.sampled_from(["pick up the mug", "-rf /", "{out}"])),
    voice=st.sampled_from(["espeak_us_m3", "joe", "nobody"]),
    condition=st.sampled_from(["clean", "babble", "reverberant"]),
    seed=st.one_of(st.integers(0, 99), st.integers(-5, 2**32)),
    suffix=st.sampled_from([".wav", ".flac", ".ogg"]),
)
def test_say_speaks_any_text_or_refuses_it_in_a_line(places, text, voice, condition, seed, suffix):
    """Real synthesis: whatever the text, a clip of 16 kHz audio or exit 2 with one line."""
    import soundfile as sf

    out = places / f"say{suffix}"
    out.unlink(missing_ok=True)
    argv = ["say", "--voice", voice, "--condition", condition, "--seed", str(seed)]
    argv += ["--out", str(out), "--", text]
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = main(argv)
    assert code in (0, 2) and "Traceback" not in err.getvalue(), (argv, err.getvalue())
    hypothesis.event(f"exit {code}")
    if code == 0:
        data, rate = sf.read(out)
        assert rate == SAMPLE_RATE and data.ndim == 1 and 0.1 < len(data) / rate < 30
    else:
        assert len(err.getvalue().splitlines()) == 1, err.getvalue()


# --- damaged files -------------------------------------------------------------------------


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    root = tmp_path_factory.mktemp("fuzz-data") / "data"
    generate(root, TINY, progress=False)
    splits = {s: GraspDataset(root, s) for s in ("train", "val", "test")}
    return root, {s: (d.rgb, d.masks, d.samples) for s, d in splits.items()}


EDITS = st.lists(
    st.tuples(
        st.sampled_from(["flip", "set", "cut", "insert", "delete"]),
        st.floats(0, 1),
        st.integers(0, 255),
    ),
    min_size=1,
    max_size=4,
)


def _damage(data: bytes, edits) -> bytes:
    b = bytearray(data)
    for kind, where, value in edits:
        i = min(int(where * len(b)), max(len(b) - 1, 0))
        if kind == "cut":
            del b[i:]
        elif not b:
            b.append(value)
        elif kind == "flip":
            b[i] ^= 1 << (value % 8)
        elif kind == "set":
            b[i] = value
        elif kind == "insert":
            b.insert(i, value)
        else:
            del b[i]
    return bytes(b)


@given(st.sampled_from(FILES), EDITS)
def test_a_damaged_shard_or_manifest_loads_as_before_or_is_named(tiny, name, edits):
    root, original = tiny
    with tempfile.TemporaryDirectory() as tmp:
        copy = Path(tmp) / "data"
        shutil.copytree(root, copy)
        good = (root / name).read_bytes()
        bad = _damage(good, edits)
        (copy / name).write_bytes(bad)
        unchanged = bad == good
        if name.endswith(".json") and not unchanged:
            with contextlib.suppress(ValueError):
                unchanged = json.loads(bad) == json.loads(good)
        for split, (rgb, masks, samples) in original.items():
            try:
                ds = GraspDataset(copy, split)
            except DataError as exc:
                assert name in str(exc), (name, str(exc))
                continue
            assert np.array_equal(ds.rgb, rgb) and np.array_equal(ds.masks, masks)
            assert ds.samples == samples
        try:
            verify_dataset(copy)
        except DataError as exc:
            assert name in str(exc), (name, str(exc))
        else:
            assert unchanged, name


@given(EDITS)
def test_a_damaged_speech_cache_entry_is_made_again(edits):
    clip = np.sin(np.arange(4000, dtype=np.float32) / 7.0)
    with tempfile.TemporaryDirectory() as tmp:
        cache = ArrayCache("fuzz", root=Path(tmp))
        key = "ef" * 32
        cache.put(key, clip)
        path = cache.path(key)
        path.write_bytes(_damage(path.read_bytes(), edits))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            got = cache.get_or_make(key, lambda: clip)
        assert np.array_equal(got, clip) and np.array_equal(cache.get(key), clip)
