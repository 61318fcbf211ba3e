"""The peer on Pendulum-v1, scored from this project's evaluation starts.

Trains sb3-contrib's TRPO or Stable-Baselines3's PPO with RL Zoo 2.9.2's Pendulum-v1
hyperparameters (hyperparams/trpo.yml, ppo.yml) for 100k env steps on one thread, then rolls
the deterministic policy out from the states the project's `evaluate` starts from (the
training seed's ten after the first rollout at or past 40k and 80k env steps and at the
end, and the 100 common ones at the end), so that the two libraries' returns compare on
equal starts. Prints one JSON line.

    pip install sb3-contrib gymnasium        # 2.9.2 / 1.4.0 when measured
    cargo run --release --example pendulum_optimum -- --starts > starts.txt
    python scripts/peer/sb3_pendulum.py trpo 0 starts.txt
"""
import json
import sys
import time

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3.common.env_util import make_vec_env


def model_for(algo, seed):
    if algo == "trpo":
        from sb3_contrib import TRPO

        env = make_vec_env("Pendulum-v1", n_envs=2, seed=seed)
        return TRPO("MlpPolicy", env, n_steps=1024, gamma=0.9, n_critic_updates=15,
                    use_sde=True, sde_sample_freq=4, seed=seed, device="cpu")
    if algo == "ppo":
        from stable_baselines3 import PPO

        env = make_vec_env("Pendulum-v1", n_envs=4, seed=seed)
        return PPO("MlpPolicy", env, n_steps=1024, gae_lambda=0.95, gamma=0.9, n_epochs=10,
                   ent_coef=0.0, learning_rate=1e-3, clip_range=0.2, use_sde=True,
                   sde_sample_freq=4, seed=seed, device="cpu")
    raise SystemExit(f"algo {algo!r}: expected trpo or ppo")


def episode_return(model, start):
    """The undiscounted 200-step return of the mean action from `start` (angle, speed)."""
    env = gym.make("Pendulum-v1")
    env.reset(seed=0)
    env.unwrapped.state = np.array(start)
    obs = env.unwrapped._get_obs()
    total = 0.0
    for _ in range(200):
        action, _ = model.predict(obs, deterministic=True)
        obs, reward, _, _, _ = env.step(action)
        total += reward
    return total


def main():
    if len(sys.argv) != 4:
        raise SystemExit(__doc__)
    algo, seed, starts_file = sys.argv[1], int(sys.argv[2]), sys.argv[3]
    starts = {}
    with open(starts_file) as f:
        for line in f:
            reset_seed, angle, speed = line.split()
            starts[int(reset_seed)] = (float(angle), float(speed))
    torch.set_num_threads(1)
    model = model_for(algo, seed)

    def own_starts():
        own = [episode_return(model, starts[1_000_000 + 1000 * seed + i]) for i in range(10)]
        return round(float(np.mean(own)), 1)

    cpu = wall = 0.0
    by_steps = {}
    # Learning in three calls continues one run (SB3 keeps its envs and counters when
    # reset_num_timesteps is False); the evaluations in between draw no training noise.
    for target in (40_000, 80_000, 100_000):
        started_cpu, started_wall = time.process_time(), time.time()
        model.learn(target - model.num_timesteps, reset_num_timesteps=False)
        cpu += time.process_time() - started_cpu
        wall += time.time() - started_wall
        by_steps[model.num_timesteps] = own_starts()
    common = [episode_return(model, starts[5_000_000 + i]) for i in range(100)]
    print(json.dumps({"algo": algo, "seed": seed, "train_cpu_s": round(cpu, 1),
                      "train_wall_s": round(wall, 1), "own_starts_by_steps": by_steps,
                      "common_100": round(float(np.mean(common)), 1)}))


if __name__ == "__main__":
    main()
