#!/usr/bin/env python3
"""Opens the report.html of a twin run, a Panda run, a compare, an identify, an excite and a
preview in headless Chromium (Debian's `chromium`) and fails on any JavaScript error, any resource
the page loads (a self-contained page loads none), charts or series missing, or a blank 3-D view.
Screenshots go to <work>/screenshots/. Exit 77 (ctest: skipped) when chromium is absent.

Usage: report_browser_test.py CADAPT_BINARY SOURCE_DIR WORK_DIR
"""
import html
import json
import os
import re
import shutil
import signal
import subprocess
import sys

CHROMIUM_FLAGS = [
    "--headless=new", "--no-sandbox",  # root (CI) needs --no-sandbox
    "--disable-dev-shm-usage",  # a container's 64 MB /dev/shm crashes or blanks the renderer
    "--use-angle=swiftshader", "--enable-unsafe-swiftshader",  # WebGL without a GPU
    "--no-first-run", "--disable-extensions", "--disable-background-networking",
    "--disable-component-update", "--disable-sync", "--hide-scrollbars",
    "--enable-logging=stderr", "--v=0", "--window-size=1280,2600",
    "--virtual-time-budget=4000",
]


def run_chromium(cmd, timeout):
    """The finished process (returncode, stdout, stderr), or None if it did not finish within
    `timeout` seconds: then its process group (the browser and its renderer, GPU and utility
    children) is killed, so that nothing is left running."""
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         start_new_session=True)
    try:
        out, err = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        try:
            os.killpg(p.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        p.communicate()
        return None
    return subprocess.CompletedProcess(cmd, p.returncode, out, err)


def run(cmd, **kw):
    print("+", " ".join(cmd), flush=True)
    return subprocess.run(cmd, check=True, **kw)


def main():
    cadapt, source, work = sys.argv[1], sys.argv[2], sys.argv[3]
    if os.path.isdir(work):
        shutil.rmtree(work)
    os.makedirs(os.path.join(work, "screenshots"))
    out = lambda name: os.path.join(work, name)
    # Without the libraries (CADAPT_JAVASCRIPT_DIR names an empty folder): the command still
    # works, the page is the plain one, and one line says what to install.
    os.makedirs(out("nolibs"), exist_ok=True)
    plain = subprocess.run([cadapt, "simulate", "-q", "--no-plots", "-o", out("nolibs/run"),
                            "--set", "simulation.duration=1"], capture_output=True, text=True,
                           env=dict(os.environ, CADAPT_JAVASCRIPT_DIR=out("nolibs")))
    notices = [l for l in plain.stderr.splitlines() if "report.html" in l]
    page = open(out("nolibs/run/report.html")).read()
    if plain.returncode != 0 or len(notices) != 1 or "apt-get install libjs-dygraphs" not in \
            notices[0] or "cadapt-data" in page or "<table>" not in page:
        print("FAILED: without the libraries: exit %d, stderr %r" % (plain.returncode, plain.stderr))
        return 1
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    if not browser:
        print("SKIPPED: chromium is not installed (apt-get install chromium; .ci/run installs it)")
        return 77
    panda = os.path.join(source, "configs", "panda.yaml")
    # The folders: each command as a user types it (short runs: the page is what is tested).
    run([cadapt, "simulate", "-q", "--no-plots", "-o", out("twin"),
         "--set", "simulation.duration=20"])
    run([cadapt, "simulate", panda, "-q", "--no-plots", "-o", out("panda"),
         "--set", "simulation.duration=6"])
    run([cadapt, "compare", "-q", "--no-plots", "-o", out("compare"),
         "--set", "simulation.duration=8", "-c", "composite_friction,slotine_li,pd_gravity"])
    run([cadapt, "identify", out("twin/log.csv"), "-q", "--no-plots", "-o", out("identify")])
    run([cadapt, "excite", "-q", "--no-plots", "-o", out("excite"), "--evaluations", "40",
         "--no-check"])
    run([cadapt, "preview", panda, "-q", "-o", out("preview")])
    # What each page must show: charts at least, series at least, a 3-D view.
    pages = {
        "twin": (8, 15, True),
        "panda": (8, 50, True),
        "compare": (3, 18, False),
        "identify": (3, 6, False),
        "excite": (3, 6, True),
        "preview": (3, 14, True),
    }
    failures = []
    for name, (charts, series, scene) in pages.items():
        page = out(name + "/report.html")
        shot = out("screenshots/" + name + ".png")
        profile = out("profile-" + name)
        # A headless Chromium may never exit on a saturated machine (seen once here, on the
        # identify page, with two busy loops beside `ctest -j2`): its whole process group is
        # killed after 240 s and the page opened once more with a fresh profile; a second
        # timeout fails the test.
        proc = None
        for attempt in (1, 2):
            proc = run_chromium([browser] + CHROMIUM_FLAGS + [
                "--user-data-dir=%s-%d" % (profile, attempt), "--screenshot=" + shot,
                "--dump-dom", "file://" + page], 240)
            if proc is not None:
                break
            print("%s: chromium did not finish within 240 s (attempt %d of 2)" % (name, attempt),
                  flush=True)
        if proc is None:
            failures.append("%s: chromium did not finish within 240 s, twice" % name)
            continue
        dom = proc.stdout
        m = re.search(r'<pre id="cadapt-status"[^>]*>([^<]*)</pre>', dom)
        problems = []
        if not m:
            problems.append("no status element in the DOM (chromium exit %d)" % proc.returncode)
            status = {}
        else:
            status = json.loads(html.unescape(m.group(1)))
        if status.get("state") != "ok":
            problems.append("state %r" % status.get("state"))
        if status.get("errors"):
            problems.append("JavaScript errors: %s" % status["errors"])
        if status.get("resources"):
            problems.append("resources loaded (the page must be self-contained): %s"
                            % status["resources"])
        if status.get("charts", 0) < charts:
            problems.append("%s charts drawn, expected >= %d" % (status.get("charts"), charts))
        if status.get("series", 0) < series:
            problems.append("%s series drawn, expected >= %d" % (status.get("series"), series))
        drawn = dom.count('class="dygraph-legend')
        if status.get("charts", 0) and drawn == 0 and dom.count("<canvas") < charts:
            problems.append("the DOM holds no chart canvases")
        if scene and status.get("scene") != "nonblank":
            problems.append("3-D view %r (pixels %s)" % (status.get("scene"),
                                                        status.get("scene_pixels")))
        console = [l for l in proc.stderr.splitlines()
                   if "CONSOLE" in l and ("Uncaught" in l or "Error" in l)]
        if console:
            problems.append("console errors: %s" % console[:5])
        if not os.path.exists(shot) or os.path.getsize(shot) < 20000:
            problems.append("no screenshot (or a blank one)")
        size = os.path.getsize(page)
        print("%-9s %7.2f MB  %s" % (name, size / 1e6, json.dumps(status)))
        if problems:
            failures.append("%s: %s" % (name, "; ".join(problems)))
        shutil.rmtree(profile, ignore_errors=True)
    print("screenshots in", out("screenshots"))
    if failures:
        print("FAILED:\n  " + "\n  ".join(failures))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
