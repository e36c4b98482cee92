#!/usr/bin/env bash
# `hinflow report DIR` writes DIR/index.html, the results page. On a small results folder made
# here (Orr–Sommerfeld values, a few frequency responses, a quick design, two short nonlinear
# runs, and one extra PNG whose name needs HTML and URL escaping), the page is opened in headless
# Chromium and checked:
#   (a) every <img> loaded (a copy of the page with a small script appended records, after the
#       load event, img.complete && img.naturalWidth > 0 for each image; the page itself has no
#       script), and every PNG below DIR is on the page;
#   (b) every relative href/src names a file that exists (and every #anchor an id); nothing is
#       fetched from elsewhere;
#   (c) a screenshot of it exists and is not blank;
#   (d) the expected sections, tables and captions are there, and every table row of summary.md
#       is a row of the page (the two are written by the same code).
# The checker must be able to fail: a PNG deleted in a copy of the folder is reported by name as
# a broken image and a broken link, and a blank page as blank. A folder with only some of the
# stages gets a page with only those sections.
# $1 = hinflow executable, $2 = source directory.
set -euo pipefail
HF="$1"; SRC="$2"
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
export HINFLOW_QUIET=1 OMP_NUM_THREADS=${OMP_NUM_THREADS:-1}  # small problems: one thread is quickest on a busy machine
CHROMIUM=${HINFLOW_CHROMIUM:-/usr/bin/chromium}
PY=/usr/bin/python3
fail() { echo "test_results_page: FAIL: $*"; exit 1; }
[ -x "$CHROMIUM" ] || fail "no $CHROMIUM (Debian package chromium, scripts/install-deps.sh installs it)"

# ---- the checker: check_page.py DIR [--expect TEXT]... [--absent TEXT]... [--summary-tables] ----
cat > "$T/check_page.py" <<'PY'
import argparse, html, html.parser, os, re, shutil, subprocess, sys, tempfile, urllib.parse
from PIL import Image

ap = argparse.ArgumentParser()
ap.add_argument("dir")
ap.add_argument("--chromium", required=True)
ap.add_argument("--checks", default="abcd", help="which of (a) images, (b) links, (c) screenshot, (d) content")
ap.add_argument("--expect", action="append", default=[], help="(d): a text the page must show")
ap.add_argument("--absent", action="append", default=[], help="(d): a text the page must not show")
ap.add_argument("--summary-tables", action="store_true", help="(d): every table row of summary.md is a row of the page")
a = ap.parse_args()
d = os.path.abspath(a.dir)
page = os.path.join(d, "index.html")
bad = []
def ok(msg): print("  ok:", msg)
def no(msg): print("  FAIL:", msg); bad.append(msg)

class Page(html.parser.HTMLParser):
    """The page's references, images, ids, tags, table rows (cell texts), figure captions and text."""
    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.refs, self.imgs, self.ids, self.tags, self.rows, self.caps = [], [], set(), [], [], []
        self.text, self.row, self.cell, self.cap = [], None, None, None
    def handle_starttag(self, tag, attrs):
        at = dict(attrs)
        self.tags.append(tag)
        if "id" in at: self.ids.add(at["id"])
        for k in ("href", "src"):
            if k in at: self.refs.append((tag, k, at[k]))
        if tag == "img": self.imgs.append(at.get("src", ""))
        if tag == "tr": self.row = []
        if tag in ("td", "th"): self.cell = []
        if tag == "figcaption": self.cap = []
    def handle_endtag(self, tag):
        if tag in ("td", "th") and self.cell is not None and self.row is not None:
            self.row.append(" ".join("".join(self.cell).split())); self.cell = None
        if tag == "tr" and self.row is not None: self.rows.append(self.row); self.row = None
        if tag == "figcaption" and self.cap is not None: self.caps.append("".join(self.cap)); self.cap = None
    def handle_data(self, data):
        self.text.append(data)
        for b in (self.cell, self.cap):
            if b is not None: b.append(data)

def chromium(path, *args):
    with tempfile.TemporaryDirectory() as prof:
        return subprocess.run([a.chromium, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                               "--no-first-run", "--disable-extensions", "--user-data-dir=" + prof, *args,
                               "file://" + urllib.parse.quote(path)], capture_output=True, text=True, timeout=90)

def check_images(src, p):
    """(a) every PNG below the folder (not hidden) is an image of the page with a caption, and every
    image loads in Chromium (a hidden copy of the page with a script that records them)."""
    shown = {urllib.parse.unquote(s) for s in p.imgs}
    pngs = []
    for root, dirs, files in os.walk(d):
        dirs[:] = [x for x in dirs if not x.startswith(".")]
        pngs += [os.path.relpath(os.path.join(root, f), d) for f in files if f.endswith(".png") and not f.startswith(".")]
    missing = sorted(set(pngs) - shown)
    if missing: no(f"PNGs not on the page: {missing}")
    else: ok(f"all {len(pngs)} PNGs of the folder are on the page")
    short = [c for c in p.caps if len(c) < 60]
    if len(p.caps) != len(p.imgs) or short: no(f"{len(p.imgs)} images, {len(p.caps)} captions, short ones: {short}")
    else: ok(f"{len(p.caps)} figures, each with a caption")
    probe = os.path.join(d, ".page_check.html")
    script = ("<script>window.addEventListener('load', function () { var o = [];"
              " document.querySelectorAll('img').forEach(function (i) {"
              " o.push((i.complete && i.naturalWidth > 0 ? 'LOADED ' : 'BROKEN ') + i.getAttribute('src')); });"
              " var e = document.createElement('pre'); e.id = 'img-check';"
              " e.textContent = o.join('\\n') + '\\nIMAGES ' + o.length; document.body.appendChild(e); });</script>")
    open(probe, "w", encoding="utf-8").write(src.replace("</body>", script + "\n</body>"))
    try:
        r = chromium(probe, "--dump-dom")
    finally:
        os.remove(probe)
    m = re.search(r'<pre id="img-check">(.*?)</pre>', r.stdout, re.S)
    if not m:
        no("Chromium's DOM has no image record (the load event did not come?)")
        return
    lines = [html.unescape(l) for l in m.group(1).splitlines()]
    failed = [l[len("BROKEN "):] for l in lines if l.startswith("BROKEN ")]
    n = int(lines[-1].split()[1]) if lines and lines[-1].startswith("IMAGES ") else -1
    for f in failed: no(f"image not loaded in Chromium: {urllib.parse.unquote(f)}")
    if n != len(p.imgs): no(f"Chromium saw {n} images, the page has {len(p.imgs)}")
    elif not failed: ok(f"Chromium loaded all {n} images")

def check_links(p):
    """(b) nothing from elsewhere, every relative target exists, every #anchor is an id."""
    for t in ("script", "link", "iframe", "object", "embed"):
        if t in p.tags: no(f"the page has a <{t}>")
    broken = 0
    for tag, k, v in p.refs:
        u = urllib.parse.urlsplit(v)
        if u.scheme or u.netloc:
            no(f"<{tag} {k}={v!r}> points outside the folder"); broken += 1
        elif not u.path:
            if u.fragment not in p.ids: no(f"<{tag} {k}={v!r}>: no element with id {u.fragment!r}"); broken += 1
        elif not os.path.exists(os.path.join(d, urllib.parse.unquote(u.path))):
            no(f"broken link <{tag} {k}={v!r}>: {urllib.parse.unquote(u.path)} does not exist"); broken += 1
    if not broken: ok(f"{len(p.refs)} href/src, all relative and all present")

def check_screenshot():
    """(c) a screenshot that is not blank."""
    with tempfile.TemporaryDirectory() as t:
        shot = os.path.join(t, "page.png")
        chromium(page, "--window-size=1280,1800", "--screenshot=" + shot)
        if not os.path.isfile(shot):
            no("Chromium wrote no screenshot")
            return
        im = Image.open(shot).convert("RGB")
        colours = im.getcolors(maxcolors=1 << 24)
        inked = 1 - max(colours)[0] / (im.width * im.height)  # off the most common colour
        if im.size != (1280, 1800) or inked < 0.005 or len(colours) < 20:
            no(f"screenshot {im.size} is blank: {inked:.1%} of its pixels off the background, {len(colours)} colours")
        else: ok(f"screenshot {im.size[0]} x {im.size[1]}: {inked:.1%} of the pixels inked, {len(colours)} colours")
        if os.environ.get("HINFLOW_PAGE_SHOT"): shutil.copy(shot, os.environ["HINFLOW_PAGE_SHOT"])

def check_content(p):
    """(d) the expected texts, and summary.md's table rows among the page's."""
    text = " ".join("".join(p.text).split())
    for e in a.expect:
        if e not in text: no(f"missing on the page: {e!r}")
    for e in a.absent:
        if e in text: no(f"on the page but should not be: {e!r}")
    ok(f"{len(a.expect)} expected texts checked, {len(a.absent)} absent ones")
    if a.summary_tables:
        rows = [[" ".join(c.replace("`", "").split()) for c in l.strip()[1:-1].split(" | ")]
                for l in open(os.path.join(d, "summary.md"), encoding="utf-8") if l.startswith("| ")]
        lost = [r for r in rows if r not in p.rows]
        if lost: no(f"{len(rows)} table rows in summary.md, not on the page: {lost}")
        else: ok(f"all {len(rows)} table rows of summary.md are rows of the page")

if not os.path.isfile(page):
    no(f"no {page}"); sys.exit(1)
src = open(page, encoding="utf-8").read()
p = Page(); p.feed(src)
if "a" in a.checks: check_images(src, p)
if "b" in a.checks: check_links(p)
if "c" in a.checks: check_screenshot()
if "d" in a.checks: check_content(p)
sys.exit(1 if bad else 0)
PY
check() { "$PY" "$T/check_page.py" --chromium "$CHROMIUM" "$@"; }

# ---- a small results folder ---------------------------------------------------------------------
R="$T/res"; mkdir -p "$R"
"$HF" os --re 10000 --alpha 1 --json > "$R/os_temporal_alpha1.json"
"$HF" os --re 10000 --omega 0.22 --json > "$R/os_w022.json"
"$HF" os --re 10000 --neutral --json > "$R/os_neutral.json"
"$HF" freqresp "$SRC/examples/paper.toml" --omega 0.1,0.17,0.2,0.22,0.25,0.27,0.4 --out "$R/freqresp.h5" > /dev/null
"$HF" freqresp "$SRC/examples/paper.toml" --omega 0.22 --out "$R/freqresp_w022.h5" > /dev/null
# a quick design: examples/study_quick.toml's reduced resolution, one reduced controller (ca. 7 s with its figures)
"$HF" design "$SRC/examples/paper.toml" --out "$R/design" --set channel.chebyshev_order=30 \
  --set 'freqresp.omega=[0.001, 0.00316228, 0.01, 0.0316228, 0.0681292, 0.1, 0.13, 0.16, 0.175, 0.19, 0.205, 0.22, 0.235, 0.25, 0.265, 0.28, 0.31, 0.34, 0.37, 0.4, 0.46, 0.52, 0.58, 0.64, 0.7, 0.79, 0.88, 1, 1.4678, 2.15443, 4.64159, 10]' \
  --set design.gamma_tolerance=1e-2 --set design.weights.control_penalty=5.6e-5 --set 'design.reduction.orders=[16]' \
  --set 'design.reduction.methods=["performance"]' --set 'design.reduction.performance_levels=[1.05]' \
  --set design.reduction.smallest_order=false --set design.analysis.points=21 --set design.paper_weights_check=false \
  > /dev/null || [ $? = 5 ]  # exit 5: no robust-stability guarantee at this resolution; every output is written
SMALL=(--set cfd.grid.nx=120 --set cfd.grid.ny=25 --set cfd.t_end=20.0 --set "cfd.output.wall_times=[20.0]"
       --set "cfd.output.field_times=[]" --set cfd.threads=1)
"$HF" simulate "$SRC/examples/cfd_short.toml" --out "$R/cfd_case_uncontrolled" "${SMALL[@]}" > /dev/null
"$HF" simulate "$SRC/examples/cfd_short.toml" --out "$R/cfd_case_prop" "${SMALL[@]}" --set 'cfd.control.type="proportional"' \
  --set cfd.control.k=-0.005 --set cfd.control.x_start=20.0 --set cfd.control.x_end=30.0 \
  --set cfd.control.zero_mass_flux=true > /dev/null
mkdir -p "$R/extra figs"; cp "$R/design/fig8_weights.png" "$R/extra figs/a&b <c>.png"  # a name to escape
"$HF" report "$R" > /dev/null
test -s "$R/summary.md" || fail "no summary.md"
ls -a "$R" | grep -q '\.tmp' && fail "a temporary file is left in $R"

echo "test_results_page: the full folder"
check "$R" --summary-tables \
  --expect "The paper against hinflow" --expect "Orr–Sommerfeld (stability stage)" \
  --expect "Frequency responses of the channel (Figs. 3–5)" --expect "Robust H-infinity design (design/design.json)" \
  --expect "Closed loop against open loop (nonlinear runs)" --expect "Nonlinear simulation cfd_case_prop" \
  --expect "reduced controller" --expect "reduction at the most downstream sensor" --expect "paper (reference)" \
  --expect "Fig. 3 of the paper" --expect "Fig. 11:" --expect "Look for:" --expect "Drawn against cfd_case_uncontrolled" \
  --expect "the proportional law (33), k = -0.005" --expect "Other figures in this folder" --expect "extra figs/a&b <c>.png" \
  || fail "the page of the full folder"
grep -q 'extra%20figs/a%26b%20%3Cc%3E.png' "$R/index.html" || fail "the extra figure's path is not percent-encoded"
grep -q 'a&amp;b &lt;c&gt;.png' "$R/index.html" || fail "the extra figure's name is not HTML-escaped"

echo "test_results_page: a copy without cfd_case_prop/sensors.png (must fail, naming it)"
cp -a "$R" "$T/broken"; rm "$T/broken/cfd_case_prop/sensors.png"
set +e; check "$T/broken" --checks ab > "$T/broken.out" 2>&1; rc=$?; set -e
cat "$T/broken.out"
[ "$rc" != 0 ] || fail "the checker passed a page with a missing PNG"
grep -q "image not loaded in Chromium: cfd_case_prop/sensors.png" "$T/broken.out" || fail "(a) did not name the PNG"
grep -q "broken link .*cfd_case_prop/sensors.png does not exist" "$T/broken.out" || fail "(b) did not name the PNG"

echo "test_results_page: a blank page (must fail)"
mkdir -p "$T/blank"; printf '<!DOCTYPE html><html><body></body></html>\n' > "$T/blank/index.html"
set +e; check "$T/blank" --checks c > "$T/blank.out" 2>&1; rc=$?; set -e
cat "$T/blank.out"
[ "$rc" != 0 ] && grep -q "is blank" "$T/blank.out" || fail "the checker passed a blank page"

echo "test_results_page: a folder with the Orr–Sommerfeld values only"
mkdir -p "$T/os"; cp "$R"/os_*.json "$T/os/"
"$HF" report "$T/os" > /dev/null
check "$T/os" --summary-tables --expect "The paper against hinflow" --expect "Orszag 1971" \
  --absent "Frequency responses" --absent "Robust H-infinity design" --absent "Closed loop" --absent "Nonlinear simulation" \
  || fail "the page of the partial folder"
! grep -q "<img" "$T/os/index.html" || fail "the partial page shows images"
echo "test_results_page: all passed"
