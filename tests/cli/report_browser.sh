#!/usr/bin/env bash
# report_browser.sh - `lagrange report` opened in a real browser (headless
# Chromium), one example of each kind: particles (double_pendulum), beams
# (example4_simply_supported_fourier), bodies (slider_crank), aero (goland_wing with
# --speeds).  For each, after the page's scripts ran:
#   - one KaTeX-typeset element per coordinate (class lg-eq holding
#     .katex), and no TeX left outside KaTeX's own annotation and the
#     data-tex attributes;
#   - the figures the model calls for: the beams' shapes for a beam, the
#     mechanism's modes and its animation for points, the time response
#     always, V-g/V-f with --speeds;
#   - the animation's positions at two moments of page time differ (a probe
#     script appended to a copy of the page records them into the DOM: at
#     300 ms, and at the first 50 ms tick that differs, 2 s at most);
#   - no URL the page could fetch: no http/https in the file but the two
#     W3C namespace names KaTeX's script passes to createElementNS (names,
#     never fetched), no src=/href= but data: and #, and the page is loaded
#     with every host name unresolvable;
#   - no console message (Chromium's stderr with --enable-logging);
#   - its screenshot is not blank (PNG decoded with zlib: many colours).
# Every bundled example's report is also built and its size and build time
# printed (not checked against a clock: the machine may be loaded).
# LG_REPORT_SHOTS=DIR keeps the screenshots there.
set -u
. "$(dirname "$0")/lib/common.bash"
browser=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$browser" ]; then
    echo "FAIL chromium is not installed (scripts/install-deps.sh --test installs it)"
    echo "0 passed, 1 failed"
    exit 1
fi
export BROWSER="$browser"
exec "$PYTHON" - <<'PY'
import glob, os, re, struct, subprocess, time, zlib
from concurrent.futures import ThreadPoolExecutor
from lgcheck import Checker, example, run, TMP, EXAMPLES

c = Checker()
CASES = [  # kind, example, options
    ("particles", "double_pendulum.lgr", ["--t-end", "2"]),
    ("beams", "example4_simply_supported_fourier.lgr", ["--t-end", "0.5"]),
    ("bodies", "slider_crank.lgr", ["--t-end", "1"]),
    ("aero", "goland_wing.lgr", ["--t-end", "0.2", "--speeds", "50:250:30"]),
]
NAMESPACES = {"http://www.w3.org/2000/svg", "http://www.w3.org/1998/Math/MathML"}
PROBE = """<script>(function(){var pts=function(){var l=document.querySelector(
'#lg-anim .lg-link');return l?l.getAttribute('points'):'none';};
var rec=function(id,v){var p=document.createElement('pre');p.id=id;p.textContent=v;
document.body.appendChild(p);};
setTimeout(function(){var a=pts(),n=0;rec('probe-a',a);
var w=setInterval(function(){var b=pts();if(b!==a||++n>=40){clearInterval(w);rec('probe-b',b);}},
50);},300);})();</script>"""


def png_pixels(path):
    """(width, height, rows of RGBA bytes) of an 8-bit RGB(A) PNG."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, w = 8, b"", 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, ctype = struct.unpack(">IIBB", body[:10])
            bpp = {2: 3, 6: 4}[ctype]
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw, stride, rows, prev = zlib.decompress(idat), w * bpp, [], bytearray(w * bpp)
    for y in range(h):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, cc = prev[i], prev[i - bpp] if i >= bpp else 0
            if f == 1: line[i] = (line[i] + a) & 255
            elif f == 2: line[i] = (line[i] + b) & 255
            elif f == 3: line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - cc
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - cc)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else cc)) & 255
        rows.append(bytes(line))
        prev = line
    return w, h, bpp, rows


def browse(kind, html):
    probe = os.path.join(TMP, kind + "-probe.html")
    with open(probe, "w") as f:
        f.write(html.replace("</body>", PROBE + "</body>"))
    shot = os.path.join(os.environ.get("LG_REPORT_SHOTS") or TMP, "report-%s.png" % kind)
    flags = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
             "--disable-background-networking", "--disable-component-update", "--disable-sync",
             "--host-resolver-rules=MAP * ~NOTFOUND", "--hide-scrollbars",
             "--user-data-dir=" + os.path.join(TMP, "profile-" + kind),
             "--enable-logging=stderr", "--v=0", "--window-size=900,1300",
             "--virtual-time-budget=3000", "--screenshot=" + shot, "--dump-dom",
             "file://" + probe]
    p = subprocess.run([os.environ["BROWSER"]] + flags, capture_output=True, text=True,
                       timeout=120)
    return p.stdout, p.stderr, shot


def expected_figures(model_text, options):
    figs = {"lg-fig-time"}
    has_beam = re.search(r"^\s*beam\s", model_text, re.M)
    has_point = re.search(r"^\s*point\s", model_text, re.M)
    if has_beam: figs.add("lg-fig-beams")
    if has_point: figs |= {"lg-fig-modes", "lg-fig-anim"}
    if not has_beam and not has_point: figs.add("lg-fig-shapes")
    if "--speeds" in options: figs.add("lg-fig-flutter")
    return figs


def ncoords(model):
    r = run(["check", model])
    m = re.search(r"^coordinates \((\d+)\)", r.out, re.M)
    return int(m.group(1)) if m else -1


def strip_tex_carriers(dom):
    dom = re.sub(r"<script\b.*?</script>", "", dom, flags=re.S)
    dom = re.sub(r"<style\b.*?</style>", "", dom, flags=re.S)
    dom = re.sub(r"<annotation\b.*?</annotation>", "", dom, flags=re.S)
    dom = re.sub(r'data-tex="[^"]*"', "", dom)
    return re.sub(r'<pre class="lg-model">.*?</pre>', "", dom, flags=re.S)


built = {}
for kind, name, opts in CASES:
    out = os.path.join(TMP, kind + ".html")
    t0 = time.monotonic()
    r = run(["report", example(name), "-o", out] + opts)
    dt = time.monotonic() - t0
    c.check("%s: report builds (%.2f s)" % (kind, dt), r.rc == 0 and os.path.exists(out),
            r.describe())
    if r.rc == 0:
        built[kind] = (name, opts, open(out).read())

with ThreadPoolExecutor(max_workers=2) as pool:
    results = dict(zip(built, pool.map(lambda k: browse(k, built[k][2]), built)))

for kind, (name, opts, html) in built.items():
    dom, log, shot = results[kind]
    text = open(example(name)).read()
    n = ncoords(example(name))
    eqs = re.findall(r'<div class="lg-eq"[^>]*>(.*?)</div>\s*(?=<div class="lg-|<h2)', dom, re.S)
    typeset = [e for e in eqs if 'class="katex"' in e]
    c.check("%s: %d equations typeset, one per coordinate" % (kind, n),
            n > 0 and len(typeset) == n, "got %d typeset of %d" % (len(typeset), len(eqs)))
    bare = strip_tex_carriers(dom)
    leftover = re.findall(r"\\(?:begin|end|frac|ddot|dot|left|right|sin|cos)\b", bare)
    c.check("%s: no raw TeX left" % kind, not leftover and 'class="katex-error"' not in bare,
            str(leftover[:5]))
    figs = set(re.findall(r'<figure class="lg-fig" id="([^"]+)"', dom))
    want = expected_figures(text, opts)
    c.check("%s: figures %s" % (kind, sorted(want)), figs == want, "got %s" % sorted(figs))
    c.check("%s: no part failed" % kind, 'class="lg-failed"' not in bare,
            "; ".join(re.findall(r'class="lg-failed">([^<]*)', dom))[:300])
    a = re.search(r'<pre id="probe-a">([^<]*)</pre>', dom)
    b = re.search(r'<pre id="probe-b">([^<]*)</pre>', dom)
    if "lg-fig-anim" in want:
        c.check("%s: the animation moves between two moments" % kind,
                a and b and a.group(1) not in ("", "none") and a.group(1) != b.group(1),
                "a=%s b=%s" % (a and a.group(1)[:60], b and b.group(1)[:60]))
    urls = set(re.findall(r"https?://[^\s\"'<>)\\]*", html)) - NAMESPACES
    c.check("%s: no http/https URL in the file" % kind, not urls, str(sorted(urls)[:5]))
    nohtml = re.sub(r"<script\b.*?</script>", "", html, flags=re.S)
    refs = [m for m in re.findall(r"""(?:src|href)\s*=\s*["']?([^"'\s>]*)""", nohtml)
            if not m.startswith(("data:", "#"))]
    refs += [m for m in re.findall(r"url\(\s*['\"]?([^)'\"]*)", html) if not m.startswith("data:")]
    c.check("%s: no reference to another file" % kind, not refs, str(refs[:5]))
    console = [l for l in log.splitlines() if "CONSOLE" in l]
    c.check("%s: no console message" % kind, not console, " | ".join(console)[:300])
    ok = os.path.exists(shot)
    if ok:
        w, h, bpp, rows = png_pixels(shot)
        colours = set()
        for row in rows[::7]:
            for x in range(0, w * bpp, bpp * 5):
                colours.add(row[x:x + 3])
        c.check("%s: screenshot not blank (%d colours sampled)" % (kind, len(colours)),
                len(colours) > 20)
    else:
        c.check("%s: screenshot taken" % kind, False, log[-300:])

# Every bundled example: size and build time (printed; stiff examples get a short T).
SHORT = {"constrained_wing_root.lgr": "0.1", "example5_cantilever_normal_modes.lgr": "0.2"}
for path in sorted(glob.glob(os.path.join(EXAMPLES, "*.lgr"))):
    name = os.path.basename(path)
    opts = ["--t-end", SHORT.get(name, "1")]
    if re.search(r"^\s*(airfoil|lifting_surface)\s", open(path).read(), re.M):
        opts += ["--speeds", "20:200:20"]
    out = os.path.join(TMP, "all.html")
    t0 = time.monotonic()
    r = run(["report", path, "-o", out] + opts)
    dt = time.monotonic() - t0
    size = os.path.getsize(out) if r.rc == 0 else 0
    print("     %-40s %6.0f ms %8.0f kB" % (name, 1000 * dt, size / 1000))
    c.check("%s: report built, under 3 MB" % name, r.rc == 0 and size < 3e6, r.describe())
raise SystemExit(c.summary())
PY
