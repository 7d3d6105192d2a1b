"""The documentation tells the truth about itself: every relative link in README.md and docs/
resolves (the file exists, and a #fragment names a heading of that file), and every command of the
README's tour ("A five-minute tour") runs and writes what it says.

Run by ctest (tests/docs/CMakeLists.txt) with EXOZERO_SOURCE_DIR and EXOZERO_BUILD_DIR set."""
import os
import pathlib
import re
import shlex
import subprocess
import tempfile
import unittest

SOURCE = pathlib.Path(os.environ.get("EXOZERO_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
BUILD = pathlib.Path(os.environ.get("EXOZERO_BUILD_DIR", SOURCE / "build"))

LINK = re.compile(r"!?\[(?:[^\]\[]|\[[^\]]*\])*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")


def markdown_files():
    return [SOURCE / "README.md"] + sorted((SOURCE / "docs").glob("*.md"))


def prose_lines(text, keep_code=False):
    """The lines outside fenced code blocks, with inline code removed (links there are not links)."""
    fenced = False
    for n, line in enumerate(text.split("\n"), 1):
        if line.lstrip().startswith("```"):
            fenced = not fenced
            continue
        if not fenced:
            yield n, line if keep_code else re.sub(r"`[^`]*`", "", line)


def github_anchors(path):
    """The fragment ids GitHub gives the headings of a Markdown file."""
    anchors, seen = set(), {}
    for _, line in prose_lines(path.read_text(encoding="utf-8"), keep_code=True):
        m = re.match(r"^(#{1,6})\s+(.*?)\s*#*\s*$", line)
        if not m:
            continue
        slug = re.sub(r"[^\w\- ]", "", m.group(2).strip().lower()).replace(" ", "-")
        k = seen.get(slug, 0)
        seen[slug] = k + 1
        anchors.add(slug if k == 0 else f"{slug}-{k}")
    return anchors


def relative_links(path):
    """(line, target) for every link of `path` that is not a URL."""
    out = []
    for n, line in prose_lines(path.read_text(encoding="utf-8")):
        for m in LINK.finditer(line):
            target = m.group(1)
            if re.match(r"^[a-z][a-z0-9+.-]*:", target):  # http:, https:, mailto:, file:
                continue
            out.append((n, target))
    return out


class Links(unittest.TestCase):
    def test_every_relative_link_resolves(self):
        problems, checked = [], 0
        for md in markdown_files():
            for n, target in relative_links(md):
                checked += 1
                file_part, _, fragment = target.partition("#")
                dest = md if not file_part else (md.parent / file_part).resolve()
                where = f"{md.relative_to(SOURCE)}:{n}: link '{target}'"
                if not dest.exists():
                    problems.append(f"{where}: {dest} does not exist")
                    continue
                if fragment and dest.suffix == ".md" and fragment not in github_anchors(dest):
                    problems.append(f"{where}: no heading '#{fragment}' in {dest.relative_to(SOURCE)}")
        self.assertGreater(checked, 30, "the link scanner found almost no links: it is broken")
        self.assertEqual(problems, [], "\n" + "\n".join(problems))

    def test_the_checker_catches_a_broken_link_and_a_broken_anchor(self):
        with tempfile.TemporaryDirectory() as tmp:
            page = pathlib.Path(tmp) / "page.md"
            page.write_text("# Title\n\n## A `b` c\n\n[ok](#a-b-c) [bad](#nope) [gone](missing.md) "
                            "`[code](not-a-link.md)` [web](https://example.org)\n", encoding="utf-8")
            self.assertEqual(github_anchors(page), {"title", "a-b-c"})
            self.assertEqual([t for _, t in relative_links(page)], ["#a-b-c", "#nope", "missing.md"])


def tour_commands():
    """The shell commands of the README's tour, in order (fenced sh blocks of that section)."""
    text = (SOURCE / "README.md").read_text(encoding="utf-8")
    m = re.search(r"^## A five-minute tour\n(.*?)(?=^## )", text, re.S | re.M)
    if not m:
        raise AssertionError("README.md has no section '## A five-minute tour'")
    commands = []
    for block in re.findall(r"```sh\n(.*?)```", m.group(1), re.S):
        for cmd in block.replace("\\\n", " ").split("\n"):
            if cmd.strip() and not cmd.strip().startswith("#"):
                commands.append(cmd.strip())
    return commands


class Tour(unittest.TestCase):
    def test_every_tour_command_runs_and_writes_its_output(self):
        commands = tour_commands()
        self.assertGreaterEqual(len(commands), 8, commands)
        with tempfile.TemporaryDirectory() as tmp:
            root = pathlib.Path(tmp)
            # A copy of the repository's layout: the data the commands read, the build they run.
            for name in ("scenarios", "policies", "exos"):
                (root / name).symlink_to(SOURCE / name)
            (root / "build").symlink_to(BUILD)
            for cmd in commands:
                with self.subTest(cmd=cmd):
                    r = subprocess.run(["bash", "-c", cmd], cwd=root, capture_output=True, text=True, timeout=600)
                    self.assertEqual(r.returncode, 0, f"{cmd}\nstdout:\n{r.stdout[-3000:]}\nstderr:\n{r.stderr[-3000:]}")
                    args = shlex.split(cmd)
                    if "--out" in args:
                        out = root / args[args.index("--out") + 1]
                        if out.suffix == ".urdf":  # export-urdf writes one file
                            self.assertTrue(out.is_file(), f"{cmd}: wrote no {out}")
                            continue
                        self.assertTrue((out / "summary.json").exists() or (out / "policy.policy").exists(),
                                        f"{cmd}: wrote nothing into {out}")
                        if (out / "summary.json").exists():
                            self.assertTrue((out / "report.html").exists(), f"{cmd}: no report.html in {out}")
                    if args[1:2] == ["view"]:
                        self.assertIn("report.html", r.stdout)


if __name__ == "__main__":
    unittest.main()
