"""The checks of Gymnasium's check_env, written out (gymnasium is not a Debian 12 package), for
both environments and the vectorised one: spaces and dtypes, spec / np_random / unwrapped, seeding,
the types reset and step return, and the end of an episode. Plus the gain environment's finite
action box and what its corners map to."""
import math
import unittest

import numpy as np

import exozero
from common import SOURCE

import os

CONFIG = os.path.join(SOURCE, "policies", "ablation_our_reward.train.yaml")
SCENARIO = os.path.join(SOURCE, "scenarios", "paper_scenario1.yaml")


def make(kind, **kw):
    if kind == "gain":
        return exozero.make("gain", config=CONFIG, episode_duration=0.3, **kw)
    return exozero.make("torque", scenario=SCENARIO, period=0.01, episode_duration=0.3, **kw)


class CheckEnv(unittest.TestCase):
    def check_space(self, space, finite):
        self.assertTrue(hasattr(space, "shape") and hasattr(space, "dtype"))
        self.assertEqual(space.dtype, np.float64)
        self.assertEqual(space.low.shape, space.shape)
        self.assertEqual(space.high.shape, space.shape)
        self.assertTrue(np.all(space.low < space.high))
        if finite:
            self.assertTrue(np.all(np.isfinite(space.low)) and np.all(np.isfinite(space.high)),
                            f"unbounded action space {space}")
        space.seed(3)
        a = [space.sample() for _ in range(5)]
        space.seed(3)
        b = [space.sample() for _ in range(5)]
        for x, y in zip(a, b):
            np.testing.assert_array_equal(x, y)
            self.assertTrue(space.contains(x))
            self.assertEqual(x.dtype, space.dtype)

    def check_obs(self, env, obs):
        self.assertIsInstance(obs, np.ndarray)
        self.assertEqual(obs.dtype, env.observation_space.dtype)
        self.assertEqual(obs.shape, env.observation_space.shape)
        self.assertTrue(env.observation_space.contains(obs))
        self.assertTrue(np.all(np.isfinite(obs)))

    def check_env(self, kind):
        env = make(kind)
        # spec, np_random, unwrapped (gymnasium.Env's attributes)
        self.assertIsNotNone(env.spec)
        self.assertEqual(env.spec.id, f"exozero/{kind}-v0")
        self.assertEqual(env.spec.kwargs["kind"], kind)
        self.assertIs(env.unwrapped, env)
        self.assertIsInstance(env.np_random, np.random.Generator)
        self.check_space(env.observation_space, finite=False)
        self.check_space(env.action_space, finite=True)

        # reset: (obs, info), deterministic for a seed, np_random reseeded by it
        obs1, info1 = env.reset(seed=11)
        draw1 = env.np_random.random(4)
        self.check_obs(env, obs1)
        self.assertIsInstance(info1, dict)
        obs2, info2 = env.reset(seed=11)
        draw2 = env.np_random.random(4)
        np.testing.assert_array_equal(obs1, obs2)
        np.testing.assert_array_equal(draw1, draw2)
        self.assertEqual(info1, info2)
        obs3, _ = env.reset(seed=12)
        self.assertFalse(np.array_equal(env.np_random.random(4), draw1))
        self.assertFalse(np.array_equal(obs3, obs1), "a different seed gave the same first observation")

        # step: (obs, float reward, bool terminated, bool truncated, dict), the same for the same seed
        def rollout(seed, action=None):
            env.reset(seed=seed)
            env.action_space.seed(seed)
            out, steps = [], 0
            while True:
                a = env.action_space.sample() if action is None else action
                obs, reward, terminated, truncated, info = env.step(a)
                self.check_obs(env, obs)
                self.assertIsInstance(reward, float)
                self.assertTrue(math.isfinite(reward))
                self.assertIsInstance(terminated, bool)
                self.assertIsInstance(truncated, bool)
                self.assertIsInstance(info, dict)
                out.append((obs.copy(), reward))
                steps += 1
                if terminated or truncated:
                    # The end of an episode: its summary, then a reset starts the next one.
                    self.assertIn("episode", info)
                    self.assertEqual(info["episode"]["length"], steps)
                    if terminated:  # a protective stop or divergence, never the clock
                        self.assertTrue(info["episode"]["failed"], info["episode"])
                    else:  # truncated at the end of the 0.3 s episode of 10 ms steps
                        self.assertEqual(steps, 30)
                        self.assertFalse(info["episode"]["failed"], info["episode"])
                    return out, terminated, truncated
                self.assertNotIn("episode", info)
                self.assertLess(steps, 1000, "the episode never ended")

        a, _, _ = rollout(5)
        b, _, _ = rollout(5)
        self.assertEqual(len(a), len(b))
        for (oa, ra), (ob, rb) in zip(a, b):
            np.testing.assert_array_equal(oa, ob)
            self.assertEqual(ra, rb)
        # The centre of the action box (the fixed gains; zero torque) runs the episode to its end.
        _, term, trunc = rollout(6, np.zeros(env.action_space.shape))
        self.assertTrue(trunc and not term)
        obs, _ = env.reset()
        self.check_obs(env, obs)
        env.close()

    def test_gain_environment(self):
        self.check_env("gain")

    def test_torque_environment(self):
        self.check_env("torque")

    def test_gain_action_box_maps_onto_the_sigmoid_ranges(self):
        env = make("gain")
        b = math.log(999.0)
        np.testing.assert_array_equal(env.action_space.low, -b)
        np.testing.assert_array_equal(env.action_space.high, b)
        lo, hi = (np.asarray(x) for x in env.action_map_bounds)
        for corner, frac in ((env.action_space.low, 0.001), (env.action_space.high, 0.999),
                             (np.zeros(env.action_space.shape), 0.5)):
            env.reset(seed=1)
            _, _, _, _, info = env.step(corner)
            gains = np.asarray(info["gains"])
            # The shared layout reports the mean joint's [K1, K2, K3]: its bounds are lo/hi's.
            want = lo + frac * (hi - lo) if lo.shape == gains.shape else None
            if want is not None:
                np.testing.assert_allclose(gains, want, rtol=1e-9, atol=1e-12)
            else:
                self.assertTrue(np.all(gains > 0))

    def test_vectorised_environment(self):
        venv = exozero.make_vec("gain", 2, config=CONFIG, episode_duration=0.3, threads=1)
        self.assertEqual(venv.spec.id, "exozero/gain-vec-v0")
        self.assertIs(venv.unwrapped, venv)
        self.check_space(venv.single_action_space, finite=True)
        obs, info = venv.reset(seed=2)
        first = venv.np_random.random(3)
        self.assertEqual(obs.shape, venv.observation_space.shape)
        self.assertEqual(obs.dtype, np.float64)
        obs, rewards, terminated, truncated, infos = venv.step(np.zeros((2, venv.single_action_space.shape[0])))
        self.assertEqual(rewards.dtype, np.float64)
        self.assertEqual(terminated.dtype, np.bool_)
        self.assertEqual(truncated.dtype, np.bool_)
        venv.reset(seed=2)
        np.testing.assert_array_equal(venv.np_random.random(3), first)


if __name__ == "__main__":
    unittest.main()
