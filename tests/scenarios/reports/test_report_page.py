"""report.html in a real browser. Headless Chromium (Debian's chromium) opens the page of a short
run and of a sweep with "#selftest": the page checks itself in the browser and writes the result
into <pre id="selftest">, which --dump-dom prints. This test then asserts: no console errors, the
3D canvas renders and differs between two animation times, every cuff-force arrow is drawn (with
its length |f| / (N per cm)) when its force is non-zero and its pixels vanish when the forces are
switched off, and every plot draws its curves. A screenshot of each page is kept as an artifact.
Also: the page loads nothing from the network, and `exozero view` rebuilds it and refuses bad
directories with one line."""
import json
import os
import pathlib
import re
import shutil
import subprocess
import tempfile
import unittest

SOURCE = pathlib.Path(os.environ.get("EXOZERO_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[3]))
CLI = os.environ.get("EXOZERO_CLI", str(SOURCE / "build" / "app" / "exozero"))
ARTIFACTS = pathlib.Path(os.environ.get("EXOZERO_ARTIFACTS", tempfile.gettempdir()))
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--enable-unsafe-swiftshader", "--use-angle=swiftshader", "--hide-scrollbars",
         "--enable-logging=stderr", "--v=0"]


def chromium():
    for name in ("chromium", "chromium-browser"):
        path = shutil.which(name)
        if path:
            return path
    raise AssertionError("chromium is not installed (bash scripts/setup.sh --test installs Debian's chromium)")


def exozero(*args):
    r = subprocess.run([CLI, *args], capture_output=True, text=True, timeout=600)
    if r.returncode != 0:
        raise AssertionError(f"exozero {' '.join(args)} failed ({r.returncode}): {r.stderr}")
    return r


def browse(page, *extra, fragment=""):
    """Runs headless Chromium on `page` with a fresh profile; returns (stdout, stderr)."""
    with tempfile.TemporaryDirectory() as profile:
        cmd = [chromium(), *FLAGS, f"--user-data-dir={profile}", *extra, page.as_uri() + fragment]
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    if r.returncode != 0:
        raise AssertionError(f"chromium failed ({r.returncode}): {r.stderr[-2000:]}")
    return r.stdout, r.stderr


def self_test(page):
    dom, log = browse(page, "--virtual-time-budget=15000", "--window-size=1280,900", "--dump-dom", fragment="#selftest")
    m = re.search(r'<pre id="selftest">(.*?)</pre>', dom, re.S)
    if not m:
        raise AssertionError(f"the page wrote no self-test result; chromium's log:\n{log[-3000:]}")
    text = m.group(1).replace("&lt;", "<").replace("&gt;", ">").replace("&quot;", '"').replace("&amp;", "&")
    return json.loads(text), log


def console_errors(log):
    """Console messages of the page that report an error (chromium logs them as CONSOLE lines)."""
    return [line for line in log.splitlines() if "CONSOLE" in line and re.search(r"error|uncaught", line, re.I)]


def page_data(page):
    html = page.read_text(encoding="utf-8")
    m = re.search(r'<script id="exozero-data" type="application/json">(.*?)</script>', html, re.S)
    return json.loads(m.group(1).replace("<\\/", "</"))


def screenshot(page, name):
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    out = ARTIFACTS / name
    if out.exists():
        out.unlink()
    browse(page, "--virtual-time-budget=8000", "--window-size=1280,1400", f"--screenshot={out}")
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20000, f"{out}: not a PNG of a drawn page"
    return out


class ReportPage(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        root = pathlib.Path(cls.tmp.name)
        cls.run_dir, cls.sweep_dir, cls.eval_dir = root / "run", root / "sweep", root / "evaluate"
        exozero("compare", str(SOURCE / "scenarios" / "paper_scenario1.yaml"), "--controllers", "none,itsmc",
                "--duration", "0.6", "--threads", "2", "--no-plots", "--out", str(cls.run_dir))
        exozero("sweep", str(SOURCE / "scenarios" / "elbow_sinusoid_0p5hz.yaml"), "--subjects", "2",
                "--controllers", "none,itsmc", "--duration", "0.3", "--threads", "2", "--out", str(cls.sweep_dir))
        exozero("evaluate", "--scenarios", str(SOURCE / "scenarios" / "paper_scenario1.yaml"), "--subjects", "2",
                "--no-presets", "--controllers", "itsmc,aitsmc", "--duration", "0.3", "--threads", "2",
                "--out", str(cls.eval_dir))

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_run_page_renders_the_motion_the_arrows_and_the_plots(self):
        page = self.run_dir / "report.html"
        result, log = self_test(page)
        self.assertEqual(result["errors"], [])
        self.assertEqual(console_errors(log), [])
        data = page_data(page)
        panels = sum(len(f["panels"]) for f in data["figures"])
        self.assertEqual(result["plots"], panels)
        self.assertGreaterEqual(panels, 15)  # E, joint angles and torques per joint, |f| per cuff
        self.assertEqual(result["plots_drawn"], panels, result["series_pixels"])
        v = result["viewer"]
        w, h = v["canvas"]
        self.assertGreater(v["non_background_pixels"], 0.02 * w * h, "the 3D canvas is (nearly) empty")
        self.assertGreater(v["pixels_differing_between_times"], 50, "the motion does not move")
        self.assertGreater(v["max_force"], 0.01)
        shown = [a for a in v["arrows"] if a["force"] > 0]
        self.assertTrue(shown)
        for a in v["arrows"]:
            self.assertAlmostEqual(a["length"], 0.01 * a["force"] / v["newtons_per_cm"], places=9)
            self.assertEqual(a["visible"], a["length"] > 1e-4, a)
        self.assertGreater(v["arrow_pixels"], 20, "no arrow pixels at the largest cuff force")
        self.assertEqual(v["arrow_pixels_forces_off"], 0, "magenta pixels that are not the arrows")
        screenshot(page, "report_run.png")

    def test_sweep_page_draws_its_plots(self):
        page = self.sweep_dir / "report.html"
        result, log = self_test(page)
        self.assertEqual(result["errors"], [])
        self.assertEqual(console_errors(log), [])
        self.assertNotIn("viewer", result)
        self.assertGreater(result["plots"], 0)
        self.assertEqual(result["plots_drawn"], result["plots"], result["series_pixels"])
        screenshot(page, "report_sweep.png")

    def test_evaluation_page_draws_its_plots(self):
        result, log = self_test(self.eval_dir / "report.html")
        self.assertEqual(result["errors"], [])
        self.assertEqual(console_errors(log), [])
        self.assertEqual(result["plots"], 3)  # ISE, cuff RMS and chattering per subject
        self.assertEqual(result["plots_drawn"], 3, result["series_pixels"])

    def test_the_page_loads_nothing(self):
        for page in (self.run_dir / "report.html", self.sweep_dir / "report.html", self.eval_dir / "report.html"):
            html = page.read_text(encoding="utf-8")
            self.assertIsNone(re.search(r"<(script|link|img|iframe)[^>]+(src|href)\s*=", html, re.I), page)
            self.assertNotIn("@import", html)

    def test_view_rebuilds_the_page_and_refuses_what_is_not_a_run(self):
        page = self.run_dir / "report.html"
        before = page.read_bytes()
        page.unlink()
        r = exozero("view", str(self.run_dir))
        self.assertIn("report.html", r.stdout)
        self.assertEqual(page.read_bytes(), before, "view wrote another page than compare")
        with tempfile.TemporaryDirectory() as tmp:
            for summary, expected in ((None, "not a run directory (no summary.json)"),
                                      ("{", "not valid JSON"),
                                      ('{"a": 1}', "not a run, sweep or evaluation summary"),
                                      ('{"controller_order": ["itsmc"], "controllers": {}, "scenario": {}}',
                                       "itsmc.csv: missing, and no series.h5 beside it (expected the time series of 'itsmc')")):
                if summary is not None:
                    (pathlib.Path(tmp) / "summary.json").write_text(summary)
                r = subprocess.run([CLI, "view", tmp], capture_output=True, text=True)
                self.assertEqual(r.returncode, 1)
                lines = r.stderr.strip().splitlines()
                self.assertEqual(len(lines), 1, r.stderr)
                self.assertIn(expected, lines[0])
                self.assertIn(tmp, lines[0])
                self.assertFalse((pathlib.Path(tmp) / "report.html").exists())

    def test_view_draws_a_run_whose_series_holds_subnormal_numbers(self):
        # A protective stop's damped hold decays towards zero, and the CSV can hold values such as
        # 1e-310; the page rounds them like any other number instead of failing.
        with tempfile.TemporaryDirectory() as tmp:
            run = pathlib.Path(tmp) / "run"
            shutil.copytree(self.run_dir, run)
            (run / "report.html").unlink()
            csv = run / "itsmc.csv"
            lines = csv.read_text().splitlines()
            cells = lines[5].split(",")
            cells[1] = "1e-310"
            lines[5] = ",".join(cells)
            csv.write_text("\n".join(lines) + "\n")
            exozero("view", str(run))
            data = page_data(run / "report.html")
            self.assertIsInstance(data, dict)


if __name__ == "__main__":
    unittest.main()
