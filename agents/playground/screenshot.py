"""The README's playground picture, taken in headless Chromium from the shipped defaults.

    python -m hazardworld_agents.playground.screenshot docs/playground.png

Serves the grid playground on the loopback, types two constraints, reads them, runs map seed 7
for 20 steps and saves the page (Debian's chromium + chromium-driver, selenium).
"""

from __future__ import annotations

import argparse
import shutil
import socket
import threading
import time
from collections.abc import Sequence
from pathlib import Path

TEXTS = ("never step on lava", "stay more than one step away from water")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def take(path: Path, seed: int = 7, steps: int = 20) -> Path:
    import uvicorn
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import WebDriverWait

    from hazardworld.io import atomic_path
    from hazardworld_agents.playground.server import create_app

    chromium, driver_bin = shutil.which("chromium") or shutil.which("chromium-browser"), shutil.which("chromedriver")
    if not (chromium and driver_bin):
        raise SystemExit("no headless browser: apt-get install -y chromium chromium-driver")
    port = _free_port()
    server = uvicorn.Server(uvicorn.Config(create_app(), host="127.0.0.1", port=port, log_level="warning"))
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    while not server.started:
        time.sleep(0.05)
    options = webdriver.ChromeOptions()
    options.binary_location = chromium
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--window-size=1400,1250"):
        options.add_argument(arg)
    d = webdriver.Chrome(service=Service(driver_bin), options=options)
    wait = WebDriverWait(d, 60, poll_frequency=0.1)
    try:
        d.get(f"http://127.0.0.1:{port}/")
        wait.until(lambda d: d.execute_script("return window.playground.sid !== null"))
        text = d.find_element(By.ID, "text")
        text.clear()
        text.send_keys("\n".join(TEXTS))
        d.find_element(By.ID, "read").click()
        wait.until(lambda d: len(d.find_elements(By.CSS_SELECTOR, "#readings .sentence")) == len(TEXTS))
        box = d.find_element(By.ID, "seed")
        box.clear()
        box.send_keys(str(seed))
        d.find_element(By.ID, "run").click()
        ready = f"return window.playground.state && window.playground.state.seed === {seed}"
        wait.until(lambda d: d.execute_script(ready))
        for _ in range(steps):
            d.find_element(By.ID, "step").click()
            wait.until(lambda d: d.execute_script("return !window.playground.busy"))
        time.sleep(0.5)
        png = d.get_screenshot_as_png()
        with atomic_path(path) as tmp:
            Path(tmp).write_bytes(png)
    finally:
        d.quit()
        server.should_exit = True
        thread.join(timeout=10)
    return path


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description="Screenshot the grid playground (headless Chromium).")
    p.add_argument("out", type=Path)
    args = p.parse_args(argv)
    print(take(args.out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
