"""The Speech2Grasp student: the DWT front end, what it inherits and trains, runs and cards."""

import json
import shutil

import numpy as np
import pytest
import pywt
import torch
from torch.nn import functional as F

from s2g_bench.errors import CheckpointError, ConfigError
from s2g_bench.models.teacher import Teacher, TeacherConfig
from s2g_bench.student.dwt import denoised_subbands, haar_inverse, haar_subbands, stem_from_rgb
from s2g_bench.student.kd import kd_lambda, kd_loss, query_loss
from s2g_bench.student.model import Student, StudentConfig

SMALL = TeacherConfig(widths=(4, 8, 8, 16))


def _images(n: int = 2, seed: int = 0) -> torch.Tensor:
    g = torch.Generator().manual_seed(seed)
    return torch.randint(0, 256, (n, 3, 224, 224), generator=g, dtype=torch.uint8)


def _teacher(cfg: TeacherConfig = SMALL) -> Teacher:
    torch.manual_seed(0)
    teacher = Teacher(cfg).eval()
    with torch.no_grad():  # non-trivial FiLM so the [CLS] matters
        for p in teacher.parameters():
            p.add_(0.01 * torch.randn_like(p))
    return teacher


def test_haar_subbands_match_pywavelets():
    x = torch.randn(2, 3, 16, 20, dtype=torch.float64)
    ll, (lh, hl, hh) = pywt.dwt2(x.numpy(), "haar", axes=(-2, -1))
    got = haar_subbands(x, ("LL", "LH", "HL", "HH")).numpy()
    np.testing.assert_allclose(got, np.concatenate([ll, lh, hl, hh], axis=1), atol=1e-12)
    assert haar_subbands(x).shape == (2, 9, 8, 10)  # HH dropped by default
    with pytest.raises(ValueError, match="even"):
        haar_subbands(torch.zeros(1, 3, 5, 4))


def test_haar_inverse_reconstructs_and_matches_pywavelets():
    x = torch.randn(2, 3, 16, 20, dtype=torch.float64)
    sub = haar_subbands(x, ("LL", "LH", "HL", "HH"))
    torch.testing.assert_close(haar_inverse(sub), x)
    c = 3
    bands = [sub[:, k * c : (k + 1) * c].numpy() for k in range(4)]
    expected = pywt.idwt2((bands[0], tuple(bands[1:])), "haar", axes=(-2, -1))
    np.testing.assert_allclose(haar_inverse(sub).numpy(), expected, atol=1e-12)


def _blocks(seed: int = 0) -> torch.Tensor:
    """(1, 3, 64, 96) piecewise-constant image in [-0.5, 0.5], like a flat-shaded render."""
    g = torch.Generator().manual_seed(seed)
    coarse = torch.rand(1, 3, 4, 6, generator=g) - 0.5
    return coarse.repeat_interleave(16, 2).repeat_interleave(16, 3)


def test_shrinkage_is_exact_identity_on_clean_images_and_denoises_noisy_ones():
    clean = _blocks()
    plain = haar_subbands(clean)
    assert torch.equal(denoised_subbands(clean), plain)  # HH is 0: sigma 0, bit for bit
    assert torch.equal(denoised_subbands(clean + 0.1, threshold=0.0), haar_subbands(clean + 0.1))
    noisy = clean + 0.1 * torch.randn(clean.shape, generator=torch.Generator().manual_seed(1))
    err_plain = (haar_subbands(noisy) - plain).pow(2).mean()
    err_shrunk = (denoised_subbands(noisy) - plain).pow(2).mean()
    assert err_shrunk < 0.5 * err_plain
    with pytest.raises(ValueError, match="divisible by 8"):
        denoised_subbands(torch.zeros(1, 3, 20, 24), ll_levels=2)


def test_stem_on_subbands_equals_rgb_stem_without_hh():
    x = np.random.default_rng(0).normal(size=(1, 3, 32, 48))
    ll, (lh, hl, hh) = pywt.dwt2(x, "haar", axes=(-2, -1))
    smooth = torch.from_numpy(pywt.idwt2((ll, (lh, hl, np.zeros_like(hh))), "haar", axes=(-2, -1)))
    w = torch.randn(8, 3, 3, 3, dtype=torch.float64)
    rgb = F.conv2d(smooth, w, stride=2, padding=1)
    sub = F.conv2d(haar_subbands(smooth), stem_from_rgb(w), padding=1)
    torch.testing.assert_close(sub, rgb)


def test_rgb_student_with_identity_projector_is_the_teacher():
    teacher = _teacher()
    student = Student.from_teacher(teacher, StudentConfig(use_dwt=False)).eval()
    tokens, mask = teacher.text_tokens(["grasp the mug by its handle"])
    tokens = tokens[:, : int(mask.sum())]  # the student's tokens carry no padding
    with torch.no_grad():
        t = teacher(_images(1), tokens, torch.ones(tokens.shape[:2], dtype=torch.bool))
        s = student.forward_speech(_images(1), tokens)
    assert s["cls"].shape == (1, 384)
    torch.testing.assert_close(s["cls"], t["cls"])
    torch.testing.assert_close(s["maps"], t["maps"])
    with torch.no_grad():  # and its query is the teacher's
        query = teacher.text_query(tokens, torch.ones(tokens.shape[:2], dtype=torch.bool))
    torch.testing.assert_close(student.speech_query(tokens), query)


def test_fusion_query_is_image_free_and_fixes_the_cls():
    teacher = _teacher().eval()
    student = Student.from_teacher(teacher, StudentConfig(use_dwt=False)).eval()
    tokens, mask = teacher.text_tokens(["grasp the mug by its handle", "pick up the bottle"])
    fusion, layer = teacher.fusion, teacher.fusion.layers[0]
    with torch.no_grad():
        query = fusion.query(tokens, mask)
        assert query.shape == (2, 384)
        for seed in (0, 1):  # from the query and the image alone, the one layer's [CLS]
            feat = teacher.encode_image(_images(2, seed=seed))[-1]
            img = fusion.image_proj(feat.flatten(2).transpose(1, 2))
            img = img + fusion.image_pos[:, : img.shape[1]]
            x = query[:, None] + layer.cross_attn(layer.n2(query[:, None]), img, img)[0]
            x = x + layer.mlp(layer.n3(x))
            torch.testing.assert_close(fusion.norm(x[:, 0]), fusion(tokens, mask, feat))
        one = tokens[:1, : int(mask[0].sum())]  # the untrained projector is the identity
        torch.testing.assert_close(student.speech_query(one), query[:1])
        feats = student.encode_image(_images(1))
        cls, both_query = student.speech_cls_and_query(feats, one)  # one projection for both
        torch.testing.assert_close(cls, student.speech_cls(feats, one))
        torch.testing.assert_close(both_query, query[:1])


def test_token_mixing_projector_starts_as_identity_and_mixes_once_trained():
    from s2g_bench.student.model import Projector

    torch.manual_seed(0)
    x = torch.randn(2, 9, 384)
    projector = Projector(384, 64, mixing=1, tokens=9)
    torch.testing.assert_close(projector(x), x)
    with torch.no_grad():
        for p in projector.parameters():
            p.add_(0.05 * torch.randn_like(p))
    y = projector(x)
    x2 = x.clone()
    x2[:, 5] += torch.randn(384)  # one token changes: a per-token MLP changes row 5 only
    changed = (projector(x2) - y).abs().amax(dim=-1)
    assert (changed[:, :5] > 1e-4).all()
    per_token = Projector(384, 64)
    with torch.no_grad():
        for p in per_token.parameters():
            p.add_(0.05 * torch.randn_like(p))
    only = (per_token(x2) - per_token(x)).abs().amax(dim=-1)
    assert (only[:, :5] == 0).all() and (only[:, 5] > 0).all()
    with pytest.raises(ConfigError, match="9 tokens"):
        projector(torch.randn(1, 10, 384))
    with pytest.raises(ConfigError):
        StudentConfig(projector_mixing=-1)
    with pytest.raises(ConfigError, match="teacher_mode"):  # fields that left the code
        StudentConfig.from_json({**StudentConfig().to_json(), "teacher_mode": "online"})


def test_only_projector_and_first_stages_train():
    teacher = _teacher()
    student = Student.from_teacher(teacher, StudentConfig(trained_stages=2))
    trained = {n for n, p in student.named_parameters() if p.requires_grad}
    firsts = tuple(f"encoder.stages.{i}." for i in (0, 1))
    assert trained and all(n.startswith(("projector.", *firsts)) for n in trained)
    assert set(student.trained_state()) == {
        k for k in student.state_dict() if k.startswith(("projector.", *firsts))
    }
    stem = student.encoder.stages[0][0]  # converted from the teacher's own RGB stem
    assert stem.in_channels == 9
    torch.testing.assert_close(stem.weight, stem_from_rgb(teacher.encoder.stages[0][0].weight))
    student.train()
    assert (
        not student.head.training and not student.decoder.training and not student.fusion.training
    )
    assert student.encoder.stages[0].training and student.projector.training
    out = student.forward_speech(_images(1), torch.randn(2, 9, 384), torch.tensor([0, 0]))
    out["maps"].sum().backward()
    assert student.head.out.weight.grad is None
    assert student.encoder.stages[0][0].weight.grad is not None
    with pytest.raises(ConfigError):
        student.forward_speech(_images(1), torch.randn(9, 384))


def test_kd_lambda_off_ramp():
    assert kd_lambda(0, 100, 10.0, 0.5) == 10.0
    assert kd_lambda(49, 100, 10.0, 0.5) == 10.0
    assert kd_lambda(75, 100, 10.0, 0.5) == pytest.approx(5.0)
    assert kd_lambda(100, 100, 10.0, 0.5) == 0.0
    values = [kd_lambda(k, 100, 10.0, 0.5) for k in range(101)]
    assert all(a >= b for a, b in zip(values, values[1:], strict=False))


def test_kd_loss_is_one_minus_cosine_plus_the_weighted_query_term():
    g = torch.Generator().manual_seed(0)
    a, b = (torch.randn(5, 384, generator=g) for _ in range(2))
    kd, q = kd_loss(a, a)
    assert q is None and abs(float(kd)) < 1e-6
    assert abs(float(kd_loss(a, -a)[0]) - 2.0) < 1e-6
    expected = (1 - F.cosine_similarity(a, b, dim=-1)).mean()
    torch.testing.assert_close(kd_loss(a, b)[0], expected)
    kd, q = kd_loss(a, b, query=2 * b, target_query=b, query_weight=0.3)
    torch.testing.assert_close(q, torch.tensor(1.0))  # |2b - b|^2 / |b|^2
    torch.testing.assert_close(kd, expected + 0.3)
    torch.testing.assert_close(query_loss(b, b), torch.tensor(0.0))


def test_shuffled_order_pairs_different_targets():
    from s2g_bench.student.diagnose import shuffled_order

    texts = ["a", "a", "b", "c", "c", "d"]
    order = shuffled_order(texts)
    assert sorted(order) == list(range(len(texts)))
    assert all(texts[i] != texts[j] for i, j in enumerate(order))


@pytest.fixture(scope="module")
def tiny_setup(tmp_path_factory):
    """A 12-sample dataset and a small exported teacher."""
    from s2g_bench.data.generate import DataConfig, generate
    from s2g_bench.train.policy import export_teacher

    root = tmp_path_factory.mktemp("student")
    generate(
        root / "data",
        DataConfig(samples={"train": 8, "val": 2, "test": 2}, samples_per_shard=8),
        progress=False,
    )
    export_teacher(_teacher(), root / "teacher", {"name": "teacher"})
    return root


def _cfg(root, out, **kw):
    from s2g_bench.student.train import StudentTrainConfig

    return StudentTrainConfig(
        data=str(root / "data"),
        out=str(out),
        teacher=str(root / "teacher"),
        speech_samples=8,
        epochs=2,
        batch_size=4,
        threads=1,
        val_limit=2,
        **kw,
    )


def test_training_resumes_where_it_stopped(tiny_setup):
    from safetensors.torch import load_file

    from s2g_bench.student.train import train_student

    root = tiny_setup
    full = train_student(_cfg(root, root / "a"), progress=False)
    (root / "b").mkdir()
    for name in ("ckpt-000.json", "ckpt-000.safetensors"):
        shutil.copy(root / "a" / name, root / "b" / name)
    resumed = train_student(_cfg(root, root / "b"), progress=False)
    a, b = (load_file(str(p.with_suffix(".safetensors"))) for p in (full, resumed))
    for key in a:
        if key.startswith("model."):
            torch.testing.assert_close(a[key], b[key])
    history = json.loads(full.read_text())["history"]
    assert len(history) == 2 and all(row["query_kd_loss"] > 0 for row in history)
    assert len(history) == 2 and 0.0 <= history[-1]["val"]["cos_mean"] <= 1.0
    with pytest.raises(ConfigError, match="another config"):
        train_student(_cfg(root, root / "a", lr=0.5), progress=False)


def test_export_load_and_refusals(tiny_setup):
    from s2g_bench.student.policy import export_student, load_student
    from s2g_bench.student.train import train_student

    root = tiny_setup
    last = train_student(_cfg(root, root / "a"), progress=False)  # resumes: already done
    from s2g_bench.train.checkpoint import load_checkpoint
    from s2g_bench.train.policy import load_teacher

    student = Student.from_teacher(load_teacher(root / "teacher"), StudentConfig())
    load_checkpoint(last, student)
    folder = export_student(
        student, root / "s2g", str(root / "teacher"), {"name": "s2g", "speech_samples": 8}
    )
    again = load_student(folder)
    tokens = torch.randn(1, 9, 384)
    torch.testing.assert_close(
        again.forward_speech(_images(1), tokens)["maps"],
        student.eval().forward_speech(_images(1), tokens)["maps"],
    )
    # a corrupt weights file
    bad = root / "bad"
    shutil.copytree(folder, bad)
    (bad / "model.safetensors").write_bytes(b"not safetensors")
    with pytest.raises(CheckpointError):
        load_student(bad)
    # a teacher that changed after the student was trained
    card = json.loads((folder / "card.json").read_text())
    card["teacher_sha256"] = "0" * 64
    (bad / "card.json").write_text(json.dumps(card))
    with pytest.raises(CheckpointError, match="retrain"):
        load_student(bad)


def test_diagnose_writes_its_figures(tiny_setup, tmp_path):
    from s2g_bench.data.dataset import GraspDataset
    from s2g_bench.student.diagnose import diagnose
    from s2g_bench.train.policy import load_teacher

    teacher = load_teacher(tiny_setup / "teacher")
    student = Student.from_teacher(teacher, StudentConfig())
    ds = GraspDataset(tiny_setup / "data", "train", teacher.cfg.crop, teacher.cfg.map_scale)
    result = diagnose(student, teacher, ds, tmp_path, ["joe_deep"], ["babble"], 4, progress=False)
    saved = json.loads((tmp_path / "diagnose.json").read_text())
    assert saved["samples"] == len(ds) == 8
    assert 0.0 <= saved["matched_beats_shuffled"] <= 1.0
    assert set(saved["by_category_split"]) == {"seen"}
    margin = saved["teacher_margin"]  # the teacher's own [CLS] shift from the shuffled text
    assert margin["lost"] == round((1 - saved["matched_beats_shuffled"]) * len(ds))
    assert 0.0 < margin["median"] <= 2.0 and 0.0 <= margin["matched_error_exceeds_margin"] <= 1.0
    assert (
        result["worst_cell"]["voice"] == "joe_deep"
        and saved["grid"]["joe_deep"]["babble"]["n"] == 4
    )
    for name in ("kde.png", "tsne.png", "kde_voices_conditions.png"):
        assert (tmp_path / name).stat().st_size > 1000


def test_speed_perturbation_changes_length_and_repeats():
    from s2g_bench.student.speech_data import augmented, speed_perturbed

    clip = np.sin(np.linspace(0, 400, 16000)).astype(np.float32)
    assert len(speed_perturbed(clip, 1.1)) == pytest.approx(16000 / 1.1, abs=2)
    assert len(speed_perturbed(clip, 0.9)) == pytest.approx(16000 / 0.9, abs=2)
    a, b = augmented(clip, 7, p_clean=1.0, speed=0.1), augmented(clip, 7, p_clean=1.0, speed=0.1)
    np.testing.assert_array_equal(a, b)
    assert 16000 / 1.1 - 2 <= len(a) <= 16000 / 0.9 + 2
    np.testing.assert_array_equal(augmented(clip, 7, p_clean=1.0), clip)


def test_category_vocabulary_says_each_category_with_its_own_parts():
    import re

    from s2g_bench.sim.catalog import load_categories
    from s2g_bench.speech.commands import spoken
    from s2g_bench.student.vocabulary import category_speech

    cats = load_categories()
    refs = category_speech(800, "joe", 1)
    assert refs[:40] == category_speech(40, "joe", 1) and refs != category_speech(800, "joe", 2)
    assert all(r["voice"] == "joe" and r["condition"] == "clean" for r in refs)
    of_phrase = {p.lower(): c for c in cats for p in c.phrases}
    unseen, heard_parts = 0, set()
    for r in refs:
        part = re.fullmatch(r"\w+(?: up)? the (.+) by (?:its|the) (.+)", r["text"])
        obj = re.fullmatch(r"(?:pick up|grasp|grab) the (.+)", r["text"])
        name = part.group(1) if part else obj.group(1)
        cat = of_phrase[name]  # a KeyError names a phrase of no category
        if part:
            assert part.group(2) in {spoken(p) for p in cat.grasp_parts}, r["text"]
            heard_parts.add(part.group(2))
        unseen += cat.split == "unseen"
    assert 0.2 < unseen / len(refs) < 0.4  # 16 of the 54 categories
    assert {"ear cup", "lip"} <= heard_parts  # unseen categories' own parts are heard


def test_sequence_commands_name_the_paired_target_and_a_second_object():
    import re

    from s2g_bench.errors import ConfigError
    from s2g_bench.sim.catalog import load_categories
    from s2g_bench.student.train import StudentTrainConfig
    from s2g_bench.student.vocabulary import category_speech, with_sequences

    cats = load_categories()
    of_phrase = {p.lower(): c.name for c in cats for p in c.phrases}
    names = [c.name for c in cats]
    # scenes of three objects: sample i's scene is i // 3
    samples = [{"target": names[(7 * i) % len(names)], "scene": i // 3} for i in range(300)]
    refs = category_speech(300, "joe", 3)
    assert with_sequences(refs, samples, 0.0, 3) == refs
    seqs = with_sequences(refs, samples, 1.0, 3)
    assert with_sequences(refs[:50], samples, 1.0, 3) == seqs[:50]  # prefixes keep theirs
    same_scene = 0
    for i, r in enumerate(seqs):
        assert {k: v for k, v in r.items() if k != "text"} == {
            k: v for k, v in refs[i].items() if k != "text"
        }
        m = re.fullmatch(r"(?:grasp|pick up) the (.+?) (?:and )?then the (.+)", r["text"])
        assert m, r["text"]
        said = [of_phrase[m.group(1)], of_phrase[m.group(2)]]
        assert samples[i]["target"] in said and said[0] != said[1]
        other = said[1] if said[0] == samples[i]["target"] else said[0]
        mates = {s["target"] for s in samples if s["scene"] == samples[i]["scene"]}
        same_scene += other in mates
    assert 0.3 < same_scene / len(seqs) < 0.7  # half a scene mate, half an absent category
    share = sum(a != b for a, b in zip(with_sequences(refs, samples, 0.25, 3), refs, strict=True))
    assert 40 < share < 110
    with pytest.raises(ConfigError, match="sequence_share"):
        StudentTrainConfig(data="d", out="o", sequence_share=1.5)


def test_default_batch_clips_are_the_pre_voices_formula(tiny_setup):
    """With no ``voices`` and no ``speaker_augment`` (every shipped recipe), a batch hears
    exactly what it heard before those options existed: the sample's own clip through
    ``augmented(clip, stable_seed(seed, epoch, i), p_clean, speed)``. (The tiny recipe run's
    weights were hashed before and after the options were added: the same sha256.)"""
    from s2g_bench.data.dataset import GraspDataset
    from s2g_bench.seeding import stable_seed
    from s2g_bench.student.speech_data import augmented, sample_speech
    from s2g_bench.student.train import StudentTrainConfig, batch_clips

    cfg = _cfg(tiny_setup, tiny_setup / "unused")
    assert "voices" not in cfg.to_json() and "speaker_augment" not in cfg.to_json()
    assert StudentTrainConfig.from_json(cfg.to_json()) == cfg
    train = GraspDataset(tiny_setup / "data", "train")
    batch = {"index": torch.tensor([0, 3, 5])}
    clips, heard = batch_clips(cfg, train, [], batch, epoch=1)
    assert heard == []
    for clip, i in zip(clips, [0, 3, 5], strict=True):
        old = augmented(sample_speech(train.samples[i]), stable_seed(0, 1, i), 0.2, 0.1)
        np.testing.assert_array_equal(clip, old)


def test_voices_option_draws_a_voice_per_sample_and_refuses_unknown_ones(tiny_setup):
    from s2g_bench.data.dataset import GraspDataset
    from s2g_bench.errors import UnknownObjectError
    from s2g_bench.speech.voices import resolve_voices
    from s2g_bench.student.speech_data import drawn_voice, sample_speech
    from s2g_bench.student.train import batch_clips

    voices = resolve_voices(["training", "diverse"])
    drawn = [drawn_voice(voices, 0, "item", i) for i in range(200)]
    assert set(drawn) == set(voices)  # every one heard
    assert drawn == [drawn_voice(voices, 0, "item", i) for i in range(200)]  # each epoch alike
    assert drawn_voice((), 0, "item", 3) is None
    cfg = _cfg(tiny_setup, tiny_setup / "unused", voices=("espeak_us_m1",), p_clean=1.0)
    assert json.loads(json.dumps(cfg.to_json()))["voices"] == ["espeak_us_m1"]
    assert cfg.heard_voices == ("espeak_us_m1",)
    train = GraspDataset(tiny_setup / "data", "train")
    clips, _ = batch_clips(cfg, train, [], {"index": torch.tensor([2])}, epoch=0)
    espeak = sample_speech(train.samples[2], "espeak_us_m1")
    assert 0.85 * len(espeak) <= len(clips[0]) <= 1.15 * len(espeak)  # speed-perturbed espeak
    with pytest.raises(UnknownObjectError, match="nobody"):
        _cfg(tiny_setup, tiny_setup / "unused", voices=("nobody",))
    with pytest.raises(ConfigError, match="speaker_augment"):
        _cfg(tiny_setup, tiny_setup / "unused", speaker_augment=1.5)


def test_speaker_augmentation_in_training_copies(tiny_setup):
    from s2g_bench.student.speech_data import augmented

    clip = np.sin(np.linspace(0, 900, 24000)).astype(np.float32)
    off = augmented(clip, 11, p_clean=1.0)
    np.testing.assert_array_equal(off, clip)
    on = [augmented(clip, s, p_clean=1.0, speaker=1.0) for s in range(6)]
    np.testing.assert_array_equal(on[0], augmented(clip, 0, p_clean=1.0, speaker=1.0))
    assert sum(not np.array_equal(x[: len(clip)], clip[: len(x)]) for x in on) >= 4


def test_discrimination_counts_rivals_beaten_and_tracks_a_drop():
    from s2g_bench.student.discrimination import discrimination, spearman, swap_object

    assert swap_object("grasp the coffee mug by its handle", "mug", "bowl") == (
        "grasp the bowl by its handle"
    )
    true = torch.tensor([[1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    rivals = torch.tensor(
        [
            [[0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            [[0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
        ]
    )
    mask = np.array([[True, True], [True, False], [False, False]])  # item 2: alone in its scene
    student = np.array([[0.9, 0.5, 0.0], [0.2, 0.9, 0.0], [0.0, 1.0, 0.0]], np.float32)
    d = discrimination(student, true, rivals, mask)
    assert d["items"] == 2
    assert d["discrimination"] == pytest.approx((1.0 + 0.0) / 2)  # item 0 beats both, item 1 none
    assert d["discrimination_all"] == pytest.approx(0.5)
    assert np.isnan(d["per_item"][2])
    assert spearman([0.1, 0.2, 0.3, 0.4], [1.0, 2.0, 3.0, 5.0]) == pytest.approx(1.0)
    assert spearman([0.1, 0.2], [1.0, 2.0]) is None and spearman([1, 1, 1], [1, 2, 3]) is None


def test_diagnose_reports_tiers_discrimination_and_correlations(tiny_setup, tmp_path):
    from s2g_bench.data.dataset import GraspDataset
    from s2g_bench.student.diagnose import diagnose
    from s2g_bench.train.policy import load_teacher

    teacher = load_teacher(tiny_setup / "teacher")
    student = Student.from_teacher(teacher, StudentConfig())
    ds = GraspDataset(tiny_setup / "data", "train", teacher.cfg.crop, teacher.cfg.map_scale)
    voices = ["joe", "joe_deep", "espeak_us_m1", "pico_gb"]
    diagnose(student, teacher, ds, tmp_path, voices, ["clean"], 6, progress=False)
    saved = json.loads((tmp_path / "diagnose.json").read_text())
    assert {v: saved["voices"][v]["tier"] for v in voices} == {
        "joe": "training",
        "joe_deep": "near",
        "espeak_us_m1": "far",  # for a student of joe alone
        "pico_gb": "far",
    }
    cell = saved["grid"]["pico_gb"]["clean"]
    assert 0.0 <= cell["discrimination"] <= 1.0 and cell["n"] == 6 and "H" in cell
    assert set(saved["tiers"]["clean"]) == {"training", "near", "far"}
    assert saved["tiers"]["clean"]["far"]["voices"] == ["espeak_us_m1", "pico_gb"]
    assert set(saved["correlation"]["clean"]) >= {"cosine_vs_H", "discrimination_vs_success"}
    assert "discrimination" in saved["clean_training_voice"]["matched"]
    assert (tmp_path / "predicts_h.png").stat().st_size > 1000
    voiced = diagnose(
        student,
        teacher,
        ds,
        tmp_path,
        ["espeak_us_m1"],
        ["clean"],
        2,
        False,
        ["training", "diverse"],
    )
    assert voiced["voices"]["espeak_us_m1"]["tier"] == "training"
