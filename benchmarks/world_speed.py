"""Speed of the world on this machine: reset, one grasp attempt, physics real-time factor,
one top-down IK solve and one procedural object.

    python benchmarks/world_speed.py --episodes 30

Targets (issue 2): reset to first observation at 224x224 within 100 ms median; one grasp
attempt (plan, physics, next observation) within 0.5 s median; physics at least 10x real time.
The IK and object figures were timed tests once (10 ms and 5 ms); wall-clock limits fail on a
loaded machine, so they are printed here instead.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import mujoco
import numpy as np

import s2g_bench  # noqa: F401
from s2g_bench.envs.oracle import oracle_action
from s2g_bench.sim import humanoid as H
from s2g_bench.sim.ik import HandIK
from s2g_bench.sim.objects import categories, sample_instance


def ik_times() -> list[float]:
    """Seconds per top-down IK solve over a grid of the workspace (both arms)."""
    ik, times = HandIK(), []
    for arm, pos, yaw in H.top_down_targets():
        t0 = time.perf_counter()
        ik.solve_top_down(arm, pos, yaw)
        times.append(time.perf_counter() - t0)
    return times


def object_seconds(rounds: int = 3) -> float:
    """Mean seconds to generate one object instance (every category, warm caches)."""
    names = categories()
    for c in names:
        sample_instance(c, np.random.default_rng(99))
    t0 = time.perf_counter()
    for seed in range(rounds):
        for c in names:
            sample_instance(c, np.random.default_rng(seed + 100))
    return (time.perf_counter() - t0) / (rounds * len(names))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=30)
    parser.add_argument("--resolution", type=int, default=224)
    parser.add_argument("--env", default="S2G-SingleObject-v0")
    args = parser.parse_args()
    env = gym.make(args.env, resolution=args.resolution, speech=False)  # TTS: speech_bench.py
    env.reset(seed=10_000)  # warm-up: GL context, first compile
    resets, attempts, sim_times, objects = [], [], [], []
    for ep in range(args.episodes):
        t0 = time.perf_counter()
        _, info = env.reset(seed=ep)
        resets.append(time.perf_counter() - t0)
        objects.append(len(info["objects"]))
        t0 = time.perf_counter()
        _, _, _, _, info = env.step(oracle_action(info))
        attempts.append(time.perf_counter() - t0)
        sim_times.append(info["sim_time"])
    world = env.unwrapped.world
    steps = 2000
    t0 = time.perf_counter()
    mujoco.mj_step(world.model, world.data, nstep=steps)
    wall = time.perf_counter() - t0
    rtf = steps * world.model.opt.timestep / wall
    ms = lambda xs: 1000 * np.median(xs)  # noqa: E731
    print(
        f"env {args.env} at {args.resolution}x{args.resolution}, {args.episodes} episodes, "
        f"{np.mean(objects):.1f} objects on average"
    )
    print(
        f"reset to first observation: median {ms(resets):.1f} ms, p95 "
        f"{1000 * np.percentile(resets, 95):.1f} ms   (target <= 100 ms median)"
    )
    print(
        f"grasp attempt (plan + physics + next observation): median {ms(attempts):.1f} ms, "
        f"p95 {1000 * np.percentile(attempts, 95):.1f} ms, {np.median(sim_times):.2f} s simulated"
        f"   (target <= 500 ms median)"
    )
    print(
        f"physics: {steps / wall:.0f} steps/s = {rtf:.1f}x real time at "
        f"{world.model.opt.timestep * 1000:.0f} ms steps   (target >= 10x)"
    )
    ik = ik_times()
    print(
        f"top-down IK solve: median {ms(ik):.2f} ms, p90 {1000 * np.percentile(ik, 90):.2f} ms "
        f"over {len(ik)} targets   (was <= 10 ms median)"
    )
    print(f"object generation: {1000 * object_seconds():.2f} ms an instance   (was <= 5 ms)")
    env.close()


if __name__ == "__main__":
    main()
