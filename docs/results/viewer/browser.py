"""A headless chromium on the view's page, reading its text every 0.5 s, for argv[2] seconds."""
import sys, time
from playwright.sync_api import sync_playwright
with sync_playwright() as pw:
    b = pw.chromium.launch(executable_path="/usr/bin/chromium", args=["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"])
    page = b.new_page(viewport={"width": 900, "height": 700})
    page.goto(sys.argv[1]); page.wait_for_selector("canvas", timeout=60000)
    print("page open", flush=True)
    t0 = time.time()
    while time.time() - t0 < float(sys.argv[2]):
        page.inner_text("body"); time.sleep(0.5)
    b.close()
