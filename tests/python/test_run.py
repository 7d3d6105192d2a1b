"""exozero.run / exozero.compare against the command line: the same metrics to the last bit (the
summary.json the program writes), the same series (its CSV, 9 significant digits), overrides as
--set, and the bad-argument messages of the CLI as ValueError."""
import math
import unittest

import numpy as np

import exozero
from common import SCENARIO1, SCENARIO2, cli_compare_out, cli_error, without_wall_time


def csv_columns(text):
    lines = text.strip().splitlines()
    header = [h.split(" ")[0] for h in lines[0].split(",")]
    rows = [line.split(",") for line in lines[1:]]
    return {h: [r[i] for r in rows] for i, h in enumerate(header)}


def same_json(a, b):
    """Exact equality of two summary entries (NaN-free JSON: null stays None)."""
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(same_json(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return isinstance(b, list) and len(a) == len(b) and all(same_json(x, y) for x, y in zip(a, b))
    if isinstance(a, float) and isinstance(b, float):
        return a == b or (math.isnan(a) and math.isnan(b))
    return a == b


class RunEqualsCli(unittest.TestCase):
    def check_series_against_csv(self, series, csv_text):
        cols = csv_columns(csv_text)
        self.assertEqual(set(cols) - set(series), set(), "every CSV column is in the series")
        for name, cells in cols.items():
            fmt = "{:.6f}" if name == "t" else "{:.9g}"
            ours = [fmt.format(v) for v in series[name]]
            self.assertEqual(ours, cells, name)

    def check_gains_vary(self, run):
        self.assertIn("PPO policy", run["metrics"]["gain_source"])
        series, fixed = run["series"], run["metrics"]["params"]
        for gain, share in (("k1", 0.05), ("k3", 0.01)):
            g = np.asarray(series["gain_" + gain + "_elbow_flexion"])
            self.assertEqual(len(g), len(series["t"]), gain)
            self.assertGreater(g.max() - g.min(), share * fixed[gain][3], gain)

    def test_one_controller_metrics_and_series_equal_the_cli(self):
        r = exozero.run(SCENARIO1, controller="itsmc", duration=0.4)
        summary, files = cli_compare_out(SCENARIO1, "--controllers", "itsmc", "--duration", "0.4")
        cli_metrics = summary["controllers"]["itsmc"]
        self.assertEqual(set(r["metrics"]), set(cli_metrics))
        self.assertTrue(same_json(without_wall_time(r["metrics"]), without_wall_time(cli_metrics)))
        self.assertGreater(r["metrics"]["ISE"], 0.0)
        self.check_series_against_csv(r["series"], files["itsmc.csv"])
        self.assertEqual(len(r["series"]["t"]), 401)
        self.assertIsInstance(r["series"]["exo_q_elbow_flexion"], np.ndarray)
        self.assertEqual(r["units"]["tau_int_true_elbow_flexion"], "N m")

    def test_compare_with_overrides_and_threads_equals_the_cli(self):
        ov = {"cuffs.forearm.stiffness": [4000, 4000, 4000], "seed": 7}
        res = exozero.compare(SCENARIO2, controllers=["smc", "aitsmc"], duration=0.3, overrides=ov, threads=2)
        self.assertEqual(list(res), ["smc", "aitsmc", "human_only"])
        summary, files = cli_compare_out(SCENARIO2, "--controllers", "smc,aitsmc", "--duration", "0.3",
                                         "--set", "cuffs.forearm.stiffness=[4000, 4000, 4000]", "--set", "seed=7")
        for name in ("smc", "aitsmc"):
            self.assertTrue(same_json(without_wall_time(res[name]["metrics"]),
                                      without_wall_time(summary["controllers"][name])), name)
            self.check_series_against_csv(res[name]["series"], files[name + ".csv"])
        self.assertTrue(same_json(res["human_only"]["metrics"], summary["human_only"]))
        self.check_series_against_csv(res["human_only"]["series"], files["human_only.csv"])
        # aitsmc ran its gain policy: the gains are recorded, one per control instant, and vary
        # over the run: K1 spans more than 5 % of the fixed K1* (measured 13 %), K3 more than 1 %
        # of K3* (measured 4.5 %).
        self.check_gains_vary(res["aitsmc"])
        # The override took effect: without it the numbers differ.
        plain = exozero.run(SCENARIO2, controller="smc", duration=0.3, overrides={"seed": 7})
        self.assertNotEqual(plain["metrics"]["ISE"], res["smc"]["metrics"]["ISE"])

    def test_default_controller_is_the_scenarios_first(self):
        r = exozero.run(SCENARIO1, duration=0.05)
        first = exozero.compare(SCENARIO1, duration=0.05)
        name = list(first)[0]
        self.assertEqual(without_wall_time(r["metrics"]), without_wall_time(first[name]["metrics"]))


class BadArgumentsRaiseTheCliMessage(unittest.TestCase):
    """Option errors: the CLI's text with the option named as the keyword; scenario, override
    and file errors: the CLI's line exactly."""

    def assert_same(self, call, cli_args, option=None):
        expected = cli_error(*cli_args)
        if option:
            self.assertTrue(expected.startswith("--" + option + ":"), expected)
            expected = expected[2:]
        with self.assertRaises(ValueError) as cm:
            call()
        self.assertEqual(str(cm.exception), expected)
        self.assertNotIn("\n", str(cm.exception))

    def test_duration(self):
        self.assert_same(lambda: exozero.run(SCENARIO1, controller="smc", duration=-1),
                         ["run", SCENARIO1, "--controller", "smc", "--duration", "-1"], "duration")
        self.assert_same(lambda: exozero.run(SCENARIO1, controller="smc", duration="x"),
                         ["run", SCENARIO1, "--controller", "smc", "--duration", "x"], "duration")
        self.assert_same(lambda: exozero.run(SCENARIO1, controller="smc", duration=4000),
                         ["run", SCENARIO1, "--controller", "smc", "--duration", "4000"], "duration")

    def test_controllers(self):
        self.assert_same(lambda: exozero.run(SCENARIO1, controller="pid"),
                         ["run", SCENARIO1, "--controller", "pid"], "controller")
        self.assert_same(lambda: exozero.run(SCENARIO1, controller="smc,itsmc"),
                         ["run", SCENARIO1, "--controller", "smc,itsmc"], "controller")
        self.assert_same(lambda: exozero.compare(SCENARIO1, controllers=["smc", "pid"]),
                         ["compare", SCENARIO1, "--controllers", "smc,pid"], "controllers")

    def test_threads(self):
        self.assert_same(lambda: exozero.compare(SCENARIO1, controllers=["smc"], threads=0),
                         ["compare", SCENARIO1, "--controllers", "smc", "--threads", "0"], "threads")
        self.assert_same(lambda: exozero.compare(SCENARIO1, controllers=["smc"], threads=65, duration=0.01),
                         ["compare", SCENARIO1, "--controllers", "smc", "--threads", "65", "--duration", "0.01"])

    def test_overrides_and_files(self):
        self.assert_same(lambda: exozero.run(SCENARIO1, controller="smc", overrides={"duration": -1}),
                         ["run", SCENARIO1, "--controller", "smc", "--set", "duration=-1"])
        self.assert_same(lambda: exozero.run(SCENARIO1, controller="smc", overrides={"cuffs.forearm.stiffness": "abc"}),
                         ["run", SCENARIO1, "--controller", "smc", "--set", "cuffs.forearm.stiffness=abc"])
        self.assert_same(lambda: exozero.run(SCENARIO1, controller="smc", overrides={"no_such_key": 1}),
                         ["run", SCENARIO1, "--controller", "smc", "--set", "no_such_key=1"])
        self.assert_same(lambda: exozero.run("nosuch.yaml", controller="smc"),
                         ["run", "nosuch.yaml", "--controller", "smc"])


if __name__ == "__main__":
    unittest.main()
