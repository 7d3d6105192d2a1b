"""HDF5 series (output.format hdf5|both, sweep --keep-series) read independently by h5py and by
exozero.load_run: every dataset equals exozero.run's series to the last bit, with the CSV's units
as attributes; the root attributes are summary.json and the resolved scenario; load_run returns
exozero.run's dict (bar the wall time), from series.h5 exactly and from a CSV to its 9 digits; a
sweep's kept runs are readable per subject; bad directories give one-line errors."""
import json
import os
import shutil
import tempfile
import unittest

import numpy as np

import exozero
from common import SCENARIO1, SCENARIO2, SOURCE, cli, without_wall_time

try:
    import h5py
except ImportError:  # python3-h5py comes from scripts/setup.sh
    h5py = None

ELBOW = os.path.join(SOURCE, "scenarios", "elbow_sinusoid_1hz.yaml")


def csv_units(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
    return {h.split(" [")[0]: h.split(" [")[1][:-1] for h in header}


class Hdf5Series(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="exozero_pyseries_")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def write(self, scenario, name, *args):
        out = os.path.join(self.tmp, name)
        cli("compare", scenario, *args, "--out", out, "--no-plots")
        return out

    @unittest.skipIf(h5py is None, "h5py (python3-h5py) not installed")
    def test_h5py_reads_what_exozero_run_computes(self):
        # Two scenarios, two controllers each (aitsmc with its gains), both formats at once.
        for scenario, controllers in ((SCENARIO1, ["aitsmc", "smc"]), (SCENARIO2, ["itsmc", "passivity"])):
            out = self.write(scenario, os.path.basename(scenario) + "_both", "--controllers", ",".join(controllers),
                             "--duration", "0.8", "--output-format", "both")
            runs = exozero.compare(scenario, controllers, duration=0.8)
            with open(os.path.join(out, "summary.json")) as f:
                summary = json.load(f)
            with h5py.File(os.path.join(out, "series.h5"), "r") as f:
                self.assertEqual(f.attrs["format"], "exozero-series 1")
                self.assertEqual(json.loads(f.attrs["summary"]), summary)
                self.assertEqual(json.loads(f.attrs["scenario"]), summary["scenario"])
                self.assertEqual(sorted(f.keys()), sorted(controllers + ["human_only"]))
                for name in controllers + ["human_only"]:
                    group = f[name]
                    series = runs[name]["series"]
                    self.assertEqual(sorted(group.keys()), sorted(series.keys()), name)
                    units = csv_units(os.path.join(out, name + ".csv"))
                    for column, values in series.items():
                        data = group[column][:]
                        self.assertEqual(data.dtype, np.float64)
                        self.assertTrue(np.array_equal(data.view(np.uint64), values.view(np.uint64)), (name, column))
                        self.assertEqual(group[column].attrs["unit"], runs[name]["units"][column], column)
                        if column in units:
                            self.assertEqual(group[column].attrs["unit"], units[column], column)
                        self.assertIsNotNone(group[column].compression)
                    self.assertEqual(group.attrs["rows"], len(series["t"]))

    @unittest.skipIf(h5py is None, "h5py (python3-h5py) not installed")
    def test_h5py_reads_every_compression_level(self):
        fresh = exozero.run(ELBOW, "itsmc", duration=0.5)["series"]
        for level in (0, 1, 9):
            out = self.write(ELBOW, f"level{level}", "--controllers", "itsmc", "--duration", "0.5",
                             "--output-format", "hdf5", "--set", f"output.compression={level}")
            with h5py.File(os.path.join(out, "series.h5"), "r") as f:
                d = f["itsmc/tau_int_true_elbow_flexion"]
                self.assertEqual(d.compression, None if level == 0 else "gzip")
                if level:
                    self.assertEqual(d.compression_opts, level)
                    self.assertTrue(d.shuffle)
                for column, values in fresh.items():
                    self.assertTrue(np.array_equal(f["itsmc"][column][:], values), (level, column))

    def test_load_run_returns_what_run_returns(self):
        out = self.write(SCENARIO1, "hdf5_only", "--controllers", "itsmc,aitsmc", "--duration", "0.6",
                         "--output-format", "hdf5")
        self.assertFalse(os.path.exists(os.path.join(out, "itsmc.csv")))
        for controller in ("itsmc", "aitsmc", "human_only"):
            loaded = exozero.load_run(out, controller)
            fresh = exozero.compare(SCENARIO1, ["itsmc", "aitsmc"], duration=0.6)[controller]
            self.assertEqual(list(loaded["series"]), list(fresh["series"]))
            for k, v in fresh["series"].items():
                self.assertTrue(np.array_equal(loaded["series"][k], v), (controller, k))
            self.assertEqual(loaded["units"], fresh["units"])
            self.assertEqual(without_wall_time(loaded["metrics"]), without_wall_time(fresh["metrics"]))
        self.assertEqual(list(exozero.load_run(out)["series"]), list(exozero.load_run(out, "itsmc")["series"]))

    def test_load_run_reads_a_csv_directory_to_its_digits(self):
        out = self.write(ELBOW, "csv_only", "--controllers", "gravity", "--duration", "0.5")
        loaded = exozero.load_run(out)
        fresh = exozero.run(ELBOW, "gravity", duration=0.5)
        for k, v in loaded["series"].items():
            np.testing.assert_allclose(v, fresh["series"][k], rtol=1e-8, atol=1e-6 if k == "t" else 1e-300, err_msg=k)
        self.assertEqual(without_wall_time(loaded["metrics"]), without_wall_time(fresh["metrics"]))

    def test_a_sweeps_kept_series_load_per_subject(self):
        out = os.path.join(self.tmp, "sweep")
        cli("sweep", SCENARIO1, "--subjects", "2", "--controllers", "itsmc", "--duration", "0.4", "--out", out,
            "--keep-series", "--output-period", "0.01")
        with open(os.path.join(out, "summary.json")) as f:
            summary = json.load(f)
        groups = [job["series_group"] for job in summary["jobs"]]
        self.assertEqual(len(set(groups)), 2)
        for job, group in zip(summary["jobs"], groups):
            r = exozero.load_run(out, "itsmc", group=group)
            self.assertEqual(r["metrics"], job["controllers"]["itsmc"])
            self.assertEqual(len(r["series"]["t"]), 41)  # 0.4 s at 100 Hz, both ends
            np.testing.assert_allclose(np.diff(r["series"]["t"]), 0.01, atol=1e-12)
            self.assertIn("human_q_elbow_flexion", exozero.load_run(out, "human_only", group=group)["series"])

    def test_bad_directories_say_what_is_missing(self):
        with self.assertRaisesRegex(ValueError, "no summary.json"):
            exozero.load_run(self.tmp)
        out = self.write(ELBOW, "for_errors", "--controllers", "none", "--duration", "0.2", "--output-format", "hdf5")
        with self.assertRaisesRegex(ValueError, r"no series of run 'smc' in .*series.h5"):
            exozero.load_run(out, "smc")
        with open(os.path.join(out, "series.h5"), "w") as f:
            f.write("not hdf5")
        with self.assertRaisesRegex(ValueError, r"series.h5: not an HDF5 file"):
            exozero.load_run(out, "none")


if __name__ == "__main__":
    unittest.main()
