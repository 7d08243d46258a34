"""Speech for dataset samples: each sample's command in a voice and room, reproducibly.

A generated sample carries a speech reference (text, voice ``joe``, seed, condition ``clean``);
:func:`sample_speech` speaks it (or the same text in another voice and condition, from the same
seed), and :func:`ensure_speech` synthesises a split's clean clips into the on-disk cache before
a run, so training time is not spent in the TTS. :func:`augmented` is the training-time
augmentation (speed perturbation, optionally a speaker augmentation, then a noisy condition),
seeded per (run seed, epoch, sample); :func:`drawn_voice` is a sample's voice in a voice-diverse
run.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from s2g_bench.seeding import stable_seed
from s2g_bench.speech.acoustics import Augmenter
from s2g_bench.speech.audio import SAMPLE_RATE, resample
from s2g_bench.speech.speak import speak_command
from s2g_bench.speech.speaker_augment import augment_speaker


def sample_speech(
    sample: dict, voice: str | None = None, condition: str | None = None, rerun: int = 0
) -> np.ndarray:
    """(N,) float32 16 kHz: the sample's command in ``voice`` and ``condition``.

    Defaults are the sample's own reference (the training voice, clean). Re-run ``r > 0``
    draws a new seed from (the sample's seed, r), so the voice's sampling noise and the room
    change between re-runs while re-run 0 is the dataset's own clip.
    """
    ref = sample["speech"]
    seed = ref["seed"] if rerun == 0 else stable_seed("rerun", ref["seed"], rerun) % 2**31
    wave, _ = speak_command(
        ref["text"], voice or ref["voice"], condition or ref["condition"], seed=seed
    )
    return wave


def ensure_speech(
    samples: Sequence[dict],
    voices: Sequence[str] | None = None,
    progress: bool = True,
    drawn: Sequence[str | None] | None = None,
) -> None:
    """Synthesises (into the cache) every sample's clean clip in each of ``voices``, or with
    ``drawn``, sample ``k``'s in ``drawn[k]`` (None: its own voice)."""
    from tqdm import tqdm

    from s2g_bench.speech import voices as voice_bank

    chosen: Sequence[str | None] = voices or [None]  # None: each sample's own voice
    jobs = [(s, v) for v in chosen for s in samples]
    if drawn is not None:
        jobs = list(zip(samples, drawn, strict=True))
    for s, v in tqdm(jobs, desc="speech", disable=not progress, mininterval=5):
        ref = s["speech"]
        voice_bank.synthesize(ref["text"], v or ref["voice"], seed=ref["seed"])


def drawn_voice(voices: Sequence[str], seed: int, kind: str, index: int) -> str | None:
    """The voice sample ``index`` of ``kind`` (``"item"``, ``"vocabulary"``) is heard in, the
    same every epoch: one of ``voices`` drawn from (seed, kind, index); None without voices
    (the sample's own)."""
    if not voices:
        return None
    rng = np.random.default_rng(stable_seed(seed, "voice", kind, index))
    return voices[int(rng.integers(len(voices)))]


def speed_perturbed(clip: np.ndarray, factor: float) -> np.ndarray:
    """``clip`` played ``factor`` times faster (tempo and pitch together, as Kaldi's 3-way
    speed perturbation does), by resampling; ``factor`` is rounded to 0.01."""
    rate = int(round(factor * 100)) * SAMPLE_RATE // 100
    return resample(clip, rate, SAMPLE_RATE)


def augmented(
    clip: np.ndarray, seed: int, p_clean: float = 0.2, speed: float = 0.0, speaker: float = 0.0
) -> np.ndarray:
    """A training copy of ``clip``: speed-perturbed by a factor drawn in [1 - speed, 1 + speed]
    (against unheard speakers' rates and pitches), with probability ``speaker`` through a
    speaker augmentation (:func:`~s2g_bench.speech.speaker_augment.augment_speaker`, drawn
    from its own stream, so ``speaker=0`` is the same copy bit for bit as before it existed),
    then in a random noisy condition (or clean with ``p_clean``)."""
    rng = np.random.default_rng(seed)
    if speed > 0:
        clip = speed_perturbed(clip, float(rng.uniform(1.0 - speed, 1.0 + speed)))
    if speaker > 0:
        own = np.random.default_rng(stable_seed("speaker", seed))
        if own.random() < speaker:
            clip = augment_speaker(clip, int(own.integers(2**63)))
    return Augmenter(p_clean=p_clean, seed=int(rng.integers(2**63)))(clip)
