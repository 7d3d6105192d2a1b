"""The gain and torque environments: spaces, determinism, equality with the C++ run of the same
episode (the episode's scenario run by exozero.run, itself equal to the CLI: test_run.py), the
vectorised environment against single ones, and bad arguments."""
import json
import os
import tempfile
import unittest

import numpy as np

import exozero
from common import SCENARIO1, SCENARIO2, cli


def rollout(env, actions, **reset):
    obs, info = env.reset(**reset)
    out = [obs]
    rewards, infos = [], []
    for a in actions:
        obs, r, term, trunc, inf = env.step(a)
        out.append(obs)
        rewards.append(r)
        infos.append(inf)
        if term or trunc:
            break
    return np.array(out), np.array(rewards), infos, info


def save_scenario(doc, **changes):
    doc = dict(doc)
    doc.update(changes)
    fd, path = tempfile.mkstemp(suffix=".yaml", prefix="exozero_episode_")
    with os.fdopen(fd, "w") as f:
        json.dump(doc, f)  # JSON is YAML
    return path


class Spaces(unittest.TestCase):
    def test_gain_spaces(self):
        env = exozero.make("gain", scenario=SCENARIO1, episode_duration=0.1)
        self.assertEqual(env.observation_space.shape, (20,))
        self.assertEqual(env.action_space.shape, (3,))
        self.assertEqual(env.observation_space.dtype, np.float64)
        self.assertEqual(env.action_space.dtype, np.float64)
        self.assertTrue(np.all(np.isfinite(env.action_space.low)) and np.all(np.isfinite(env.action_space.high)))  # test_gym_api.py
        a = env.action_space.sample()
        self.assertTrue(env.action_space.contains(a))
        self.assertFalse(env.action_space.contains(np.zeros(4)))
        obs, _ = env.reset(seed=3)
        self.assertTrue(env.observation_space.contains(obs))
        per_joint = exozero.make("gain", scenario=SCENARIO1, layout="per_joint", episode_duration=0.1)
        self.assertEqual(per_joint.action_space.shape, (15,))

    def test_torque_spaces_are_the_torque_limits(self):
        env = exozero.make("torque", scenario=SCENARIO1)
        self.assertEqual(env.observation_space.shape, (15,))
        self.assertEqual(env.action_space.shape, (5,))
        # Independent: the torque limits `exozero info --json` prints for the anatomical exo.
        info = json.loads(cli("info", "--json")[1])
        limits = [j["torque_limit"] for j in info["exo_presets"]["anatomical"]["joints"]]
        self.assertEqual(len(limits), 5)
        np.testing.assert_array_equal(env.action_space.high, np.array(limits))
        np.testing.assert_array_equal(env.action_space.low, -np.array(limits))
        for _ in range(20):
            self.assertTrue(env.action_space.contains(env.action_space.sample()))
        self.assertFalse(env.action_space.contains(env.action_space.high * 1.01))


class GainEnvironment(unittest.TestCase):
    def test_deterministic_for_a_seed(self):
        kw = dict(scenario=[SCENARIO1, SCENARIO2], episode_duration=0.15)
        acts = np.random.default_rng(0).normal(size=(15, 3))
        a = rollout(exozero.make("gain", **kw), acts, seed=11)
        b = rollout(exozero.make("gain", **kw), acts, seed=11)
        c = rollout(exozero.make("gain", **kw), acts, seed=12)
        np.testing.assert_array_equal(a[0], b[0])
        np.testing.assert_array_equal(a[1], b[1])
        self.assertEqual(a[3]["episode_seed"], b[3]["episode_seed"])
        self.assertNotEqual(a[3]["episode_seed"], c[3]["episode_seed"])
        self.assertFalse(np.array_equal(a[0][0], c[0][0]))
        self.assertTrue(a[2][-1]["episode"])  # the episode's summary at its end
        self.assertEqual(len(a[1]), 15)  # 0.15 s / 10 ms policy period

    def test_action_zero_is_the_fixed_gain_controller_and_matches_the_cpp_run(self):
        env = exozero.make("gain", scenario=SCENARIO1, episode_duration=0.2, randomize=False)
        steps = 20
        obs, rewards, infos, info = rollout(env, np.zeros((steps, 3)), options={"episode_seed": 42})
        self.assertEqual(len(rewards), steps)
        self.assertTrue(infos[-1]["episode"] and not infos[-1]["episode"]["failed"])
        # The episode's scenario (a sampled subject, its sensor seed) run by the C++ run path with
        # aitsmc on its fixed gains.
        doc = env.episode_scenario()
        ctrl = [c for c in doc["controllers"] if c["name"] == "aitsmc"][0]
        ctrl = dict(ctrl, policy="fixed")
        path = save_scenario(doc, controllers=[ctrl])
        try:
            r = exozero.run(path, controller="aitsmc", duration=0.2)
        finally:
            os.remove(path)
        params = r["metrics"]["params"]
        # action 0 -> the centre of the sigmoid bounds = the fixed gains' means over the joints
        # (the shared layout keeps their per-joint profile); numpy's pairwise mean may differ by an ulp
        np.testing.assert_allclose(infos[0]["gains"], [np.mean(params["k1"]), np.mean(params["k2"]),
                                                        np.mean(params["k3"])], rtol=1e-15, atol=0)
        s = r["series"]
        joints = ["shoulder_flexion", "shoulder_abduction", "shoulder_rotation", "elbow_flexion", "pronation"]
        names = [n for n in s if n.startswith("tau_int_measured_")]
        self.assertEqual(len(names), 5)
        tau_meas = np.stack([s["tau_int_measured_" + n.split("tau_int_measured_")[1]] for n in names], axis=1)
        tau_true = np.stack([s[n.replace("measured", "true")] for n in names], axis=1)
        u = np.stack([s[n.replace("tau_int_measured", "u_command")] for n in names], axis=1)
        # The observation frame's E is the measured interaction torque at t = 10 ms k (bit for bit).
        # (within rounding: the action range's centre gives the fixed gains back within an ulp)
        np.testing.assert_allclose(obs[:, 0:5], tau_meas[0:10 * steps + 1:10], rtol=1e-9, atol=1e-12)
        # The reward recomputed from the C++ run's series (TrainingEnv's definition, default weights:
        # w_CE = w_ch = 1e-3, w_F = w_N = 0.02 m^2 on the cuff forces and the null-space cuff load).
        dt, T = 1e-3, 0.2
        cuff_sq = sum(s[n][:-1] ** 2 for n in s if n.startswith("cuff_") and n[-3:] in ("_fx", "_fy", "_fz"))
        null_sq = s["cuff_null_space_force"][:-1] ** 2
        cost = ((tau_true[:-1] ** 2).sum(1) + 0.02 * cuff_sq + 0.02 * null_sq) * dt + 1e-3 * (u[:-1] ** 2).sum(1) * dt
        chatter = np.concatenate([[0.0], np.abs(np.diff(u[:-1], axis=0)).sum(1)])
        cost = cost + 1e-3 * chatter / T
        expected = -cost.reshape(steps, 10).sum(1)
        np.testing.assert_allclose(rewards, expected, rtol=1e-9, atol=0)
        del joints

    def test_reset_seed_is_the_training_workers_first_episode(self):
        # PPO worker 0 of a training with seed S draws its first episode seed from makeRng(S, 1000).
        env = exozero.make("gain", scenario=SCENARIO1, episode_duration=0.05)
        _, info = env.reset(seed=5)
        _, info2 = env.reset(options={"episode_seed": info["episode_seed"]})
        self.assertEqual(info["episode_seed"], info2["episode_seed"])
        _, info3 = env.reset()  # the stream goes on
        self.assertNotEqual(info3["episode_seed"], info["episode_seed"])


class TorqueEnvironment(unittest.TestCase):
    def test_zero_torque_is_the_unpowered_exo_of_the_cpp_run(self):
        env = exozero.make("torque", scenario=SCENARIO1, episode_duration=0.1)
        obs, rewards, infos, info = rollout(env, np.zeros((10, 5)), options={"episode_seed": 9})
        self.assertEqual(len(rewards), 10)
        self.assertTrue(infos[-1]["episode"])
        r = exozero.run(SCENARIO1, controller="none", duration=0.1, overrides={"seed": 9})
        s = r["series"]
        names = [n for n in s if n.startswith("tau_int_measured_")]
        tau = np.stack([s[n] for n in names], axis=1)
        np.testing.assert_array_equal(obs[:, 10:15], tau[0::10])
        self.assertEqual(float(np.abs(np.stack([s[n.replace('tau_int_measured', 'u_command')] for n in names])).max()), 0.0)

    def test_torque_moves_the_exo_and_the_safety_layer_clips(self):
        env = exozero.make("torque", scenario=SCENARIO1, episode_duration=0.1)
        zero = rollout(env, np.zeros((10, 5)), options={"episode_seed": 1})[0]
        push = np.zeros((10, 5))
        push[:, 3] = 3.0  # elbow flexion +3 N m
        pushed = rollout(env, push, options={"episode_seed": 1})[0]
        self.assertGreater(pushed[-1, 8] - zero[-1, 8], 0.0)  # q' of the elbow (obs 5..9 = q')
        big = np.zeros((10, 5))
        big[:, 3] = 1e4  # far above the 25 N m limit: the same as the limit itself
        limited = np.zeros((10, 5))
        limited[:, 3] = env.action_space.high[3]
        np.testing.assert_array_equal(rollout(env, big, options={"episode_seed": 1})[0],
                                      rollout(env, limited, options={"episode_seed": 1})[0])


class Vectorised(unittest.TestCase):
    def test_vec_equals_single_envs_and_does_not_depend_on_threads(self):
        kw = dict(scenario=[SCENARIO1, SCENARIO2], episode_duration=0.05)
        n, steps = 3, 7  # 5 steps per episode: auto-reset happens
        acts = np.random.default_rng(1).normal(size=(steps, n, 3))
        runs = []
        for threads in (1, 2):
            v = exozero.make_vec("gain", n, threads=threads, **kw)
            obs, info = v.reset(seed=21)
            trace = [obs]
            rew, finals, seeds = [], [], [info["episode_seed"]]
            for k in range(steps):
                obs, r, term, trunc, inf = v.step(acts[k])
                trace.append(obs)
                rew.append(r)
                if inf:
                    finals.append((k, inf["_final_observation"].copy(), inf["final_observation"].copy()))
            runs.append((np.array(trace), np.array(rew), finals, seeds))
        np.testing.assert_array_equal(runs[0][0], runs[1][0])
        np.testing.assert_array_equal(runs[0][1], runs[1][1])
        trace, rew, finals, seeds = runs[0]
        self.assertEqual(len(finals), 1)
        k_end, mask, final_obs = finals[0]
        self.assertEqual(k_end, 4)
        self.assertTrue(mask.all())
        # Environment 0 is a single env reset with the same seed; every i replays its episode seed.
        single = exozero.make("gain", **kw)
        for i in range(n):
            reset = {"seed": 21} if i == 0 else {"options": {"episode_seed": int(seeds[0][i])}}
            o, r, infos, _ = rollout(single, acts[:, i], **reset)
            np.testing.assert_array_equal(o[:5], trace[:5, i])
            np.testing.assert_array_equal(o[5], final_obs[i])
            np.testing.assert_array_equal(r[:5], rew[:5, i])
        # After the auto-reset, environment 0 runs the next episode of its stream.
        single.reset(seed=21)
        o2, _ = single.reset()
        np.testing.assert_array_equal(o2, trace[5, 0])

    def test_vec_spaces_and_bad_actions(self):
        v = exozero.make_vec("torque", 2, scenario=SCENARIO1, episode_duration=0.05)
        self.assertEqual(v.observation_space.shape, (2, 15))
        self.assertEqual(v.action_space.shape, (2, 5))
        self.assertEqual(v.single_action_space.shape, (5,))
        v.reset(seed=0)
        with self.assertRaises(ValueError) as cm:
            v.step(np.zeros((3, 5)))
        self.assertEqual(str(cm.exception), "actions: expected shape (2, 5), got shape (3, 5)")


class BadArguments(unittest.TestCase):
    def test_messages_name_the_key(self):
        cases = [
            (lambda: exozero.make("speed", scenario=SCENARIO1),
             "kind: unknown environment 'speed'; expected one of: gain, torque"),
            (lambda: exozero.make("gain", scenario=SCENARIO1, foo=1),
             "make: unknown option 'foo' for the gain environment; expected one of: config, overrides, "
             "episode_duration, layout, randomize, population_seed, subject_pool, ce_weight, chattering_weight, "
             "failure_penalty"),
            (lambda: exozero.make("gain", scenario=SCENARIO1, episode_duration=0),
             "episode_duration: expected a number in [0.05, 60] s, got 0"),
            (lambda: exozero.make("gain", scenario=SCENARIO1, layout="diagonal"),
             "layout: expected shared or per_joint, got 'diagonal'"),
            (lambda: exozero.make("torque", scenario=SCENARIO1, period=0.0015),
             "period: expected a whole multiple of the control period 0.001 s, got 0.0015 s"),
            (lambda: exozero.make("gain", scenario=SCENARIO1, overrides={"duration": -1}),
             "--set duration=-1: key 'duration': expected a number in [0.001, 3600] s, got -1"),
            (lambda: exozero.make_vec("gain", 0, scenario=SCENARIO1), "n: expected a whole number >= 1, got 0"),
            (lambda: exozero.make("gain", scenario=SCENARIO1).reset(seed=-1),
             "seed: expected a whole number in [0, 2^64), got -1"),
            (lambda: exozero.make("gain", scenario=SCENARIO1).step(np.zeros(3)),
             "step() before reset() (or after the episode ended): call reset()"),
        ]
        for call, message in cases:
            with self.assertRaises(ValueError) as cm:
                call()
            self.assertEqual(str(cm.exception), message)
        env = exozero.make("gain", scenario=SCENARIO1, episode_duration=0.05)
        env.reset(seed=0)
        with self.assertRaises(ValueError) as cm:
            env.step(np.array([0.0, np.nan, 0.0]))
        self.assertEqual(str(cm.exception), "action: entry 1 is nan, expected a finite number")
        with self.assertRaises(ValueError) as cm:
            env.step(np.zeros(4))
        self.assertEqual(str(cm.exception), "action: expected shape (3,), got shape (4,)")


if __name__ == "__main__":
    unittest.main()
