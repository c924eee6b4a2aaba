#!/usr/bin/env python3
"""The run's pages in a real browser (issue 30, item 8): runs a small workflow through every
stage and the report, copies its store elsewhere (the pages must not depend on where the store
lies), and has headless Chromium (Debian's `chromium`) load the run index and the report index.
In the browser every image must load and every link must resolve; the pages must hold what a
reader needs: one row per instance with links to its artifact, log and parameters, the manifest,
the report's comparison with the paper and every artifact's provenance.

    check_in_browser.py --bin BUILD/bin [--keep DIR]
Exit 0 when all holds, 1 with the reasons otherwise."""
import argparse
import html.parser
import pathlib
import shutil
import subprocess
import sys
import tempfile

import yaml

WORKFLOW = """version: 1
description: the report's browser check - a small pile through a short window of trajectory 6
stages:
  body: {run: rubblepile, params: {sphere_count: 200}}
  flyby: {run: flyby, params: {trajectory: 6}, inputs: {body: body}}
  forcing:
    run: forcing
    params: {sites: "p_x,p_y,p_z", map_longitudes: 8, map_latitudes: 4}
    inputs: {body: body, flyby: flyby}
  pile:
    run: sandpile
    params: {material: glass_beads, free_grains: 60, floor_radius: 0.2, outlet_radius: 0.06, top_radius: 0.1,
             outlet_height: 0.08, cone_height: 0.08, gravity: 1e-3}
    threads: 1
  local:
    run: local
    params: {site: p_y, start_distance: 5.605, end_distance: 5.605, hold: 30}
    inputs: {sandpile: pile, forcing: forcing}
    threads: 1
  avalanche: {run: avalanche, inputs: {local: local, sandpile: pile}}
  report:
    run: report
    params: {title: browser check, dpi: 40}
    inputs: {body: body, flyby: flyby, forcing: forcing, sandpile: pile, local: local, avalanche: avalanche}
"""

# Loads PAGE in an iframe, then reports each image (loaded or not) and each link (an XHR of its
# target: file:// requests are allowed by --allow-file-access-from-files) into <pre id=out>.
CHECKER = """<!doctype html><meta charset=utf-8><iframe id=f src="{page}"></iframe><pre id=out>pending</pre>
<script>
const f = document.getElementById('f');
f.onload = async () => {{
  const d = f.contentDocument, lines = [];
  for (const img of d.images)
    lines.push((img.complete && img.naturalWidth > 0 ? 'image-ok ' : 'image-broken ') + img.getAttribute('src'));
  for (const a of d.querySelectorAll('a[href]')) {{
    if (a.getAttribute('href').startsWith('#')) continue;
    const ok = await new Promise(done => {{
      const x = new XMLHttpRequest();
      x.open('GET', a.href);
      x.onload = () => done(x.status === 0 || x.status === 200);
      x.onerror = () => done(false);
      try {{ x.send(); }} catch (e) {{ done(false); }}
    }});
    lines.push((ok ? 'link-ok ' : 'link-broken ') + a.getAttribute('href'));
  }}
  document.getElementById('out').textContent = 'checked\\n' + lines.join('\\n');
}};
</script>
"""


class Page(html.parser.HTMLParser):
    """The links, images, table rows and headings of a page."""

    def __init__(self, text):
        super().__init__()
        self.links, self.images, self.rows, self.headings, self._heading = [], [], 0, [], False
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "a" and "href" in a:
            self.links.append(a["href"])
        elif tag == "img":
            self.images.append(a.get("src", ""))
        elif tag == "tr":
            self.rows += 1
        elif tag in ("h1", "h2"):
            self._heading = True
            self.headings.append("")

    def handle_endtag(self, tag):
        if tag in ("h1", "h2"):
            self._heading = False

    def handle_data(self, data):
        if self._heading:
            self.headings[-1] += data


def in_browser(page):
    """What Chromium found on `page`: {'image-ok': [...], 'image-broken': [...], 'link-ok': [...], ...}."""
    checker = page.parent / f".check-{page.stem}.html"
    checker.write_text(CHECKER.format(page=page.name))
    # a profile of its own, and no /dev/shm (small in containers): what a CI machine has
    profile = tempfile.mkdtemp(prefix="tidepile-chromium-")
    done = subprocess.run(["chromium", "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                           f"--user-data-dir={profile}", "--allow-file-access-from-files",
                           "--virtual-time-budget=20000", "--dump-dom", checker.as_uri()],
                          capture_output=True, text=True, timeout=120)
    shutil.rmtree(profile, ignore_errors=True)
    checker.unlink()
    dom = done.stdout
    if "checked" not in dom:
        sys.exit(f"chromium did not finish checking {page} (exit {done.returncode}): {done.stderr[-2000:]}")
    found = {}
    for line in dom[dom.index("checked"):dom.index("</pre>")].splitlines()[1:]:
        kind, _, target = line.partition(" ")
        found.setdefault(kind, []).append(target)
    return found


def check_page(page, problems):
    found = in_browser(page)
    for kind in ("image-broken", "link-broken"):
        for target in found.get(kind, []):
            problems.append(f"{page}: {kind.replace('-', ' ')}: {target}")
    return Page(page.read_text()), found


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", required=True)
    ap.add_argument("--keep", default="")
    args = ap.parse_args()
    if shutil.which("chromium") is None:
        sys.exit("chromium is not installed: scripts/install-deps.sh --test installs it")
    work = pathlib.Path(args.keep or tempfile.mkdtemp(prefix="tidepile-browser-"))
    made = work / "made"
    made.mkdir(parents=True, exist_ok=True)
    (made / "wf.yaml").write_text(WORKFLOW)
    run = subprocess.run([str(pathlib.Path(args.bin, "tidepile")), "run", "wf.yaml", "-j", "2"], cwd=made,
                         capture_output=True, text=True, timeout=900)
    if run.returncode != 0:
        sys.exit(f"the workflow failed ({run.returncode}):\n{run.stdout}{run.stderr}")
    index_line = [line for line in run.stdout.splitlines() if line.startswith("Open ")]
    if not index_line or not index_line[-1].endswith("runs/wf/index.html"):
        sys.exit(f"the run's last line does not name its index: {run.stdout}")
    moved = work / "elsewhere"  # a copied store: every link relative
    shutil.rmtree(moved, ignore_errors=True)
    subprocess.run(["cp", "-a", str(made / ".tidepile"), str(moved)], check=True)
    shutil.rmtree(made / ".tidepile")
    run_dir = moved / "runs" / "wf"
    problems = []
    index, found = check_page(run_dir / "index.html", problems)
    manifest = yaml.safe_load((run_dir / "manifest.yaml").read_text())["instances"]
    for entry in manifest:
        stage = entry["stage"]
        for what in (f"outputs/{stage}/{stage}.h5", f"outputs/{stage}/{stage}.d/log.txt",
                     f"outputs/{stage}/{stage}.d/params.yaml"):
            if what not in index.links:
                problems.append(f"the run index has no link to {what}")
    if "manifest.yaml" not in index.links:
        problems.append("the run index has no link to the manifest")
    if index.rows < len(manifest) + 1:
        problems.append(f"the run index's table has {index.rows} rows for {len(manifest)} instances")
    report_link = "outputs/report/report.d/index.html"
    if report_link not in index.links:
        problems.append("the run index does not link the report")
    report, report_found = check_page(run_dir / report_link, problems)
    if len(report.images) < 8 or len(report_found.get("image-ok", [])) != len(report.images):
        problems.append(f"the report shows {len(report_found.get('image-ok', []))} of {len(report.images)} images")
    for heading in ("Compared with the paper", "Figures", "Provenance"):
        if heading not in report.headings:
            problems.append(f"the report has no '{heading}' section (it has {report.headings})")
    text = (run_dir / report_link).read_text()
    for words in ("trajectory 6", "glass_beads pile of", "at p_y", "§3.2", "§3.3"):
        if words not in text:
            problems.append(f"the report never says '{words}'")
    for p in problems:
        print("PROBLEM", p)
    print(f"browser check: run index {len(found.get('link-ok', []))} links resolved; report "
          f"{len(report_found.get('image-ok', []))} images loaded, {len(report_found.get('link-ok', []))} links; "
          f"{len(problems)} problems")
    if not problems and not args.keep:
        shutil.rmtree(work, ignore_errors=True)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
