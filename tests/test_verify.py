"""Data read against its manifest: swapped, flipped and truncated files are named, `verify`
checks a folder fully, and a rerun of `generate` remakes what does not match."""

import json
import shutil

import numpy as np
import pytest
import torch

from s2g_bench.cli import main
from s2g_bench.data.dataset import GraspDataset, make_loader
from s2g_bench.data.generate import DataConfig, generate
from s2g_bench.data.verify import read_manifest, verify_dataset
from s2g_bench.errors import ConfigError, DataError

TINY = DataConfig(samples={"train": 6, "val": 2, "test": 4}, samples_per_shard=3)


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    root = tmp_path_factory.mktemp("verify") / "data"
    generate(root, TINY, progress=False)
    return root


@pytest.fixture
def copy(tiny, tmp_path):
    shutil.copytree(tiny, tmp_path / "data")
    return tmp_path / "data"


def _flip(path, at):
    data = bytearray(path.read_bytes())
    data[at % len(data)] ^= 0x10
    path.write_bytes(bytes(data))


def test_a_swapped_shard_is_named_not_loaded(copy):
    """The outside user's case: a shard replaced by another valid shard loaded silently."""
    shutil.copy(copy / "test-0001.npz", copy / "test-0000.npz")
    with pytest.raises(DataError, match=r"test-0000\.npz: sha256 .* manifest\.json"):
        GraspDataset(copy, "test")
    GraspDataset(copy, "train")  # the other splits still load


@pytest.mark.parametrize("how", ["flip", "truncate", "empty"])
def test_a_corrupt_shard_or_manifest_is_a_data_error_naming_it(copy, how):
    shard, manifest = copy / "train-0001.npz", copy / "manifest.json"
    for path in (shard, manifest):
        good = path.read_bytes()
        if how == "flip":
            _flip(path, len(good) // 2)
        else:
            path.write_bytes(good[: len(good) // 3] if how == "truncate" else b"")
        with pytest.raises(DataError, match=path.name):
            GraspDataset(copy, "train")
        with pytest.raises(DataError, match=path.name):
            verify_dataset(copy)
        path.write_bytes(good)
    assert len(GraspDataset(copy, "train")) == 6


def test_a_manifest_that_disagrees_with_its_config_or_shards_is_refused(copy):
    path = copy / "manifest.json"
    m = json.loads(path.read_text())
    for change, what in (
        (lambda m: m["config"].update(seed=1), "config.json"),
        (lambda m: m["config"]["samples"].update(train=7), "shards"),
        (lambda m: m["shards"][0].update(scenes=99), "train-0000"),
        (lambda m: m["counts"]["val"].update(samples=3), "counts"),
        (lambda m: m["config"].update(seed="0"), "wrong kind"),
        (lambda m: m.pop("counts"), "expected config, counts and shards"),
    ):
        bad = json.loads(json.dumps(m))
        change(bad)
        path.write_text(json.dumps(bad))
        with pytest.raises(DataError, match=what):
            read_manifest(copy)
    shutil.rmtree(copy)
    with pytest.raises(ConfigError, match="no manifest.json"):
        read_manifest(copy)


def test_verify_command(copy, capsys):
    assert main(["verify", str(copy)]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["ok"] and report["shards"] == 5 and report["counts"]["train"]["samples"] == 6
    _flip(copy / "val-0000.npz", 500)
    (copy / "test-0001.npz").write_bytes(b"")
    assert main(["verify", str(copy)]) == 2
    err = capsys.readouterr().err
    assert "2 problem(s)" in err and "val-0000.npz" in err and "test-0001.npz" in err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_a_rerun_of_generate_remakes_every_shard_that_does_not_match(tiny, copy):
    """With a manifest each shard is checked by its sha256; without one (an interrupted run)
    by reading it back whole and writing it again. Either way the flipped shards are remade and
    the manifest records the original hashes, byte for byte."""
    _flip(copy / "train-0000.npz", 3000)  # inside the data: meta still reads back
    (copy / "val-0000.npz").write_bytes((copy / "val-0000.npz").read_bytes()[:-10])
    generate(copy, TINY, progress=False)
    for name in ("train-0000.npz", "val-0000.npz", "manifest.json"):
        assert (copy / name).read_bytes() == (tiny / name).read_bytes(), name
    (copy / "manifest.json").unlink()
    _flip(copy / "test-0001.npz", 1000)
    _flip(copy / "train-0001.npz", 40)  # a zip header byte
    generate(copy, TINY, progress=False)
    for name in ("test-0001.npz", "train-0001.npz", "manifest.json"):
        assert (copy / name).read_bytes() == (tiny / name).read_bytes(), name
    (copy / "manifest.json").write_text('{"config": {')  # truncated: rebuilt
    generate(copy, TINY, progress=False)
    assert (copy / "manifest.json").read_bytes() == (tiny / "manifest.json").read_bytes()
    (copy / "config.json").write_text("{")
    with pytest.raises(DataError, match="config.json"):
        generate(copy, TINY, progress=False)


def test_iterating_a_loader_leaves_torchs_global_rng_alone(tiny):
    """So a resumed run stores the torch RNG state of an uninterrupted one."""
    ds = GraspDataset(tiny, "train")
    torch.manual_seed(5)
    before = torch.get_rng_state()
    batches = [b["index"].tolist() for b in make_loader(ds, 4, seed=3)]
    assert torch.equal(torch.get_rng_state(), before)
    assert sorted(sum(batches, [])) == list(range(6))
    np.testing.assert_array_equal(
        [b["index"].tolist() for b in make_loader(ds, 4, seed=3)][0], batches[0]
    )
