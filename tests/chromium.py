"""Debian's Chromium as the tests and benchmarks start it: the flags that keep it off the
network (this machine has none, and Chromium's background connections are refused many at
a time otherwise), and a Selenium driver through Debian's chromedriver (no download)."""
import shutil

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
CHROMEDRIVER = shutil.which("chromedriver")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync", "--hide-scrollbars"]


def driver(window: str = "1400,1000"):
    """A Selenium Chrome driver on Debian's Chromium and chromedriver, headless, browser
    console logged (``driver.get_log("browser")``)."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for flag in ["--headless=new" if f == "--headless" else f for f in FLAGS] + [f"--window-size={window}",
                                                                                 "--disable-dev-shm-usage"]:
        opts.add_argument(flag)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    return webdriver.Chrome(service=Service(executable_path=CHROMEDRIVER), options=opts)
